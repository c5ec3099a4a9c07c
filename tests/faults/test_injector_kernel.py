"""The compiled injector: component protocol, turbine-file nominals, kernel == formulas, live table."""
import math
import random

import numpy as np
import pytest
import yaml

from windftc_faults import injector as injmod
from windftc_control.factory import injector_component, turbine_nominals
from windftc_faults.injector import (
    COLUMNS,
    N_COLS,
    SCHEMA,
    FaultInjector,
    injector_output,
)
from windftc_faults.models import OMEGA_N0, TIME_EPS, ZETA0, FaultSpec, pitch_dynamics
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.component import Component, port
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import FAULT_IDS, SENSOR_CHANNELS, layout
from windftc_interfaces.diagram import CH4, build_component
from windftc_interfaces.paths import config_path

DT = 0.01
S = {n: i for i, n in enumerate(layout("sensors"))}
P = {n: i for i, n in enumerate(layout("plant_params"))}
F = {n: i for i, n in enumerate(layout("fault_state"))}
RAW = tuple(
    {"rad": math.radians(3.0) + 0.001 * i, "rad/s": 1.7 if "omega_r" in c.name else 162.0,
     "N*m": 3.0e4, "W": 4.8e6, "m/s": 15.0}[c.unit]
    for i, c in enumerate(SENSOR_CHANNELS)
)


# ------------------------------------------------------------------ reference
def reference(specs, t, raw=RAW, omega_n0=OMEGA_N0, zeta0=ZETA0, eta_dt0=0.97):
    """Outputs at ``t`` straight from the formulas of models.py (windows in start order)."""
    s = list(raw)
    state = [0.0] * len(FAULT_IDS)
    w2 = [omega_n0 ** 2] * 3
    zw = [zeta0 * omega_n0] * 3
    pitch = False
    fric = 1.0
    offset = 0.0
    eff = 1.0
    for spec in sorted(specs, key=lambda x: x.start):
        if not (spec.start - TIME_EPS <= t < spec.end - TIME_EPS):
            continue
        a = spec.activation(t)
        k = FAULT_IDS.index(spec.id)
        state[k] = max(state[k], a)
        if spec.kind == "sensor_fixed":
            for n in spec.targets:
                s[S[n]] = (1.0 - a) * s[S[n]] + a * spec.value
        elif spec.kind == "sensor_gain":
            for n in spec.targets:
                s[S[n]] = (1.0 + a * (spec.gain - 1.0)) * s[S[n]]
        elif spec.kind == "drivetrain_friction":
            fric += a * spec.severity
        elif spec.kind == "converter_offset":
            offset += a * spec.value
        elif spec.kind == "drivetrain_efficiency":  # eta_dt = value at a = 1
            eff += a * (spec.value / eta_dt0 - 1.0)
        else:  # eq. GrindEQ__4-FF1_ with f = a * severity, superposed
            f = a * spec.severity
            wf, zf = spec.faulty_point
            b = spec.blade - 1
            w2[b] += f * (wf * wf - omega_n0 ** 2)
            zw[b] += f * (zf * wf - zeta0 * omega_n0)
            pitch = True
    wn = [math.sqrt(x) for x in w2] if pitch else [omega_n0] * 3
    ze = [z / w for z, w in zip(zw, wn)] if pitch else [zeta0] * 3
    return tuple(s), tuple(wn + ze + [fric, offset, eff]), tuple(state)


def sample_times(specs, duration):
    """Sample times t_k = k*DT around every window edge, inside ramps and in between."""
    ts = set()
    for w in specs:
        end = min(w.end, duration)
        for t in (w.start - DT, w.start, w.start + DT, 0.5 * (w.start + end), end - DT, end, end + DT):
            ts.add(t)
        if w.ramp > 0:
            ts.update((w.start + 0.25 * w.ramp, w.start + 0.5 * w.ramp, w.start + w.ramp))
        if w.ramp_out > 0:
            ts.update((end - 0.75 * w.ramp_out, end - 0.5 * w.ramp_out, end - 0.1 * w.ramp_out))
    ts.update((0.0, 10.0, duration))
    return sorted(round(t / DT) * DT for t in ts if 0.0 <= t <= duration)


def assert_matches(got, want, rel=1e-12):
    for g, w in zip(got, want):
        assert len(g) == len(w)
        assert g == pytest.approx(w, rel=rel, abs=1e-12)


# ------------------------------------------------------------------ protocol
def test_component_protocol_and_diagram_block():
    block = CH4.block("fault_injector")
    sc = load_scenario("thesis_ch4")
    inj = build_component(block, sc)
    assert isinstance(inj, FaultInjector) and isinstance(inj, Component)
    assert (inj.NAME, inj.INPUTS, inj.OUTPUTS) == (block.name, block.inputs, block.outputs)
    assert inj.update_kernel is None and inj.output_kernel is injector_output
    state, params, table = inj.arrays()
    assert all(a.dtype == np.float64 for a in (state, params, table))
    assert table.ndim == 2 and table.shape[1] == N_COLS == len(COLUMNS)
    assert table.shape[0] > len(sc.faults)  # spare rows for live windows
    assert state[injmod.S_COUNT] == len(sc.faults)
    assert np.all(np.diff(table[: len(sc.faults), injmod.C_START]) >= 0.0)  # sorted by start
    np.testing.assert_array_equal(params, SCHEMA.pack({"omega_n0": 11.11, "zeta0": 0.6, "eta_dt0": 0.97}))
    assert SCHEMA.numeric == ("omega_n0", "zeta0", "eta_dt0")
    # The protocol's array step (the fused loop's call) == the tuple API.
    raw = np.array(RAW)
    ids = [id(a) for a in inj.arrays()]
    for t in (10.0, 2050.0, 2950.0, 3515.0, 4200.0):
        outs = [a.copy() for a in inj.step_arrays(t, raw)]
        inj.reset()
        assert [tuple(a.tolist()) for a in outs] == list(inj.step(t, RAW))
        inj.reset()
    inj.reset()
    assert [id(a) for a in inj.arrays()] == ids  # reset rewrites in place


def test_kernel_called_directly_with_port_buffers():
    inj = FaultInjector(load_scenario("thesis_ch4").faults)
    raw = np.array(RAW)
    outs = [port(k) for k in inj.OUTPUTS]
    injector_output(2950.0, *inj.arrays(), raw, *outs)
    assert outs[1][P["omega_n2"]] == pytest.approx(3.42) and outs[2][F["F5"]] == 1.0
    assert tuple(outs[0]) == RAW


# -------------------------------------------------------- kernel == formulas
def test_kernel_matches_formulas_on_thesis_ch4():
    sc = load_scenario("thesis_ch4")
    inj = FaultInjector(sc.faults)
    times = sample_times(sc.faults, sc.duration)
    assert len(times) > 50
    for t in times:  # forwards, as the simulator steps
        assert_matches(inj.step(t, RAW), reference(sc.faults, t))
    shuffled = list(times)
    random.Random(4).shuffle(shuffled)
    for t in shuffled:  # any order: every step back in time rewinds
        assert_matches(inj.step(t, RAW), reference(sc.faults, t))


def test_kernel_exact_values_in_each_thesis_window():
    inj = FaultInjector(load_scenario("thesis_ch4").faults)
    r = RAW
    sens, p, st = inj.step(2050.0, r)
    assert sens[S["beta1_m1"]] == math.radians(5.0) and st[F["F1"]] == 1.0
    assert inj.step(2450.0, r)[0][S["beta2_m2"]] == math.radians(1.2)
    assert inj.step(2650.0, r)[0][S["beta3_m2"]] == math.radians(5.0)
    assert inj.step(2800.0, r)[0][S["beta1_m1"]] == math.radians(5.0)
    _, p, _ = inj.step(2950.0, r)
    assert (p[P["omega_n2"]], p[P["zeta2"]]) == pytest.approx((3.42, 0.9), abs=1e-12)
    for t, f in ((3507.5, 0.25), (3515.0, 0.5), (3550.0, 1.0), (3585.0, 0.5), (3597.0, 0.1)):
        _, p, st = inj.step(t, r)
        assert st[F["F6"]] == pytest.approx(f, abs=1e-12)
        assert (p[P["omega_n3"]], p[P["zeta3"]]) == pytest.approx(
            pitch_dynamics(f, omega_nf=5.73, zeta_f=0.45), rel=1e-12)
    sens, _, _ = inj.step(3900.0, r)
    assert sens[S["omega_r_m2"]] == pytest.approx(1.1 * r[S["omega_r_m2"]], rel=1e-15)
    assert sens[S["omega_g_m1"]] == pytest.approx(0.9 * r[S["omega_g_m1"]], rel=1e-15)
    assert inj.step(4200.0, r)[1][P["friction_factor"]] == 1.5


def test_kernel_matches_formulas_with_overlaps_and_ramps():
    d = math.radians(1.0)
    specs = [
        FaultSpec("F1", "sensor_fixed", 1.0, 5.0, ("beta1_m1", "beta1_m2"), value=4 * d, ramp=1.0),
        FaultSpec("F2", "sensor_gain", 2.0, 6.0, ("beta1_m1",), gain=1.3, ramp=0.5, ramp_out=1.5),
        FaultSpec("F5", "pitch_hydraulic", 0.5, 7.0, blade=1, severity=0.7, ramp=2.0),
        FaultSpec("F6", "pitch_air", 1.5, 4.0, blade=1, severity=0.4, ramp_out=1.0),
        FaultSpec("F6", "pitch_air", 3.0, 8.0, blade=3, severity=1.0, omega_nf=6.0, zeta_f=0.5),
        FaultSpec("F7", "drivetrain_friction", 2.5, 9.0, severity=0.1, ramp=3.0, ramp_out=2.0),
        FaultSpec("F7", "drivetrain_friction", 4.0, 5.0, severity=0.5),
    ]
    inj = FaultInjector(specs, omega_n0=10.0, zeta0=0.7)
    for k in range(0, 1000, 3):
        t = k * DT
        assert_matches(inj.step(t, RAW), reference(specs, t, omega_n0=10.0, zeta0=0.7))


# ------------------------------------------------- nominals from the turbine
@pytest.fixture
def other_turbine(tmp_path):
    """A scenario next to a turbine file with pitch omega_n = 9.5 rad/s, zeta = 0.7."""
    data = yaml.safe_load(config_path("windftc_plant", "benchmark_4p8mw.yaml").read_text())
    data["pitch"]["omega_n"] = 9.5
    data["pitch"]["zeta"] = 0.7
    (tmp_path / "slow_pitch.yaml").write_text(yaml.safe_dump(data))
    sc = yaml.safe_load(config_path("windftc_faults", "scenarios", "thesis_ch4.yaml").read_text())
    sc["turbine"] = "slow_pitch.yaml"  # relative to the scenario file
    (tmp_path / "slow.yaml").write_text(yaml.safe_dump(sc))
    return load_scenario(tmp_path / "slow.yaml")


def test_nominals_come_from_the_turbine_file(other_turbine):
    assert turbine_nominals(other_turbine) == {"omega_n0": 9.5, "zeta0": 0.7, "eta_dt0": 0.97}
    inj = injector_component(other_turbine)
    assert (inj.omega_n0, inj.zeta0) == (9.5, 0.7)
    _, p, st = inj.step(10.0, RAW)  # no fault active
    assert p == (9.5,) * 3 + (0.7,) * 3 + (1.0, 0.0, 1.0) and st == (0.0,) * len(FAULT_IDS)
    # eq. GrindEQ__4-FF1_ interpolates from the file's nominal point.
    _, p, _ = inj.step(2950.0, RAW)  # F5, f = 1: the faulty end point, whatever the nominal
    assert (p[P["omega_n2"]], p[P["zeta2"]]) == pytest.approx((3.42, 0.9), rel=1e-12)
    assert (p[P["omega_n1"]], p[P["zeta1"]]) == (9.5, 0.7)
    _, p, st = inj.step(3515.0, RAW)  # F6 half-way up its ramp, f = 0.5
    assert st[F["F6"]] == pytest.approx(0.5)
    assert (p[P["omega_n3"]], p[P["zeta3"]]) == pytest.approx(
        pitch_dynamics(0.5, omega_n0=9.5, zeta0=0.7, omega_nf=5.73, zeta_f=0.45), rel=1e-12)
    assert p[P["omega_n3"]] != pytest.approx(pitch_dynamics(0.5, omega_nf=5.73, zeta_f=0.45)[0])
    inj.start("F5", 20.0, severity=0.25, blade=1)
    _, p, _ = inj.step(20.0, RAW)
    assert (p[P["omega_n1"]], p[P["zeta1"]]) == pytest.approx(
        pitch_dynamics(0.25, omega_n0=9.5, zeta0=0.7), rel=1e-12)


def test_shipped_turbine_and_overrides():
    sc = load_scenario("thesis_ch4")
    assert turbine_nominals(sc) == {"omega_n0": OMEGA_N0, "zeta0": ZETA0, "eta_dt0": 0.97}
    inj = injector_component(sc, omega_n0=12.0)
    assert (inj.omega_n0, inj.zeta0) == (12.0, ZETA0)
    assert inj.step(1.0, RAW)[1][:3] == (12.0,) * 3
    with pytest.raises(ConfigError, match="fault_injector.nope"):
        injector_component(sc, nope=1.0)
    with pytest.raises(ConfigError, match="omega_n0"):
        injector_component(sc, omega_n0=-1.0)


def test_set_param_changes_nominal_and_active_faults():
    inj = FaultInjector([FaultSpec("F5", "pitch_hydraulic", 0.0, 10.0, blade=2, severity=0.5)])
    inj.set_param("omega_n0", 9.0)
    inj.set_param("zeta0", 0.8)
    _, p, _ = inj.step(1.0, RAW)
    assert p[P["omega_n1"]] == 9.0 and p[P["zeta3"]] == 0.8
    assert (p[P["omega_n2"]], p[P["zeta2"]]) == pytest.approx(
        pitch_dynamics(0.5, omega_n0=9.0, zeta0=0.8), rel=1e-12)


# ------------------------------------------------------ live table editing
def test_live_start_stop_edit_the_compiled_table_in_place():
    sc = load_scenario("thesis_ch4")
    inj = FaultInjector(sc.faults, spare=2)
    state, params, table = inj.arrays()
    n0 = len(sc.faults)
    raw = np.array(RAW)
    outs = [port(k) for k in inj.OUTPUTS]

    def kernel(t):  # what a compiled loop holding the arrays computes
        injector_output(t, state, params, table, raw, *outs)
        return [tuple(o.tolist()) for o in outs]

    assert kernel(2950.0)[2][F["F5"]] == 1.0
    added = inj.start("F7", 2950.0, severity=1.0)  # live, open-ended, in the F5 window
    assert inj.arrays()[2] is table and state[injmod.S_COUNT] == n0 + 1
    r = [s for s in inj._rows[: n0 + 1]].index(added[0])
    assert table[r, injmod.C_START] == 2950.0 and math.isinf(table[r, injmod.C_END])
    assert np.all(np.diff(table[: n0 + 1, injmod.C_START]) >= 0.0)
    live = sc.faults + tuple(added)
    for t in (2950.0, 2960.0, 3515.0, 4200.0):  # F7 live + scheduled superpose
        assert_matches(kernel(t), reference(live, t))
    assert kernel(4200.0)[1][P["friction_factor"]] == 2.5
    assert inj.stop("F7", 4200.5) == 2  # the live window and the scheduled one
    assert table[r, injmod.C_END] == 4200.5
    assert kernel(4200.49)[1][P["friction_factor"]] == 2.5
    assert kernel(4200.5)[1][P["friction_factor"]] == 1.0
    # A rewind replays from the table: the live window (cut at 4200.5) survives.
    assert kernel(3000.0)[1][P["friction_factor"]] == 2.0
    cut = [w for w in inj.active_faults(3000.0) if w.id == "F7"]
    assert len(cut) == 1 and cut[0].end == 4200.5
    # Past the spare rows the table grows; the Python API keeps working.
    inj.start("F1", 3001.0, duration=1.0)
    inj.start("F4", 3001.0, duration=1.0)  # two windows (both F4 channels)
    assert state[injmod.S_COUNT] == n0 + 4 and inj.arrays()[2].shape[0] > table.shape[0]
    sens, _, st = inj.step(3001.5, RAW)
    assert st[F["F1"]] == 1.0 and st[F["F4"]] == 1.0 and st[F["F5"]] == 0.0
    assert sens[S["omega_r_m2"]] == pytest.approx(1.1 * RAW[S["omega_r_m2"]])
    assert inj.step(3002.0, RAW)[2][F["F1"]] == 0.0
    inj.reset()
    assert inj.arrays()[0][injmod.S_COUNT] == n0
    assert inj.step(4200.0, RAW)[1][P["friction_factor"]] == 1.5


def test_live_window_started_before_cursor_is_seen():
    inj = FaultInjector([FaultSpec("F3", "sensor_fixed", 0.0, 1.0, ("beta3_m1",), value=0.1)])
    for k in range(300):
        inj.step(k * DT, RAW)  # the cursor has passed the dead first row
    assert inj.arrays()[0][injmod.S_LO] == 1.0
    inj.start(FaultSpec("F2", "sensor_gain", 0.0, 10.0, ("beta2_m1",), gain=2.0), 0.5)
    assert inj.step(3.0, RAW)[0][S["beta2_m1"]] == 2.0 * RAW[S["beta2_m1"]]
    assert inj.step(0.5, RAW)[0][S["beta3_m1"]] == 0.1  # rewind


def test_status_and_active_faults_after_a_cut_inside_the_ramp():
    inj = FaultInjector(load_scenario("thesis_ch4").faults)
    inj.stop("F6", 3510.0)  # inside its 30 s onset ramp
    (w,) = inj.active_faults(3505.0)
    assert w.id == "F6" and w.end == 3510.0 and w.ramp_out == 0.0
    assert "F6" in inj.parse_command("status", 3505.0)
    assert inj.step(3510.0, RAW)[2][F["F6"]] == 0.0
