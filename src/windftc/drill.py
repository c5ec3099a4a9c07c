"""``windftc drill {stamp,zero-length,fuzz,loss,kill} SCENARIO``: attack a live graph, print the verdict.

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
rejection.

Two drills run the graph differently (:func:`run_loss`, :func:`run_kill`):

* ``loss``: a clean run, then the same run with a lossy relay
  (:mod:`windftc.relay`, seeded) between topic ``--topic`` (default
  ``estimates``) and the node ``--node`` (default ``pitch_controller``), dropping
  a fraction ``--loss`` (default 0.1).  Lockstep: PASS when the lossy run is bit
  for bit the clean one.  Wall clock: PASS when the supervisor never trips once
  armed and ||P_g - P_g,opt||_2, mean power and RMS speed error are within
  ``--tolerance`` (default 5 %) of the clean run made just before.  Both runs
  are compared only where this machine kept the period: if the clean run
  missed more than 2 % of its periods, or a scheduling probe beside the lossy
  run says scheduling alone would, both are made again at half the
  ``--realtime-factor`` (twice at most; every attempt is printed).
* ``kill``: SIGKILL of node ``--node`` (a block of the diagram or ``recorder``)
  at sample time ``--at``.  PASS when the run ends within ``--bound`` s (default
  30) of the kill with one error line naming the node and the signal, and the
  bag reads back without a gap up to the kill; in wall-clock mode, for a node
  the commands depend on, also when the plant reached the safe state within the
  supervisor's command timeout and omega_g stayed below the overspeed limit.

Exit status 0 on PASS, 1 on FAIL, 2 on bad input.
"""
from __future__ import annotations

import argparse
import math
import os
import queue
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from windftc_interfaces.config import ConfigError

DRILLS = ("stamp", "zero-length", "fuzz", "loss", "kill")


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


class _SpinningNode:
    """A drill's own node spun on a thread (``node``, ``thread``, ``_stop``; ``ctx``: its context)."""

    ctx = None  # None: the default rclpy context

    def _spin(self) -> None:
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor(context=self.ctx)
        ex.add_node(self.node)
        while not self._stop.is_set():
            ex.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        import rclpy

        self._stop.set()
        self.thread.join(5.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


class _Injector(_SpinningNode):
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

    _check_common(kind, duration, at)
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


def _check_common(kind: str, duration: float, at: float) -> None:
    if kind not in DRILLS:
        raise ConfigError("command line", "drill", f"unknown drill {kind!r} (one of {', '.join(DRILLS)})")
    if not (math.isfinite(duration) and duration > 0):
        raise ConfigError("command line", "--duration", f"must be a finite number > 0, got {duration!r}")
    if not (math.isfinite(at) and 0 < at < duration):
        raise ConfigError("command line", "--at", f"must lie inside the run (0, {duration:g}) s, got {at!r}")


def _supervisor_params(timeout_periods: Optional[int], rearm_periods: Optional[int],
                       realtime_factor: Optional[float] = None) -> dict:
    """Plant parameters given on the command line: the supervisor's (checked by its SCHEMA)
    and the wall-clock ``realtime_factor``."""
    from windftc_plant.supervisor import SCHEMA

    out: dict = {}
    if realtime_factor is not None:
        if not (math.isfinite(realtime_factor) and 0.05 <= realtime_factor <= 4.0):
            raise ConfigError("command line", "--realtime-factor",
                              f"must lie in [0.05, 4], got {realtime_factor!r}")
        out["realtime_factor"] = float(realtime_factor)
    for key, value in (("timeout_periods", timeout_periods), ("rearm_periods", rearm_periods)):
        if value is None:
            continue
        p = SCHEMA[key]
        if not p.low <= value <= p.high:
            raise ConfigError("command line", "--" + key.replace("_", "-"),
                              f"must lie in [{p.low:g}, {p.high:g}], got {value}")
        out[key] = int(value)
    return out


def _verdict(checks: Dict[str, bool]) -> bool:
    ok = all(checks.values())
    print(f"  verdict: {'PASS' if ok else 'FAIL (' + ', '.join(k for k, v in checks.items() if not v) + ')'}")
    return ok


def _graph(sc, bagdir: Path, clock: str, timeout: float, **kw) -> Tuple[object, str]:
    """``run_graph`` as ``windftc run`` runs it: ``(GraphRun or None, failure line or '')``."""
    from .graph import GraphFailure, run_graph
    from .study import params_snapshot

    try:
        run = run_graph(sc, bagdir, params_snapshot(sc), timeout=timeout, clock=clock, **kw)
    except GraphFailure as exc:
        return None, str(exc)
    if run.interrupted:
        return run, "interrupted (timeout)"
    return run, ("incomplete recording: " + "; ".join(run.incomplete)) if run.incomplete else ""


# ------------------------------------------------------------------------- loss
def _start_relay(src: str, dst: str, p: float, seed: int, key: str) -> subprocess.Popen:
    """The lossy relay in a process of its own, returned once it relays (its 'relaying' line)."""
    proc = subprocess.Popen([sys.executable, "-m", "windftc.relay", src, dst, repr(p), "--seed",
                             str(seed), "--key", key], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines: "queue.Queue[str]" = queue.Queue()

    def pump() -> None:
        for line in proc.stdout:  # type: ignore[union-attr]
            lines.put(line)
        lines.put("")
    threading.Thread(target=pump, daemon=True, name="relay-stdout").start()
    proc.lines = lines  # type: ignore[attr-defined]
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        try:
            line = lines.get(timeout=1.0)
        except queue.Empty:
            continue
        if line.startswith("relaying"):
            return proc
        if line == "":
            break
    proc.kill()
    proc.wait()
    raise RuntimeError("the lossy relay did not start")


def _stop_relay(proc: subprocess.Popen) -> Tuple[int, int]:
    """Stop the relay; ``(dropped, seen)`` from its last line."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    dropped = seen = 0
    while True:
        try:
            line = proc.lines.get(timeout=5.0)  # type: ignore[attr-defined]
        except queue.Empty:
            break
        if line == "":
            break
        if line.startswith("dropped "):
            dropped, seen = int(line.split()[1]), int(line.split()[3])
    return dropped, seen


def loss_figures(bag: Path) -> Dict[str, float]:
    """The figures the loss drill compares: ||P_g - P_g,opt||_2 (W), mean power (W), RMS speed
    error over the run (rad/s), and, wall clock, missed periods and the safe time once armed."""
    import numpy as np

    from .bag import read_run
    from .study import study_of_run

    run = read_run(bag)
    m = study_of_run(run).metrics(run)  # the run's own study (chapter 4: the truth topic)
    out = {k: m[k] for k in ("pg_err_l2", "mean_power_W", "omega_g_rms_err_all")}
    if "applied" in run.signals and len(run.signals["applied"]):
        ap = run.signals["applied"]
        safe = np.asarray(ap["safe"])
        armed = np.flatnonzero(safe == 0.0)
        out["missed"] = float(ap["missed"][-1])
        out["safe_after_arm_periods"] = float((safe[armed[0]:] != 0.0).sum()) if armed.size else math.inf
    return out


def run_loss(scenario: str, duration: float, clock: str = "sim", loss: float = 0.1,
             topic: str = "estimates", node: str = "pitch_controller", seed: int = 20,
             bags: Path = Path("bags"), timeout: float = 900.0, tolerance: float = 0.05,
             plant_params: Optional[dict] = None, slower: int = 2,
             keep_limit: float = 0.02) -> int:
    """The ``loss`` drill (see the module docstring); prints the verdict; 0 PASS, 1 FAIL.

    Wall clock: a scheduling probe runs beside each run; when the clean run missed more
    than ``keep_limit`` of its periods, or the probe says scheduling alone would make the
    lossy one miss that many, the machine did not keep the period and both runs are made
    again at half the ``realtime_factor``, at most ``slower`` times.
    """
    import numpy as np

    from windftc_faults.scenario import load_scenario
    from windftc_interfaces.contract import TOPICS
    from windftc_interfaces.diagram import diagram

    from .bag import new_run_id, read_run
    from .jitter import SchedulingProbe

    if not (math.isfinite(loss) and 0.0 < loss < 1.0):
        raise ConfigError("command line", "--loss", f"must lie in (0, 1), got {loss!r}")
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ConfigError("command line", "--tolerance", f"must be a number > 0, got {tolerance!r}")
    sc = load_scenario(scenario).with_overrides(duration=duration)
    dia = diagram(sc.diagram)
    names = [b.name for b in dia.blocks]
    if node not in names:
        raise ConfigError("command line", "--node", f"no block {node!r} in diagram '{sc.diagram}' "
                          f"(one of {', '.join(names)})")
    if topic not in dia.block(node).reads:
        raise ConfigError("command line", "--topic", f"{node} does not read {topic!r} (it reads "
                          f"{', '.join(dia.block(node).reads)})")
    root = Path(bags) / new_run_id(f"drill-loss-{sc.name}")
    root.mkdir(parents=True, exist_ok=True)
    src, dst = TOPICS[topic].name, f"/windftc_drill/lossy{TOPICS[topic].name}"
    factors: List[Optional[float]] = [None]
    if clock == "wall":
        rf0 = float((plant_params or {}).get("realtime_factor", 1.0))
        factors = [rf0 / 2 ** i for i in range(slower + 1)]
    t0 = time.monotonic()
    for i, rf in enumerate(factors):
        base = root if i == 0 else root / f"at-{rf:g}x"
        pp = dict(plant_params or {}, **({"realtime_factor": rf} if rf else {}))
        floors = {}

        def paced(name, **kw):  # the run, with the scheduling floor beside its steps
            if not rf:
                return _graph(sc, base / name, clock, timeout, plant_params=pp, **kw)
            marks: List[float] = []
            with SchedulingProbe(sc.dt / rf) as probe:
                out = _graph(sc, base / name, clock, timeout, plant_params=pp,
                             progress=lambda k, n: marks.append(time.monotonic()), **kw)
            if len(marks) > 1:
                floors[name] = probe.floor(marks[0], marks[-1])
            return out
        clean, clean_fail = paced("clean")
        relay = _start_relay(src, dst, loss, seed, topic)
        try:
            lossy, lossy_fail = paced("lossy", node_args={node: ["-r", f"{src}:={dst}"]})
        finally:
            dropped, seen = _stop_relay(relay)
        if rf is None or clean_fail or lossy_fail or i + 1 == len(factors):
            break
        # Comparable only if the machine kept the period: a clean run that misses periods,
        # or a scheduler that would make the lossy one miss them, moves the figures as much
        # as the loss does (seen on 2 shared cores: 350 of 1000 clean periods missed).
        missed = loss_figures(base / "clean").get("missed", 0.0) / sc.n_steps
        beside = floors["lossy"].miss_fraction() if "lossy" in floors else 0.0
        if missed <= keep_limit and beside <= keep_limit:
            break
        print(f"  at realtime_factor {rf:g} this machine did not keep the period (the clean run "
              f"missed {100 * missed:.1f} % of its periods; scheduling beside the lossy run alone "
              f"would miss {100 * beside:.1f} %): both runs again at {factors[i + 1]:g}")
    wall = time.monotonic() - t0
    print(f"drill loss on {sc.name} ({clock} clock, {duration:g} s"
          + (f", realtime_factor {rf:g}" if rf else "") + f"): {src} -> {node} through a "
          f"relay dropping {100 * loss:g} % (seed {seed}): {dropped} of {seen} dropped")
    for name, fl in floors.items():
        print(f"  this machine beside the {name} run: {fl}; scheduling alone would miss "
              f"{100 * fl.miss_fraction():.1f} % of the periods")
    for name, fail in (("clean", clean_fail), ("lossy", lossy_fail)):
        print(f"  {name} run: {fail or 'complete'}")
    checks = {"runs complete": not clean_fail and not lossy_fail, "messages dropped": dropped > 0}
    if checks["runs complete"]:
        a, b = loss_figures(base / "clean"), loss_figures(base / "lossy")
        print(f"  {'figure':<28} {'clean':>14} {'lossy':>14} {'apart':>9}")
        for key, label in (("pg_err_l2", "||P_g - P_g,opt||_2 (W)"), ("mean_power_W", "mean power (W)"),
                           ("omega_g_rms_err_all", "RMS omega_g error (rad/s)"),
                           ("missed", "missed periods"), ("safe_after_arm_periods", "safe periods once armed")):
            if key in a:
                rel = abs(b[key] - a[key]) / abs(a[key]) if a[key] else abs(b[key] - a[key])
                print(f"  {label:<28} {a[key]:>14.6g} {b[key]:>14.6g} "
                      f"{(f'{100 * rel:.3f} %') if key in ('pg_err_l2', 'mean_power_W', 'omega_g_rms_err_all') else '':>9}")
        if clock == "sim":
            ra, rb = read_run(base / "clean"), read_run(base / "lossy")
            same = all(np.array_equal(ra.signals[k].values, rb.signals[k].values)
                       for k in ("truth", "cmd_pitch", "cmd_torque"))
            checks["bit-identical to the clean run"] = same
        else:
            checks["never tripped once armed"] = b["safe_after_arm_periods"] == 0.0
            for key in ("pg_err_l2", "mean_power_W", "omega_g_rms_err_all"):
                checks[f"{key} within {100 * tolerance:g} %"] = \
                    abs(b[key] - a[key]) <= tolerance * abs(a[key])
    print(f"  bags: {base}/clean, {base}/lossy ({wall:.1f} s wall)")
    return 0 if _verdict(checks) else 1


# ------------------------------------------------------------------------- kill
def _child_pid(module: str, marker: str) -> Optional[int]:
    """The pid of this process's child running ``python -m module`` with ``marker`` in its argv."""
    me = os.getpid()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
            if ppid != me:
                continue
            with open(f"/proc/{entry}/cmdline", "rb") as fh:
                argv = fh.read().decode(errors="replace").split("\0")
        except (OSError, ValueError, IndexError):
            continue
        if module in argv and any(marker in a for a in argv):
            return int(entry)
    return None


class _Killer(_SpinningNode):
    """A drill node in this process: watches ``/clock`` and SIGKILLs one graph process at ``at``."""

    def __init__(self, at: float, module: str, marker: str):
        import rclpy
        from rosgraph_msgs.msg import Clock

        from windftc_interfaces import cdr
        from windftc_interfaces.contract import TOPICS
        from windftc_interfaces.rosio import qos_profile

        self.ctx = rclpy.Context()  # its own context: callable beside another rclpy user
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("windftc_drill", context=self.ctx)
        self.at_ns, self.module, self.marker = int(round(at * 1e9)), module, marker
        self.killed_at: Optional[float] = None  # sample time of the kill (s)
        self.killed_wall: Optional[float] = None  # time.monotonic() of the kill
        self.pid: Optional[int] = None
        self._time = lambda d: cdr.time_ns(*cdr._STAMP.unpack_from(d, 4))
        self.node.create_subscription(Clock, TOPICS["clock"].name, self._on_clock,
                                      qos_profile(TOPICS["clock"].qos), raw=True)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True, name="drill")
        self.thread.start()

    def _on_clock(self, data: bytes) -> None:
        if self.killed_at is not None or len(data) < 12 or self._time(data) < self.at_ns:
            return
        pid = _child_pid(self.module, self.marker)
        if pid is None:
            return  # not found (yet): try on the next sample
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            return
        self.pid, self.killed_wall, self.killed_at = pid, time.monotonic(), self._time(data) * 1e-9



def _loop_nodes(dia) -> List[str]:
    """Blocks the plant's commands depend on (their loss starves a command stream)."""
    producers = {k: b.name for b in dia.blocks for k in b.outputs}
    plant = next(b for b in dia.blocks if b.update_inputs)
    need = [k for k in ("cmd_pitch", "cmd_torque") if k in plant.update_inputs]
    out: List[str] = []
    while need:
        name = producers.get(need.pop())
        if name is None or name == plant.name or name in out:
            continue
        out.append(name)
        need.extend(dia.block(name).reads)
    return out


def run_kill(scenario: str, duration: float, at: float, node: str = "pitch_controller",
             clock: str = "sim", bags: Path = Path("bags"), timeout: float = 900.0,
             bound: float = 30.0, plant_params: Optional[dict] = None) -> int:
    """The ``kill`` drill (see the module docstring); prints the verdict; 0 PASS, 1 FAIL."""
    import numpy as np

    from windftc_faults.scenario import load_scenario
    from windftc_interfaces.diagram import diagram
    from windftc_plant.supervisor import SCHEMA as SUP

    from .bag import new_run_id, read_run
    from .metrics import run_param

    _check_common("kill", duration, at)
    if not (math.isfinite(bound) and bound > 0):
        raise ConfigError("command line", "--bound", f"must be a number > 0, got {bound!r}")
    sc = load_scenario(scenario).with_overrides(duration=duration)
    dia = diagram(sc.diagram)
    names = [b.name for b in dia.blocks] + ["recorder"]
    if node not in names:
        raise ConfigError("command line", "--node", f"no node {node!r} in diagram '{sc.diagram}' "
                          f"(one of {', '.join(names)})")
    bagdir = Path(bags) / new_run_id(f"drill-kill-{sc.name}")
    module = "windftc.record" if node == "recorder" else dia.block(node).module
    marker = str(bagdir) if node == "recorder" else str(bagdir / "ros_params.yaml")
    killer = _Killer(at, module, marker)
    t0 = time.monotonic()
    try:
        _run, failure = _graph(sc, bagdir, clock, timeout, plant_params=plant_params)
    finally:
        killer.close()
    ended = time.monotonic()
    took = ended - killer.killed_wall if killer.killed_wall is not None else math.nan
    lines = failure.splitlines()
    one_line = len(lines) == 1 and "SIGKILL" in lines[0] and (node in lines[0] or (
        node == "plant" and "the plant" in lines[0]))
    truth_end, gapless, err = math.nan, False, ""
    try:
        run = read_run(bagdir)
        tr = run.signals["truth"]
        truth_end = float(tr.t[-1])
        gapless = len(tr) == int(round(truth_end / sc.dt)) + 1
    except Exception as exc:  # a damaged bag is this drill's finding, not a crash of it
        run, err = None, f"{type(exc).__name__}: {exc}"
    kill_t = killer.killed_at if killer.killed_at is not None else math.nan
    print(f"drill kill on {sc.name} ({clock} clock, {duration:g} s): SIGKILL to {node} (pid "
          f"{killer.pid}) at t={kill_t:.2f} s")
    print(f"  run: {failure or 'completed (the kill was not noticed)'}")
    print(f"  ended {took:.2f} s after the kill ({ended - t0:.1f} s wall)")
    print(f"  bag: {bagdir}: " + (err or f"truth 0.00-{truth_end:.2f} s, "
                                   f"{'no gap' if gapless else 'GAPS'}"))
    checks = {"killed": killer.killed_at is not None,
              f"ended within {bound:g} s": took <= bound,
              "one error line naming it": one_line,
              "bag readable up to the kill": (not err and gapless and (
                  node == "recorder" or truth_end >= kill_t - 0.5))}
    if clock == "wall" and node in _loop_nodes(dia) and run is not None and "applied" in run.signals:
        n_to = int((plant_params or {}).get("timeout_periods", SUP["timeout_periods"].default))
        ap = run.signals["applied"]
        t = np.asarray(ap.t)
        safe, age = np.asarray(ap["safe"]), np.asarray(ap["cmd_age"])
        after = np.flatnonzero((t >= kill_t - 2 * sc.dt) & (safe != 0.0))
        w = np.asarray(tr["omega_g"])[np.asarray(tr.t) >= kill_t]
        limit = float((plant_params or {}).get("overspeed_factor", SUP["overspeed_factor"].default)) \
            * run_param(run, "omega_nom")
        if after.size:
            i = after[0]
            cause = int(ap["cause"][i])
            print(f"  safe state at t={t[i]:.2f} s ({int(age[i])} periods after the last command; "
                  f"timeout {n_to}), cause {cause}; max omega_g after the kill {w.max():.2f} rad/s")
            checks["safe state within the timeout"] = cause in (1, 2) and age[i] <= n_to
        else:
            print(f"  no safe state in the bag after the kill (bag ends at t={t[-1]:.2f} s)")
            checks["safe state within the timeout"] = False
        checks[f"omega_g below {limit:.1f} rad/s"] = bool(w.size) and float(w.max()) < limit
    return 0 if _verdict(checks) else 1


def main(args) -> int:
    plant = _supervisor_params(args.timeout_periods, args.rearm_periods, args.realtime_factor)
    if args.drill == "loss":
        _check_common("loss", args.duration, args.at)
        return run_loss(args.scenario, args.duration, args.clock, args.loss, args.topic,
                        args.node or "pitch_controller", args.seed, Path(args.bags), args.timeout,
                        args.tolerance, plant)
    if args.drill == "kill":
        return run_kill(args.scenario, args.duration, args.at, args.node or "pitch_controller",
                        args.clock, Path(args.bags), args.timeout, args.bound, plant)
    return run_drill(args.drill, args.scenario, args.duration, args.at, args.bit, args.clock,
                     Path(args.bags), args.seed, args.timeout)


def add_parser(sub) -> None:
    p = sub.add_parser("drill", help="attack a live graph (stamp flip, zero-length, fuzz, message "
                                     "loss, a killed node) and print the verdict")
    p.add_argument("drill", choices=DRILLS)
    p.add_argument("scenario", help="shipped scenario name or a YAML path")
    p.add_argument("--duration", type=float, default=6.0, help="seconds of the scenario (default 6)")
    p.add_argument("--at", type=float, default=3.0, help="sample time of the injection (default 3 s)")
    p.add_argument("--bit", type=int, default=29, help="nanosec bit the stamp drill flips (default 29)")
    p.add_argument("--clock", choices=("sim", "wall"), default="sim")
    p.add_argument("--seed", type=int, default=20,
                   help="seed of the fuzz drill's random bytes and of the loss drill's relay")
    p.add_argument("--loss", type=float, default=0.1, help="loss: fraction dropped (default 0.1)")
    p.add_argument("--topic", default="estimates", help="loss: contract key of the lossy topic")
    p.add_argument("--node", default=None, help="loss: the node reading the lossy topic; kill: the "
                   "node killed (default pitch_controller; a diagram block or 'recorder')")
    p.add_argument("--tolerance", type=float, default=0.05,
                   help="loss, wall clock: relative difference allowed from the clean run (0.05)")
    p.add_argument("--bound", type=float, default=30.0,
                   help="kill: seconds the run may take to end after the kill (default 30)")
    p.add_argument("--timeout-periods", type=int, default=None,
                   help="the plant supervisor's timeout_periods for the drill's runs")
    p.add_argument("--rearm-periods", type=int, default=None,
                   help="the plant supervisor's rearm_periods for the drill's runs")
    p.add_argument("--realtime-factor", type=float, default=None,
                   help="wall clock: run the plant at this x real time (< 1: slower, for a "
                        "machine that cannot keep the period)")
    p.add_argument("--bags", default="bags", help="folder for the drill's run directory")
    p.add_argument("--timeout", type=float, default=900.0, help="wall-clock limit of the run (s)")
    p.set_defaults(func=main)
