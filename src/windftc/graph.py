"""Run the windftc graph: one OS process per node plus the recorder, lockstep sim-time.

Start order: recorder first; then fault injector, observer and controllers;
the plant last, told to wait until the recorder announces that it has matched
every publisher (``/windftc/run/recorder_ready``) and until its own outputs
have their subscribers.  The plant then steps the graph in lockstep (see
:mod:`windftc_plant.plant_node`) to the end of the scenario, announces
``done``; the recorder finishes the bag once the graph is quiet, and the other
nodes are stopped with SIGINT.  On Ctrl-C / SIGTERM every node gets SIGINT and
the recorder still finishes a readable bag.
"""
from __future__ import annotations

import os
import platform
import queue
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import yaml

from windftc_interfaces.scenario import Scenario
from windftc_interfaces.diagram import CH4

from . import __version__

#: The diagram the launcher starts (blocks, their topics and readers).
DIAGRAM = CH4
#: (node name, python module) in start order: every reader before its writer, plant last.
NODES = tuple((b.name, b.module) for b in DIAGRAM.start_order())
#: Matched readers of each node's outputs, recorder included (derived from the diagram).
EXPECTED_READERS = {b.name: DIAGRAM.expected_readers(b.name) for b in DIAGRAM.blocks}
VECTOR_TOPICS = DIAGRAM.vector_topics


@dataclass
class GraphRun:
    bag: Path
    steps: int
    wall_time: float
    exit_codes: Dict[str, Optional[int]] = field(default_factory=dict)
    interrupted: bool = False
    incomplete: List[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.interrupted and not self.incomplete


def run_info(sc: Scenario, mode: str, extra: Optional[dict] = None) -> dict:
    return {
        "windftc_version": __version__,
        "mode": mode,
        "scenario": sc.name,
        "controllers": dict(sc.controllers),
        "python": platform.python_version(),
        "rmw": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"),
        "ros_distro": "kilted",
        "host": platform.node(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "command": " ".join(sys.argv),
        **(extra or {}),
    }


def write_snapshots(bagdir: Path, sc: Scenario, params: dict, info: dict) -> Path:
    """Scenario/params/run info beside the bag; returns the scenario snapshot path."""
    bagdir.mkdir(parents=True, exist_ok=True)
    scen = sc.dump(bagdir / "scenario.yaml")
    for name, data in (("params.yaml", params), ("run.yaml", info)):
        with open(bagdir / name, "w") as fh:
            yaml.safe_dump(data, fh, sort_keys=False)
    return scen


#: How often the launcher checks that every node is still alive (s).
WATCH_PERIOD = 0.2
#: Wall clock: how long the plant runs on after another node died, so that its
#: supervisor's safe state (after ``timeout_periods``) is in the bag (s).
WALL_LOSS_GRACE = 1.0
#: After an interruption: the longest the launcher lets samples in flight (a lagging
#: diagnoser's backlog, a first step still compiling) reach the bag once the plant has
#: stopped (s).  A second Ctrl-C/SIGTERM skips the wait.
DRAIN_TIMEOUT = 60.0


def _drain(bagdir: Path, alive: Callable[[], bool], timeout: float = DRAIN_TIMEOUT) -> float:
    """Wait until every stamped topic the recorder follows has reached the same last sample
    (its progress file, :data:`windftc.record.PROGRESS_FILE`), while ``alive()`` (every
    node still runs), at most ``timeout`` s; returns the wait (s)."""
    from .record import PROGRESS_FILE

    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout and alive():
        try:
            oldest, newest = map(int, (bagdir / PROGRESS_FILE).read_text().split())
        except OSError:  # not recording yet, or the bag is closed
            break
        except ValueError:  # (written atomically; never expected)
            oldest, newest = 0, 1
        if oldest == newest:
            break
        time.sleep(0.05)
    return time.monotonic() - t0


#: Default limit (s) for the graph to start (the plant's first sample): nodes up, kernels
#: compiled, the recorder 'ready'.  Measured start-ups take 5-60 s on a loaded 2-core machine.
STARTUP_TIMEOUT = 240.0


def _last_log_line(log: Path, marker: str = "") -> str:
    """The message of the last line of ``log`` containing ``marker`` ('' if none)."""
    try:
        lines = [ln for ln in log.read_text(errors="replace").splitlines() if marker in ln]
    except OSError:
        return ""
    if not lines:
        return ""
    line = lines[-1]
    return line.split("]: ", 1)[-1].strip()


class GraphFailure(RuntimeError):
    """A node of a running graph died; the bag holds everything recorded up to then."""


def _die_with_parent() -> None:
    """In the child: get SIGINT if the launcher dies (even by SIGKILL): no orphan nodes."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGINT)  # PR_SET_PDEATHSIG
    except OSError:  # not Linux: best effort only
        pass


def _describe_exit(code: Optional[int]) -> str:
    if code is None:
        return "no exit code"
    if code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"status {code}"


def _stop(procs: Dict[str, subprocess.Popen], sig=signal.SIGINT, timeout: float = 10.0) -> None:
    for p in procs.values():
        if p.poll() is None:
            try:
                p.send_signal(sig)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + timeout
    for p in procs.values():
        try:
            p.wait(max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def run_graph(sc: Scenario, bagdir: Path, params: dict, *,
              progress: Optional[Callable[[int, int], None]] = None,
              python: str = sys.executable, node_args: Optional[Dict[str, List[str]]] = None,
              timeout: Optional[float] = None,
              foxglove: Optional[Tuple[str, int]] = None, clock: str = "sim",
              plant_params: Optional[dict] = None,
              startup_timeout: Optional[float] = STARTUP_TIMEOUT,
              placement: str = "separate") -> GraphRun:
    """Run ``sc`` through the node graph, recording into ``bagdir``.

    Parameters
    ----------
    params : dict
        Parameter snapshot written as ``params.yaml``.
    node_args : extra ``--ros-args`` per node name (e.g. ``{"pitch_controller": ["-p", "kp:=5.0"]}``).
    timeout : wall-clock limit for the whole run (s); the run is interrupted after it.
    foxglove : ``(host, port)``: also serve every recorded topic live over the Foxglove
        WebSocket protocol (:mod:`windftc.foxglove_bridge`).
    clock : ``sim`` (lockstep sim-time, deterministic) or ``wall`` (the plant on its own
        timer at the scenario rate, controllers on sample arrival, the supervisor on;
        the applied commands, supervisor state and latency are recorded on
        ``/windftc/plant/applied``).
    plant_params : extra ROS parameters of the plant (e.g. ``{"realtime_factor": 2.0}``).
    startup_timeout : wall-clock limit (s) for the plant's first sample; the run fails with
        what the plant still waits for (e.g. the recorder's 'ready').  None: no limit.
    placement : ``separate`` (every block its own process), ``default`` (the diagram's
        default placement) or another placement the diagram declares: the blocks of a
        container share one process (:mod:`windftc_interfaces.container`), their fast ports
        published as frames that the recorder expands into per-sample messages.
    """
    if clock not in ("sim", "wall"):
        raise ValueError(f"clock must be 'sim' or 'wall', not {clock!r}")
    wall = clock == "wall"
    bagdir = Path(bagdir)
    from windftc_interfaces.diagram import diagram as _diagram

    dia = _diagram(sc.diagram)
    sched = dia.schedule(sc.dt, scenario=sc)
    plants = [b.name for b in dia.blocks if b.update_inputs]
    plant_name = plants[0] if plants else "plant"
    from windftc_interfaces.config import ConfigError

    try:
        procs_of = dia.processes(placement)
    except KeyError as exc:
        raise ConfigError("--placement", placement, str(exc.args[0])) from None
    from windftc_interfaces.container import Plan

    plans = {g: Plan(dia, sched, g) for g in procs_of if len(g) > 1}
    framed = tuple(k for p in plans.values() for k in p.framed)
    clock_frames = next((p.plant.outputs[0] for p in plans.values() if p.clock_framed), None)
    proc_of = {name: i for i, g in enumerate(procs_of) for name in g}
    # one subscription per reading process (a container subscribes once per input)
    readers = {b.name: [len({proc_of[r] for r in dia.readers(k) if proc_of[r] != proc_of[b.name]})
                        + int(k not in framed) for k in b.outputs] for b in dia.blocks}
    nodes = []
    for g in procs_of:
        if len(g) == 1:
            nodes.append((g[0], ["-m", dia.block(g[0]).module]))
        else:
            name = plant_name if plant_name in g else "container_" + g[0]
            nodes.append((name, ["-m", "windftc_interfaces.container", "--blocks", *g]))
    hosted_args: Dict[str, dict] = {}
    for g in procs_of:
        if len(g) > 1:
            for name in g:  # '-p name:=value' of a hosted block: into its own section of the file
                items = (node_args or {}).get(name, [])
                for flag, item in zip(items[::2], items[1::2]):
                    if flag == "-p" and ":=" in item:
                        k, _, v = item.partition(":=")
                        hosted_args.setdefault(name, {})[k] = yaml.safe_load(v)
    # the plant node's wall-clock outputs (what it applied, the supervisor's commands); a
    # container's wall-clock numbers are in its log and /diagnostics
    wall_topics = (("applied", "supervisor_command")
                   if wall and (plant_name,) in procs_of else ())
    info = run_info(sc, "graph-wallclock" if wall else "graph-lockstep",
                    {"placement": placement, "processes": [list(g) for g in procs_of]})
    scen = write_snapshots(bagdir, sc, params, info)
    logs = bagdir / "logs"
    logs.mkdir(exist_ok=True)
    ros_params = bagdir / "ros_params.yaml"
    common = {"scenario": str(scen.resolve())}
    with open(ros_params, "w") as fh:
        yaml.safe_dump({
            "/**": {"ros__parameters": common},
            f"/{plant_name}": {"ros__parameters": {"wait_for_recorder": True,
                                                   "expect_subscribers": readers[plant_name][0],
                                                   "progress": True, "lockstep": not wall,
                                                   **(plant_params or {})}},
            # exit_on_done off: the launcher stops the nodes once the recorder has every sample
            **{f"/{node}": {"ros__parameters": {"expect_subscribers": counts, "exit_on_done": False}}
               for node, counts in readers.items() if node != plant_name},
        }, fh, sort_keys=False)
    if hosted_args:
        with open(ros_params) as fh:
            data = yaml.safe_load(fh)
        for name, vals in hosted_args.items():
            data.setdefault(f"/{name}", {"ros__parameters": {}})["ros__parameters"].update(vals)
        with open(ros_params, "w") as fh:
            yaml.safe_dump(data, fh, sort_keys=False)
    env = dict(os.environ)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    procs: Dict[str, subprocess.Popen] = {}
    files = []

    def spawn(name: str, argv: List[str], stdout=None) -> subprocess.Popen:
        fh = open(logs / f"{name}.log", "w")
        files.append(fh)
        p = subprocess.Popen(argv, stdout=stdout or fh, stderr=fh if stdout else subprocess.STDOUT,
                             env=env, start_new_session=True, preexec_fn=_die_with_parent)
        procs[name] = p
        return p

    t0 = time.monotonic()
    interrupted = False
    failure: Optional[str] = None
    old_term = signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    try:
        recorder = spawn("recorder", [python, "-m", "windftc.record", str(bagdir),
                                      "--wait-for", "clock", *dia.vector_topics,
                                      "--dt", repr(sc.dt), "--topics", *dia.recorded_topics(), *wall_topics,
                                      *(a for k in sched.held_topics()
                                        for a in ("--period", f"{k}={sched.topic_ratio(k) * sc.dt!r}")),
                                      *(("--framed", *framed) if framed else ()),
                                      *(("--clock-frames", clock_frames) if clock_frames else ())])
        if foxglove is not None:
            spawn("foxglove", [python, "-m", "windftc.foxglove_bridge", "--scenario", str(scen),
                               "--host", foxglove[0], "--port", str(foxglove[1])])
        for name, how in nodes:
            own = [] if "windftc_interfaces.container" in how else (node_args or {}).get(name, [])
            argv = [python, *how, "--ros-args", "--params-file", str(ros_params), *own]
            spawn(name, argv, stdout=subprocess.PIPE if name == plant_name else None)
        plant = procs[plant_name]
        lines: "queue.Queue[Optional[str]]" = queue.Queue()

        def pump():  # the plant's progress lines, read off the main thread so it can watch the others
            for raw in plant.stdout:  # type: ignore[union-attr]
                lines.put(raw.decode(errors="replace").strip())
            lines.put(None)

        threading.Thread(target=pump, daemon=True, name="plant-stdout").start()
        steps = 0
        started = False
        eof = False
        while not eof:
            try:
                line = lines.get(timeout=WATCH_PERIOD)
            except queue.Empty:
                line = ""
            if line is None:
                eof = True
            elif line.startswith("progress "):
                k, n = map(int, line.split()[1:3])
                steps, started = k, True
                if progress:
                    progress(k, n)
            if timeout is not None and time.monotonic() - t0 > timeout:
                raise KeyboardInterrupt
            if not started and startup_timeout is not None and time.monotonic() - t0 > startup_timeout:
                waits = _last_log_line(logs / f"{plant_name}.log", "waiting for ")
                rec = _last_log_line(logs / "recorder.log", "waiting for ")
                failure = (f"the graph did not start within {startup_timeout:g} s"
                           + (f"; the plant is {waits}" if waits else "")
                           + (f"; the recorder is {rec}" if rec else "")
                           + f"; see {logs}")
                break
            # A node that exits before the plant is done stalls lockstep for ever: stop the run.
            for name, p in procs.items():
                if name in ("foxglove",) or (p.poll() == 0 and steps >= sc.n_steps):
                    continue  # a node leaving cleanly once the plant is done is no failure
                if name != plant_name and p.poll() is not None:
                    failure = (f"node '{name}' exited with {_describe_exit(p.returncode)} at step "
                               f"{steps}; see {logs / (name + '.log')}")
                    if wall and name != "recorder":  # the supervisor acts on the loss: record it
                        time.sleep(WALL_LOSS_GRACE)
                    break
            if failure:
                break
        if failure is None:
            plant.wait()
            if plant.returncode != 0:
                why = _last_log_line(logs / f"{plant_name}.log", "[ERROR]")
                failure = (f"the plant exited with {_describe_exit(plant.returncode)}"
                           + (f": {why}" if why else "") + f"; see {logs / (plant_name + '.log')}")
        if failure is None:
            try:
                recorder.wait(60.0)
            except subprocess.TimeoutExpired:
                recorder.send_signal(signal.SIGINT)
                recorder.wait(30.0)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if interrupted and plant_name in procs:
            # The plant first: no new samples.  The other nodes then finish what they have
            # queued (a diagnoser lagging the loop by seconds) before they are stopped.
            try:
                _stop({plant_name: procs[plant_name]})
                print(f"interrupted: letting the queued samples reach the bag (at most "
                      f"{DRAIN_TIMEOUT:g} s; Ctrl-C again to skip)", file=sys.stderr, flush=True)
                _drain(bagdir, lambda: all(p.poll() is None for n, p in procs.items()
                                           if n not in (plant_name, "foxglove")))
            except KeyboardInterrupt:  # a second Ctrl-C or SIGTERM: stop now
                pass
        signal.signal(signal.SIGTERM, old_term)
        others = {n: p for n, p in procs.items() if n != "recorder"}
        _stop(others)
        _stop({"recorder": procs["recorder"]} if "recorder" in procs else {}, timeout=60.0)
        for fh in files:
            fh.close()
    if failure is not None:
        if not (bagdir / "metadata.yaml").is_file():
            from .recover import recover_bag

            recover_bag(bagdir)
        raise GraphFailure(failure)
    wall = time.monotonic() - t0
    codes = {n: p.returncode for n, p in procs.items()}
    run = GraphRun(bagdir, steps, wall, codes, interrupted)
    if not interrupted:
        # wall clock: the plant's own outputs are complete; commands may miss periods
        run.incomplete = check_complete(bagdir, sc.n_steps + 1, dia.block(plant_name).outputs
                                        if wall else dia.vector_topics,
                                        {k: sched.samples(k, sc.n_steps) for k in dia.vector_topics})
    return run


def check_complete(bagdir: Path, expected: int, topics=VECTOR_TOPICS,
                   counts_by_key: Optional[Dict[str, int]] = None) -> List[str]:
    """Topics whose sample count differs from ``expected`` (empty list: complete).

    ``counts_by_key``: the expected count of topics that differ (a held topic of a
    slower block carries one message per its period, :meth:`Schedule.samples`).
    """
    from windftc_interfaces.contract import TOPICS

    try:
        meta = yaml.safe_load((Path(bagdir) / "metadata.yaml").read_text())
    except OSError:
        return ["<no metadata.yaml>"]
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in meta["rosbag2_bagfile_information"]["topics_with_message_count"]}
    bad = []
    for key in ("clock", *topics):
        got = counts.get(TOPICS[key].name, 0)
        want = (counts_by_key or {}).get(key, expected)
        if got != want:
            bad.append(f"{TOPICS[key].name}: {got} of {want}")
    return bad
