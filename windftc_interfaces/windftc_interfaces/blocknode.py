"""Run any block of a declared diagram as a ROS 2 node.

A :class:`BlockNode` builds the block's component with the block's factory
(exactly as the in-process loop does), subscribes to every input port,
and steps once a complete set of inputs stamped with the same sample time
``t_k`` has arrived; it then publishes every output stamped ``t_k``.  That is
the lockstep protocol of the graph: the plant publishes ``t_k``, every block
answers ``t_k``, and the plant advances once its update inputs are in.

* A repeated sample (a re-send after a loss) republishes the cached outputs
  without stepping again; an older one is ignored; so the component's state
  is the in-process state whatever the middleware does.
* Inputs go through the contract checks of :class:`~.rosio.VectorInput`; a
  rejected message never fills a slot.
* Parameters are declared from the component's schema (``SCHEMA``) with
  their ranges; ``ros2 param set`` on a live parameter applies on the next
  step (:meth:`Component.set_param`), anything else is refused with a reason.

New blocks (chapter 5/6 controllers, observers, diagnosers) need no node code
of their own: their console script is ``main = block_main("<block name>")``.
"""
from __future__ import annotations

from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .component import as_array
from .rosio import VectorInput, VectorOutput, WindftcNode, declare_schema, spin_node


class BlockNode(WindftcNode):
    """One diagram block as a node (see the module docstring).

    Parameters
    ----------
    block_name : str
        Name of the block in the scenario's diagram (also the node name).
    """

    def __init__(self, block_name: str, **kwargs):
        super().__init__(block_name, **kwargs)
        from windftc_faults.scenario import load_scenario

        from .diagram import build_component, diagram

        scenario = self.declare_parameter("scenario", "thesis_ch4").value
        sc = load_scenario(scenario)
        self.scenario = sc
        self.block = diagram(sc.diagram).block(block_name)
        probe = build_component(self.block, sc)
        self.schema = getattr(probe, "SCHEMA", None)
        values = {}
        if self.schema is not None:
            current = probe.effective_params()
            values = declare_schema(self, self.schema, {k: v for k, v in current.items()
                                                        if k in self.schema})
        self.component = build_component(self.block, sc, **self._factory_overrides(values))
        self.component.reset()
        self.outputs = [VectorOutput(self, k) for k in self.block.outputs]
        expect = self.declare_parameter("expect_subscribers", [0] * len(self.outputs)).value
        self._expect = [int(n) for n in expect] + [0] * (len(self.outputs) - len(expect))
        self._ready = False
        self._pending: Dict[str, Dict[int, Tuple[float, ...]]] = {k: {} for k in self.block.inputs}
        self._last_ns: Optional[int] = None
        self._cache: Optional[Tuple[float, List[np.ndarray]]] = None
        self.stale = 0
        self.steps = 0
        self.inputs = {k: VectorInput(self, k, self._make_cb(k)) for k in self.block.inputs}
        for vin in self.inputs.values():  # stamps advance by the run's dt (StampGuard)
            vin.guard.widen(sc.dt)
        self._ready_timer = self.create_timer(0.01, self._check_ready)
        self.add_on_set_parameters_callback(self._on_set)
        self.get_logger().info(f"block {block_name} of diagram {sc.diagram}: "
                               f"{', '.join(self.block.inputs)} -> {', '.join(self.block.outputs)}")

    # ---------------------------------------------------------------- params
    def _factory_overrides(self, values: dict) -> dict:
        """Node parameters -> factory keyword arguments (override in a subclass)."""
        return {}

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult

        if self.schema is None:
            return SetParametersResult(successful=True)
        for p in params:
            if p.name not in self.schema:
                continue
            par = self.schema[p.name]
            if not par.live:
                return SetParametersResult(successful=False, reason=f"{p.name} is read-only: "
                                           f"{par.read_only_reason or 'fixed at start'}")
            problem = par.check(p.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
        for p in params:
            if p.name in self.schema and self.schema[p.name].kind != "str":
                self.component.set_param(p.name, self.schema[p.name].si(p.value))
        return SetParametersResult(successful=True)

    # ---------------------------------------------------------------- stepping
    def _check_ready(self) -> bool:
        if not self._ready and all(o.pub.get_subscription_count() >= n
                                   for o, n in zip(self.outputs, self._expect)):
            self._ready = True
            self._ready_timer.cancel()
            self._try_step()
        return self._ready

    def _make_cb(self, key: str) -> Callable:
        pending = self._pending[key]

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
            pending[ns] = values
            self._try_step()
        return cb

    def input_resynced(self, vin, ns: int) -> None:
        # A new timeline on one input (StampGuard): forget the last stamp and the
        # partial sets of the old one, or every later sample would be 'stale'.
        self._last_ns, self._cache = None, None
        for p in self._pending.values():
            p.clear()

    def _try_step(self) -> None:
        if not self._ready:
            return
        while True:
            common = set.intersection(*(set(p) for p in self._pending.values())) if self._pending else set()
            if not common:
                return
            ns = min(common)
            vals = [self._pending[k].pop(ns) for k in self.block.inputs]
            for p in self._pending.values():  # older partial sets can never complete
                for old in [s for s in p if s < ns]:
                    del p[old]
            t = ns * 1e-9
            outs = [o.copy() for o in self.component.step(t, *(as_array(v) for v in vals))]
            self._last_ns = ns
            self._cache = (t, outs)
            self.steps += 1
            self._publish(t, outs)

    def _publish(self, t: float, outs) -> None:
        for o, v in zip(self.outputs, outs):
            o.publish(t, v)

    def diagnostic_values(self) -> Dict[str, str]:
        return {"steps": str(self.steps), "stale samples ignored": str(self.stale)}


def block_main(block_name: str, cls=BlockNode) -> Callable[..., int]:
    """A console-script ``main`` running block ``block_name`` of the scenario's diagram."""

    def main(args=None) -> int:
        return spin_node(lambda: cls(block_name), args)

    main.__doc__ = f"Run the diagram block {block_name!r} as a node."
    return main
