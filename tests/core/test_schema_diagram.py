"""The one-schema Param and the declared diagram (ROS-free)."""
import math

import numpy as np
import pytest

from windftc_interfaces.config import ConfigError, validate
from windftc_interfaces.contract import DEG, TOPICS
from windftc_interfaces.diagram import CH4, Block, Diagram
from windftc_interfaces.schema import Param, ParamSchema


def _kp():
    return Param("kp", 4.0, unit="rad/(rad/s)", file_unit="deg/(rad/s)", scale=DEG,
                 low=-500.0, high=500.0, doc="proportional gain")


def test_param_views_agree_on_range_and_units():
    p = _kp()
    s = ParamSchema([p, Param("upsilon", 4, kind="int", low=1, high=1000, live=False,
                              read_only_reason="sizes the memory")])
    # validation, descriptor and tune bounds come from the same numbers
    assert validate({"kp": 400.0}, s.fields()) == {"kp": 400.0, "upsilon": 4}
    with pytest.raises(ConfigError, match=r"600 outside \[-500, 500\]"):
        validate({"kp": 600.0}, s.fields(), "f.yaml")
    d = p.descriptor()
    assert d["floating_point_range"] == (-500.0, 500.0) and not d["read_only"]
    assert s["upsilon"].descriptor()["read_only"]
    assert "sizes the memory" in s["upsilon"].descriptor()["additional_constraints"]
    assert s.bounds(["kp"]) == {"kp": (-500.0, 500.0)}
    assert "outside [-500, 500] deg/(rad/s)" in p.check(600.0)
    assert p.check(400.0) is None
    # degrees to radians exactly once
    si = s.to_si(s.resolve({"kp": 4.0}))
    assert si["kp"] == 4.0 * DEG
    assert np.array_equal(s.pack(si), np.array([4.0 * DEG, 4.0]))
    assert s.index("upsilon") == 1


def test_resolve_names_file_and_key():
    s = ParamSchema([_kp()])
    with pytest.raises(ConfigError) as e:
        s.resolve({"kq": 1.0}, file="sc.yaml", prefix="controllers.pitch.gains")
    assert "sc.yaml" in str(e.value) and "controllers.pitch.gains.kq" in str(e.value)
    with pytest.raises(ConfigError, match="must be finite"):
        s.resolve({"kp": math.nan}, file="sc.yaml")


def test_param_rejects_bad_declarations():
    with pytest.raises(ValueError):
        Param("x", 5.0, low=0.0, high=1.0)
    with pytest.raises(ValueError):
        ParamSchema([Param("x", 0.0), Param("x", 1.0)])


def test_ch4_diagram_order_readers_and_topics():
    names = [b.name for b in CH4.order()]
    assert names == ["plant", "fault_injector", "sensor_observer", "pitch_controller",
                     "torque_controller", "fault_diagnoser"]
    # every reader plus the recorder must match before the first sample
    assert CH4.expected_readers("fault_injector") == [3, 2, 1]
    assert CH4.expected_readers("sensor_observer") == [4, 1]
    assert CH4.expected_readers("fault_diagnoser") == [1, 1, 1, 1]
    assert CH4.expected_readers("plant") == [2, 1]
    assert CH4.recorded_topics()[0] == "clock"
    assert set(CH4.vector_topics) == {k for b in CH4.blocks for k in b.outputs}
    assert CH4.start_order()[-1].name == "plant"
    for k in CH4.vector_topics:
        assert TOPICS[k].channels


def test_diagram_rejects_bad_wiring():
    a = Block("a", "p", "a", "m", "m:f", inputs=("sensors",), outputs=("estimates",))
    b = Block("b", "p", "b", "m", "m:f", inputs=("estimates",), outputs=("sensors",))
    with pytest.raises(ValueError, match="algebraic loop"):
        Diagram("loop", (a, b))
    with pytest.raises(ValueError, match="no block writes"):
        Diagram("open", (a,))
    with pytest.raises(ValueError, match="written by"):
        Diagram("twice", (a, Block("c", "p", "c", "m", "m:f", outputs=("estimates",)),
                          Block("d", "p", "d", "m", "m:f", outputs=("sensors",))))


def test_graph_launcher_is_derived_from_the_diagram():
    from windftc import graph

    assert graph.VECTOR_TOPICS == CH4.vector_topics
    assert [n for n, _ in graph.NODES] == [b.name for b in CH4.start_order()]
    assert graph.EXPECTED_READERS["sensor_observer"] == CH4.expected_readers("sensor_observer")


def test_params_snapshot_records_the_effective_node_parameters():
    """`--node-param pitch_controller:kp:=5.0` must show up in params.yaml (review bug)."""
    from windftc.study import params_snapshot as _params
    from windftc_interfaces.scenario import load_scenario

    sc = load_scenario("thesis_ch4")
    plain = _params(sc)["effective"]
    p = _params(sc, {"pitch_controller": {"kp": 5.0}, "torque_controller": {"dtd_gain": 100.0}})
    eff = p["effective"]
    assert plain["pitch_controller"]["gains"]["kp"] == 4.0  # Table 4-5
    assert eff["pitch_controller"]["gains"]["kp"] == 5.0
    assert eff["torque_controller"]["dtd_gain"] == 100.0
    # the injector's nominal actuator values come from the turbine file
    assert eff["fault_injector"]["omega_n0"] == p["turbine"]["omega_n"]


def test_file_field_carries_its_unit_into_errors_and_docs():
    """A Field's unit is data: the range error names it and the generated table shows it."""
    import pytest

    from windftc_interfaces.config import ConfigError, fields_markdown, validate
    from windftc_plant.wind import WIND_SCHEMA

    with pytest.raises(ConfigError, match=r"constant: 100 outside \[0, 60\] m/s"):
        validate({"constant": 100.0}, WIND_SCHEMA, "w.yaml")
    table = fields_markdown(WIND_SCHEMA, "wind.")
    row = next(r for r in table.splitlines() if r.startswith("| `wind.model.length_scale`"))
    assert row.split("|")[3].strip() == "m"
