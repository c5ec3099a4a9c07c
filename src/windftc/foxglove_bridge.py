"""Serve a running windftc graph live over the Foxglove WebSocket protocol.

``windftc run ... --foxglove`` starts this bridge beside the graph (and
``windftc foxglove`` starts it alone, next to any graph you launched
yourself).  It subscribes to every topic the diagram records, takes the raw
CDR bytes, and logs them to a ``foxglove-sdk`` WebSocket server as channels
with ``cdr`` encoding and ``ros2msg`` schemas: the very bytes and schemas the
bag holds, so the Foxglove app decodes them natively and the shipped layout
(``docs/foxglove/windftc.json``) works on the live view and on a recorded bag.

The server binds to ``127.0.0.1`` by default (``--foxglove-host`` opens it up:
there is no authentication).  Subscribing to sensor topics best-effort keeps
the bridge from ever slowing the lockstep graph: a slow viewer loses samples,
the graph does not.
"""
from __future__ import annotations

import argparse
import sys
from typing import Dict, Optional, Sequence

DEFAULT_PORT = 8765
#: Message types whose CDR starts with a builtin_interfaces/Time (header.stamp or clock).
STAMPED_TYPES = ("sensor_msgs/msg/JointState", "rosgraph_msgs/msg/Clock",
                 "diagnostic_msgs/msg/DiagnosticArray")


def ros2msg_schema(msg_type: str) -> bytes:
    """The ros2msg schema text of a message type (as in the bag's MCAP schemas)."""
    from .bag import _msgdef

    return _msgdef(msg_type).encode()


class Bridge:
    """ROS subscriptions -> foxglove-sdk channels (one per topic)."""

    def __init__(self, node, topics: Sequence[str], host: str = "127.0.0.1", port: int = DEFAULT_PORT):
        import foxglove
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        from windftc_interfaces.contract import TOPICS

        self.channels: Dict[str, object] = {}
        self.counts: Dict[str, int] = {}
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
        for key in topics:
            t = TOPICS[key]
            schema = foxglove.Schema(name=t.msg_type, encoding="ros2msg", data=ros2msg_schema(t.msg_type))
            ch = foxglove.Channel(t.name, schema=schema, message_encoding="cdr")
            self.channels[t.name] = ch
            self.counts[t.name] = 0
            cls = _msg_class(t.msg_type)
            stamped = t.msg_type in STAMPED_TYPES
            node.create_subscription(cls, t.name, self._make_cb(t.name, ch, stamped), qos, raw=True)
        # The server after every channel: a client that connected while channels were still
        # being created was advertised ids the server then called unknown on 'subscribe'.
        self.server = foxglove.start_server(name="windftc", host=host, port=port)
        self.port = self.server.port

    def _make_cb(self, name: str, ch, stamped: bool):
        from windftc_interfaces import cdr

        def cb(data: bytes) -> None:
            # log time = the sample's own stamp (sim time): header.stamp / clock lead the CDR
            t_ns = None
            if stamped and len(data) >= 12:
                sec, nsec = cdr._STAMP.unpack_from(data, 4)
                t_ns = cdr.time_ns(sec, nsec)
            ch.log(data, log_time=t_ns)
            self.counts[name] += 1
        return cb

    def stop(self) -> None:
        self.server.stop()


def _msg_class(msg_type: str):
    import importlib

    pkg, _, name = msg_type.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="windftc foxglove",
                                 description="serve the graph's topics live to the Foxglove app")
    ap.add_argument("--scenario", default="thesis_ch4",
                    help="scenario whose diagram names the topics (default thesis_ch4)")
    ap.add_argument("--host", default="127.0.0.1", help="bind address (default localhost only)")
    ap.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port (default {DEFAULT_PORT})")
    args, ros_args = ap.parse_known_args(argv)

    import rclpy

    from windftc_interfaces.scenario import load_scenario
    from windftc_interfaces.diagram import diagram

    topics = diagram(load_scenario(args.scenario).diagram).recorded_topics()
    rclpy.init(args=[sys.argv[0], *ros_args])
    node = rclpy.create_node("foxglove_bridge")
    bridge = Bridge(node, topics, args.host, args.port)
    print(f"foxglove: ws://{args.host}:{bridge.port} ({len(topics)} topics); open it in the "
          f"Foxglove app with the layout docs/foxglove/windftc.json", flush=True)
    try:
        from windftc_interfaces.fastspin import spin

        spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        bridge.stop()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
