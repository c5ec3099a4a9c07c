"""The recorder node: every topic of a run into ``bags/<run-id>/`` (rosbag2 + MCAP).

Subscriptions are *raw*: the CDR bytes are written exactly as received.  Log
times are the sample's own stamp (sim time) for stamped messages and the last
``/clock`` otherwise, so the bag's timeline is simulation time.  A repeated
sample (the plant re-sending after a lost message) is recorded once.  A stamped
message whose stamp the nodes' own :class:`~windftc_interfaces.rosio.StampGuard`
rejects (a bit flip, a sample stamped 1e5 s: out of sequence on its topic) is
not written, since its stamp would be its log time and stretch the bag's
timeline to it; it is counted and logged, and the nodes' rejections of it are in
the bag's ``/diagnostics``.

The bag is finished (MCAP summary + ``metadata.yaml``) on the plant's
``done``, on SIGINT/SIGTERM, or when the process is asked to stop in any
ordinary way, so an interrupted run still leaves a readable bag.
"""
from __future__ import annotations

import argparse
import importlib
import os
import signal
import struct
import sys
import time
from pathlib import Path
from typing import Dict, Optional, Sequence

import numpy as np
import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH4

RECORDED = CH4.recorded_topics()
#: Wall-clock seconds after which the recorder closes (and flushes) its MCAP chunk.
RECORDER_CHUNK_AGE = 0.5
from windftc_interfaces.fastspin import spin
from windftc_interfaces.rosio import StampGuard, qos_profile, source_time

from .bag import BagWriter

_STAMPED = {"sensor_msgs/msg/JointState", "rosgraph_msgs/msg/Clock"}
#: File in the run directory with the oldest and newest last stamp (ns) of the stamped
#: topics the recorder waited for, while it records (removed when the bag is closed).
PROGRESS_FILE = ".recorder_progress"
#: After 'done', how long to wait for topics that are still behind the others (s).
STRAGGLER_WAIT = 20.0


def msg_class(msg_type: str):
    pkg, _, name = msg_type.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class Recorder(Node):
    def __init__(self, bagdir: Path, keys: Sequence[str] = RECORDED,
                 wait_for: Sequence[str] = (), snapshots: Optional[dict] = None,
                 idle_close: float = 1.0, dt: Optional[float] = None,
                 periods: Optional[Dict[str, float]] = None, framed: Sequence[str] = (),
                 clock_frames: Optional[str] = None):
        super().__init__("windftc_recorder")
        topics = [TOPICS[k] for k in keys]
        # zstd chunks, as the in-process runner: BagWriter.write sustains ~0.8 M msg/s
        # with zstd (lz4 and no compression measured no faster), far above what the
        # raw rclpy subscriptions deliver, so compression costs the recorder nothing.
        # chunks closed at least every 0.5 s of wall time: a SIGKILLed run keeps all but that
        self.writer = BagWriter(bagdir, topics, snapshots, compression="zstd",
                                max_chunk_age=RECORDER_CHUNK_AGE)

        self.clock_ns = 0
        self.last_ns: Dict[str, int] = {}
        self.duplicates = 0
        self.bad_stamps: Dict[str, int] = {}
        self.received = 0
        self.exit_code = 0
        self._done_at: Optional[float] = None
        self._last_msg = time.monotonic()
        self.idle_close = idle_close
        self.subs = {}
        self.framed = tuple(framed)
        self.clock_frames = clock_frames
        self.frames = 0
        for t in topics:
            if t.key in self.framed or (t.key == "clock" and clock_frames):
                continue  # written from the frames (below)
            stamped = t.msg_type in _STAMPED
            guard = StampGuard(1.0 / t.rate_hz if t.rate_hz > 0 else 0.0) if stamped else None
            if guard is not None and dt:
                guard.widen(dt)
            if guard is not None and (periods or {}).get(t.key):
                guard.widen(periods[t.key])  # a held topic: one message per its block's period
            holder: list = []
            self.subs[t.key] = self.create_subscription(
                msg_class(t.msg_type), t.name, self._make_cb(t.name, guard, t.key == "clock", holder),
                qos_profile(t.qos), raw=True)
            holder.append(self.subs[t.key])
        from std_msgs.msg import Float64MultiArray

        from windftc_interfaces.contract import frame_topic

        for key in self.framed:
            self.subs[key] = self.create_subscription(
                Float64MultiArray, frame_topic(key), self._make_frame_cb(key),
                qos_profile(TOPICS[key].qos), raw=True)
        self.create_subscription(String, TOPICS["run_status"].name, self._on_status,
                                 qos_profile(TOPICS["run_status"].qos))
        self.ready_pub = self.create_publisher(String, TOPICS["recorder_ready"].name,
                                               qos_profile(TOPICS["recorder_ready"].qos))
        self._wait_for = [self.subs[k] for k in wait_for if k in self.subs]
        self._matched_at: Optional[float] = None
        self._progress_topics = [TOPICS[k].name for k in wait_for
                                 if TOPICS[k].msg_type in _STAMPED]
        # a held topic's last message covers the samples up to its next one
        base_ns = int(round((dt or 0.0) * 1e9))
        self._covers_ns = {TOPICS[k].name: max(0, int(round(p * 1e9)) - base_ns)
                           for k, p in (periods or {}).items() if k in TOPICS}
        self.progress_pub = self.create_publisher(Clock, TOPICS["recorder_progress"].name,
                                                  qos_profile(TOPICS["recorder_progress"].qos))
        self._ready = False
        self._ready_sent = 0.0
        self._ready_count = 0
        self.progress_file = Path(bagdir) / PROGRESS_FILE
        self._progress_written = None
        self.create_timer(0.05, self._tick)

    def _make_cb(self, name: str, guard: Optional[StampGuard], is_clock: bool, holder=()):
        write = self.writer.write
        last = self.last_ns
        bad = self.bad_stamps

        def cb(data: bytes) -> None:
            self.received += 1
            if guard is not None:  # periodic diagnostics must not keep a finished run open
                self._last_msg = now = time.monotonic()
                try:
                    ns = cdr.time_ns(*cdr._STAMP.unpack_from(data, 4))
                except struct.error:  # shorter than a header: nothing to time it by
                    ns = None
                if ns is not None and last.get(name) == ns:
                    self.duplicates += 1
                    return
                if ns is None or guard.offer(ns, source_time(holder[0] if holder else None,
                                                             now))[0]:
                    bad[name] = bad.get(name, 0) + 1
                    self.get_logger().warning(
                        f"{name}: message stamped {'?' if ns is None else f'{ns * 1e-9:.6f} s'} "
                        "out of sequence: not written", throttle_duration_sec=2.0)
                    return
                last[name] = ns
                if is_clock:
                    self.clock_ns = ns
            else:
                ns = self.clock_ns
            write(name, ns, data)
        return cb

    def _make_frame_cb(self, key: str):
        """Frames of ``key`` (a container's fast port): every row becomes the sample's own
        contract message, byte for byte what a node publishing it would have sent."""
        write = self.writer.write
        name = TOPICS[key].name
        names = TOPICS[key].channel_names
        clock = TOPICS["clock"].name if key == self.clock_frames else None
        last = self.last_ns

        def cb(data: bytes) -> None:
            self.received += 1
            self._last_msg = time.monotonic()
            try:
                rows = cdr.decode_frame(data)
            except (ValueError, struct.error) as exc:
                self.bad_stamps[name] = self.bad_stamps.get(name, 0) + 1
                self.get_logger().warning(f"{name}: undecodable frame ({exc}): not written",
                                          throttle_duration_sec=2.0)
                return
            ns = cdr.time_ns_many(rows[:, 0])
            keep = ns > last.get(name, -1)  # a re-sent frame: its rows are written once
            self.duplicates += int(np.count_nonzero(~keep))
            if not np.any(keep):
                return
            rows, ns = rows[keep], ns[keep]
            msgs = cdr.encode_joint_state_many(names, rows[:, 0], rows[:, 1:])
            clocks = cdr.encode_clock_many(rows[:, 0]) if clock else None
            for i in range(len(ns)):
                n_i = int(ns[i])
                if clock:
                    write(clock, n_i, clocks[i].tobytes())
                    self.clock_ns = n_i
                write(name, n_i, msgs[i].tobytes())
            last[name] = int(ns[-1])
            if clock:
                last[clock] = int(ns[-1])
            self.frames += 1
        return cb

    def _on_status(self, msg: String) -> None:
        if msg.data.startswith("done") and self._done_at is None:
            self._done_at = time.monotonic()

    def _tick(self) -> None:
        if not self._ready:
            # Matched by *our* subscriptions (not merely discovered in the graph),
            # then a short settle so the writers have matched us as well.
            if all(sub.get_publisher_count() > 0 for sub in self._wait_for):
                if self._matched_at is None:
                    self._matched_at = time.monotonic()
                elif time.monotonic() - self._matched_at > 0.5:
                    self._ready = True
                    self._ready_sent = time.monotonic()
                    self._ready_count = 1
                    self.ready_pub.publish(String(data="ready"))
            else:
                self._matched_at = None
                missing = [sub.topic_name for sub in self._wait_for
                           if sub.get_publisher_count() == 0]
                self.get_logger().info(f"waiting for a publisher of {', '.join(missing)}",
                                       throttle_duration_sec=5.0)
        elif not self.last_ns and time.monotonic() - self._ready_sent > 1.0:
            # Latched, yet a plant waited 4 minutes for it on a loaded machine (its reader
            # never had the sample): say it again each second until the first sample comes.
            self._ready_sent = time.monotonic()
            self._ready_count += 1
            if self._ready_count % 10 == 0:  # a writer announced afresh (the plant also re-subscribes)
                self.destroy_publisher(self.ready_pub)
                self.ready_pub = self.create_publisher(String, TOPICS["recorder_ready"].name,
                                                       qos_profile(TOPICS["recorder_ready"].qos))
            self.ready_pub.publish(String(data="ready"))
            self.get_logger().info(f"'ready' said {self._ready_count} times; no sample yet "
                                   f"({self.ready_pub.get_subscription_count()} readers of it)",
                                   throttle_duration_sec=5.0)
        if self._progress_topics and all(n in self.last_ns for n in self._progress_topics):
            newest = max(self.last_ns[n] for n in self._progress_topics)
            oldest = min(self._covered(n, newest) for n in self._progress_topics)
            self.progress_pub.publish(cdr.encode_clock(oldest * 1e-9))
            if (oldest, newest) != self._progress_written:
                # for the launcher (no ROS there): how far the slowest topic is behind
                self._progress_written = (oldest, newest)
                tmp = self.progress_file.with_suffix(".tmp")
                tmp.write_text(f"{oldest} {newest}\n")
                os.replace(tmp, self.progress_file)  # atomic: a reader never sees it half written
        if self._done_at is not None and time.monotonic() - self._last_msg > self.idle_close:
            # Quiet after 'done'.  A sample the transport dropped under load is repaired by
            # the reliable protocol only at the writer's next heartbeat (seconds): while the
            # stamped topics do not all end at the same sample, wait (at most STRAGGLER_WAIT).
            newest = max((self.last_ns[n] for n in self._progress_topics if n in self.last_ns),
                         default=None)
            ends = {None if n not in self.last_ns else self._covered(n, newest)
                    for n in self._progress_topics}
            if len(ends) > 1 and time.monotonic() - self._done_at < STRAGGLER_WAIT:
                return
            from windftc_interfaces.fastspin import request_stop

            request_stop()  # main() closes the bag outside any callback

    def _covered(self, name: str, newest: int) -> int:
        """Last sample (ns) topic ``name`` has delivered: its last stamp, or for a held topic
        the samples its last message holds (up to ``newest``)."""
        return min(self.last_ns[name] + self._covers_ns.get(name, 0), newest)

    def close(self) -> Path:
        path = self.writer.close()
        self.progress_file.unlink(missing_ok=True)
        bad = sum(self.bad_stamps.values())
        print(f"bag {path} ({self.writer.message_count} messages, "
              f"{self.duplicates} repeated samples dropped"
              + (f", {bad} out-of-sequence stamps not written: "
                 + ", ".join(f"{t} {n}" for t, n in self.bad_stamps.items()) if bad else "")
              + ")", flush=True)
        return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="windftc record",
                                 description="Record the windftc topics into a rosbag2/MCAP run directory.")
    ap.add_argument("bagdir", type=Path, help="run directory to create, e.g. bags/my-run")
    ap.add_argument("--topics", nargs="*", default=list(RECORDED),
                    help=f"contract topic keys to record (default: all: {' '.join(RECORDED)})")
    ap.add_argument("--wait-for", nargs="*", default=[],
                    help="topic keys that must have a publisher before 'ready' is announced")
    ap.add_argument("--dt", type=float, help="the run's sample time (s), if longer than the "
                    "topics' contract periods: stamps advance by it")
    ap.add_argument("--period", action="append", default=[], metavar="KEY=SECONDS",
                    help="a topic published once per SECONDS (a block slower than --dt): its "
                    "stamps advance by that")
    ap.add_argument("--framed", nargs="*", default=[], metavar="KEY",
                    help="topics published as frames (<topic>/frames, a container's fast ports): "
                    "every row is written as the sample's own message")
    ap.add_argument("--clock-frames", metavar="KEY",
                    help="write /clock from the rows of this framed topic (not from /clock)")
    ap.add_argument("--snapshot", action="append", default=[], metavar="FILE",
                    help="YAML file copied beside the bag (scenario, params, run info)")
    args, ros_args = ap.parse_known_args(argv)
    import yaml

    snaps = {Path(f).name: yaml.safe_load(Path(f).read_text()) for f in args.snapshot}
    from rclpy.signals import SignalHandlerOptions

    from windftc_interfaces.fastspin import request_stop

    rclpy.init(args=[sys.argv[0], *ros_args], signal_handler_options=SignalHandlerOptions.NO)

    def on_signal(*_):  # first SIGINT/SIGTERM: finish the bag; any later one is ignored
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        request_stop()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    periods = {}
    for item in args.period:
        key, _, sec = item.partition("=")
        try:
            periods[key] = float(sec)
        except ValueError:
            ap.error(f"--period {item!r}: expected KEY=SECONDS")
    node = Recorder(args.bagdir, args.topics, args.wait_for, snaps, dt=args.dt, periods=periods,
                    framed=args.framed, clock_frames=args.clock_frames)
    try:
        spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        node.close()
        try:
            node.destroy_node()
        except Exception:
            pass
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
