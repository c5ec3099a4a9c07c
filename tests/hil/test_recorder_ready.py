"""The wait for the recorder's latched 'ready' re-subscribes while no publisher is matched.

On a loaded machine a recorder's writer once matched the plant's reader while that
reader never matched the writer (0 publishers for 200 s); a new subscription is a new
reader, announced afresh, and the latched sample reaches it when it matches.
"""
from __future__ import annotations

import pytest

from rosprobe import spin_until

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401
from std_msgs.msg import String  # noqa: E402

from windftc_interfaces.contract import TOPICS  # noqa: E402
from windftc_interfaces.rosio import RecorderReady, qos_profile  # noqa: E402


def test_wait_resubscribes_then_takes_the_latched_ready(ros):
    node, ex = ros
    ready = RecorderReady(node, every=0.2)
    first = ready.sub
    assert spin_until(ex, lambda: ready.waiting() and ready.resubscribed >= 2, 30)
    assert ready.sub is not first and "0 publisher(s) matched" in ready.waiting()
    pub = node.create_publisher(String, TOPICS["recorder_ready"].name,
                                qos_profile(TOPICS["recorder_ready"].qos))
    try:
        pub.publish(String(data="ready"))  # latched: a reader matched later still gets it
        assert spin_until(ex, lambda: ready.waiting() == "", 30), ready.waiting()
        assert ready.value
    finally:
        node.destroy_subscription(ready.sub)
        node.destroy_publisher(pub)
