"""``--set <block>.<param>=value`` reaches every block's schema (scenario ``blocks:``)."""
from __future__ import annotations

import math

import pytest

from windftc_interfaces.scenario import apply_text_overrides, load_scenario, parse_scenario
from windftc_interfaces.component import block_values
from windftc_interfaces.config import ConfigError
from windftc_interfaces.diagram import build_component, check_block_params, diagram


@pytest.mark.parametrize("scenario,item,name,si", [
    ("thesis_ch4", "pitch_controller.kp=5", "kp", math.radians(5.0)),
    ("thesis_ch4", "torque_controller.k_opt=1.25", "k_opt", None),
    ("thesis_ch4", "fault_injector.zeta0=0.7", "zeta0", 0.7),
    ("thesis_ch5", "torque_loss.severity=0.5", "severity", 0.5),
    ("thesis_ch6_ase", "plant.model=1", "model", 1.0),
    ("thesis_ch6_ase", "dfig_current_controller.eta_a=5000", "eta_a", 5000.0),
])
def test_set_reaches_the_kernel(scenario, item, name, si):
    sc = apply_text_overrides(load_scenario(scenario), [item])
    check_block_params(sc)
    block = item.partition(".")[0]
    comp = build_component(diagram(sc.diagram).block(block), sc)
    value = comp.params[comp.SCHEMA.index(name)]
    want = comp.SCHEMA[name].si(float(item.partition("=")[2])) if si is None else si
    assert value == pytest.approx(want, rel=1e-12)
    # the scenario file round trip keeps it (what the launcher hands every node)
    again = parse_scenario(sc.to_dict())
    assert again.blocks == sc.blocks


def test_selection_by_set_builds_that_law():
    sc = apply_text_overrides(load_scenario("thesis_ch4"), ["pitch_controller.algorithm=fopid"])
    comp = build_component(diagram("ch4").block("pitch_controller"), sc)
    assert comp.algorithm == "fopid" and block_values(comp)["delta"] == pytest.approx(0.7)


@pytest.mark.parametrize("item,key", [
    ("pitch_controller.kpp=5", "pitch_controller.kpp"),
    ("pitch_controller.kp=5000", "pitch_controller"),
    ("torque_controller.dt=0.02", "torque_controller"),
])
def test_bad_block_value_names_block_and_key(item, key):
    sc = apply_text_overrides(load_scenario("thesis_ch4"), [item])
    with pytest.raises(ConfigError) as exc:
        check_block_params(sc)
    assert key in str(exc.value)


def test_unknown_block_in_a_scenario_file_is_named():
    data = load_scenario("thesis_ch4").to_dict()
    data["blocks"] = {"pitch_control": {"kp": 5.0}}
    with pytest.raises(ConfigError, match="blocks.pitch_control"):
        check_block_params(parse_scenario(data, "x.yaml"), "x.yaml")
