"""One parameter path: a start-up value and a live value of every block reach its kernel.

Each block of each shipped diagram is built as its node (the generic
:class:`BlockNode`; the plant, which steps the run, as ``PlantNode`` on the
same :class:`~windftc_interfaces.blockparams.BlockParameters`) with a parameter override,
the path of ``ros2 run ... --ros-args -p name:=value`` and of a parameter
file; then one live parameter is changed through ``set_parameters``, the path
of ``ros2 param set``.  Both must arrive in the component's packed parameter
vector (``component.params``), in SI.
"""
from __future__ import annotations

import math

import pytest

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from windftc_interfaces.scenario import load_scenario  # noqa: E402
from windftc_interfaces.blocknode import BlockNode  # noqa: E402
from windftc_interfaces.config import ConfigError  # noqa: E402
from windftc_interfaces.diagram import build_component, diagram  # noqa: E402

SCENARIOS = ("thesis_ch4", "thesis_ch5", "thesis_ch6_ase")
CASES = [(s, b.name) for s in SCENARIOS for b in diagram(load_scenario(s).diagram).blocks
         if not b.update_inputs]


def _other(par, value):
    """A value in range that differs from ``value`` (file units)."""
    lo, hi = par.low, par.high
    if par.kind == "bool":
        return not value
    cand = value * 1.1 + (1 if par.kind == "int" else 0.1) if value else (hi if math.isfinite(hi) else 1.0)
    if not lo <= cand <= hi:
        cand = (value + lo) / 2 if math.isfinite(lo) else value - 1.0
    return int(round(cand)) if par.kind == "int" else float(cand)


@pytest.fixture(scope="module")
def ros():
    rclpy.init()
    yield
    rclpy.shutdown()


def _pick(comp, live):
    numeric = [n for n in comp.SCHEMA.numeric if n not in ("dt", "ftc_applied")
               and comp.SCHEMA[n].kind in ("float", "int") and (comp.SCHEMA[n].live or not live)]
    return numeric[0] if numeric else None


@pytest.mark.parametrize("scenario,block", CASES)
def test_startup_and_live_value_reach_the_kernel(ros, scenario, block):
    sc = load_scenario(scenario)
    probe = build_component(diagram(sc.diagram).block(block), sc)
    if probe.SCHEMA is None or not probe.SCHEMA.numeric:
        pytest.skip(f"{block} has no numeric parameters")
    start = _pick(probe, live=False)
    cur = probe.effective_params()
    cur = {**cur, **cur.get("gains", {})}
    new = _other(probe.SCHEMA[start], cur[start])
    node = BlockNode(block, sc.diagram, parameter_overrides=[
        Parameter("scenario", value=scenario), Parameter(start, value=new)])
    try:
        comp = node.component
        i = comp.SCHEMA.index(start)
        assert comp.params[i] == pytest.approx(comp.SCHEMA[start].si(new), rel=1e-12), start
        assert node.get_parameter(start).value == new
        live = _pick(comp, live=True)
        if live is None:
            pytest.skip(f"{block} has no live numeric parameter")
        par = comp.SCHEMA[live]
        v = _other(par, node.get_parameter(live).value)
        res = node.set_parameters([Parameter(live, value=v)])[0]
        assert res.successful, res.reason
        assert comp.params[comp.SCHEMA.index(live)] == pytest.approx(par.si(v), rel=1e-12)
        # out of range: refused with a reason, kernel unchanged
        if math.isfinite(par.high):
            bad = par.high * 2 + 1 if par.kind == "float" else int(par.high) + 1
            res = node.set_parameters([Parameter(live, value=bad)])[0]
            assert not res.successful and live in res.reason
            assert comp.params[comp.SCHEMA.index(live)] == pytest.approx(par.si(v), rel=1e-12)
    finally:
        node.destroy_node()


def test_current_controller_eta_a_startup_value(ros):
    """The case of the issue: -p eta_a:=5000.0 on the chapter-6 current controller."""
    node = BlockNode("dfig_current_controller", "ch6", parameter_overrides=[
        Parameter("eta_a", value=5000.0)])
    try:
        comp = node.component
        assert comp.params[comp.SCHEMA.index("eta_a")] == 5000.0
    finally:
        node.destroy_node()


def test_integer_for_a_float_gain_is_taken(ros):
    node = BlockNode("pitch_controller", "ch4", parameter_overrides=[Parameter("kp", value=5)])
    try:
        comp = node.component
        assert comp.params[comp.SCHEMA.index("kp")] == pytest.approx(math.radians(5.0))
        res = node.set_parameters([Parameter("kp", value=3)])[0]
        assert res.successful, res.reason
        assert comp.params[comp.SCHEMA.index("kp")] == pytest.approx(math.radians(3.0))
    finally:
        node.destroy_node()


def test_selection_at_startup_builds_that_law_and_read_only_refused(ros):
    node = BlockNode("pitch_controller", "ch4", parameter_overrides=[
        Parameter("algorithm", value="em_fopid"), Parameter("upsilon", value=7)])
    try:
        assert node.component.algorithm == "em_fopid"
        assert node.component.effective_params()["gains"]["upsilon"] == 7
        res = node.set_parameters([Parameter("upsilon", value=9)])[0]
        assert not res.successful and "read-only" in res.reason
    finally:
        node.destroy_node()


def test_value_the_factory_cannot_take_is_refused(ros):
    with pytest.raises(ConfigError, match="dt"):
        BlockNode("torque_controller", "ch4", parameter_overrides=[Parameter("dt", value=0.02)])


# ------------------------------------------------------------------ the plant block
PLANT_CASES = [("thesis_ch4", "J_g", 400.0), ("thesis_ch5", "J_r", 1.0e5),
               ("thesis_ch6_ase", None, None)]


@pytest.mark.parametrize("scenario,name,value", PLANT_CASES)
def test_plant_startup_value_reaches_the_kernel_and_constants_are_read_only(ros, scenario, name,
                                                                             value):
    """The plant node builds its block through the same parameter path."""
    from windftc_plant.plant_node import PlantNode

    sc = load_scenario(scenario)
    probe = build_component(diagram(sc.diagram).block("plant"), sc)
    if name is None:  # the first numeric parameter, changed by 10 %
        name = next(n for n in probe.SCHEMA.numeric if probe.SCHEMA[n].kind == "float")
        value = _other(probe.SCHEMA[name], probe.effective_params()[name])
    node = PlantNode(parameter_overrides=[Parameter("scenario", value=scenario),
                                          Parameter(name, value=value)])
    try:
        comp = node.plant
        par = comp.SCHEMA[name]
        assert comp.params[comp.SCHEMA.index(name)] == pytest.approx(par.si(value), rel=1e-12)
        assert node.get_parameter(name).value == value
        res = node.set_parameters([Parameter(name, value=value * 1.5)])[0]
        if par.live:
            assert res.successful, res.reason
            assert comp.params[comp.SCHEMA.index(name)] == pytest.approx(par.si(value * 1.5))
        else:  # a turbine constant: refused with the reason, kernel unchanged
            assert not res.successful and "read-only" in res.reason
            assert comp.params[comp.SCHEMA.index(name)] == pytest.approx(par.si(value), rel=1e-12)
    finally:
        node.destroy_node()


def test_plant_refuses_a_value_it_would_ignore(ros):
    from windftc_plant.plant_node import PlantNode

    with pytest.raises(ConfigError, match="omega_n.*injector"):
        PlantNode(parameter_overrides=[Parameter("omega_n", value=5.0)])
    with pytest.raises(ConfigError, match="dt"):
        PlantNode(parameter_overrides=[Parameter("dt", value=0.02)])


def test_plant_supervisor_parameter_set_live_takes_effect(ros):
    from windftc_plant.plant_node import PlantNode

    node = PlantNode(parameter_overrides=[Parameter("lockstep", value=False)])
    try:
        assert node.supervisor is not None
        res = node.set_parameters([Parameter("timeout_periods", value=7)])[0]
        assert res.successful, res.reason
        assert node.supervisor.timeout_periods == 7
        res = node.set_parameters([Parameter("timeout_periods", value=0)])[0]
        assert not res.successful and node.supervisor.timeout_periods == 7
    finally:
        node.destroy_node()
