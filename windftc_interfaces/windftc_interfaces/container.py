"""A composed container: several blocks of a placement group in one process.

ROS 2 answers "nodes that must talk faster than a process hop allows" with
composition: the nodes share one process and hand data over in memory.
rclpy has no intra-process transport, so the container does it itself:

* **Each hosted block stays a node** (:class:`HostedBlock`): its own name,
  its parameters through the one schema path of every block
  (:class:`~windftc_interfaces.blockparams.BlockParameters`, live ``ros2 param
  set`` included: a change is written into the packed parameter vector the
  compiled loop reads on its next sample), its ``/diagnostics``, its topics.
  All of them are spun by one loop (:func:`windftc_interfaces.fastspin.spin`).
* **Edges inside the container are direct calls** in the diagram's fused
  order: the hosted blocks' kernels run in one generated, numba-compiled
  function (:func:`generate_source`, the fused loop restricted to the group)
  on shared port buffers, at the diagram's rates (a slower hosted block on its
  own samples only, its outputs held).
* **Inputs from outside** (the 100 Hz speed reference and load in the
  chapter-6 default placement) are waited for on the samples their producer
  steps (:class:`~windftc_interfaces.lockstep.InputSets`): such a *sync*
  sample is split in two phases.  Phase A runs the blocks that depend on no
  outside input (the plant's output, the injector, the observer), and their
  ports go out on their contract topics for the outside readers; once the
  outside inputs of the sample are in, phase B runs the rest and the plant's
  update.  Between two sync samples the container runs alone, in one
  compiled call.
* **Every port is still published.**  A port faster than
  :data:`~windftc_interfaces.contract.FRAME_ABOVE_HZ` is published as frames
  on ``<topic>/frames`` (``std_msgs/Float64MultiArray``, one row
  ``[t, channels...]`` per sample, docs/interfaces.md), one frame per
  :data:`FRAME_ROWS` samples; the recorder expands every row into the sample's contract message,
  so the bag is the bag of a separate-process run, sample for sample.  Its
  contract topic carries the samples an outside reader steps at.  A slower
  port is published one message per sample on its contract topic.
* **Wall clock** (``-p lockstep:=false``): :class:`WallPacer` computes every
  sample on its own wall time and applies an outside answer from the first
  sample after it arrives; it counts each sample's lateness and the missed
  frames (docs/ros2.md).
* **The plant** (the container must host it: it drives the run) publishes
  ``/clock``, ``run_status`` and the ``progress`` lines as the plant node does,
  waits for the recorder's ``ready``, and never runs further ahead of the
  recorder than ``max_lead_steps``.  With framed plant outputs ``/clock`` is
  published once per sync sample and the recorder writes the per-sample
  ``/clock`` from the plant's frames.

Run as ``ros2 run windftc_interfaces container [--blocks <name> ...] --ros-args
-p scenario:=<name>`` (bare: the plant's process of the scenario's default
placement), from ``ros2 launch windftc_control <diagram>_<placement>.launch.py``,
or by ``windftc run --placement default``.
"""
from __future__ import annotations

import argparse
import sys
import threading
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from windftc_interfaces import cdr
from windftc_interfaces.component import port
from windftc_interfaces.contract import FRAME_ABOVE_HZ, TOPICS, frame_topic
from windftc_interfaces.diagram import Diagram, Schedule

from .fused import _kernel_ref, load_generated

#: Rows a frame gathers before it is published (0.1 s of a 5 kHz port).
FRAME_ROWS = 500

# ---------------------------------------------------------------------- the plan


class Plan:
    """What a container does, derived from the diagram, its schedule and the hosted blocks.

    Attributes
    ----------
    hosted : blocks in evaluation order
    external : inputs read by hosted blocks and written outside the container
    phase_a : hosted blocks that depend (within the container) on no outside input
    ports : every topic a hosted block reads or writes
    outputs : topics written by hosted blocks
    outside_readers : per output, the blocks outside the container that read it
    framed : outputs published as frames (faster than ``FRAME_ABOVE_HZ``)
    """

    def __init__(self, diagram: Diagram, schedule: Schedule, hosted: Sequence[str]):
        names = set(hosted)
        unknown = names - set(diagram.names)
        if unknown:
            raise ValueError(f"diagram {diagram.name} has no block(s) {sorted(unknown)}")
        self.diagram, self.schedule = diagram, schedule
        self.hosted = tuple(b for b in diagram.order() if b.name in names)
        self.outputs = tuple(k for b in self.hosted for k in b.outputs)
        self.external = tuple(dict.fromkeys(k for b in self.hosted for k in b.reads
                                            if k not in self.outputs))
        self.plant = next((b for b in self.hosted if b.update_inputs), None)
        if self.plant is None:
            raise ValueError("a container must host the plant (it drives the run); "
                             f"{', '.join(hosted)} has none")
        tainted = set(self.external)
        pa = []
        for b in self.hosted:
            if tainted.intersection(b.inputs):
                tainted.update(b.outputs)
            else:
                pa.append(b.name)
        self.phase_a = tuple(pa)
        self.ports = tuple(dict.fromkeys((*self.outputs, *self.external)))
        self.outside_readers = {k: tuple(r for r in diagram.readers(k) if r not in names)
                                for k in self.outputs}
        dt = schedule.dt
        self.framed = tuple(k for k in self.outputs
                            if 1.0 / (schedule.topic_ratio(k) * dt) > FRAME_ABOVE_HZ)
        self.clock_framed = bool(self.plant.outputs) and self.plant.outputs[0] in self.framed
        #: per output: its producer's ratio and the ratios of the outside readers (lookups
        #: once here: :meth:`contract_at` runs for every published row)
        self._ratio = {k: schedule.topic_ratio(k) for k in self.outputs}
        self._reader_ratios = {k: tuple(sorted({schedule.ratio(r) for r in self.outside_readers[k]}))
                               for k in self.outputs}
        self._ext_ratios = tuple(sorted({schedule.topic_ratio(e) for e in self.external}))
        #: May a sync sample's phase A go out before the rows of the interval it ends?  Only
        #: if no topic would then carry a stamp before one already sent: /clock comes from
        #: frames, and every unframed port steps on sync samples only.
        self.publish_ahead = self.clock_framed and all(
            k in self.framed or all(self._ratio[k] % m == 0 for m in self._ext_ratios)
            for k in self.outputs)

    def next_sync(self, k: int, last: int) -> int:
        """First sync sample after ``k`` (``last + 1`` if none is left)."""
        ratios = self._ext_ratios
        if not ratios:
            return last + 1
        nxt = min(((k // m) + 1) * m for m in ratios)
        return nxt if nxt <= last else last + 1

    def is_sync(self, k: int) -> bool:
        """Does sample ``k`` read an outside input (a sample its producer steps at)?"""
        return any(k % m == 0 for m in self._ext_ratios)

    def contract_at(self, key: str, k: int) -> bool:
        """Is output ``key`` of sample ``k`` published as a message on its contract topic?"""
        if k % self._ratio[key]:
            return False  # not a sample of its block
        if key not in self.framed:
            return True
        return any(k % r == 0 for r in self._reader_ratios[key])

    def contract_mask(self, key: str, k0: int, n: int) -> np.ndarray:
        """:meth:`contract_at` for the samples ``k0 .. k0 + n - 1`` at once."""
        ks = np.arange(k0, k0 + n)
        m = ks % self._ratio[key] == 0
        if key in self.framed:
            rr = self._reader_ratios[key]
            m &= np.logical_or.reduce([ks % r == 0 for r in rr]) if rr else False
        return m


def generate_source(plan: Plan, components) -> str:
    """Source of the container's compiled loop (see :func:`run` semantics below).

    ``run(times, ka, resume, kb, last, n_i..., arrays..., ports..., records...)``
    computes sample ``ka`` (only its phase B if ``resume``), every sample up to
    ``kb - 1`` whole, then phase A of ``kb`` (the blocks depending on no outside
    input) and stops; each completed sample's outputs are copied to the record
    rows and the plant is advanced past it (not past ``last``).  Returns the rows.
    """
    lines = ['"""Generated by windftc_interfaces.container for diagram %r: do not edit."""' % plan.diagram.name,
             "from numba import njit"]
    for i, b in enumerate(plan.hosted):
        c = components[b.name]
        mod, name = _kernel_ref(c.output_kernel, f"{b.name}.output_kernel")
        lines.append(f"from {mod} import {name} as out{i}")
        if b.update_inputs:
            mod, name = _kernel_ref(c.update_kernel, f"{b.name}.update_kernel")
            lines.append(f"from {mod} import {name} as upd{i}")
    args = ["times", "ka", "resume", "kb", "last"]
    args += [f"n{i}" for i, b in enumerate(plan.hosted) if b.period != 1]
    for i, b in enumerate(plan.hosted):
        args += [f"a{i}_{j}" for j in range(len(components[b.name].arrays()))]
    args += [f"p_{k}" for k in plan.ports]
    args += [f"r_{k}" for k in plan.outputs]
    lines += ["", "", "@njit(cache=True, nogil=True)", f"def run({', '.join(args)}):",
              "    n = 0",
              "    for k in range(ka, kb + 1):",
              "        first = resume and k == ka",
              "        stop = k == kb and not first",
              "        t = times[k]"]
    for i, b in enumerate(plan.hosted):
        arr = [f"a{i}_{j}" for j in range(len(components[b.name].arrays()))]
        ports = [f"p_{k}" for k in (*b.inputs, *b.outputs)]
        cond = "not first" if b.name in plan.phase_a else "not stop"
        if b.period != 1:
            cond += f" and k % n{i} == 0"
        lines += [f"        if {cond}:", f"            out{i}(t, {', '.join(arr + ports)})"]
    lines += ["        if stop:", "            break"]
    for k in plan.outputs:
        lines.append(f"        r_{k}[n, :] = p_{k}")
    lines += ["        n += 1", "        if k == last:", "            break"]
    for i, b in enumerate(plan.hosted):
        if b.update_inputs:
            arr = [f"a{i}_{j}" for j in range(len(components[b.name].arrays()))]
            ports = [f"p_{k}" for k in b.update_inputs]
            lines.append(f"        upd{i}(t, {', '.join(arr + ports)})")
    lines += ["    return n", ""]
    return "\n".join(lines)


def compile_container(plan: Plan, components) -> Callable:
    return load_generated(generate_source(plan, components), "windftc_container")


class Engine:
    """The container's compiled loop over its components (ROS-free: tests drive it directly).

    :meth:`advance` runs from the current point to phase A of the next sync
    sample; the caller sets the outside inputs of that sample in :attr:`ports`
    (via :meth:`set_input`) before the next :meth:`advance`.
    """

    #: Most rows one call records (a sync interval is shorter in every shipped diagram).
    MAX_ROWS = 4096

    def __init__(self, plan: Plan, components, times: np.ndarray):
        self.plan, self.components = plan, components
        self.times = np.ascontiguousarray(times, dtype=np.float64)
        self.last = len(self.times) - 1
        self.ports = {k: port(k) for k in plan.ports}
        self._run = compile_container(plan, components)
        self._rec = {k: np.empty((self.MAX_ROWS, len(TOPICS[k].channels))) for k in plan.outputs}
        self._ratios = [plan.schedule.ratio(b.name) for b in plan.hosted if b.period != 1]
        #: sample whose phase A is done and which waits for its outside inputs (None: not started)
        self.at: Optional[int] = None

    def _args(self, ka: int, resume: bool, kb: int):
        args = [self.times, ka, resume, kb, self.last, *self._ratios]
        for b in self.plan.hosted:
            args += list(self.components[b.name].arrays())
        args += [self.ports[k] for k in self.plan.ports]
        args += [self._rec[k] for k in self.plan.outputs]
        return args

    def start(self) -> int:
        """Phase A of sample 0; returns 0."""
        self._run(*self._args(0, False, 0))
        self.at = 0
        return 0

    def set_input(self, key: str, values) -> None:
        self.ports[key][:] = values

    def advance(self, until: Optional[int] = None) -> Tuple[int, Dict[str, np.ndarray], Optional[int]]:
        """Finish the waiting sample and run to phase A of the next sync sample (or of
        sample ``until``, if sooner: a sample between two sync samples reads no outside
        input, so stopping inside it changes nothing).

        Returns ``(first_row_sample, rows, next_sync)``: the recorded rows (views,
        valid until the next call) of samples ``first_row_sample ..``; ``next_sync``
        the sample now waiting (None when the run is complete).
        """
        ka = self.at
        kb = self.plan.next_sync(ka, self.last)
        kb = min(kb, ka + self.MAX_ROWS, *((until,) if until is not None else ()))
        n = self._run(*self._args(ka, True, kb))
        rows = {k: self._rec[k][:n] for k in self.plan.outputs}
        self.at = kb if kb <= self.last else None
        return ka, rows, self.at


class WallPacer:
    """Wall-clock mode of a container: every sample on its own wall time, on a thread.

    Sample ``k`` is computed at ``start + k dt / realtime_factor`` (the compiled loop
    one sample per call; it releases the GIL, so the node's executor keeps taking the
    outside inputs meanwhile).  An outside input (the 100 Hz speed reference and load)
    is applied from the first sample after it arrives, as a converter's current loop
    takes a new reference; nothing waits for it.  The clock starts once the graph has
    answered sample 0, as a lockstep run does.  Counted: each sample's lateness (its
    start minus its wall time), and per outside input the *missed frames*: sync samples
    at which the answer to the previous sync sample had not arrived.  Rows are
    published once per sync interval, phase-A ports (the outside readers' inputs) on
    the sample itself.
    """

    def __init__(self, driver):
        self.d = driver
        c = driver.container
        self.period = c.scenario.dt / driver.realtime_factor
        self.late = np.zeros(c.n_steps + 1)
        self.missed = {k: 0 for k in c.plan.external}
        self.finished = False
        self.error: Optional[str] = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._guarded, daemon=True, name="wall-pacer")
        self._n = 0

    def start(self) -> None:
        # The executor thread takes the outside answers; with the default 5 ms switch
        # interval a pacer running late (no sleep) would keep the GIL for 25 samples.
        sys.setswitchinterval(min(sys.getswitchinterval(), 0.2 * self.period))
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=5.0)

    def _guarded(self) -> None:
        try:
            self._run()
        except Exception as exc:  # reported by the node (its executor thread), never lost
            self.error = f"{type(exc).__name__}: {exc}"
        finally:
            self.finished = True

    def _run(self) -> None:
        d, c = self.d, self.d.container
        eng, plan = c.engine, c.plan
        ns_of = (np.rint(c.times * 1e9)).astype(np.int64)
        ratio = {k: c.schedule.topic_ratio(k) for k in plan.external}
        eng.start()
        d._publish_phase_a(0)
        while not all(c.latest.get(k, (None,))[0] == ns_of[0] for k in plan.external):
            if self._stop.wait(0.0005):
                return
        applied = {k: -1 for k in plan.external}
        acc = {k: np.empty((Engine.MAX_ROWS, len(TOPICS[k].channels))) for k in plan.outputs}
        k_acc, n_acc = 0, 0
        start = time.perf_counter()
        while eng.at is not None and not self._stop.is_set():
            k = eng.at
            for key in plan.external:
                ns, v = c.latest[key]
                if ns != applied[key]:
                    eng.set_input(key, v)
                    applied[key] = ns
                if k and k % ratio[key] == 0 and applied[key] < ns_of[k - ratio[key]]:
                    self.missed[key] += 1
            _, rows, nxt = eng.advance(until=k + 1)
            for key, r in rows.items():
                acc[key][n_acc] = r[0]
            n_acc += 1
            if nxt is None or plan.is_sync(nxt) or n_acc == Engine.MAX_ROWS:
                # a batch starts at a sync sample: its phase A goes out on the sample itself
                # (the outside readers' inputs), the rest of the batch once it is complete
                ahead = plan.publish_ahead and nxt is not None
                if ahead:
                    d._publish_phase_a(nxt)
                d._publish_rows(k_acc, {key: a[:n_acc] for key, a in acc.items()})
                d._flush_frames()
                k_acc, n_acc = k + 1, 0
                if nxt is not None and not ahead:
                    d._publish_phase_a(nxt)
            if nxt is None:
                break
            due = start + nxt * self.period
            now = time.perf_counter()
            if now < due:
                time.sleep(due - now)
                now = time.perf_counter()
            self.late[nxt] = now - due
            self._n = nxt + 1
            if d.progress and nxt >= d._next_progress:
                print(f"progress {nxt} {c.n_steps}", flush=True)
                d._next_progress = (nxt // 1000 + 1) * 1000
        if d.progress and eng.at is None:
            print(f"progress {c.n_steps} {c.n_steps}", flush=True)

    def summary(self) -> str:
        late = self.late[1:self._n] * 1e6
        if not late.size:
            return "not started"
        p50, p99, mx = np.percentile(late, 50), np.percentile(late, 99), late.max()
        missed = ", ".join(f"{TOPICS[k].name} {n}" for k, n in self.missed.items())
        return (f"lateness p50 {p50:.0f} / p99 {p99:.0f} / max {mx:.0f} us over {late.size} "
                f"samples of {self.period * 1e6:.0f} us; missed frames: {missed or 'none'}")


# ---------------------------------------------------------------------- ROS side


def _rows_of(times: np.ndarray, k0: int, vals: np.ndarray, ratio: int) -> np.ndarray:
    if ratio == 1:  # a base-rate port: every row (no index arrays)
        return np.column_stack([times[k0:k0 + len(vals)], vals])
    ks = np.arange(k0, k0 + len(vals))
    m = ks % ratio == 0
    return np.column_stack([times[ks[m]], vals[m]])


def build_container(blocks: Sequence[str] = (), placement: str = "default"):
    """Create the hosted nodes and the driver (call after ``rclpy.init``); returns the driver.

    Without ``blocks``: the process of ``placement`` that hosts the plant, in the diagram
    of the ``scenario`` parameter (what a bare ``ros2 run windftc_interfaces container``
    starts).
    """
    if not blocks:
        blocks = _plant_process(placement)
    return Container(blocks)


def _plant_process(placement: str) -> Tuple[str, ...]:
    from windftc_interfaces.config import ConfigError
    from windftc_interfaces.diagram import diagram
    from windftc_interfaces.rosio import WindftcNode
    from windftc_interfaces.scenario import load_scenario

    probe = WindftcNode("windftc_container")  # reads the 'scenario' every hosted node gets
    try:
        name = probe.declare_fixed("scenario", DEFAULT_SCENARIO, "scenario name or file")
    finally:
        probe.destroy_node()
    dia = diagram(load_scenario(name).diagram)
    try:
        procs = dia.processes(placement)
    except KeyError as exc:
        raise ConfigError("--placement", placement, str(exc.args[0])) from None
    return next(g for g in procs if any(dia.block(b).update_inputs for b in g))


#: The scenario of a container started bare: chapter 6, whose 5 kHz loop is why it exists.
DEFAULT_SCENARIO = "thesis_ch6_ase"


class Container:
    """The hosted nodes of one process and the lockstep driver (see the module docstring)."""

    def __init__(self, blocks: Sequence[str]):
        from windftc_interfaces.config import ConfigError
        from windftc_interfaces.diagram import diagram
        from windftc_interfaces.scenario import load_scenario

        from .scenario import sample_times

        first = HostedBlock.make(blocks[0], None, self)
        sc = load_scenario(first.scenario_name)
        self.scenario = sc
        dia = diagram(sc.diagram)
        for name in blocks:
            if name not in dia.names:
                raise ConfigError("--blocks", name, f"diagram {dia.name} has no block {name!r} "
                                  f"(its blocks: {', '.join(dia.names)})")
        self.nodes: List[HostedBlock] = [first] + [HostedBlock.make(b, sc, self) for b in blocks[1:]]
        for n in self.nodes:  # the plant's 'duration' (as the plant node's): the run's length
            if dia.block(n.get_name()).update_inputs:
                duration = float(n.declare_fixed("duration", -1.0, "run length (s); <= 0: the scenario's"))
                if duration > 0:
                    sc = sc.with_overrides(duration=duration)
                    self.scenario = sc
        for n in self.nodes:
            n.setup(dia.block(n.get_name()), sc)
        comps = {n.get_name(): n.component for n in self.nodes}
        self.schedule = dia.schedule(sc.dt, comps, scenario=sc)
        try:
            self.plan = Plan(dia, self.schedule, blocks)
        except ValueError as exc:
            raise ConfigError("--blocks", " ".join(blocks), str(exc)) from None
        self.by_name = {n.get_name(): n for n in self.nodes}
        self.plant_node = self.by_name[self.plan.plant.name]
        self.times = sample_times(sc)
        self.n_steps = sc.n_steps
        self.engine = Engine(self.plan, comps, self.times)
        self._warm_up()
        for n in self.nodes:
            n.make_outputs(self.plan)
        from windftc_interfaces.lockstep import InputSets

        base_ns = int(round(sc.dt * 1e9))
        self.sets = InputSets(self.plan.external, base_ns, 1,
                              {k: self.schedule.topic_ratio(k) for k in self.plan.external})
        self.inputs = {}
        #: wall clock: the newest outside input per key, (stamp ns, values)
        self.latest: Dict[str, Tuple[int, np.ndarray]] = {}
        for key in self.plan.external:
            reader = next(b for b in self.plan.hosted if key in b.reads)
            self.inputs[key] = self.by_name[reader.name].make_input(key, self._on_input,
                                                                    sc.dt * self.schedule.topic_ratio(key))
        self.plant_node.make_driver(self)
        self.exit_code = 0

    def _warm_up(self) -> None:
        """Compile the loop now (one sample and back): the run itself is unchanged."""
        saved = {n.get_name(): [a.copy() for a in n.component.arrays()] for n in self.nodes}
        ports = {k: v.copy() for k, v in self.engine.ports.items()}
        self.engine.start()
        self.engine.advance()
        for n in self.nodes:
            for a, v in zip(n.component.arrays(), saved[n.get_name()]):
                a[...] = v
        for k, v in ports.items():
            self.engine.ports[k][...] = v
        self.engine.at = None

    def _on_input(self, key: str, t: float, values, ok: bool) -> None:
        if not ok or values is None:
            return
        ns = int(round(t * 1e9))
        if not self.plant_node.lockstep:  # wall clock: the pacer applies the newest one
            self.latest[key] = (ns, np.array(values, dtype=np.float64))
            return
        self.sets.offer(key, ns, values)
        self.plant_node.try_advance()

    def stop(self) -> None:
        """Stop the wall-clock pacer (if any) before the nodes are destroyed."""
        pacer = getattr(self.plant_node, "pacer", None)
        if pacer is not None:
            pacer.stop()


class HostedBlock:
    """Factory of the hosted nodes (the rclpy class is imported lazily)."""

    @staticmethod
    def make(name: str, sc, container) -> "HostedBlock":
        return _hosted_class()(name, container)


_CLS = []


def _hosted_class():
    if _CLS:
        return _CLS[0]
    from rclpy.parameter import Parameter  # noqa: F401  (rclpy imported)
    from windftc_interfaces.blockparams import BlockParameters
    from windftc_interfaces.rosio import (ClockOutput, RecorderReady, VectorInput, VectorOutput,
                                          WindftcNode, declare_run_params, publish_reliably, qos_profile,
                                          string_msg, string_publisher)

    class _Hosted(WindftcNode):
        """One hosted block: a node with its parameters, diagnostics and topics."""

        def __init__(self, name: str, container):
            super().__init__(name)
            self.container = container
            self.scenario_name = self.declare_fixed("scenario", DEFAULT_SCENARIO,
                                                    "scenario name or file")

        def setup(self, block, sc) -> None:
            self.block = block
            self.parameters = BlockParameters(self, block, sc, now=lambda: self._now())
            self.schema = self.parameters.schema
            self.component = self.parameters.component
            self.component.reset()
            self.add_on_set_parameters_callback(self.parameters.on_set)
            if hasattr(self.component, "parse_command"):
                from std_msgs.msg import String

                self.create_subscription(String, TOPICS["fault_command"].name, self._on_command,
                                         qos_profile(TOPICS["fault_command"].qos))
            self.commands = 0

        def _now(self) -> float:
            at = self.container.engine.at if hasattr(self.container, "engine") else None
            return float(self.container.times[at]) if at is not None else 0.0

        def _on_command(self, msg) -> None:
            t = self._now()
            try:
                reply = self.component.parse_command(msg.data, t)
                self.commands += 1
                self.get_logger().info(f"t={t:.2f}: {reply}")
            except ValueError as exc:
                self.rejects.reject(TOPICS["fault_command"].name, str(exc))
                self.get_logger().warning(f"rejected command {msg.data!r}: {exc}")

        def make_outputs(self, plan: Plan) -> None:
            from std_msgs.msg import Float64MultiArray

            self.outputs = {k: VectorOutput(self, k) for k in self.block.outputs}
            self.frames = {k: self.create_publisher(Float64MultiArray, frame_topic(k),
                                                    qos_profile(TOPICS[k].qos))
                           for k in self.block.outputs if k in plan.framed}

        def make_input(self, key: str, cb, period: float):
            vin = VectorInput(self, key, lambda t, v, ok: cb(key, t, v, ok))
            vin.guard.widen(period)
            return vin

        def vector_inputs(self):
            return list(self.all_vector_inputs)

        def diagnostic_values(self) -> Dict[str, str]:
            c = self.container
            out = {"container": ", ".join(n.get_name() for n in c.nodes),
                   "period": f"{c.schedule.period(self.block.name):g} s",
                   "outputs": ", ".join(TOPICS[k].name + (" (frames)" if k in c.plan.framed else "")
                                        for k in self.block.outputs)}
            if getattr(self, "_driver", False):
                out.update(self.driver_values())
            if hasattr(self.component, "parse_command"):
                out["live commands"] = str(self.commands)
            return out

        # ------------------------------------------------------------ driver (the plant)
        def make_driver(self, c: Container) -> None:
            from rosgraph_msgs.msg import Clock
            from std_msgs.msg import String

            self._driver = True
            run = declare_run_params(self)
            self.wait_for_recorder = bool(run["wait_for_recorder"])
            #: outside subscribers of the plant's first output to wait for (-1: its readers;
            #: 2 when `ros2 bag record` should see the first sample), as the plant node's
            self.expect_subscribers = int(run["expect_subscribers"])
            self.progress = bool(run["progress"])
            self.max_lead = int(run["max_lead_steps"])
            self.retransmit_timeout = float(run["retransmit_timeout"])
            self.frame_rows = max(1, int(self.declare_fixed(
                "frame_rows", FRAME_ROWS, "most samples of a fast port per published frame")))
            self.lockstep = bool(run["lockstep"])
            self.realtime_factor = float(run["realtime_factor"])
            if not (np.isfinite(self.realtime_factor) and self.realtime_factor > 0):
                from windftc_interfaces.config import ConfigError

                raise ConfigError(f"node {self.get_name()}", "realtime_factor",
                                  f"must be a finite number > 0, not {self.realtime_factor!r}")
            self.pacer: Optional[WallPacer] = None
            self.clock = ClockOutput(self)
            self.status = string_publisher(self, "run_status")
            self._recorded_k = None
            self._ready = RecorderReady(self) if self.wait_for_recorder else None
            if self.wait_for_recorder:
                self._recorded_k = -1
                self.create_subscription(Clock, TOPICS["recorder_progress"].name, self._on_recorded,
                                         qos_profile(TOPICS["recorder_progress"].qos), raw=True)
            self.started = self.done = False
            self.throttled = self.retransmits = 0
            self._last_seen, self._stuck = -1, 0
            self._created = time.monotonic()
            self._logged = 0.0
            self._next_progress = 0
            #: per sync interval (us): compiled call, publishing (frames + phase A), the wait
            #: from the phase-A messages to the outside inputs (the round trip through the hops)
            self.times_us = {"compute": [], "publish": [], "wait": []}
            self._sent_at = None
            self._frame_buf: Dict[str, list] = {}
            self._frame_rows: Dict[str, int] = {}
            self.status.publish(string_msg("waiting"))
            self._start_timer = self.create_timer(0.05, self._try_start)
            self.create_timer(self.retransmit_timeout, self._watch)

        def _on_recorded(self, data: bytes) -> None:
            self._recorded_k = int(round(cdr.decode_clock(data) / self.container.scenario.dt))
            if self.started and not self.done:
                self.try_advance()

        def waiting_for(self) -> List[str]:
            c = self.container
            out = []
            ready = self._ready.waiting() if self._ready is not None else ""
            if ready:
                out.append(ready)
            rec = int(self.wait_for_recorder)
            for n in c.nodes:
                for k, o in n.outputs.items():
                    # every outside reader and the recorder (on the frames of a framed port):
                    # a reader matched late would miss the first samples, which nobody re-sends
                    need = len({r for r in c.plan.outside_readers[k]})
                    framed = k in c.plan.framed
                    if not framed:
                        need += rec
                    if n is self and k == self.block.outputs[0]:
                        need = max(need, self.expect_subscribers)
                    have = o.pub.get_subscription_count()
                    if have < need:
                        out.append(f"{need} subscribers of {o.pub.topic_name} (have {have})")
                    fp = getattr(n, "frames", {}).get(k) if framed else None
                    if fp is not None and fp.get_subscription_count() < rec:
                        out.append(f"the recorder on {fp.topic_name}")
            out += [f"a publisher on {vin.name}" for vin in c.inputs.values()
                    if vin.sub.get_publisher_count() == 0]
            return out

        def _try_start(self) -> None:
            if self.started:
                return
            waits = self.waiting_for()
            if waits:
                now = time.monotonic()
                if now - self._logged > 5.0 and now - self._created > 1.0:
                    self._logged = now
                    self.get_logger().info("waiting for " + "; ".join(waits))
                return
            self.started = True
            self._start_timer.cancel()
            self.get_logger().info("graph ready, starting (container: "
                                   f"{', '.join(n.get_name() for n in self.container.nodes)})")
            self.status.publish(string_msg("running"))
            if not self.lockstep:
                self.pacer = WallPacer(self)
                self.create_timer(0.05, self._check_pacer)
                self.pacer.start()
                return
            self.container.engine.start()
            self._publish_phase_a(0)
            self.try_advance()

        def _check_pacer(self) -> None:
            if self.pacer is not None and self.pacer.finished and not self.done:
                if self.pacer.error is not None:
                    self.get_logger().error(f"wall-clock pacer failed: {self.pacer.error}")
                    self.container.exit_code = 1
                self._finish()

        def _publish_phase_a(self, k: int, clock: bool = True) -> None:
            """The sample ``k`` outputs of phase A (and /clock) for the outside readers."""
            c = self.container
            t = float(c.times[k])
            if clock:
                self.clock.publish(t)  # once per sync sample (framed plant) or per sample
            for n in c.nodes:
                if n.get_name() not in c.plan.phase_a:
                    continue
                for key, o in n.outputs.items():
                    if c.plan.contract_at(key, k):
                        o.publish(t, c.engine.ports[key])
            self.last_output_wall = time.monotonic()

        def try_advance(self) -> None:
            c = self.container
            if not self.started or self.done or not self.lockstep:
                return
            eng = c.engine
            while eng.at is not None:
                k = eng.at
                ns = int(round(float(c.times[k]) * 1e9))
                if not c.sets.complete(ns):
                    return
                if self._recorded_k is not None and k - self._recorded_k > self.max_lead:
                    self.throttled += 1
                    return  # resumed by _on_recorded
                vals = c.sets.take(ns)
                w0 = time.perf_counter()
                if self._sent_at is not None:
                    self.times_us["wait"].append((w0 - self._sent_at) * 1e6)
                for key, v in zip(c.plan.external, vals):
                    eng.set_input(key, v)
                k0, rows, nxt = eng.advance()
                w1 = time.perf_counter()
                ahead = c.plan.publish_ahead and nxt is not None
                if ahead:  # the outside readers start on the next sample while we publish
                    self._publish_phase_a(nxt)
                self._publish_rows(k0, rows)
                self._flush_frames()
                if nxt is not None and not ahead:
                    self._publish_phase_a(nxt)
                w2 = time.perf_counter()
                self._sent_at = w2
                self.times_us["compute"].append((w1 - w0) * 1e6)
                self.times_us["publish"].append((w2 - w1) * 1e6)
                if self.progress and (nxt is None or (nxt or 0) >= self._next_progress):
                    kk = c.n_steps if nxt is None else nxt
                    print(f"progress {kk} {c.n_steps}", flush=True)
                    self._next_progress = (kk // 1000 + 1) * 1000
                if nxt is None:
                    self._finish()
                    return

        def _publish_rows(self, k0: int, rows: Dict[str, np.ndarray]) -> None:
            c = self.container
            plan, times = c.plan, c.times
            n = len(next(iter(rows.values()))) if rows else 0
            if n == 0:
                return
            for node in c.nodes:
                pa = node.get_name() in plan.phase_a
                for key, o in node.outputs.items():
                    vals = rows[key]
                    ratio = c.schedule.topic_ratio(key)
                    if key in plan.framed:
                        fr = _rows_of(times, k0, vals, ratio)
                        if len(fr):
                            self._frame_buf.setdefault(key, []).append(fr)
                            self._frame_rows[key] = self._frame_rows.get(key, 0) + len(fr)
                    if key in plan.framed and not plan.outside_readers[key]:
                        continue  # frames only: nobody outside reads its contract topic
                    mask = plan.contract_mask(key, k0, n)
                    if pa:
                        mask[0] = False  # published at its phase A (before the outside inputs)
                    clock = key == plan.plant.outputs[0] and not plan.clock_framed
                    for i in np.flatnonzero(mask):
                        t = float(times[k0 + i])
                        if clock:
                            self.clock.publish(t)
                        o.publish(t, vals[i])

        def _flush_frames(self, force: bool = False) -> None:
            """Publish the rows gathered per framed port once there are ``frame_rows`` of them
            (parameter of the plant's node, default :data:`FRAME_ROWS`: fewer, larger
            messages, since a publish costs about the same whatever its size here)."""
            c = self.container
            for node in c.nodes:
                for key, pub in node.frames.items():
                    if self._frame_rows.get(key, 0) >= self.frame_rows or \
                            (force and self._frame_buf.get(key)):
                        publish_reliably(pub, cdr.encode_frame(np.vstack(self._frame_buf.pop(key))))
                        self._frame_rows[key] = 0

        def _watch(self) -> None:
            """Lockstep: re-send the waiting sample's phase A when nothing moved (a lost message)."""
            c = self.container
            if not self.started or self.done or c.engine.at is None or not self.lockstep:
                return
            if c.engine.at != self._last_seen:
                self._last_seen, self._stuck = c.engine.at, 0
                return
            self._stuck += 1
            if self._stuck >= 10:
                self._stuck = 0
                self.retransmits += 1
                self._publish_phase_a(c.engine.at)

        def _finish(self) -> None:
            c = self.container
            self.done = True
            self._flush_frames(force=True)
            self.status.publish(string_msg(f"done {c.n_steps}"))
            if self.pacer is not None:
                self.get_logger().info(f"done: {c.n_steps} steps, wall clock: {self.pacer.summary()}")
            else:
                self.get_logger().info(f"done: {c.n_steps} steps, {self.throttled} waits for the "
                                       f"recorder, {self.retransmits} re-sends; per sync interval "
                                       f"{self.timing()}")
            self._done_wall = time.monotonic()
            self.create_timer(0.1, self._shutdown)

        def _shutdown(self) -> None:
            from windftc_interfaces.fastspin import request_stop

            waited = time.monotonic() - self._done_wall
            behind = self._recorded_k is not None and self._recorded_k < self.container.n_steps
            if waited < 0.5 or (behind and waited < 60.0):
                return
            request_stop()

        def timing(self) -> str:
            """p50 of each part of a sync interval (us) and the intervals counted."""
            parts = [f"{k} p50 {np.percentile(v, 50):.0f} us" for k, v in self.times_us.items() if v]
            n = len(self.times_us["compute"])
            return ", ".join(parts) + f" over {n} intervals" if parts else "no intervals"

        def driver_values(self) -> Dict[str, str]:
            c = self.container
            out = {"step": str(c.engine.at if c.engine.at is not None else c.n_steps),
                   "steps": str(c.n_steps)}
            if self.pacer is not None:
                out.update({"mode": "wall clock (container)", "wall clock": self.pacer.summary()})
            else:
                out.update({"mode": "lockstep (container)",
                            "throttled by recorder": str(self.throttled),
                            "re-sends": str(self.retransmits), "per sync interval": self.timing()})
            if not self.started:
                out["waiting for"] = "; ".join(self.waiting_for())
            return out

    _CLS.append(_Hosted)
    return _Hosted


def main(argv=None) -> int:
    """``ros2 run windftc_interfaces container [--blocks A B ...] [--ros-args ...]``."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from windftc_interfaces.config import EXIT_CONFIG_ERROR, ConfigError
    from windftc_interfaces.rosio import _install_shutdown_handlers

    argv = list(sys.argv[1:] if argv is None else argv)
    ros = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    ap = argparse.ArgumentParser(prog="container",
                                 description="Several blocks of a diagram in one process (lockstep).")
    ap.add_argument("--blocks", nargs="+", default=(),
                    help="block names, the plant among them (default: the process of --placement "
                         "that hosts the plant, in the diagram of the 'scenario' parameter)")
    ap.add_argument("--placement", default="default",
                    help="the placement whose plant process is hosted when --blocks is not given")
    args = ap.parse_args(argv[:ros])
    rclpy.init(args=[sys.argv[0], *argv[ros:]], signal_handler_options=SignalHandlerOptions.NO)
    _install_shutdown_handlers()
    cont = None
    try:
        try:
            cont = build_container(args.blocks, args.placement)
        except ConfigError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_CONFIG_ERROR
        except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
            return 0
        from windftc_interfaces.fastspin import spin

        try:
            spin(cont.nodes)
        except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
            pass
        return cont.exit_code
    finally:
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if cont is not None:
            cont.stop()
        for n in (cont.nodes if cont is not None else []):
            try:
                n.destroy_node()
            except Exception:
                pass
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
