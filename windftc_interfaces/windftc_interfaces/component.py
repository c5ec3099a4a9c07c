"""The component protocol: ports by contract key, array state, compiled steps.

In the spirit of Drake's systems framework, a component declares what it
reads and writes and keeps its state in arrays; wiring is the separate
:mod:`.diagram`.  Every component of windftc (plant, fault injector,
observers, controllers) is a :class:`Component`:

* ``INPUTS`` / ``OUTPUTS``: contract topic keys (:data:`.contract.TOPICS`);
  each port is a 1-D ``float64`` array in the topic's channel order.
* ``arrays()``: the tuple of NumPy arrays that *are* the component: its
  ``state`` vector first, its packed ``params`` vector
  (:meth:`.schema.ParamSchema.pack`) second, then any tables it needs (noise,
  wind, fault windows, memory weights).  ``reset()`` rewrites them in place,
  so a compiled loop holding them sees the reset.
* ``output_kernel``: a numba-compiled function
  ``output_kernel(t, *arrays, *inputs, *outputs) -> None`` that computes the
  outputs of sample ``t`` (and, for controllers and observers, advances their
  discrete state: the step *is* the output computation).
* ``update_kernel`` (plants only, ``None`` elsewhere):
  ``update_kernel(t, *arrays, *update_inputs) -> None`` integrates the
  continuous state from ``t`` to ``t + dt`` with ``UPDATE_INPUTS`` held.
  A plant's outputs depend on its state only (no direct feedthrough), which
  is what lets the diagram close the loop.

The same kernels run unchanged under a ROS node (one call per message) and
inside the fused in-process loop (:mod:`windftc_interfaces.fused`); since they are
compiled without ``fastmath`` both compute bit-identical numbers.

This module imports NumPy only; kernels live in the packages that own the
physics and import numba there.
"""
from __future__ import annotations

from typing import Any, ClassVar, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from .contract import TOPICS
from .schema import ParamSchema


def port(key: str) -> np.ndarray:
    """A zeroed buffer for one sample of topic ``key``."""
    return np.zeros(len(TOPICS[key].channels), dtype=np.float64)


class Component:
    """Base of every compiled component (see the module docstring).

    Subclasses set the class attributes and implement :meth:`arrays` and
    :meth:`reset`; they get :meth:`step` / :meth:`update` for free.
    """

    #: Node / component name in the diagram (``plant``, ``pitch_controller``).
    NAME: ClassVar[str] = ""
    INPUTS: ClassVar[Tuple[str, ...]] = ()
    OUTPUTS: ClassVar[Tuple[str, ...]] = ()
    UPDATE_INPUTS: ClassVar[Tuple[str, ...]] = ()
    #: Output buffer lengths of a core without contract ports (a block wraps it); by
    #: default each buffer has its ``OUTPUTS`` topic's channel count.
    OUTPUT_SIZES: ClassVar[Tuple[int, ...]] = ()
    #: The parameter schema of the component (one entry per parameter).
    SCHEMA: ClassVar[Optional[ParamSchema]] = None

    output_kernel: Any = None
    update_kernel: Any = None

    # ----------------------------------------------------------- to implement
    def arrays(self) -> Tuple[np.ndarray, ...]:
        """``(state, params, *tables)``: what the kernels receive after ``t``."""
        raise NotImplementedError

    def reset(self) -> None:
        """Rewrite :meth:`arrays` in place to the initial state."""
        raise NotImplementedError

    # ----------------------------------------------------------- provided
    def _buffers(self) -> Tuple[np.ndarray, ...]:
        bufs = getattr(self, "_out_buffers", None)
        if bufs is None:
            bufs = (tuple(np.zeros(n) for n in self.OUTPUT_SIZES) if self.OUTPUT_SIZES
                    else tuple(port(k) for k in self.OUTPUTS))
            self._out_buffers = bufs
        return bufs

    def step(self, t: float, *inputs: np.ndarray) -> Tuple[np.ndarray, ...]:
        """Outputs of sample ``t`` from the input arrays (one per ``INPUTS`` key).

        Returns the component's own output buffers: copy them if you keep them
        past the next call.
        """
        outs = self._buffers()
        self.output_kernel(float(t), *self.arrays(), *inputs, *outs)
        return outs

    def update(self, t: float, *inputs: np.ndarray) -> None:
        """Advance the continuous state from ``t`` to ``t + dt`` (plants only)."""
        if self.update_kernel is None:
            raise TypeError(f"{type(self).__name__} has no continuous state")
        self.update_kernel(float(t), *self.arrays(), *inputs)

    @property
    def params(self) -> np.ndarray:
        """The packed parameter vector (``arrays()[1]``); writing it changes the next step."""
        return self.arrays()[1]

    def set_param(self, name: str, value_si: float) -> None:
        """Change one numeric parameter (SI) for the next step."""
        if self.SCHEMA is None:
            raise KeyError(name)
        self.params[self.SCHEMA.index(name)] = float(value_si)

    def effective_params(self) -> Dict[str, Any]:
        """The numeric parameters in effect, in file units (what a run records)."""
        if self.SCHEMA is None:
            return {}
        p = self.params
        out: Dict[str, Any] = {}
        for i, name in enumerate(self.SCHEMA.numeric):
            par = self.SCHEMA[name]
            v = par.from_si(float(p[i]))
            out[name] = int(v) if par.kind == "int" else (bool(v) if par.kind == "bool" else v)
        return out

    def selections(self) -> Dict[str, str]:
        """The choices the scenario made for this block (law, observer kind, ...), by name.

        A block node shows them as read-only string parameters and passes a
        start-up value to the block's factory under the same name.
        """
        return {}

    @classmethod
    def ports(cls) -> Dict[str, Tuple[str, ...]]:
        return {"inputs": cls.INPUTS, "outputs": cls.OUTPUTS, "update_inputs": cls.UPDATE_INPUTS}


def block_values(component: Component) -> Dict[str, Any]:
    """Every schema parameter of ``component`` (file units, grouped ones flattened) and its selections.

    The names a block node declares and a factory takes as keyword arguments.
    """
    vals: Dict[str, Any] = {}
    for k, v in component.effective_params().items():
        if isinstance(v, Mapping):
            vals.update(v)  # grouped values (the pitch law's gains)
        else:
            vals[k] = v
    vals.update(component.selections())
    return vals


def as_array(values: Sequence[float]) -> np.ndarray:
    """A float64 copy of ``values`` (tuples from the CDR decoder, lists from tests)."""
    return np.array(values, dtype=np.float64)
