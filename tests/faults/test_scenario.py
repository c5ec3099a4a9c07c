"""Scenario files: shipped ones load as documented; bad ones fail naming file and key."""
import math
from pathlib import Path

import pytest
import yaml

from windftc_interfaces.scenario import (
    Scenario,
    apply_text_overrides,
    load_scenario,
    parse_scenario,
    scenario_names,
)
from windftc_interfaces.config import ConfigError

SHIPPED = ("fault_free", "odgaard2013", "thesis_ch4")


def test_shipped_scenarios_all_load():
    assert set(SHIPPED) <= set(scenario_names())
    for name in SHIPPED:
        sc = load_scenario(name)
        assert sc.name == name
        assert sc.duration == 4400.0 and sc.dt == 0.01 and sc.n_steps == 440000
        assert sc.wind == {"profile": "thesis_ch4_4400s.csv", "shear_tower_shadow": True}
        assert sc.turbine == ("odgaard2013_4p8mw.yaml" if name == "odgaard2013" else "benchmark_4p8mw.yaml")
        assert sc.controllers == {"pitch": {"algorithm": "pi"}}
        assert isinstance(sc.seed, int)
    assert load_scenario("fault_free").faults == ()


def _windows(sc, fid):
    return sorted((f.start, f.end) for f in sc.faults_of(fid))


def test_thesis_ch4_is_table_4_1():
    sc = load_scenario("thesis_ch4")
    assert _windows(sc, "F1") == [(2000, 2100), (2700, 2900)]
    assert _windows(sc, "F2") == [(2400, 2500)]
    assert _windows(sc, "F3") == [(2600, 2700)]
    assert _windows(sc, "F4") == [(3805, 4400), (3805, 4400)]
    assert _windows(sc, "F5") == [(2900, 3000)]
    assert _windows(sc, "F6") == [(3500, 3600)]
    assert _windows(sc, "F7") == [(4100, 4300)]
    f1, f2, f3 = sc.faults_of("F1")[0], sc.faults_of("F2")[0], sc.faults_of("F3")[0]
    assert (f1.kind, f1.targets, f1.value) == ("sensor_fixed", ("beta1_m1",), pytest.approx(math.radians(5)))
    assert (f2.kind, f2.targets, f2.value) == ("sensor_fixed", ("beta2_m2",), pytest.approx(math.radians(1.2)))
    assert (f3.targets, f3.value) == (("beta3_m2",), pytest.approx(math.radians(5)))
    assert {f.targets: f.gain for f in sc.faults_of("F4")} == {("omega_r_m2",): 1.1, ("omega_g_m1",): 0.9}
    f5, f6, f7 = sc.faults_of("F5")[0], sc.faults_of("F6")[0], sc.faults_of("F7")[0]
    assert (f5.kind, f5.blade, f5.severity) == ("pitch_hydraulic", 2, 1.0)
    assert (f6.kind, f6.blade) == ("pitch_air", 3)
    assert f7.kind == "drivetrain_friction" and f7.severity == 0.5


def test_odgaard2013_is_the_benchmark_data_file():
    """Every fault, window and sensor noise std of odgaard2013 against FDIBenchMarkData.m (issue 18).

    Numbers of the data file ([A] in docs/seed-notes.md); its sigma_* are variances of the
    model's Random Number blocks, so the plant's std must be their square roots.
    """
    sc = load_scenario("odgaard2013")
    assert _windows(sc, "F1") == [(2000, 2100)]
    f1 = sc.faults_of("F1")[0]
    assert (f1.kind, f1.targets, f1.value) == ("sensor_fixed", ("beta1_m1",), pytest.approx(math.radians(5)))
    f2 = sc.faults_of("F2")[0]
    assert (f2.kind, f2.targets, f2.gain, f2.start, f2.end) == ("sensor_gain", ("beta2_m2",), 1.2, 2300, 2400)
    f3 = sc.faults_of("F3")[0]
    assert (f3.targets, f3.value, f3.start, f3.end) == (("beta3_m1",), pytest.approx(math.radians(10)), 2600, 2700)
    assert _windows(sc, "F4") == [(1000, 1100), (1000, 1100), (1500, 1600)]
    fixed = [f for f in sc.faults_of("F4") if f.kind == "sensor_fixed"][0]
    assert fixed.targets == ("omega_r_m1",) and fixed.value == 1.4  # rad/s: no degree conversion
    gains = {f.targets[0]: f.gain for f in sc.faults_of("F4") if f.kind == "sensor_gain"}
    assert gains == {"omega_r_m2": 1.1, "omega_g_m2": 0.9}
    # fault 6: actuator 2, abrupt, xi2 = 0.45, omega_n2 = 5.73
    (f5,) = sc.faults_of("F5")
    assert (f5.blade, f5.severity, f5.faulty_point, f5.start, f5.end, f5.ramp, f5.ramp_out) == (
        2, 1.0, (5.73, 0.45), 2900, 3000, 0.0, 0.0)
    # fault 7: actuator 3, xi3 = 0.9, omega_n3 = 3.42, 30 s ramp from 3400 s, 40 s, 30 s back
    (f6,) = sc.faults_of("F6")
    assert (f6.blade, f6.severity, f6.faulty_point, f6.start, f6.end, f6.ramp, f6.ramp_out) == (
        3, 1.0, (3.42, 0.9), 3400, 3500, 30.0, 30.0)
    # the file's ramp (0:1/3000:2999/3000) reaches j/3000 at the j-th sample after the start
    assert f6.activation(3400 + 1234 * 0.01) == pytest.approx(1234 / 3000, abs=1e-9)
    assert f6.activation(3450.0) == 1.0 and f6.activation(3499.99) == pytest.approx(1 / 3000, abs=1e-9)
    (f8,) = sc.faults_of("F8")
    assert (f8.kind, f8.value, f8.start, f8.end) == ("converter_offset", 100.0, 3800, 3900)
    (f7,) = sc.faults_of("F7")  # fault 9: eta_dt 0.97 -> 0.92
    assert (f7.kind, f7.value, f7.start, f7.end) == ("drivetrain_efficiency", 0.92, 4000, 4200)
    # sensor noise std = sqrt(file sigma), and the tf2ss pitch realisation
    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    tp = TurbineParams.load(resolve_turbine_file(sc.turbine))
    file_sigma = {"sigma_beta": (0.2, math.radians(1)), "sigma_omega_r": (0.004 * 2 * math.pi, 1.0),
                  "sigma_omega_g": (0.05, 1.0), "sigma_tau_g": (90.0, 1.0), "sigma_p_g": (1e3, 1.0)}
    for key, (variance, unit) in file_sigma.items():
        assert getattr(tp, key) == pytest.approx(math.sqrt(variance) * unit, rel=2e-5), key
    assert (math.degrees(tp.sigma_beta), tp.sigma_omega_r, tp.sigma_omega_g, tp.sigma_tau_g,
            tp.sigma_p_g) == pytest.approx((0.4472, 0.1585, 0.2236, 9.4868, 31.62), rel=3e-4)
    assert tp.pitch_realisation == "benchmark"
    # everything else is the thesis' turbine
    base = TurbineParams.load()
    same = {k: v for k, v in base.as_dict().items()
            if not k.startswith("sigma_") and k not in ("pitch_realisation", "source")}
    assert {k: tp.as_dict()[k] for k in same} == same
    assert base.pitch_realisation == "physical"


def test_thesis_ch4_keeps_the_thesis_pitch_faults():
    sc = load_scenario("thesis_ch4")
    (f5,) = sc.faults_of("F5")
    (f6,) = sc.faults_of("F6")
    assert (f5.blade, f5.faulty_point, f5.start) == (2, (3.42, 0.9), 2900)
    assert (f6.blade, f6.faulty_point, f6.start, f6.end) == (3, (5.73, 0.45), 3500, 3600)


def test_overrides_severity_and_shorter_duration():
    sc = load_scenario("thesis_ch4")
    sev = sc.with_overrides(fault_params={"F7": {"severity": 1.0}})
    assert sev.faults_of("F7")[0].severity == 1.0
    assert sc.faults_of("F7")[0].severity == 0.5  # original unchanged
    short = sc.with_overrides(duration=2650.0)
    assert short.n_steps == 265000
    assert short.fault_ids() == ("F1", "F2", "F3")
    assert _windows(short, "F1") == [(2000, 2100)]  # 2700-2900 dropped
    assert _windows(short, "F3") == [(2600, 2650)]  # clipped
    assert all(f.end <= 2650.0 for f in short.faults)
    # The result is a valid scenario again (round trip through the file schema).
    assert parse_scenario(short.to_dict()) == short
    with pytest.raises(ValueError):
        sc.with_overrides(fault_params={"F5": {"severity": 3.0}})
    with pytest.raises(ValueError):
        load_scenario("fault_free").with_overrides(fault_params={"F7": {"severity": 1.0}})
    with pytest.raises(ValueError):
        sc.with_overrides(duration=100.005)  # not a whole number of steps


def test_text_overrides():
    sc = apply_text_overrides(load_scenario("thesis_ch4"),
                              ["F7.severity=0.05", "F2.kind=sensor_gain", "F2.gain=1.2",
                               "F1.value=10", "drop=F4", "seed=7", "F5.target=1"])
    assert sc.faults_of("F7")[0].severity == 0.05
    assert (sc.faults_of("F2")[0].kind, sc.faults_of("F2")[0].gain) == ("sensor_gain", 1.2)
    assert sc.faults_of("F1")[0].value == pytest.approx(math.radians(10))
    assert sc.faults_of("F4") == () and sc.seed == 7
    assert sc.faults_of("F5")[0].blade == 1
    with pytest.raises(ValueError):
        apply_text_overrides(sc, ["F9.severity=1"])


def test_round_trip_and_dump(tmp_path):
    for name in SHIPPED:
        sc = load_scenario(name)
        p = sc.dump(tmp_path / f"{name}.yaml")
        assert load_scenario(p) == sc


# ----------------------------------------------------------- bad files
GOOD = {
    "name": "t", "duration": 100, "seed": 3, "wind": {"profile": "x.csv"},
    "faults": [
        {"id": "F1", "kind": "sensor_fixed", "target": "beta1_m1", "value": 5, "start": 10, "end": 20},
        {"id": "F4", "kind": "sensor_gain", "target": ["omega_r_m2", "omega_g_m1"], "gain": 1.1,
         "start": 30, "end": 40},
        {"id": "F5", "kind": "pitch_hydraulic", "target": 2, "start": 50, "end": 60},
    ],
}


def _write(tmp_path, data) -> Path:
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def _mutate(path_keys, value):
    import copy
    d = copy.deepcopy(GOOD)
    node = d
    for k in path_keys[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path_keys[-1]]
    else:
        node[path_keys[-1]] = value
    return d


def test_good_file_loads(tmp_path):
    sc = load_scenario(_write(tmp_path, GOOD))
    assert isinstance(sc, Scenario) and len(sc.faults) == 3
    assert sc.faults[2].severity == 1.0 and sc.dt == 0.01


@pytest.mark.parametrize("path, value, key", [
    (("name",), KeyError, "name"),                                  # missing key
    (("duration",), KeyError, "duration"),
    (("faults",), KeyError, "faults"),
    (("wind",), KeyError, "wind"),
    (("faults", 1, "start"), KeyError, "faults[1].start"),
    (("colour",), "red", "colour"),                                 # unknown key
    (("faults", 2, "sevrity"), 0.5, "faults[2].sevrity"),
    (("faults", 0, "gain"), 1.1, "faults[0].gain"),                 # key not used by kind
    (("duration",), "long", "duration"),                            # wrong type
    (("seed",), 1.5, "seed"),
    (("wind",), "gusty", "wind"),
    (("faults", 2, "start"), "soon", "faults[2].start"),
    (("faults", 2, "target"), "beta1_m1", "faults[2].target"),
    (("faults", 1, "end"), 25, "faults[1].end"),                    # end < start
    (("faults", 0, "end"), 10, "faults[0].end"),                    # end == start
    (("faults", 2, "end"), 150, "faults[2].end"),                   # outside [0, duration]
    (("faults", 0, "start"), -5, "faults[0].start"),
    (("faults", 0, "target"), "beta4_m1", "faults[0].target"),      # unknown channel
    (("faults", 1, "target"), ["omega_r_m2", "omega_x"], "faults[1].target[1]"),
    (("faults", 2, "target"), 4, "faults[2].target"),
    (("faults", 0, "id"), "F9", "faults[0].id"),
    (("faults", 0, "kind"), "sensor_drift", "faults[0].kind"),
    (("faults", 2, "severity"), 1.5, "faults[2].severity"),
    (("faults", 0, "value"), KeyError, "faults[0].value"),
    (("faults", 0, "ramp"), 30, "faults[0].ramp"),                  # ramp longer than window
    (("dt",), 0.0, "dt"),
])
def test_bad_file_names_file_and_key(tmp_path, path, value, key):
    p = _write(tmp_path, _mutate(path, value))
    with pytest.raises(ConfigError) as exc:
        load_scenario(p)
    assert exc.value.key == key
    assert exc.value.file == str(p)
    assert str(p) in str(exc.value) and key in str(exc.value)


def test_friction_needs_severity(tmp_path):
    d = _mutate(("faults",), [{"id": "F7", "kind": "drivetrain_friction", "start": 1, "end": 2}])
    with pytest.raises(ConfigError) as exc:
        load_scenario(_write(tmp_path, d))
    assert exc.value.key == "faults[0].severity"


def test_unknown_name_and_malformed_yaml(tmp_path):
    with pytest.raises(ConfigError) as exc:
        load_scenario("no_such_scenario")
    assert "shipped" in str(exc.value)
    p = tmp_path / "broken.yaml"
    p.write_text("name: [unclosed\n")
    with pytest.raises(ConfigError) as exc:
        load_scenario(p)
    assert exc.value.file == str(p)
