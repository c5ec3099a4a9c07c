"""In-process runner: the scenario's diagram in one compiled loop, no middleware.

The blocks of the diagram (:mod:`windftc_interfaces.diagram`) are built by the
same factories the nodes use and run, per sample ``t_k``, exactly what the
lockstep graph does with messages::

    plant       -> sensors_raw_k, truth_k
    injector    (t_k, sensors_raw_k)  -> sensors_k, plant_params_k, fault_state_k
    observer    (sensors_k)           -> estimates_k, fdi_flags_k
    pitch       (estimates_k)         -> cmd_pitch_k
    torque      (estimates_k)         -> cmd_torque_k
    plant.update(cmd_pitch_k, cmd_torque_k, plant_params_k)

inside :class:`windftc_interfaces.fused.FusedLoop` (one numba function per wiring), in
chunks so that a bag can be written and Ctrl-C honoured between them.  Both
runs give the same trajectories bit for bit: the graph carries float64
values and nanosecond stamps, and the times handed to the kernels here are
quantised the same way (:func:`sample_times`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Mapping, Optional, Sequence

import numpy as np

from windftc_interfaces.scenario import Scenario, sample_times  # noqa: F401  (re-exported)
from windftc_interfaces import cdr
from windftc_interfaces.component import Component
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH4, Diagram, build_component

from .bag import BagWriter, Signal
from windftc_interfaces.fused import FusedLoop

#: Vector topics produced each step, in the order the loop produces them.
STEP_TOPICS = CH4.vector_topics
#: Samples per compiled chunk (100 s at 100 Hz): bounded memory, responsive Ctrl-C.
CHUNK = 10_000


def stamp(t: float) -> float:
    """Time as it survives a ``builtin_interfaces/Time`` stamp (ns resolution)."""
    return cdr.time_ns(*cdr.split_time(t)) * 1e-9


def scenario_diagram(sc: Scenario) -> Diagram:
    """The diagram a scenario runs (chapter 4 unless the scenario names another)."""
    from windftc_interfaces.diagram import diagram

    return diagram(getattr(sc, "diagram", None) or "ch4")


def build_components(sc: Scenario, overrides: Optional[Mapping[str, Mapping]] = None,
                     dia: Optional[Diagram] = None) -> Dict[str, Component]:
    """The scenario's components, built by the same factories the nodes use.

    ``overrides``: per block name, keyword arguments of its factory (e.g.
    ``{"pitch_controller": {"algorithm": "fopid", "gains": {...}}}``).
    """
    dia = dia or scenario_diagram(sc)
    over = overrides or {}
    return {b.name: build_component(b, sc, **dict(over.get(b.name, {}))) for b in dia.blocks}


@dataclass
class SimResult:
    scenario: Scenario
    signals: Dict[str, Signal]
    wall_time: float
    steps: int
    interrupted: bool = False
    bag: Optional[Path] = None
    components: Optional[Dict[str, Component]] = None

    @property
    def realtime_factor(self) -> float:
        return self.steps * self.scenario.dt / self.wall_time if self.wall_time > 0 else float("inf")


def _write_chunk(writer: BagWriter, times: np.ndarray, rec: Dict[str, np.ndarray],
                 topics: Sequence[str], k0: int = 0, ratios: Optional[Mapping[str, int]] = None) -> None:
    """Write one chunk (samples ``k0..``): /clock then every vector topic, in time order.

    A held topic (``ratios[key] = n > 1``, its producer's schedule ratio) gets the
    samples ``k % n == 0`` only: one message per own period, as its node publishes.
    """
    ratios = ratios or {}
    ks = np.arange(k0, k0 + len(times))
    every = [k for k in topics if ratios.get(k, 1) == 1]
    held = [k for k in topics if ratios.get(k, 1) != 1]
    bulk = getattr(writer, "write_arrays", None)
    if bulk is not None:
        bulk(times, {k: rec[k] for k in every}, clock=True)
        for k in held:
            m = ks % ratios[k] == 0
            if np.any(m):
                bulk(times[m], {k: rec[k][m]}, clock=False)
        return
    enc = {k: cdr.codec(TOPICS[k].channel_names).encode for k in topics}
    names = {k: TOPICS[k].name for k in topics}
    clock = TOPICS["clock"].name
    for i, t in enumerate(times):
        t = float(t)
        ns = cdr.time_ns(*cdr.split_time(t))
        writer.write(clock, ns, cdr.encode_clock(t))
        for k in topics:
            if (k0 + i) % ratios.get(k, 1) == 0:
                writer.write(names[k], ns, enc[k](t, rec[k][i]))


def simulate(sc: Scenario, *, writer: Optional[BagWriter] = None, keep: Sequence[str] = STEP_TOPICS,
             progress: Optional[Callable[[int, int], None]] = None,
             components: Optional[Mapping[str, Component]] = None,
             overrides: Optional[Mapping[str, Mapping]] = None,
             chunk: int = CHUNK, prune: bool = False) -> SimResult:
    """Run a scenario in-process.

    Parameters
    ----------
    writer : BagWriter, optional
        Record every topic (same bytes and topics as the graph's recorder).
    keep : topic keys whose samples are returned as arrays (empty for speed); every
        sample, a held topic (a block slower than the base rate) as its zero-order hold.
        A bag gets a held topic's own samples only (one message per its period).
    progress : callback ``(k, n)`` called after every chunk.
    components : prebuilt components by block name (e.g. with a tuned pitch law).
    overrides : factory keyword arguments per block (see :func:`build_components`).
    chunk : samples per compiled call.
    prune : evaluate only the blocks on a path to what is recorded (``keep``, or
        every topic with a writer); see :func:`windftc_interfaces.fused.needed_blocks`.
    """
    dia = scenario_diagram(sc)
    comps = dict(components) if components is not None else build_components(sc, overrides, dia)
    for c in comps.values():
        c.reset()
    times = sample_times(sc)
    topics = dia.vector_topics
    record = tuple(topics) if writer is not None else tuple(k for k in topics if k in keep)
    loop = FusedLoop(dia, comps, times, record, prune=prune,
                     schedule=dia.schedule(sc.dt, comps))
    ratios = {k: loop.schedule.topic_ratio(k) for k in topics}
    n = sc.n_steps
    store: Dict[str, list] = {k: [] for k in keep}
    interrupted = False
    t0 = time.perf_counter()
    try:
        while not loop.done:
            k0 = loop.k
            rec = loop.run_chunk(chunk)
            tk = times[k0:loop.k]
            if writer is not None:
                _write_chunk(writer, tk, rec, topics, k0, ratios)
            for k in keep:
                store[k].append(rec[k])
            if progress is not None:
                progress(loop.k - 1, n)
    except KeyboardInterrupt:
        interrupted = True
    wall = time.perf_counter() - t0
    steps = max(loop.k - 1, 0)
    tarr = times[:loop.k]
    signals = {}
    for k in keep:
        vals = np.concatenate(store[k]) if store[k] else np.empty((0, len(TOPICS[k].channels)))
        signals[k] = Signal(tarr[:len(vals)], vals, TOPICS[k].channel_names)
    return SimResult(sc, signals, wall, steps, interrupted, writer.dir if writer else None, comps)
