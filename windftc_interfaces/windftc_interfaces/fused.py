"""The fused loop: a whole diagram in one compiled function, generated from the diagram.

For a :class:`~windftc_interfaces.diagram.Diagram` and its components this
module writes the source of one numba function that, for every sample
``k`` of a chunk, calls each block's ``output_kernel`` in the diagram's
evaluation order on shared port buffers, copies the recorded ports into
preallocated arrays, then calls the plants' ``update_kernel``: exactly what
the lockstep graph does with messages, with no Python between the steps.

Rates come from the diagram's schedule
(:meth:`~windftc_interfaces.diagram.Diagram.schedule`): a block of ratio
``n > 1`` (the chapter-6 speed controller and aero block, 100 Hz in a 5 kHz
loop) is called only on the samples ``k % n == 0`` and its port buffers keep
their values in between, which is the zero-order hold of its outputs; its
recorded ports are therefore the held signal at every sample.  The ratios
are arguments of the generated function (one compiled loop serves every
ratio); a block declared at the base rate has no test at all.

The generated module is written once per distinct wiring (its file name is
the hash of its source) under the windftc cache directory, so numba's
on-disk cache (``cache=True``) keeps its machine code between runs; the
first run on a machine pays the compile time (``windftc bench`` prints it).
It is compiled with ``nogil=True``: threads evaluating different parameter
sets (``windftc tune``, ``windftc campaign``) run on all cores.

Two further modes, both derived from the diagram:

* **pruned** (``FusedLoop(..., prune=True)``): only the blocks on a path to
  what the run records (:func:`needed_blocks`) are evaluated; the outputs it
  returns are identical bit for bit, since no evaluated block reads a pruned
  one (e.g. a tuning run of a passive pitch law skips the fault diagnoser);
* **interpreted** (``NUMBA_DISABLE_JIT=1``): the kernels are plain Python
  functions, so no loop is generated and the same per-sample calls run one
  at a time (:func:`step_by_step`'s loop), equal to the compiled run to
  rounding.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
import threading
from pathlib import Path
from typing import Callable, Dict, Mapping, Sequence, Tuple

import numpy as np

from windftc_interfaces.component import Component, port
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import Diagram, Schedule


def cache_dir() -> Path:
    """Where generated loops live: beside numba's cache, keyed by the kernels' source
    (:mod:`windftc_interfaces.jit`), so an edited kernel never runs stale inlined code."""
    from windftc_interfaces.jit import cache_root, digest

    d = cache_root() / "fused" / digest()
    d.mkdir(parents=True, exist_ok=True)
    return d


def _kernel_ref(kernel, what: str) -> Tuple[str, str]:
    """(module, name) of a module-level compiled kernel, checked to resolve to itself."""
    py = getattr(kernel, "py_func", None)
    if py is None:
        raise TypeError(f"{what} is not a numba-compiled function")
    mod, name = py.__module__, py.__name__
    if getattr(importlib.import_module(mod), name, None) is not kernel:
        raise TypeError(f"{what} ({mod}.{name}) must be a module-level kernel")
    return mod, name


def needed_blocks(diagram: Diagram, targets: Sequence[str]) -> Tuple[str, ...]:
    """Blocks on a path to the topics ``targets``, in evaluation order.

    A block is needed when it writes a needed topic; then everything it reads
    (output-stage and update inputs) is needed too.  A plant's update inputs
    feed back into its next outputs, so the closed loop stays whole while a
    block nobody needed reads (e.g. a diagnoser whose outputs are neither
    recorded nor fed back) drops out.
    """
    unknown = [k for k in targets if k not in diagram.vector_topics]
    if unknown:
        raise KeyError(f"diagram {diagram.name} writes no topic {unknown}")
    need, keep = set(targets), set()
    changed = True
    while changed:
        changed = False
        for b in diagram.blocks:
            if b.name not in keep and need.intersection(b.outputs):
                keep.add(b.name)
                need.update(b.reads)
                changed = True
    return tuple(b.name for b in diagram.order() if b.name in keep)


def _blocks(diagram: Diagram, blocks: Sequence[str] | None) -> Tuple:
    """The evaluated blocks (all, or the named subset), in the diagram's order."""
    if blocks is None:
        return diagram.order()
    return tuple(b for b in diagram.order() if b.name in set(blocks))


def jit_disabled() -> bool:
    """True under ``NUMBA_DISABLE_JIT=1`` (kernels are plain Python functions)."""
    from numba.core import config

    return bool(config.DISABLE_JIT)


def generate_source(diagram: Diagram, components: Mapping[str, Component],
                    record: Sequence[str], blocks: Sequence[str] | None = None) -> str:
    """Source of the fused loop for ``diagram`` with ``components``, evaluating ``blocks``
    (default: all).

    The source does not depend on ``record`` (only checked here): every output
    of an evaluated block has a record array, and an empty (0-row) one is
    skipped, so one compiled loop per diagram and block set serves every
    command (``sim``, ``tune``, ``campaign``, ``bench``) and a warmed cache
    covers them all.
    """
    order = _blocks(diagram, blocks)
    recordable = [k for b in order for k in b.outputs]
    extra = [k for k in record if k not in recordable]
    if extra:
        raise KeyError(f"record {extra}: not written by the evaluated blocks of {diagram.name}")
    lines = ['"""Generated by windftc_interfaces.fused from diagram %r: do not edit."""' % diagram.name,
             "from numba import njit"]
    for i, b in enumerate(order):
        c = components[b.name]
        mod, name = _kernel_ref(c.output_kernel, f"{b.name}.output_kernel")
        lines.append(f"from {mod} import {name} as out{i}")
        if b.update_inputs:
            mod, name = _kernel_ref(c.update_kernel, f"{b.name}.update_kernel")
            lines.append(f"from {mod} import {name} as upd{i}")
    topics = diagram.vector_topics
    args = ["times", "k0", "k1", "last"]
    args += [f"n{i}" for i, b in enumerate(order) if b.period != 1]
    for i, b in enumerate(order):
        args += [f"a{i}_{j}" for j in range(len(components[b.name].arrays()))]
    args += [f"p_{k}" for k in topics]
    args += [f"r_{k}" for k in recordable]
    lines += ["", "", "@njit(cache=True, nogil=True)",
              f"def run({', '.join(args)}):",
              "    n = 0",
              "    for k in range(k0, k1):",
              "        t = times[k]"]
    for i, b in enumerate(order):
        arr = [f"a{i}_{j}" for j in range(len(components[b.name].arrays()))]
        ports = [f"p_{k}" for k in (*b.inputs, *b.outputs)]
        call = f"out{i}(t, {', '.join(arr + ports)})"
        if b.period != 1:  # a slower block: its own samples only, outputs held in between
            lines += [f"        if k % n{i} == 0:", f"            {call}"]
        else:
            lines.append(f"        {call}")
    for k in recordable:
        lines += [f"        if r_{k}.shape[0] != 0:", f"            r_{k}[n, :] = p_{k}"]
    lines += ["        n += 1",
              "        if k == last:",
              "            break"]
    for i, b in enumerate(order):
        if b.update_inputs:
            arr = [f"a{i}_{j}" for j in range(len(components[b.name].arrays()))]
            ports = [f"p_{k}" for k in b.update_inputs]
            lines.append(f"        upd{i}(t, {', '.join(arr + ports)})")
    lines += ["    return n", ""]
    return "\n".join(lines)


_LOADED: Dict[str, Callable] = {}
#: Threads of one process (the evaluation pool) build the same loop at once.
_LOCK = threading.Lock()


def base_dt(diagram: Diagram, components: Mapping[str, Component], times: np.ndarray) -> float:
    """The base sample time of a run: the plant's ``dt`` if it states one, else the mean step
    of ``times`` (1 for a single sample, where every block steps anyway)."""
    for b in diagram.blocks:
        if b.update_inputs:
            dt = getattr(components.get(b.name), "dt", None)
            if isinstance(dt, (int, float)) and dt > 0:
                return float(dt)
    if len(times) > 1:
        return float((times[-1] - times[0]) / (len(times) - 1))
    return 1.0


def compile_loop(diagram: Diagram, components: Mapping[str, Component],
                 record: Sequence[str], blocks: Sequence[str] | None = None) -> Callable:
    """The fused ``run`` function (generated, imported, compiled lazily by numba)."""
    return load_generated(generate_source(diagram, components, record, blocks), "windftc_fused")


def load_generated(src: str, prefix: str) -> Callable:
    """The ``run`` function of generated source ``src``, written once to the per-machine
    cache as ``<prefix>_<hash>.py`` (so numba's on-disk cache keys on it) and imported."""
    digest = hashlib.sha1(src.encode()).hexdigest()[:16]
    with _LOCK:
        fn = _LOADED.get(digest)
        if fn is not None:
            return fn
        name = f"{prefix}_{digest}"
        path = cache_dir() / f"{name}.py"
        if not path.is_file() or path.read_text() != src:
            # unique per process and thread: other processes may write the same file
            tmp = path.with_suffix(f".{os.getpid()}.{threading.get_ident()}.tmp")
            tmp.write_text(src)
            os.replace(tmp, path)
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)  # type: ignore[union-attr]
        _LOADED[digest] = mod.run
        return mod.run


class FusedLoop:
    """Run a diagram's components over a time grid in compiled chunks.

    Parameters
    ----------
    diagram : Diagram
    components : mapping block name -> Component (already reset)
    times : ndarray
        Sample times ``t_0 .. t_n`` (stamp-quantised, as the graph sees them).
    record : sequence of topic keys
        Ports copied out every sample.
    prune : bool
        Evaluate only :func:`needed_blocks` of ``record`` (the recorded outputs
        are unchanged; pruned blocks' state and ports are left untouched).
    schedule : Schedule, optional
        The diagram's rates (default: :meth:`Diagram.schedule` of the base dt,
        :func:`base_dt`, resolved on ``components``).
    """

    def __init__(self, diagram: Diagram, components: Mapping[str, Component],
                 times: np.ndarray, record: Sequence[str] = (), prune: bool = False,
                 schedule: Schedule | None = None):
        missing = [b.name for b in diagram.blocks if b.name not in components]
        if missing:
            raise KeyError(f"no component for block(s) {missing}")
        for b in diagram.blocks:
            c = components[b.name]
            if tuple(c.INPUTS) != b.inputs or tuple(c.OUTPUTS) != b.outputs or \
                    tuple(c.UPDATE_INPUTS) != b.update_inputs:
                raise ValueError(f"component {type(c).__name__} ports {c.ports()} do not match "
                                 f"block {b.name} of diagram {diagram.name}")
        self.diagram = diagram
        self.components = components
        self.times = np.ascontiguousarray(times, dtype=np.float64)
        self.schedule = schedule or diagram.schedule(base_dt(diagram, components, self.times),
                                                     components)
        self.record = tuple(record)
        self.blocks = needed_blocks(diagram, self.record) if prune else diagram.names
        self.order = _blocks(diagram, self.blocks)
        self.ports = {k: port(k) for k in diagram.vector_topics}
        self.interpreted = jit_disabled()
        self._run = None if self.interpreted else \
            compile_loop(diagram, components, self.record, None if not prune else self.blocks)
        self._recordable = tuple(k for b in self.order for k in b.outputs)
        self._skip = {k: np.empty((0, len(TOPICS[k].channels))) for k in self._recordable}
        self.k = 0  # next sample to compute

    @property
    def last(self) -> int:
        return len(self.times) - 1

    def run_chunk(self, n_samples: int) -> Dict[str, np.ndarray]:
        """Compute up to ``n_samples`` further samples; return their recorded ports.

        The last sample's outputs are computed but the plant is not advanced
        past it (as in the graph, which publishes ``t_n`` and stops).
        """
        k0 = self.k
        k1 = min(k0 + int(n_samples), len(self.times))
        rec = {k: np.empty((k1 - k0, len(TOPICS[k].channels))) for k in self.record}
        if k1 <= k0:
            return rec
        if self.interpreted:
            n = _python_loop(self.order, self.components, self.ports, self.times, k0, k1, self.last, rec,
                             self.schedule)
            self.k = k0 + n
            return {k: v[:n] for k, v in rec.items()}
        args = [self.times, k0, k1, self.last]
        args += [self.schedule.ratio(b.name) for b in self.order if b.period != 1]
        for b in self.order:
            args += list(self.components[b.name].arrays())
        args += [self.ports[k] for k in self.diagram.vector_topics]
        args += [rec.get(k, self._skip[k]) for k in self._recordable]
        n = self._run(*args)
        self.k = k0 + n
        return {k: v[:n] for k, v in rec.items()}

    @property
    def done(self) -> bool:
        return self.k > self.last


def _python_loop(order, components, ports, times, k0, k1, last, rec, schedule: Schedule) -> int:
    """Samples ``k0..k1-1`` one kernel call at a time (the generated loop, in Python)."""
    n = 0
    ratios = {b.name: schedule.ratio(b.name) for b in order}
    for k in range(k0, k1):
        t = float(times[k])
        for b in order:
            if k % ratios[b.name]:
                continue  # not its sample: its outputs are held
            c = components[b.name]
            c.output_kernel(t, *c.arrays(), *(ports[x] for x in (*b.inputs, *b.outputs)))
        for key, arr in rec.items():
            arr[n] = ports[key]
        n += 1
        if k == last:
            break
        for b in order:
            if b.update_inputs:
                c = components[b.name]
                c.update_kernel(t, *c.arrays(), *(ports[x] for x in b.update_inputs))
    return n


def step_by_step(diagram: Diagram, components: Mapping[str, Component], times: np.ndarray,
                 record: Sequence[str], schedule: Schedule | None = None) -> Dict[str, np.ndarray]:
    """The same loop in Python, one kernel call at a time (the reference of the fused loop).

    This is what a graph of nodes does: each call is one node's step on one
    message.  Used by the tests to show fused == step-by-step bit for bit.
    """
    ports = {k: port(k) for k in diagram.vector_topics}
    out = {k: np.empty((len(times), len(TOPICS[k].channels))) for k in record}
    sched = schedule or diagram.schedule(base_dt(diagram, components, times), components)
    _python_loop(diagram.order(), components, ports, times, 0, len(times), len(times) - 1, out, sched)
    return out
