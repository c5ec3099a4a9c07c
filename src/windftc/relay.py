"""A lossy relay for the drills: ``python -m windftc.relay IN OUT P [--seed S] [--key KEY]``.

Raw CDR messages from topic IN to topic OUT with the contract QoS of ``KEY``
(default ``estimates``), each dropped with probability ``P`` from a seeded
stream (reproducible: the same seed drops the same message indexes).  Prints
``relaying IN -> OUT`` once its publisher and subscription exist (the drill
waits for that line) and ``dropped N of M`` on SIGINT/SIGTERM.  Nothing is
reordered, delayed or altered: a message is forwarded as received or not at all.
"""
from __future__ import annotations

import argparse
import importlib
import random
import signal
import sys
from typing import List, Optional


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m windftc.relay", description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("p", type=float, help="drop probability per message, 0..1")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--key", default="estimates", help="contract key of the topic (type and QoS)")
    a = ap.parse_args(argv)
    if not 0.0 <= a.p <= 1.0:
        ap.error(f"P must lie in [0, 1], got {a.p!r}")

    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from windftc_interfaces.contract import TOPICS
    from windftc_interfaces.fastspin import request_stop, spin
    from windftc_interfaces.rosio import qos_profile

    if a.key not in TOPICS:
        ap.error(f"unknown contract key {a.key!r}")
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: request_stop())
    signal.signal(signal.SIGTERM, lambda *_: request_stop())
    node = rclpy.create_node("lossy_relay")
    q = qos_profile(TOPICS[a.key].qos)
    pkg, _, cls = TOPICS[a.key].msg_type.split("/")
    msg_type = getattr(importlib.import_module(f"{pkg}.msg"), cls)
    pub = node.create_publisher(msg_type, a.dst, q)
    rng = random.Random(a.seed)
    n = [0, 0]

    def cb(data: bytes) -> None:
        n[1] += 1
        if rng.random() < a.p:
            n[0] += 1
            return
        pub.publish(data)
    node.create_subscription(msg_type, a.src, cb, q, raw=True)
    print(f"relaying {a.src} -> {a.dst}", flush=True)
    spin(node)
    print(f"dropped {n[0]} of {n[1]}", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
