"""rclpy adapters for the contract: QoS, vector topics, validation, diagnostics.

Nodes stay thin (the one generic :class:`~.blocknode.BlockNode` runs every block): it
declares parameters, builds a core component, and wires :class:`VectorInput` /
:class:`VectorOutput` around its ``step``.  Every input
goes through :func:`windftc_interfaces.contract.check_vector`; a bad message
(NaN/Inf, wrong length, unknown names, out of range) is rejected, counted and
reported on ``/diagnostics``, and the last good value is used instead, so a
node never crashes on input.
"""
from __future__ import annotations

import math
import os
import signal
import struct
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from . import cdr
from .contract import TOPICS, QosSpec, Topic, check_vector


def qos_profile(spec: QosSpec) -> QoSProfile:
    """Map a contract :class:`QosSpec` to an rclpy profile."""
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE if spec.reliability == "reliable"
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == "transient_local"
        else DurabilityPolicy.VOLATILE,
        history=HistoryPolicy.KEEP_ALL if spec.history == "keep_all" else HistoryPolicy.KEEP_LAST,
        depth=spec.depth,
    )


def best_effort_qos(spec: QosSpec) -> QoSProfile:
    """The best-effort twin of an input's QoS (matches best-effort *and* reliable publishers)."""
    return QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE,
                      history=HistoryPolicy.KEEP_LAST, depth=max(spec.depth, 10))


#: Fastest a stream's stamps may advance, in stamp seconds per wall second (a wall-clock
#: plant runs at ``realtime_factor`` <= this; lockstep advances one period per sample).
STAMP_RATE_MAX = 4.0
#: An input with a matched publisher but no sample for this long (s), after samples had
#: arrived, is re-subscribed: a DDS reader stream can stall for good (a zero-length sample).
INPUT_STALL_RESUBSCRIBE = 1.0


class StampGuard:
    """Decides which input stamps may move a node's timeline (the contract: ``docs/ros2.md``).

    A stream advances by about one period per sample: ``ref + period`` in
    lockstep, and in wall-clock mode no faster than :data:`STAMP_RATE_MAX`
    stamp seconds per wall second since the last accepted sample was published
    (``wall`` is the publication time, :func:`source_time`).  So a stamp
    is *in sequence* if it repeats the last accepted one (a lockstep re-send)
    or lies in ``(ref, ref + allowed]`` with ``allowed = 2 period +
    STAMP_RATE_MAX * wall elapsed``, capped at ``max_jump``.  Anything else (a
    stamp bit flip, a NaN sample stamped 1e5 s, a stamp going backwards) is
    rejected and leaves the reference unchanged, so one bad sample can never
    become the timeline.  A new timeline (a restarted or re-based publisher)
    is adopted only after ``resync_after`` consecutive rejected samples that
    are in sequence with each other (repeats included: a restarted lockstep
    plant re-sends its first sample); any accepted sample in between clears
    the candidates.  The first sample ever is accepted as it is.
    """

    def __init__(self, period: float = 0.0, max_jump: float = 1.0, resync_after: int = 3):
        if not (math.isfinite(period) and period >= 0 and math.isfinite(max_jump) and max_jump > 0):
            raise ValueError(f"StampGuard: period {period!r} and max_jump {max_jump!r} "
                             "must be finite, period >= 0 and max_jump > 0")
        self.period_ns = int(round(period * 1e9))
        self.max_jump_ns = int(max_jump * 1e9)
        self.resync_after = max(1, int(resync_after))
        self.ref_ns: Optional[int] = None
        self.ref_wall = 0.0
        self._cand: List[Tuple[int, float]] = []
        self.resyncs = 0

    def widen(self, period: float) -> None:
        """Use ``period`` if it is longer than the topic's (a scenario with a longer ``dt``)."""
        self.period_ns = max(self.period_ns, int(round(period * 1e9)))

    def allowed_ns(self, wall_elapsed: float) -> int:
        """Largest advance of the stamp accepted ``wall_elapsed`` s after the reference sample."""
        rate = int(STAMP_RATE_MAX * max(0.0, wall_elapsed) * 1e9)
        return min(self.max_jump_ns, 2 * self.period_ns + rate) if self.period_ns \
            else self.max_jump_ns

    def check(self, ns: int, wall: float) -> str:
        """``''`` if stamp ``ns`` (received at monotonic ``wall``) is in sequence, else why not.

        Does not change the reference.
        """
        if self.ref_ns is None or ns == self.ref_ns:
            return ""
        if ns < self.ref_ns:
            return f"stamp {ns * 1e-9:.6f} s before the last accepted {self.ref_ns * 1e-9:.6f} s"
        allowed = self.allowed_ns(wall - self.ref_wall)
        if ns - self.ref_ns > allowed:
            return (f"stamp {ns * 1e-9:.6f} s more than {allowed * 1e-9:.3g} s after "
                    f"the last accepted {self.ref_ns * 1e-9:.6f} s")
        return ""

    def out_of_sequence(self, ns: int, wall: float) -> bool:
        """Note a rejected (but otherwise valid) sample; True if it completes a re-sync."""
        c = self._cand
        if c:
            last_ns, last_wall = c[-1]
            if not 0 <= ns - last_ns <= self.allowed_ns(wall - last_wall):
                c.clear()
        c.append((ns, wall))
        if len(c) >= self.resync_after:
            c.clear()
            self.resyncs += 1
            return True
        return False

    def accept(self, ns: int, wall: float) -> None:
        self.ref_ns, self.ref_wall = ns, wall
        self._cand.clear()

    def offer(self, ns: int, wall: float) -> Tuple[str, bool]:
        """Judge a valid sample: ``(reason, resynced)``; an empty reason means accepted
        (the reference moved to ``ns``), ``resynced`` that it completed a re-sync."""
        problem = self.check(ns, wall)
        resynced = bool(problem) and self.out_of_sequence(ns, wall)
        if resynced:
            problem = ""
        if not problem:
            self.accept(ns, wall)
        return problem, resynced


def source_time(sub, fallback: float) -> float:
    """When the sample was *published* (s, the middleware's source timestamp, system clock),
    for the StampGuard's wall-clock bound; ``fallback`` (the arrival time, monotonic) if the
    spin loop gave none.

    The publish time does not bunch up when the reader drains a queue after being starved
    of CPU, so a stream's gap is judged against the publisher's own time, not the reader's.
    (One clock per input: fastspin gives the source timestamp with every sample.)
    """
    info = getattr(sub, "windftc_info", None)
    return info["source_timestamp"] * 1e-9 if info else fallback


class HopTimer:
    """Per-sample timing of a node: publish->take latency, compute and publish cost.

    Latency is the middleware's ``received_timestamp - source_timestamp`` of
    the input (both system clock, same machine), so it covers DDS and the
    wake-up of this process.  Kept in a ring of the last :data:`N` samples.
    """

    N = 8192

    def __init__(self):
        import numpy as np

        self.lat = np.zeros(self.N)
        self.cpu = np.zeros(self.N)
        self.pub = np.zeros(self.N)
        self.n = 0

    def add(self, latency_us: float, compute_us: float, publish_us: float) -> None:
        i = self.n % self.N
        self.lat[i], self.cpu[i], self.pub[i] = latency_us, compute_us, publish_us
        self.n += 1

    def summary(self) -> Dict[str, str]:
        import numpy as np

        m = min(self.n, self.N)
        if m == 0:
            return {}
        out = {"timed samples": str(self.n)}
        for key, a in (("latency", self.lat), ("compute", self.cpu), ("publish", self.pub)):
            x = a[:m]
            out[f"{key} us p50"] = f"{np.percentile(x, 50):.1f}"
            out[f"{key} us p99"] = f"{np.percentile(x, 99):.1f}"
            out[f"{key} us mean"] = f"{x.mean():.1f}"
        return out


class RejectCounter:
    """Counts rejected messages per topic and remembers the last reason."""

    def __init__(self):
        self.counts: Dict[str, int] = {}
        self.reasons: Dict[str, str] = {}
        self.accepted: Dict[str, int] = {}
        self.stalls: Dict[str, int] = {}
        self.stall_reasons: Dict[str, str] = {}

    def stall(self, topic: str, reason: str) -> None:
        """An input stream that stopped and was restored by re-subscribing."""
        self.stalls[topic] = self.stalls.get(topic, 0) + 1
        self.stall_reasons[topic] = reason

    def reject(self, topic: str, reason: str) -> None:
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self.reasons[topic] = reason

    def accept(self, topic: str) -> None:
        self.accepted[topic] = self.accepted.get(topic, 0) + 1

    @property
    def total(self) -> int:
        return sum(self.counts.values())


class VectorInput:
    """Validated subscription to a contract vector topic.

    Messages are taken as raw CDR and decoded with :mod:`.cdr` (a typed
    rclpy message costs ~3x more per hop, which dominates the lockstep step).
    Any JointState publisher is understood: messages are mapped by channel
    *name*, so a real sensor driver may order channels differently; every
    contract channel must be present.  The callback receives ``(t, values,
    ok)``: on a rejected message ``values`` is the last good sample (``None``
    if there was none) and ``ok`` is False.
    """

    def __init__(self, node: "WindftcNode", key: str,
                 callback: Callable[[float, Optional[Tuple[float, ...]], bool], None],
                 topic_name: Optional[str] = None):
        self.topic: Topic = TOPICS[key]
        self.key = key
        self.node = node
        self.names = self.topic.channel_names
        self.codec = cdr.codec(self.names)
        self._prefix = self.codec.encode(0.0, (0.0,) * len(self.names))[12:self.codec.data_offset]
        self._plen = len(self._prefix)
        self._fast = struct.Struct(f"<{len(self.names)}d")
        self._order: Optional[List[int]] = None
        self._order_for: Optional[Tuple[str, ...]] = None
        self.last: Optional[Tuple[float, ...]] = None
        self.last_t: Optional[float] = None
        self._cb = callback
        self.reliable = True
        self.sub = node.create_subscription(JointState, topic_name or self.topic.name, self._on_msg,
                                            qos_profile(self.topic.qos), raw=True)
        # The name actually read (after ``-r`` remapping), used in logs and diagnostics.
        self.name = self.sub.topic_name
        # A reliable reader does not match a best-effort publisher (the sensor-data QoS of
        # real drivers).  Watch the topic's publishers and, when a best-effort one shows up,
        # re-subscribe best effort (which matches both kinds), with a log line.
        self._qos_timer = node.create_timer(0.25, self._watch)
        rate = self.topic.rate_hz
        self.guard = StampGuard(1.0 / rate if rate > 0 else 0.0, getattr(node, "max_stamp_jump", 1.0))
        self.last_wall: Optional[float] = None
        #: monotonic time of the last message of any kind (rejected ones included)
        self.last_msg_wall: Optional[float] = None
        self._resubscribed_at: Optional[float] = None
        self.stalls = 0
        node.all_vector_inputs.append(self)

    def _subscribe(self) -> None:
        qos = qos_profile(self.topic.qos) if self.reliable else best_effort_qos(self.topic.qos)
        self.sub = self.node.create_subscription(JointState, self.name, self._on_msg, qos, raw=True)

    def _watch(self) -> None:
        self._check_publishers()
        self._check_stall()

    def _check_stall(self) -> None:
        """Re-subscribe an input whose stream stopped although its publisher is still matched.

        A reliable DDS reader that was sent a zero-length sample receives nothing from
        that writer afterwards (measured with Fast DDS); a fresh reader does.  Queued
        samples are taken first, so a node that was merely starved of CPU loses nothing.
        Silent at the end of a run too: the re-subscription is then counted only if
        samples arrive on the new reader (a stall it repaired).
        """
        last = self.last_msg_wall
        if last is None or time.monotonic() - last < INPUT_STALL_RESUBSCRIBE:
            return
        try:
            if self.sub.get_publisher_count() == 0:
                return
            taken = self.sub.handle.take_message(JointState, True)
        except Exception:  # the context is going down
            return
        if taken is not None:
            self.sub.windftc_info = taken[1]  # (as the spin loop does: its source time)
            self._on_msg(taken[0])
            return
        self.node.get_logger().debug(f"{self.name}: silent for {time.monotonic() - last:.1f} s "
                                     "with a matched publisher: re-subscribing")
        self.node.destroy_subscription(self.sub)
        self._subscribe()
        self._resubscribed_at = last
        self.last_msg_wall = None

    def _check_publishers(self) -> None:
        if not self.reliable:
            return
        try:
            infos = self.node.get_publishers_info_by_topic(self.name)
        except Exception:  # the context is going down
            return
        if any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos):
            self.node.get_logger().warning(
                f"{self.name}: a best-effort publisher appeared; subscribing best effort "
                "(a reliable reader would not match it)")
            self.node.destroy_subscription(self.sub)
            self.reliable = False
            self._subscribe()

    def _decode(self, data: bytes) -> Tuple[float, Optional[Tuple[float, ...]], str]:
        if len(data) >= self.codec.size and data[12:12 + self._plen] == self._prefix:
            sec, nsec = cdr._STAMP.unpack_from(data, 4)  # our own layout: fixed offsets
            values = self._fast.unpack_from(data, self.codec.data_offset)
            t = cdr.time_ns(sec, nsec) * 1e-9
        else:
            t, names, pos = cdr.decode_joint_state(data)
            if len(pos) != len(names):
                return t, None, f"{len(names)} names but {len(pos)} positions"
            if names == self.names:
                values = tuple(pos)
            else:
                if names != self._order_for:
                    idx = {n: i for i, n in enumerate(names)}
                    missing = [n for n in self.names if n not in idx]
                    if missing:
                        return t, None, f"missing channels {missing[:3]}"
                    self._order, self._order_for = [idx[n] for n in self.names], names
                values = tuple(pos[i] for i in self._order)
        problem = check_vector(self.key, values)
        return (t, None, problem) if problem else (t, values, "")

    def _on_msg(self, data: bytes) -> None:
        now = time.monotonic()
        self.last_msg_wall = now
        wall = source_time(self.sub, now)
        if self._resubscribed_at is not None:  # a stall that the re-subscription repaired
            self.stalls += 1
            self.node.rejects.stall(self.name, f"no sample for {now - self._resubscribed_at:.1f} s "
                                    "with a matched publisher; re-subscribing restored the stream")
            self.node.get_logger().warning(f"{self.name}: input stream stalled for "
                                           f"{now - self._resubscribed_at:.1f} s; re-subscribed")
            self._resubscribed_at = None
        try:
            t, values, problem = self._decode(data) if len(data) else (
                self.last_t or 0.0, None, "empty message (0 bytes)")
        except Exception as exc:  # malformed beyond the checks: never crash
            t, values, problem = (self.last_t or 0.0), None, f"undecodable: {exc}"
        if values is not None:
            # the stamp as the exact integer of header.stamp (a float of seconds loses
            # nanoseconds beyond 2**53 ns, about 104 days)
            ns = cdr.time_ns(*cdr._STAMP.unpack_from(data, 4))
            horizon = getattr(self.node, "stamp_horizon_ns", None)
            limit = horizon() if horizon is not None else None
            if limit is not None and ns > limit:
                # a stamp the local clock has not reached: never fresh, never a new timeline
                problem = (f"stamp {t:.6f} s ahead of the local clock {limit * 1e-9:.6f} s")
            else:
                was = self.guard.ref_ns
                problem, resynced = self.guard.offer(ns, wall)
                if resynced:
                    self.node.get_logger().warning(
                        f"{self.name}: {self.guard.resync_after} consistent samples on a new "
                        f"timeline (t={t:.3f} s, was {was * 1e-9:.3f} s): re-synchronised")
                    self.node.input_resynced(self, ns)
        if problem or values is None:
            # A rejected message changes no state: not the last value, not the clock.
            self.node.rejects.reject(self.name, problem)
            self.node.get_logger().warning(
                f"rejected message on {self.name} at t={t:.3f}: {problem}",
                throttle_duration_sec=2.0)
            self._cb(t, self.last, False)
            return
        self.node.rejects.accept(self.name)
        self.last, self.last_t = values, t
        self.last_wall = now
        self._cb(t, values, True)


def publish_reliably(pub, data, give_up_after: float = 30.0) -> None:
    """Publish, waiting while a reliable subscriber's queue is full.

    With reliable QoS a publisher whose history holds only unacknowledged
    samples (a recorder momentarily behind) fails after its blocking time;
    in lockstep the right answer is back-pressure, so retry until the reader
    catches up instead of dropping the sample or crashing the node.
    """
    import time

    from rclpy._rclpy_pybind11 import RCLError

    deadline = None
    delay = 0.0005
    while True:
        try:
            pub.publish(data)
            return
        except RCLError:
            now = time.monotonic()
            deadline = deadline or now + give_up_after
            if now > deadline:
                raise
            time.sleep(delay)
            delay = min(delay * 2, 0.05)


class VectorOutput:
    """Publisher of a contract vector topic (pre-serialised CDR, see :mod:`.cdr`)."""

    def __init__(self, node: Node, key: str, topic_name: Optional[str] = None):
        self.topic = TOPICS[key]
        self._encode = cdr.codec(self.topic.channel_names).encode
        self.pub = node.create_publisher(JointState, topic_name or self.topic.name,
                                         qos_profile(self.topic.qos))

    def publish(self, t: float, values: Sequence[float]) -> None:
        publish_reliably(self.pub, self._encode(t, values))


class ClockOutput:
    def __init__(self, node: Node):
        self.pub = node.create_publisher(Clock, TOPICS["clock"].name,
                                         qos_profile(TOPICS["clock"].qos))

    def publish(self, t: float) -> None:
        publish_reliably(self.pub, cdr.encode_clock(t))


class RecorderReady:
    """The recorder's latched 'ready', as the node that steps the run waits for it.

    Seen on a loaded machine: the recorder's writer had matched this reader, yet this
    reader never matched the writer (0 publishers for 200 s, 'ready' said 207 times).
    So while no publisher is matched, the subscription is made anew every ``every`` s:
    a new reader is announced afresh, and the latched sample reaches it on matching.
    """

    def __init__(self, node: Node, every: float = 5.0):
        self.node, self.every = node, every
        self.value = False
        self.resubscribed = 0
        self._make()

    def _make(self) -> None:
        from std_msgs.msg import String

        self.sub = self.node.create_subscription(
            String, TOPICS["recorder_ready"].name, self._on, qos_profile(TOPICS["recorder_ready"].qos))
        self._since = time.monotonic()

    def _on(self, msg) -> None:
        self.value = True

    def waiting(self) -> str:
        """'' once ready; else what is waited for (re-subscribing when it is due)."""
        if self.value:
            return ""
        n = self.sub.get_publisher_count()
        if n == 0 and time.monotonic() - self._since > self.every:
            self.node.destroy_subscription(self.sub)
            self._make()
            self.resubscribed += 1
            self.node.get_logger().info(f"no publisher of {TOPICS['recorder_ready'].name} matched "
                                        f"in {self.every:g} s: subscribed anew "
                                        f"({self.resubscribed} times)")
        return (f"the recorder's 'ready' on {TOPICS['recorder_ready'].name} ({n} publisher(s) "
                f"matched, subscribed {self.resubscribed + 1} times)")


#: The node-level parameters of what steps a run (the plant node, a container's plant block),
#: read at start only: name -> (default, doc).
RUN_PARAMS: Dict[str, Tuple[Any, str]] = {
    "lockstep": (True, "true: step once every command of the sample has arrived (sim time); "
                 "false: wall clock, a timer steps the plant"),
    "wait_for_recorder": (False, "start on the recorder's 'ready' and keep within "
                          "max_lead_steps of what it has written"),
    "expect_subscribers": (-1, "subscribers of the first output to wait for before the first "
                           "sample; -1: the mode's default"),
    "progress": (False, "print 'progress k n' lines on stdout"),
    "max_lead_steps": (2000, "most samples ahead of what the recorder has written"),
    "retransmit_timeout": (0.03, "lockstep: re-send a sample after this long without progress (s)"),
    "realtime_factor": (1.0, "wall clock: simulated seconds per wall-clock second"),
}


def declare_run_params(node: "WindftcNode") -> Dict[str, Any]:
    """Declare :data:`RUN_PARAMS` on ``node`` (read-only); their values by name."""
    return {name: node.declare_fixed(name, default, doc)
            for name, (default, doc) in RUN_PARAMS.items()}


class WindftcNode(Node):
    """Base of the windftc nodes: rejection counting and ``/diagnostics``."""

    def __init__(self, name: str, **kwargs):
        super().__init__(name, **kwargs)
        self.rejects = RejectCounter()
        #: every VectorInput of this node (they add themselves)
        self.all_vector_inputs: List["VectorInput"] = []
        self._diag_pub = self.create_publisher(DiagnosticArray, TOPICS["diagnostics"].name,
                                               qos_profile(TOPICS["diagnostics"].qos))
        self.declare_fixed("diagnostics_period", 1.0, "period of /diagnostics (s); 0: none")
        # Stamps further than this ahead of the last accepted one are rejected (StampGuard).
        self.max_stamp_jump = float(self.declare_fixed(
            "max_stamp_jump", 1.0, "stamps further ahead of the last accepted one are rejected (s)"))
        period = float(self.get_parameter("diagnostics_period").value)
        self._diag_timer = self.create_timer(period, self.publish_diagnostics) if period > 0 else None
        #: wall time (monotonic) of the last output and of the last accepted input
        self.last_output_wall: Optional[float] = None
        self.param_changes: List[str] = []
        # The first log call of a node costs 17-75 ms (measured, loaded machine); made here,
        # not at the first rejected message, where it made a wall-clock loop miss periods.
        self.get_logger().info(f"node {name} up")

    def declare_fixed(self, name: str, default: Any, doc: str) -> Any:
        """Declare a node-level parameter that is read at start only; its value.

        Read-only: ``ros2 param set`` is refused with rclpy's reason instead of being
        accepted and ignored; ``-p`` and parameter files still set it at start.
        """
        from rcl_interfaces.msg import ParameterDescriptor

        return self.declare_parameter(name, default, ParameterDescriptor(
            description=f"{doc} (fixed at start)", read_only=True)).value

    def diagnostic_values(self) -> Dict[str, str]:
        """Extra key/values a node reports (override)."""
        return {}

    def input_resynced(self, vin: "VectorInput", ns: int) -> None:
        """``vin`` adopted a new timeline at stamp ``ns`` (:class:`StampGuard`); override to
        forget the node's own last-stamp state, which belongs to the old timeline."""

    def health_warning(self) -> str:
        """A node-specific warning for the status message (override; empty: none)."""
        return ""

    def stalled(self) -> str:
        """Non-empty if inputs keep arriving but the node stopped producing output."""
        inputs = [i for i in getattr(self, "vector_inputs", lambda: [])() if i.last_wall]
        if not inputs:
            return ""
        latest_in = max(i.last_wall for i in inputs)
        out = self.last_output_wall
        if out is None:
            return "no output yet although inputs arrive" if time.monotonic() - latest_in < 2.0 else ""
        if latest_in - out > 1.0:
            return f"stopped producing output {time.monotonic() - out:.1f} s ago although inputs arrive"
        return ""

    def note_parameter_change(self, text: str) -> None:
        """Record an accepted live parameter change (reported on /diagnostics, hence in the bag)."""
        self.param_changes.append(text)
        self.get_logger().info(f"parameter change: {text}")
        if self._diag_timer is not None:
            self.publish_diagnostics()

    def publish_diagnostics(self) -> None:
        st = DiagnosticStatus()
        st.name = self.get_fully_qualified_name()
        st.hardware_id = "windftc"
        total = self.rejects.total
        stalls = sum(self.rejects.stalls.values())
        stall = self.stalled()
        health = self.health_warning()
        st.level = DiagnosticStatus.WARN if (total or stall or health or stalls) else DiagnosticStatus.OK
        st.message = "; ".join(x for x in (
            health, stall, f"{total} rejected messages" if total else "",
            f"{stalls} stalled input streams restored" if stalls else "") if x) or "ok"
        kv = {f"rejected {t}": str(n) for t, n in self.rejects.counts.items()}
        kv.update({f"last reason {t}": r for t, r in self.rejects.reasons.items()})
        kv.update({f"input stalls {t}": str(n) for t, n in self.rejects.stalls.items()})
        kv.update({f"stamp re-syncs {i.name}": str(i.guard.resyncs)
                   for i in self.all_vector_inputs if i.guard.resyncs})
        kv.update({f"accepted {t}": str(n) for t, n in self.rejects.accepted.items()})
        if self.param_changes:
            kv["parameter changes"] = str(len(self.param_changes))
            kv["last parameter change"] = self.param_changes[-1]
        if stall:
            kv["output stalled"] = stall
        kv.update(self.diagnostic_values())
        st.values = [KeyValue(key=k, value=v) for k, v in kv.items()]
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [st]
        self._diag_pub.publish(arr)


def make_executor():
    """Single-threaded executor (``WINDFTC_EXECUTOR=events`` tries EventsExecutor).

    The experimental EventsExecutor of the Kilted wheels delivered no
    subscription callbacks in our ping-pong test, so it is opt-in only.
    """
    if os.environ.get("WINDFTC_EXECUTOR") == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor()


def _install_shutdown_handlers() -> None:
    """SIGINT/SIGTERM: the first one shuts the context down, every later one is ignored.

    ``ros2 launch`` forwards Ctrl-C to the process group and then signals again;
    with rclpy's default handler the second SIGINT raises ``KeyboardInterrupt``
    in whatever runs at that moment (``destroy_node`` during clean-up), which
    printed a traceback.  Here no signal ever raises: the spin loop sees the
    context go down (within its 0.1 s wait) and the node closes normally.
    """
    from .fastspin import request_stop

    def handler(signum, frame):
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        request_stop()  # the loop returns at its next wake-up; shut down outside any callback

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def spin_node(factory: Callable[[], Node], args=None) -> int:
    """Init rclpy, build the node, spin until shutdown (SIGINT/SIGTERM); return exit code.

    A :class:`windftc_interfaces.config.ConfigError` raised while building the
    node is printed as one line and gives exit status 2.  The lean
    :func:`~windftc_interfaces.fastspin.spin_fast` loop is used unless
    ``WINDFTC_EXECUTOR`` is ``single`` (rclpy's SingleThreadedExecutor) or
    ``events``.  Shutdown is clean under any number of SIGINT/SIGTERM (see
    :func:`_install_shutdown_handlers`).
    """
    from rclpy.signals import SignalHandlerOptions

    from .config import EXIT_CONFIG_ERROR, ConfigError

    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    _install_shutdown_handlers()
    node = None
    try:
        try:
            node = factory()
        except ConfigError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_CONFIG_ERROR
        except (rclpy.exceptions.InvalidParameterTypeException,
                rclpy.exceptions.InvalidParameterValueException) as exc:
            # a node-level parameter (diagnostics_period, lockstep, ...) of the wrong type
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_CONFIG_ERROR
        except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
            return 0
        try:
            if os.environ.get("WINDFTC_EXECUTOR", "fast") in ("fast", "single"):
                from .fastspin import spin

                spin(node)
            else:
                from .fastspin import stop_requested

                executor = make_executor()
                executor.add_node(node)
                while node.context.ok() and not stop_requested():
                    executor.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
            pass
        finally:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # clean-up is never interrupted
            close = getattr(node, "close", None)
            if close:
                close()
        return getattr(node, "exit_code", 0)
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if node is not None:
            try:
                node.destroy_node()
            except Exception:  # the context may already be gone: nothing left to free
                pass
        rclpy.try_shutdown()


def descriptor(param) -> "ParameterDescriptor":
    """The rclpy ``ParameterDescriptor`` of a :class:`~windftc_interfaces.schema.Param`."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    d = param.descriptor()
    # A float parameter takes an integer too (``-p kp:=5``, ``ros2 param set .. kp 5``):
    # dynamic typing lets it through rclpy, and the schema's own check then coerces and
    # range-checks it (rclpy's floating-point range applies to doubles only).
    out = ParameterDescriptor(description=d["description"], read_only=d["read_only"],
                              additional_constraints=d.get("additional_constraints", ""),
                              dynamic_typing=param.kind == "float")
    if "floating_point_range" in d:
        lo, hi = d["floating_point_range"]
        out.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
    if "integer_range" in d:
        lo, hi = d["integer_range"]
        out.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    return out


def declare_schema(node: Node, schema, defaults=None, names=None):
    """Declare ``schema``'s parameters on ``node`` (file units); return ``{name: value}``.

    ``defaults`` (file units) override the schema defaults (e.g. the scenario's
    values).  A start-up value outside its range raises
    :class:`~windftc_interfaces.config.ConfigError` naming the parameter and range.
    """
    from .config import ConfigError

    out = {}
    for name in (names or list(schema)):
        p = schema[name]
        default = (defaults or {}).get(name, p.default)
        if p.kind == "float":
            default = float(default)
        elif p.kind == "int":
            default = int(default)
        try:
            value = node.declare_parameter(name, default, descriptor(p)).value
            if p.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
        except (rclpy.exceptions.InvalidParameterValueException,
                rclpy.exceptions.InvalidParameterTypeException) as exc:
            # The override given with -p was outside the descriptor's range (or of the wrong type).
            raise ConfigError(f"node {node.get_name()}", name,
                              f"rejected start-up value ({type(exc).__name__}); allowed "
                              f"[{p.low:g}, {p.high:g}] {p.shown_unit}" if p.kind in ("float", "int")
                              else f"rejected start-up value: {exc}") from None
        problem = p.check(value)
        if problem:
            raise ConfigError(f"node {node.get_name()}", name, problem)
        out[name] = value
    return out


def string_publisher(node: Node, key: str):
    from std_msgs.msg import String

    t = TOPICS[key]
    return node.create_publisher(String, t.name, qos_profile(t.qos))


def string_msg(text: str):
    from std_msgs.msg import String

    return String(data=text)

