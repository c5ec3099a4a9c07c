"""``windftc drill {stamp,zero-length,fuzz} SCENARIO``: attack a live graph, print the verdict.

The drills of issue 20, for a user to check their own setup.  The graph runs as
``windftc run`` runs it (lockstep, or ``--clock wall``); a drill node in this
process watches ``/windftc/sensors`` and, at sample time ``--at``, injects:

* ``stamp``: a copy of the sample with bit ``--bit`` (default 29, +0.537 s) of
  ``header.stamp.nanosec`` flipped (a radiation or bus bit flip);
* ``zero-length``: one zero-length serialized message from a reliable
  ``keep_last(1000)`` publisher;
* ``fuzz``: NaN, Inf, a short vector, wrong channel names, random bytes (seeded),
  a stamp 0.5 s back and one 1e5 s ahead (malformed ones carry the current
  sample's stamp, so the recorder keeps them out of the bag as repeats).

Verdict PASS when the run completes (every topic has every sample, the plant
did not freeze), the bag spans exactly the scenario (no bogus stamp in it), and,
for ``stamp`` and ``fuzz``, the nodes reading ``/windftc/sensors`` logged the
rejection.  Exit status 0 on PASS, 1 on FAIL, 2 on bad input.
"""
from __future__ import annotations

import argparse
import math
import random
import threading
import time
from pathlib import Path
from typing import List, Optional

from windftc_interfaces.config import ConfigError

DRILLS = ("stamp", "zero-length", "fuzz")


def _payloads(kind: str, data: bytes, bit: int, rng: random.Random) -> List[bytes]:
    """The messages a drill sends, built from one real sample ``data`` (CDR JointState)."""
    from windftc_interfaces import cdr
    from windftc_interfaces.contract import TOPICS

    if kind == "stamp":
        out = bytearray(data)
        sec, nsec = cdr._STAMP.unpack_from(data, 4)
        cdr._STAMP.pack_into(out, 4, sec, nsec ^ (1 << bit))
        return [bytes(out)]
    if kind == "zero-length":
        return [b""]
    t, names, pos = cdr.decode_joint_state(data)
    codec = cdr.codec(names)
    stamp = data[4:12]

    def at_stamp(b: bytes) -> bytes:  # malformed, but timed as the current sample
        b = bytearray(b.ljust(12, b"\x00"))
        b[4:12] = stamp
        return bytes(b)
    nan, inf = list(pos), list(pos)
    nan[0], inf[-1] = math.nan, math.inf
    short = cdr.codec(names[:-1]).encode(t, pos[:-1])
    wrong = cdr.codec(tuple(n + "_x" for n in names)).encode(t, pos)
    noise = [bytes(rng.getrandbits(8) for _ in range(rng.randrange(12, 300))) for _ in range(3)]
    assert names == TOPICS["sensors"].channel_names
    return [at_stamp(codec.encode(t, nan)), at_stamp(codec.encode(t, inf)), short, wrong,
            *(at_stamp(b"\x00\x01\x00\x00" + n[4:]) for n in noise),
            codec.encode(t - 0.5, pos), codec.encode(t + 1e5, pos)]


class _Injector:
    """A drill node in this process: sends the drill's messages once at sample time ``at``."""

    def __init__(self, kind: str, at: float, bit: int, seed: int):
        import rclpy
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState

        from windftc_interfaces import cdr
        from windftc_interfaces.contract import TOPICS
        from windftc_interfaces.rosio import qos_profile

        rclpy.init()
        self.node = rclpy.create_node("windftc_drill")
        self.kind, self.at_ns, self.bit = kind, int(round(at * 1e9)), bit
        self.rng = random.Random(seed)
        self.sent: List[bytes] = []
        self.sent_at: Optional[float] = None
        topic = TOPICS["sensors"].name
        q = (QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                        depth=1000) if kind == "zero-length" else qos_profile(TOPICS["sensors"].qos))
        self.pub = self.node.create_publisher(JointState, topic, q)
        self._time = lambda d: cdr.time_ns(*cdr._STAMP.unpack_from(d, 4))
        self.node.create_subscription(JointState, topic, self._on_sample,
                                      qos_profile(TOPICS["sensors"].qos), raw=True)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True, name="drill")
        self.thread.start()

    def _on_sample(self, data: bytes) -> None:
        if self.sent_at is not None or len(data) < 12 or data in self.sent:
            return
        if self._time(data) >= self.at_ns:
            self.sent = _payloads(self.kind, data, self.bit, self.rng)
            self.sent_at = self._time(data) * 1e-9
            for m in self.sent:
                self.pub.publish(m)

    def _spin(self) -> None:
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor()
        ex.add_node(self.node)
        while not self._stop.is_set():
            ex.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        import rclpy

        self._stop.set()
        self.thread.join(5.0)
        self.node.destroy_node()
        rclpy.try_shutdown()


def _rejecting_nodes(logs: Path, topic: str) -> List[str]:
    out = []
    for log in sorted(logs.glob("*.log")):
        text = log.read_text(errors="replace")
        if f"rejected message on {topic}" in text or f"{topic}: message stamped" in text:
            out.append(log.stem)
    return out


def run_drill(kind: str, scenario: str, duration: float, at: float, bit: int = 29,
              clock: str = "sim", bags: Path = Path("bags"), seed: int = 20,
              timeout: float = 900.0) -> int:
    """Run drill ``kind`` on ``scenario``; print the verdict lines; 0 PASS, 1 FAIL."""
    from windftc_faults.scenario import load_scenario
    from windftc_interfaces.contract import TOPICS

    from .bag import iter_raw, new_run_id
    from .study import params_snapshot as _params
    from .graph import GraphFailure, run_graph

    if kind not in DRILLS:
        raise ConfigError("command line", "drill", f"unknown drill {kind!r} (one of {', '.join(DRILLS)})")
    if not (math.isfinite(duration) and duration > 0):
        raise ConfigError("command line", "--duration", f"must be a finite number > 0, got {duration!r}")
    if not (math.isfinite(at) and 0 < at < duration):
        raise ConfigError("command line", "--at", f"must lie inside the run (0, {duration:g}) s, got {at!r}")
    if not 0 <= bit < 30:
        raise ConfigError("command line", "--bit", f"must be a nanosec bit 0..29, got {bit}")
    sc = load_scenario(scenario).with_overrides(duration=duration)
    bagdir = Path(bags) / new_run_id(f"drill-{kind}-{sc.name}")
    inj = _Injector(kind, at, bit, seed)
    t0 = time.monotonic()
    try:
        run = run_graph(sc, bagdir, _params(sc), timeout=timeout, clock=clock)
        failure = "interrupted (timeout)" if run.interrupted else (
            "incomplete recording: " + "; ".join(run.incomplete) if run.incomplete else "")
    except GraphFailure as exc:
        failure = str(exc)
    finally:
        inj.close()
    wall = time.monotonic() - t0
    sensors = TOPICS["sensors"].name
    times = [t for _topic, _type, t, _d in iter_raw(bagdir, [])] if bagdir.is_dir() else []
    span = (min(times) * 1e-9, max(times) * 1e-9) if times else (math.nan, math.nan)
    rejecting = _rejecting_nodes(bagdir / "logs", sensors) if bagdir.is_dir() else []
    checks = {
        "injected": inj.sent_at is not None,
        "run complete": not failure,
        "bag spans the run": bool(times) and span[1] <= duration + 1e-9,
        "rejected": kind == "zero-length" or bool(rejecting),
    }
    ok = all(checks.values())
    what = {"stamp": f"1 copy with nanosec bit {bit} flipped (+{(1 << bit) * 1e-9:.3f} s)",
            "zero-length": "1 zero-length message (reliable keep_last(1000))",
            "fuzz": f"{len(inj.sent)} malformed messages"}[kind]
    print(f"drill {kind} on {sc.name} ({clock} clock, {duration:g} s): {what} on {sensors} at "
          f"t={inj.sent_at if inj.sent_at is not None else float('nan'):.2f} s")
    print(f"  run: {failure or 'complete, every topic has every sample'} ({wall:.1f} s wall)")
    print(f"  bag: {bagdir} spans {span[0]:.2f}-{span[1]:.2f} s")
    print(f"  rejected by: {', '.join(rejecting) or 'none'}")
    print(f"  verdict: {'PASS' if ok else 'FAIL (' + ', '.join(k for k, v in checks.items() if not v) + ')'}")
    return 0 if ok else 1


def main(args) -> int:
    return run_drill(args.drill, args.scenario, args.duration, args.at, args.bit, args.clock,
                     Path(args.bags), args.seed, args.timeout)


def add_parser(sub) -> None:
    p = sub.add_parser("drill", help="attack a live graph (stamp flip, zero-length, fuzz) and "
                                     "print the verdict")
    p.add_argument("drill", choices=DRILLS)
    p.add_argument("scenario", help="shipped scenario name or a YAML path")
    p.add_argument("--duration", type=float, default=6.0, help="seconds of the scenario (default 6)")
    p.add_argument("--at", type=float, default=3.0, help="sample time of the injection (default 3 s)")
    p.add_argument("--bit", type=int, default=29, help="nanosec bit the stamp drill flips (default 29)")
    p.add_argument("--clock", choices=("sim", "wall"), default="sim")
    p.add_argument("--seed", type=int, default=20, help="seed of the fuzz drill's random bytes")
    p.add_argument("--bags", default="bags", help="folder for the drill's run directory")
    p.add_argument("--timeout", type=float, default=900.0, help="wall-clock limit of the run (s)")
    p.set_defaults(func=main)
