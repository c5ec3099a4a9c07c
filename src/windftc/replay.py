"""Republish a recorded run so any node can be run against recorded data.

Messages go out as the recorded CDR bytes, in log-time order, with ``/clock``
(sim time) so nodes started with ``use_sim_time:=true`` follow the bag.  A
typical use: replay only the sensors and run a new observer on them::

    windftc replay bags/<run-id> --topics /windftc/sensors --rate 0
    ros2 run windftc_control sensor_observer   # in another shell
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Optional, Sequence

import rclpy
from rosgraph_msgs.msg import Clock

from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.rosio import qos_profile

from .bag import iter_raw, topics_of
from .record import msg_class

_BY_NAME = {t.name: t for t in TOPICS.values()}


def _first_acked(pub, deadline: float) -> None:
    """Block until every matched reliable reader acknowledged what ``pub`` sent (or the deadline)."""
    from rclpy.duration import Duration

    left = max(0.0, deadline - time.monotonic()) + 1.0
    if pub.get_subscription_count() and hasattr(pub, "wait_for_all_acked"):
        pub.wait_for_all_acked(Duration(seconds=left))


def replay(bag: Path, rate: float = 1.0, topics: Optional[Sequence[str]] = None,
           loop: bool = False, start: float = 0.0, clock: bool = True, wait: float = 15.0) -> int:
    """Publish the bag; ``rate`` 1 = recorded speed, 2 = twice as fast, 0 = flat out."""
    types = topics_of(bag)
    clock_name = TOPICS["clock"].name
    wanted = set(topics) if topics else {n for n in types if n != clock_name}
    unknown = wanted - set(types)
    if unknown:
        print(f"error: {bag}: no topic(s) {sorted(unknown)} (have {sorted(types)})")
        return 2
    rclpy.init()
    node = rclpy.create_node("windftc_replay")
    pubs = {}
    for name in sorted(wanted):
        spec = _BY_NAME.get(name)
        qos = qos_profile(spec.qos) if spec else 100
        pubs[name] = node.create_publisher(msg_class(types[name]), name, qos)
    clock_pub = node.create_publisher(Clock, clock_name, qos_profile(TOPICS["clock"].qos)) if clock else None
    # Give subscribers up to `wait` s to match, so the first samples are not lost.
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p in pubs.values()):
        time.sleep(0.05)
    # The writer can match before the reader does, and a volatile reader misses what is sent
    # in between: the first message of each topic is sent until a matched reader acknowledged
    # it (reliable QoS; an event, not a fixed wait), at most ``wait`` s in all.
    acked: set = set()
    sent = 0
    damage: list = []
    try:
        while True:
            wall0 = t_first = None
            last_clock = None
            for topic, _type, t_ns, data in iter_raw(bag, damage):
                if t_ns < start * 1e9:
                    continue
                if t_first is None:
                    t_first, wall0 = t_ns, time.monotonic()
                if rate > 0:
                    due = wall0 + (t_ns - t_first) * 1e-9 / rate
                    delay = due - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                if clock_pub is not None and t_ns != last_clock:
                    clock_pub.publish(cdr.encode_clock(t_ns * 1e-9))
                    last_clock = t_ns
                pub = pubs.get(topic)
                if pub is not None:
                    pub.publish(data)
                    sent += 1
                    if topic not in acked:
                        acked.add(topic)
                        _first_acked(pub, deadline)
            if not loop:
                break
    except KeyboardInterrupt:
        pass
    finally:
        for line in dict.fromkeys(damage):  # (a looped replay meets the same damage again)
            print(f"warning: {line}", file=sys.stderr)
        print(f"replayed {sent} messages from {bag}")
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
