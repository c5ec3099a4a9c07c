"""FaultInjector: sample-exact windows, sensor faults, plant parameters, live injection."""
import math

import pytest

from windftc_faults.injector import FaultInjector
from windftc_faults.models import OMEGA_N0, ZETA0, FaultSpec, pitch_dynamics
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.contract import (
    FAULT_IDS,
    FAULT_STATE_CHANNELS,
    PLANT_PARAM_CHANNELS,
    SENSOR_CHANNELS,
    check_vector,
    layout,
)

DT = 0.01
S = {n: i for i, n in enumerate(layout("sensors"))}
P = {n: i for i, n in enumerate(layout("plant_params"))}
F = {n: i for i, n in enumerate(layout("fault_state"))}

# A plausible operating point in contract order (pitch 3 deg, rated speeds).
RAW = tuple(
    {"rad": math.radians(3.0) + 0.001 * i, "rad/s": 1.7 if "omega_r" in c.name else 162.0,
     "N*m": 3.0e4, "W": 4.8e6, "m/s": 15.0}[c.unit]
    for i, c in enumerate(SENSOR_CHANNELS)
)


def run(inj, t0, t1, raw=RAW):
    """Step from t0 to t1 (inclusive) at DT with t_k = k*DT, as the simulator does."""
    k0, k1 = int(round(t0 / DT)), int(round(t1 / DT))
    return {k: inj.step(k * DT, raw) for k in range(k0, k1 + 1)}


def thesis():
    return FaultInjector(load_scenario("thesis_ch4").faults)


@pytest.mark.parametrize("fid, start, end", [
    ("F1", 2000, 2100), ("F2", 2400, 2500), ("F3", 2600, 2700), ("F4", 3805, 4400),
    ("F5", 2900, 3000), ("F7", 4100, 4300),
])
def test_thesis_windows_are_sample_exact(fid, start, end):
    inj = thesis()
    out = run(inj, start - 2 * DT, min(end + DT, 4400.0))
    ks, ke = int(round(start / DT)), int(round(end / DT))
    state = {k: v[2][F[fid]] for k, v in out.items()}
    assert state[ks - 1] == 0.0
    assert state[ks] == 1.0
    assert state[ke - 1] == 1.0
    if ke in state:
        assert state[ke] == 0.0  # [start, end): inactive from `end` on
    assert all(state[k] == 1.0 for k in range(ks, ke))


def test_second_f1_window_and_inactive_between():
    inj = thesis()
    out = run(inj, 2099.98, 2700.01)
    s = {k: v[0][S["beta1_m1"]] for k, v in out.items()}
    assert s[209999] == math.radians(5.0)
    assert s[210000] == RAW[S["beta1_m1"]]
    assert s[269999] == RAW[S["beta1_m1"]]
    assert s[270000] == math.radians(5.0)


def test_fixed_value_and_gain_sensor_faults():
    inj = thesis()
    sens, _, _ = inj.step(2050.0, RAW)
    assert sens[S["beta1_m1"]] == math.radians(5.0)
    others = [i for i in range(len(RAW)) if i != S["beta1_m1"]]
    assert [sens[i] for i in others] == [RAW[i] for i in others]
    sens, _, st = inj.step(3900.0, RAW)
    assert sens[S["omega_r_m2"]] == pytest.approx(1.1 * RAW[S["omega_r_m2"]], rel=1e-15)
    assert sens[S["omega_g_m1"]] == pytest.approx(0.9 * RAW[S["omega_g_m1"]], rel=1e-15)
    assert sens[S["omega_r_m1"]] == RAW[S["omega_r_m1"]]
    assert sens[S["omega_g_m2"]] == RAW[S["omega_g_m2"]]
    assert st[F["F4"]] == 1.0 and sum(st) == 1.0


def test_fault_free_passes_everything_through():
    inj = thesis()
    sens, params, state = inj.step(10.0, RAW)
    assert sens == RAW
    assert params == (OMEGA_N0,) * 3 + (ZETA0,) * 3 + (1.0, 0.0, 1.0)
    assert state == (0.0,) * len(FAULT_IDS)
    for key, v in (("sensors", sens), ("plant_params", params), ("fault_state", state)):
        assert check_vector(key, v) is None


def test_plant_params_f5_f6_f7():
    inj = thesis()
    _, p, _ = inj.step(2950.0, RAW)  # F5: actuator 2, f = 1
    assert (p[P["omega_n2"]], p[P["zeta2"]]) == pytest.approx((3.42, 0.9), abs=1e-12)
    assert (p[P["omega_n1"]], p[P["zeta1"]], p[P["omega_n3"]], p[P["zeta3"]]) == (OMEGA_N0, ZETA0, OMEGA_N0, ZETA0)
    _, p, st = inj.step(3550.0, RAW)  # F6 full: actuator 3
    assert (p[P["omega_n3"]], p[P["zeta3"]]) == pytest.approx((5.73, 0.45), abs=1e-12)
    assert st[F["F6"]] == 1.0
    _, p, st = inj.step(3515.0, RAW)  # F6 half-way up its 30 s ramp: f = 0.5
    assert st[F["F6"]] == pytest.approx(0.5)
    assert (p[P["omega_n3"]], p[P["zeta3"]]) == pytest.approx(pitch_dynamics(0.5, omega_nf=5.73, zeta_f=0.45))
    _, p, st = inj.step(4200.0, RAW)  # F7 +50 %
    assert p[P["friction_factor"]] == 1.5
    assert p[:6] == (OMEGA_N0,) * 3 + (ZETA0,) * 3
    for t in (2950.0, 3550.0, 4200.0):
        assert check_vector("plant_params", inj.step(t, RAW)[1]) is None


def test_ramp_shape_is_linear_up_and_down():
    inj = FaultInjector([FaultSpec("F2", "sensor_gain", 1.0, 3.0, ("beta2_m2",), gain=2.0,
                                   ramp=0.5, ramp_out=0.5)])
    out = run(inj, 0.9, 3.1)
    a = {k: v[2][F["F2"]] for k, v in out.items()}
    y = {k: v[0][S["beta2_m2"]] for k, v in out.items()}
    raw = RAW[S["beta2_m2"]]
    for k in range(90, 311):
        t = k * DT
        expect = 0.0 if t < 1.0 - 1e-9 or t >= 3.0 - 1e-9 else min(1.0, (t - 1.0) / 0.5, (3.0 - t) / 0.5)
        assert a[k] == pytest.approx(expect, abs=1e-9)
        assert y[k] == pytest.approx(raw * (1.0 + a[k]), rel=1e-12)


def test_ramped_fixed_value_blends_to_stuck_value():
    v = math.radians(10.0)
    inj = FaultInjector([FaultSpec("F3", "sensor_fixed", 0.0, 10.0, ("beta3_m1",), value=v, ramp=4.0)])
    raw = RAW[S["beta3_m1"]]
    assert inj.step(1.0, RAW)[0][S["beta3_m1"]] == pytest.approx(0.75 * raw + 0.25 * v)
    assert inj.step(5.0, RAW)[0][S["beta3_m1"]] == v


def test_two_pitch_faults_on_one_blade_superpose_in_affine_coordinates():
    inj = FaultInjector([FaultSpec("F5", "pitch_hydraulic", 0.0, 10.0, blade=1, severity=0.3),
                         FaultSpec("F6", "pitch_air", 0.0, 10.0, blade=1, severity=0.4)])
    _, p, _ = inj.step(1.0, RAW)
    w2 = OMEGA_N0 ** 2 + 0.3 * (3.42 ** 2 - OMEGA_N0 ** 2) + 0.4 * (5.73 ** 2 - OMEGA_N0 ** 2)
    zw = ZETA0 * OMEGA_N0 + 0.3 * (0.9 * 3.42 - ZETA0 * OMEGA_N0) + 0.4 * (0.45 * 5.73 - ZETA0 * OMEGA_N0)
    assert p[0] == pytest.approx(math.sqrt(w2)) and p[3] == pytest.approx(zw / math.sqrt(w2))


def test_time_rewind_replays_identically():
    inj = thesis()
    a = [inj.step(t, RAW) for t in (2000.0, 2950.0, 3550.0)]
    b = [inj.step(t, RAW) for t in (2000.0, 2950.0, 3550.0)]  # t goes back: rebuilt
    assert a == b


def test_live_start_stop_by_id():
    inj = FaultInjector([])
    assert inj.step(5.0, RAW)[2][F["F5"]] == 0.0
    added = inj.start("F5", 5.0, severity=0.5, blade=1)
    assert len(added) == 1 and math.isinf(added[0].end)
    _, p, st = inj.step(5.0, RAW)
    assert st[F["F5"]] == 1.0
    assert (p[P["omega_n1"]], p[P["zeta1"]]) == pytest.approx(pitch_dynamics(0.5))
    assert p[P["omega_n2"]] == OMEGA_N0
    assert inj.step(500.0, RAW)[2][F["F5"]] == 1.0
    assert inj.stop("F5", 500.01) == 1
    _, p, st = inj.step(500.01, RAW)
    assert st[F["F5"]] == 0.0 and p[P["omega_n1"]] == OMEGA_N0
    assert inj.stop("F5", 501.0) == 0


def test_live_stop_cuts_a_scheduled_window_and_reset_restores_it():
    inj = thesis()
    assert inj.step(2950.0, RAW)[2][F["F5"]] == 1.0
    inj.stop("F5", 2950.5)
    assert inj.step(2950.49, RAW)[2][F["F5"]] == 1.0
    assert inj.step(2950.5, RAW)[2][F["F5"]] == 0.0
    assert inj.step(3550.0, RAW)[2][F["F6"]] == 1.0  # other faults unaffected
    inj.reset()
    assert inj.step(2960.0, RAW)[2][F["F5"]] == 1.0


def test_live_start_uses_scenario_template_and_spec_shift():
    inj = thesis()
    inj.start("F4", 100.0, duration=10.0)  # both F4 channels, with the scenario's gains
    sens, _, st = inj.step(105.0, RAW)
    assert sens[S["omega_r_m2"]] == pytest.approx(1.1 * RAW[S["omega_r_m2"]])
    assert sens[S["omega_g_m1"]] == pytest.approx(0.9 * RAW[S["omega_g_m1"]])
    assert inj.step(110.0, RAW)[2][F["F4"]] == 0.0
    spec = FaultSpec("F7", "drivetrain_friction", 0.0, 20.0, severity=1.0)
    inj.start(spec, 200.0)
    assert inj.step(219.99, RAW)[1][P["friction_factor"]] == 2.0
    assert inj.step(220.0, RAW)[1][P["friction_factor"]] == 1.0


def test_parse_command():
    inj = FaultInjector([])
    msg = inj.parse_command("start F5 severity=0.5 blade=2", 1.0)
    assert "F5" in msg and "actuator 2" in msg
    assert inj.step(1.0, RAW)[1][P["omega_n2"]] == pytest.approx(pitch_dynamics(0.5)[0])
    inj.parse_command("start F1 value=7 target=beta1_m1,beta1_m2", 1.0)  # degrees, like files
    sens = inj.step(1.01, RAW)[0]
    assert sens[S["beta1_m1"]] == sens[S["beta1_m2"]] == math.radians(7.0)
    inj.parse_command("start F4 target=omega_r_m1 value=1.4 kind=sensor_fixed", 1.0)  # rad/s, SI
    assert inj.step(1.02, RAW)[0][S["omega_r_m1"]] == 1.4
    assert "stopped 1" in inj.parse_command("stop F5", 2.0)
    assert inj.step(2.0, RAW)[2][F["F5"]] == 0.0
    assert "F1" in inj.parse_command("status", 2.0)
    inj.parse_command("stop all", 3.0)
    assert inj.step(3.0, RAW)[2] == (0.0,) * len(FAULT_IDS)
    for bad in ("", "begin F5", "start F9", "start F5 blade=4", "start F5 severity=abc",
                "start F5 severity", "start F5 foo=1", "start F1 target=nope", "stop F5 now",
                "start F5 severity=2", "start F1 blade=1", "start F7 target=beta1_m1"):
        with pytest.raises(ValueError):
            inj.parse_command(bad, 4.0)


def test_affected_channels():
    inj = thesis()
    assert inj.affected_channels("F1") == ("beta1_m1",)
    assert inj.affected_channels("F4") == ("omega_r_m2", "omega_g_m1")
    assert inj.affected_channels("F5") == ("omega_n2", "zeta2")
    assert inj.affected_channels("F7") == ("friction_factor",)
    assert set(inj.affected_channels("F6")) <= set(layout("plant_params"))
    assert FaultInjector([]).affected_channels("F3") == ("beta3_m2",)  # thesis default


# Step cost is measured by `windftc bench` (house rule: no timed tests).
