"""The contract module: layouts, validation, generated docs, CDR codec vs rclpy/rosbags."""
import math
from pathlib import Path

import pytest

from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS, as_dict, check_vector, from_dict, layout

ROOT = Path(__file__).resolve().parents[1]


def test_interfaces_doc_is_current():
    from windftc.docgen import render

    assert (ROOT / "docs" / "interfaces.md").read_text() == render(), "run 'make docs'"


def test_channel_names_unique_and_units_si():
    for t in TOPICS.values():
        names = t.channel_names
        assert len(names) == len(set(names)), t.key
        for c in t.channels:
            assert c.unit in {"rad", "rad/s", "N*m", "W", "m/s", "1", "A", "V", "var", "s"}, (t.key, c.name, c.unit)


def test_dict_round_trip():
    vals = tuple(float(i) for i in range(len(layout("sensors"))))
    assert from_dict("sensors", as_dict("sensors", vals)) == vals
    with pytest.raises(ValueError):
        as_dict("sensors", vals[:-1])
    with pytest.raises(KeyError):
        from_dict("cmd_pitch", {"beta_ref1": 0.0})


@pytest.mark.parametrize("bad, why", [
    (lambda v: v[:-1], "wrong length"),
    (lambda v: [math.nan, *v[1:]], "non-finite"),
    (lambda v: [math.inf, *v[1:]], "non-finite"),
    (lambda v: [*v[:8], 1e9, *v[9:]], "outside"),
])
def test_check_vector_rejects(bad, why):
    good = [0.1] * 6 + [1.7, 1.7, 162.0, 162.0, 3e4, 4.8e6, 12.0]
    assert check_vector("sensors", good) is None
    assert why in check_vector("sensors", bad(good))


@pytest.mark.parametrize("key", [k for k, t in TOPICS.items() if t.channels])
def test_codec_round_trip_and_rosbags_agree(key):
    """Our encoder's bytes deserialize with rosbags to the same stamp, names, values."""
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_KILTED)
    c = cdr.codec(layout(key))
    vals = [0.5 * i - 1.25 for i in range(c.n)]
    data = c.encode(12.345678901, vals)
    msg = ts.deserialize_cdr(data, "sensor_msgs/msg/JointState")
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345678901)
    assert tuple(msg.name) == layout(key) and list(msg.position) == vals
    assert len(msg.velocity) == 0 and len(msg.effort) == 0
    again = ts.serialize_cdr(msg, "sensor_msgs/msg/JointState")
    assert c.decode(again) == (pytest.approx(12.345678901, abs=1e-9), tuple(vals))
    t, v = c.decode_many([data, again])
    assert (v == vals).all()


def test_codec_matches_rclpy_serialization():
    from rclpy.serialization import deserialize_message, serialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    c = cdr.codec(layout("truth"))
    vals = [float(i) / 7 for i in range(c.n)]
    m = deserialize_message(c.encode(3.25, vals), JointState)
    assert list(m.position) == vals and tuple(m.name) == layout("truth")
    assert (m.header.stamp.sec, m.header.stamp.nanosec) == (3, 250000000)
    assert c.decode(serialize_message(m))[1] == tuple(vals)
    clk = Clock()
    clk.clock.sec, clk.clock.nanosec = 7, 5
    assert cdr.decode_clock(serialize_message(clk)) == pytest.approx(7 + 5e-9)
    assert deserialize_message(cdr.encode_clock(7 + 5e-9), Clock).clock.nanosec == 5
