"""The one node kind: any block of a declared diagram as a ROS 2 node.

A :class:`BlockNode` builds the block's component with the block's factory
(exactly as the in-process loop does), subscribes to every input port, and
steps once a complete set of inputs stamped with the same sample time
``t_k`` has arrived; it then publishes every output stamped ``t_k``.  That
is the lockstep protocol of the graph: the plant publishes ``t_k``, every
block answers ``t_k``, and the plant advances once its update inputs are in.

* A repeated sample (a re-send after a loss) republishes the cached outputs
  without stepping again; an older one is ignored; so the component's state
  is the in-process state whatever the middleware does.
* **Rates** (:meth:`~.diagram.Diagram.schedule`): a block slower than the
  base rate (ratio ``n``) steps only on its own samples ``k % n == 0`` and
  drops every other message on arrival; an input from a slower block is
  waited for only on the samples its producer steps, its last value held in
  between (:class:`~.lockstep.InputSets`), exactly as the fused loop holds it.
* Time is the inputs' stamp.  The component steps once per own period of
  stamp time: a sample less than half a period after the last step is not
  stepped (a burst integrates nothing extra) and a gap of ``n`` periods steps
  it ``n`` times on the held inputs (up to ``max_catch_up``; a longer gap
  re-anchors).  In lockstep every sample is one period after the last.
* Inputs go through the contract checks of :class:`~.rosio.VectorInput`; a
  rejected message never fills a slot.
* **One parameter path** (:class:`~.blockparams.BlockParameters`, shared with
  the plant node): every schema parameter once, under one name, with its
  range and unit; a start-up value goes to the block's factory and is checked
  to arrive in the kernel; ``ros2 param set`` on a live parameter applies on
  the next step, a read-only one is refused with its reason.
* A component with ``parse_command(text, t)`` (the fault injector) takes
  live commands on ``/windftc/faults/command``.
* On ``/windftc/run/status`` ``done`` the node exits (``exit_on_done``).

Every executable is ``main = block_main("<diagram>", "<block>")``; started
bare it runs its diagram's default scenario (:attr:`Diagram.default_scenario`).
"""
from __future__ import annotations

import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .blockparams import BlockParameters
from .component import as_array
from .contract import TOPICS
from .lockstep import InputSets
from .rosio import (HopTimer, VectorInput, VectorOutput, WindftcNode, qos_profile,
                    spin_node)


class BlockNode(WindftcNode):
    """One diagram block as a node (see the module docstring).

    Parameters
    ----------
    block_name : str
        Name of the block in the scenario's diagram (also the node name).
    diagram_name : str, optional
        The diagram the executable belongs to; its default scenario is the
        ``scenario`` parameter's default.
    """

    def __init__(self, block_name: str, diagram_name: str = "ch4", **kwargs):
        super().__init__(block_name, **kwargs)
        from windftc_interfaces.scenario import load_scenario

        from .config import ConfigError
        from .diagram import diagram

        home = diagram(diagram_name)
        scenario = self.declare_fixed("scenario", home.default_scenario, "scenario name or file")
        sc = load_scenario(scenario)
        self.scenario = sc
        try:
            self.block = diagram(sc.diagram).block(block_name)
        except KeyError:
            raise ConfigError(sc.source or sc.name, "diagram",
                              f"diagram {sc.diagram!r} has no block {block_name!r} "
                              f"(its blocks: {', '.join(diagram(sc.diagram).names)})") from None
        self.parameters = BlockParameters(self, self.block, sc,
                                          now=lambda: (self._last_ns or 0) * 1e-9)
        self.schema = self.parameters.schema
        self.component = self.parameters.component
        self.component.reset()
        dia = diagram(sc.diagram)
        self.schedule = dia.schedule(sc.dt, {block_name: self.component}, scenario=sc)
        base_ns = int(round(float(sc.dt) * 1e9))
        self.ratio = self.schedule.ratio(block_name)
        self.period_ns = self.ratio * base_ns
        self.max_catch_up = int(self.declare_fixed(
            "max_catch_up", 50, "most missed samples answered at once after a gap in the input"))
        self.warm_up()
        # Output publishers only after the warm-up compiled the kernels: a graph waiting
        # for them (recorder, wall-clock plant) then never starts before the block can answer.
        self.outputs = [VectorOutput(self, k) for k in self.block.outputs]
        expect = self.declare_fixed("expect_subscribers", [0] * len(self.outputs),
                                    "subscribers per output to wait for before the first step")
        self._expect = [int(n) for n in expect] + [0] * (len(self.outputs) - len(expect))
        self._ready = False
        self._stopping = False
        self._sets = InputSets(self.block.inputs, base_ns, self.ratio,
                               {k: self.schedule.topic_ratio(k) for k in self.block.inputs})
        self._last_ns: Optional[int] = None
        self._step_ns: Optional[int] = None
        self._cache: Optional[Tuple[float, List[np.ndarray]]] = None
        self.stale = self.decimated = self.caught_up = self.steps = self.commands = 0
        self.timer = HopTimer()
        self.inputs = {k: VectorInput(self, k, self._make_cb(k)) for k in self.block.inputs}
        for key, vin in self.inputs.items():
            # stamps advance by the producer's period, or by this block's own where only its
            # samples are sent (a container's fast port, read here at 100 Hz) (StampGuard)
            vin.guard.widen(sc.dt * max(self.schedule.topic_ratio(key), self.ratio))
        self._ready_timer = self.create_timer(0.01, self._check_ready)
        self.add_on_set_parameters_callback(self.parameters.on_set)
        from std_msgs.msg import String

        if hasattr(self.component, "parse_command"):
            self.create_subscription(String, TOPICS["fault_command"].name, self._on_command,
                                     qos_profile(TOPICS["fault_command"].qos))
        if bool(self.declare_fixed("exit_on_done", True, "exit when the plant says 'done'")):
            self.create_subscription(String, TOPICS["run_status"].name, self._on_status,
                                     qos_profile(TOPICS["run_status"].qos))
        sel = ", ".join(f"{k}={v}" for k, v in self.component.selections().items())
        self.get_logger().info(f"block {block_name} of diagram {sc.diagram} (scenario {sc.name}"
                               f"{', ' + sel if sel else ''}): {', '.join(self.block.inputs) or '-'}"
                               f" -> {', '.join(self.block.outputs)}")

    def _on_command(self, msg) -> None:
        t = (self._last_ns or 0) * 1e-9
        try:
            reply = self.component.parse_command(msg.data, t)
            self.commands += 1
            self.get_logger().info(f"t={t:.2f}: {reply}")
        except ValueError as exc:
            self.rejects.reject(TOPICS["fault_command"].name, str(exc))
            self.get_logger().warning(f"rejected command {msg.data!r}: {exc}")

    def _on_status(self, msg) -> None:
        # Only a run this node took part in: the status is latched, so a node started
        # while a finished plant is still up would otherwise get its 'done' and leave.
        if msg.data.startswith("done") and self._last_ns is not None and not self._stopping:
            # the run is over: step nothing more (a straggler's answer could block on a reader
            # that is gone) and leave once the last outputs are out
            self._stopping = True
            self.get_logger().info(f"run status '{msg.data}': stopping")
            from .fastspin import request_stop

            self.create_timer(0.5, request_stop)  # let the last outputs leave first

    # ---------------------------------------------------------------- stepping
    def warm_up(self) -> None:
        """Step once on plausible inputs and restore the arrays: compiles the kernels.

        Compiling on the first real message (seconds with a cold numba cache)
        stalled the first samples; the state is put back exactly, so the run is
        unchanged (lockstep stays bit-identical to in-process).
        """
        comp = self.component
        saved = [a.copy() for a in comp.arrays()]
        ins = [np.array([0.0 if c.low <= 0.0 <= c.high else float(c.low) for c in TOPICS[k].channels])
               for k in self.block.inputs]
        try:
            comp.step(0.0, *ins)
        except Exception as exc:  # an optimisation only: never fail start-up on it
            self.get_logger().warning(f"kernel warm-up skipped: {exc}")
        finally:
            for a, v in zip(comp.arrays(), saved):
                a[...] = v

    def vector_inputs(self):
        return list(self.inputs.values())

    def _check_ready(self) -> bool:
        if not self._ready and all(o.pub.get_subscription_count() >= n
                                   for o, n in zip(self.outputs, self._expect)):
            self._ready = True
            self._ready_timer.cancel()
            self._try_step()
        return self._ready

    def _make_cb(self, key: str) -> Callable:
        offer = self._sets.offer

        def cb(t, values, ok):
            if not ok or values is None:
                return  # rejected (counted by VectorInput): fills no slot
            ns = int(round(t * 1e9))
            if self._last_ns is not None and ns <= self._last_ns:
                if ns == self._last_ns and self._cache is not None:
                    self._publish(*self._cache)  # a re-send: answer from the cache
                else:
                    self.stale += 1
                return
            if offer(key, ns, values):  # else: not one of this block's samples
                self._try_step()
        return cb

    def input_resynced(self, vin, ns: int) -> None:
        # A new timeline on one input (StampGuard): forget the last stamp and the
        # partial sets and the stepping anchor of the old one, or every later sample
        # would be 'stale' (or 'not due yet').
        self._last_ns, self._step_ns, self._cache = None, None, None
        self._sets.clear()

    def _try_step(self) -> None:
        if not self._ready or self._stopping:
            return
        while True:
            got = self._sets.pop()
            if got is None:
                return
            ns, vals = got
            self._step_at(ns, [as_array(v) for v in vals])

    def _step_at(self, ns: int, vals: List[np.ndarray]) -> None:
        steps, per = 1, self.period_ns
        if self._step_ns is not None:
            steps = (2 * (ns - self._step_ns) + per) // (2 * per)  # nearest whole number of periods
            if steps < 1:
                self.decimated += 1  # a burst: not due yet, nothing integrated
                return
            if steps > self.max_catch_up:
                steps, self._step_ns = 1, ns
            else:
                self._step_ns += steps * per
        else:
            self._step_ns = ns
        c0 = time.perf_counter()
        if steps > 1:  # a gap: integrate the held inputs over every missed period
            self.caught_up += steps - 1
            for j in range(steps - 1, 0, -1):
                self.component.step((ns - j * per) * 1e-9, *vals)
        t = ns * 1e-9
        outs = [np.array(o, dtype=np.float64) for o in self.component.step(t, *vals)]  # copies
        c1 = time.perf_counter()
        self._last_ns = ns
        self._cache = (t, outs)
        self.steps += 1
        self._publish(t, outs)
        c2 = time.perf_counter()
        first = next(iter(self.inputs.values()), None)
        info = getattr(first.sub, "windftc_info", None) if first is not None else None
        lat = (info["received_timestamp"] - info["source_timestamp"]) * 1e-3 if info else float("nan")
        self.timer.add(lat, (c1 - c0) * 1e6, (c2 - c1) * 1e6)

    def _publish(self, t: float, outs) -> None:
        for o, v in zip(self.outputs, outs):
            o.publish(t, v)
        self.last_output_wall = time.monotonic()

    def diagnostic_values(self) -> Dict[str, str]:
        out = {"input topic": ", ".join(i.name for i in self.inputs.values()),
               "steps": str(self.steps), "stale samples ignored": str(self.stale),
               "burst samples not stepped": str(self.decimated),
               "periods caught up": str(self.caught_up), **self.timer.summary()}
        if self.ratio != 1:
            out["period"] = f"{self.period_ns * 1e-9:g} s ({self.ratio} samples)"
            out["samples of other rates dropped"] = str(self._sets.not_own)
        if hasattr(self.component, "parse_command"):
            out["live commands"] = str(self.commands)
        return out


def block_main(diagram_name: str, block_name: str, cls=BlockNode) -> Callable[..., int]:
    """A console-script ``main`` running block ``block_name`` (default scenario: ``diagram_name``'s)."""

    def main(args=None) -> int:
        return spin_node(lambda: cls(block_name, diagram_name), args)

    main.__doc__ = f"Run block {block_name!r} of diagram {diagram_name!r} (or of the scenario's) as a node."
    return main
