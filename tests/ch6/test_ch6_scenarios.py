"""Chapter-6 scenarios, wind files and the diagram's blocks (no ROS)."""
from __future__ import annotations

import numpy as np
import pytest

from windftc.sim import build_components, simulate
from windftc_interfaces.scenario import load_scenario, parse_scenario
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH6, diagram
from windftc_interfaces.paths import config_path
from windftc_faults.current_faults import SEC64, SEC65
from windftc_plant.dfig_plant import WIND_FILES, read_wind, wind_file_text


@pytest.mark.parametrize("name", [w[0] for w in WIND_FILES])
def test_wind_files_regenerate_byte_for_byte(name):
    path = config_path("windftc_plant", "wind", name)
    assert path.read_text() == wind_file_text(name)


@pytest.mark.parametrize("sc_name, wind, T, mean, lo, hi, windows", [
    ("thesis_ch6_ase", "thesis_ch6_ase_50s.csv", 50.0, 5.3, 3.7, 6.7, SEC64),
    ("thesis_ch6_smo", "thesis_ch6_smo_200s.csv", 200.0, 5.2, 3.8, 5.8, SEC65),
])
def test_scenarios(sc_name, wind, T, mean, lo, hi, windows):
    sc = load_scenario(sc_name)
    assert sc.diagram == "ch6" and sc.duration == T and sc.dt == 2e-4
    assert sc.plant == {"model": 0, "d_f": 0.5, "d_h": 0.5}
    assert sorted(sc.current_faults) == sorted(windows)  # the windows documented in docs/ch6.md
    v, dt = read_wind(config_path("windftc_plant", "wind", wind))
    assert dt == 0.01 and len(v) >= round(T / dt) + 1
    v = v[: int(round(T / dt)) + 1]
    assert lo <= v.min() and v.max() <= hi and abs(v.mean() - mean) < 0.025
    # round trip through the snapshot format (what a bag records)
    again = parse_scenario(sc.to_dict())
    assert again.current_faults == sc.current_faults and again.plant == sc.plant
    short = sc.with_overrides(duration=20.0)
    assert all(s < 20.0 and e <= 20.0 for s, e, *_ in short.current_faults)


def test_current_faults_validation():
    base = load_scenario("thesis_ch6_ase").to_dict()
    bad = dict(base, current_faults=[{"channel": "i_xr", "kind": "bias", "start": 1, "end": 2}])
    with pytest.raises(ConfigError, match=r"current_faults\[0\]\.channel"):
        parse_scenario(bad)
    bad = dict(base, current_faults=[{"channel": "i_dr", "kind": "bias", "start": 3, "end": 2}])
    with pytest.raises(ConfigError, match=r"current_faults\[0\]\.end"):
        parse_scenario(bad)


def test_blocks_ports_and_factories():
    assert diagram("ch6") is CH6
    assert [b.name for b in CH6.order()] == ["plant", "dfig_aero", "dfig_fault_injector",
                                             "dfig_current_observer", "dfig_speed_controller",
                                             "dfig_current_controller"]
    sc = load_scenario("thesis_ch6_ase")
    comps = build_components(sc)
    for b in CH6.blocks:
        c = comps[b.name]
        assert (c.INPUTS, c.OUTPUTS, c.UPDATE_INPUTS) == (b.inputs, b.outputs, b.update_inputs)
    plant = comps["plant"]
    assert plant.k == 0 and plant.t == 0.0 and len(plant.hold_inputs()) == 2
    for k in ("dfig_current_ref", "dfig_speed_ref"):
        assert TOPICS[k].rate_hz == 100.0
    assert TOPICS["dfig_raw"].rate_hz == 5000.0


def test_speed_loop_holds_between_updates():
    sc = load_scenario("thesis_ch6_ase").with_overrides(duration=0.1)
    r = simulate(sc, keep=("dfig_current_ref", "dfig_speed_ref"))
    ref = r.signals["dfig_current_ref"].values
    changes = np.nonzero(np.any(np.diff(ref, axis=0) != 0.0, axis=1))[0] + 1
    assert len(changes) > 0 and np.all(changes % 50 == 0)  # updates only at 100 Hz
