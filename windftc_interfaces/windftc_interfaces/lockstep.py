"""Lockstep input sets at the diagram's rates (ROS-free; used by every node kind).

A node of block ``B`` steps sample ``t_k`` once it has, for each input, either
the message stamped ``t_k`` or, for an input whose producer does not step at
``k`` (a 100 Hz block read at 5 kHz), the value it holds: the last message
stamped at or before ``t_k`` (zero-order hold, as the fused loop's port buffer
holds it).  Which inputs are waited for at which sample comes from the
diagram's :class:`~windftc_interfaces.diagram.Schedule`; samples are counted
from ``t = 0`` in base periods, ``k = round(t / dt)``, as the fused loop
counts them.  A block slower than the base rate steps on its own samples
(``k % n == 0``) only: a message of any other sample is not its business and
is dropped on arrival.
"""
from __future__ import annotations

from typing import Dict, List, Mapping, Optional, Sequence, Tuple


class InputSets:
    """Pending input messages of one block, by stamp (see the module docstring).

    Parameters
    ----------
    keys : contract keys of the inputs, in the order :meth:`pop` returns them.
    base_ns : the diagram's base sample time (ns).
    ratio : the block's schedule ratio (it steps on ``k % ratio == 0``).
    input_ratios : per key, its producer's ratio (default 1: every sample).
    """

    def __init__(self, keys: Sequence[str], base_ns: int, ratio: int = 1,
                 input_ratios: Optional[Mapping[str, int]] = None):
        self.keys = tuple(keys)
        self.base_ns = int(base_ns)
        self.ratio = int(ratio)
        self.in_ratio = {k: int((input_ratios or {}).get(k, 1)) for k in self.keys}
        self.pending: Dict[str, Dict[int, object]] = {k: {} for k in self.keys}
        # inputs that are not waited for on some of the block's samples: held between messages
        self._holdable = tuple(k for k in self.keys if self.in_ratio[k] > self.ratio)
        self.held: Dict[str, Tuple[int, object]] = {}
        #: messages dropped because their sample is not one of the block's
        self.not_own = 0

    def sample(self, ns: int) -> int:
        return (int(ns) + self.base_ns // 2) // self.base_ns

    def own(self, ns: int) -> bool:
        """Does the block step at the sample stamped ``ns``?"""
        return self.ratio == 1 or self.sample(ns) % self.ratio == 0

    def required(self, ns: int) -> Tuple[str, ...]:
        """Inputs whose message stamped ``ns`` is waited for (the others are held)."""
        if not self._holdable:
            return self.keys
        k = self.sample(ns)
        return tuple(key for key in self.keys if k % self.in_ratio[key] == 0)

    def offer(self, key: str, ns: int, values) -> bool:
        """File a message; False (and dropped) if its sample is not one of the block's."""
        if not self.own(ns):
            self.not_own += 1
            return False
        self.pending[key][int(ns)] = values
        return True

    def _held_at(self, key: str, ns: int):
        """The value input ``key`` holds at ``ns``: its latest message at or before ``ns``."""
        p = self.pending[key]
        best = max((s for s in p if s <= ns), default=None)
        if best is not None and (key not in self.held or self.held[key][0] < best):
            return best, p[best]
        return self.held.get(key)

    def complete(self, ns: int) -> bool:
        req = self.required(ns)
        for key in self.keys:
            if key in req:
                if ns not in self.pending[key]:
                    return False
            elif self._held_at(key, ns) is None:
                return False
        return True

    def take(self, ns: int) -> Optional[List[object]]:
        """The input set of sample ``ns`` if complete (consumed; older messages dropped), else None."""
        if not self.complete(ns):
            return None
        req = self.required(ns)
        vals: List[object] = []
        for key in self.keys:
            p = self.pending[key]
            if key in req:
                v = p.pop(ns)
                if key in self._holdable:
                    self.held[key] = (ns, v)
            else:
                h = self._held_at(key, ns)
                self.held[key] = h
                v = h[1]
            vals.append(v)
            for old in [s for s in p if s <= ns]:  # older partial sets can never complete
                del p[old]
        return vals

    def pop(self) -> Optional[Tuple[int, List[object]]]:
        """The earliest complete input set ``(ns, values)`` (consumed), or None."""
        stamps = set()
        for p in self.pending.values():
            stamps.update(p)
        for ns in sorted(stamps):
            vals = self.take(ns)
            if vals is not None:
                return ns, vals
        return None

    def clear(self) -> None:
        for p in self.pending.values():
            p.clear()
        self.held.clear()


__all__ = ["InputSets"]
