"""One schema entry per parameter: unit, range, default, doc — said once.

A component declares its parameters as a :class:`ParamSchema` of
:class:`Param` entries.  That one declaration feeds

* YAML validation (:meth:`ParamSchema.fields`, :func:`windftc_interfaces.config.validate`),
* scenario overrides (the same fields, same ranges),
* the ROS ``ParameterDescriptor`` of each node parameter
  (:meth:`Param.descriptor`, turned into an rclpy object by :mod:`.rosio`),
* the search bounds of ``windftc tune`` (:meth:`ParamSchema.bounds`),
* the generated parameter tables of the docs (:meth:`ParamSchema.markdown`),
* the packed ``float64`` parameter vector a compiled step reads
  (:meth:`ParamSchema.pack`).

Units
-----
A parameter has an SI ``unit`` (what the compiled core computes with) and,
where the thesis states the value in other units (degrees), a ``file_unit``
with the ``scale`` that converts a file value to SI: ``si = file * scale``.
Files, scenario overrides and ROS parameters carry *file* units (the numbers
of the thesis' tables); :meth:`ParamSchema.to_si` converts exactly once.
Ranges (``low``/``high``) are in file units, the units a user types.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Dict, Iterable, Iterator, Mapping, Optional, Sequence, Tuple

import numpy as np

from .config import ConfigError, Field

_KINDS = ("float", "int", "bool", "str")


@dataclass(frozen=True)
class Param:
    """One parameter of a component.

    Parameters
    ----------
    name : str
        Key in files, scenarios and ROS (``kp``, ``omega_n``).
    default : float, int, bool or str
        Default in file units.
    unit : str
        SI unit of the value the core sees.
    doc : str
        One line: what it is (and the seed equation it belongs to).
    low, high : float
        Accepted range, in file units (inclusive).
    file_unit : str, optional
        Unit of files/ROS/scenarios when it differs from ``unit`` (e.g. ``deg``).
    scale : float
        ``si = file_value * scale``.
    kind : {'float', 'int', 'bool', 'str'}
    choices : sequence, optional
        Allowed values (``str``/``int`` kinds).
    live : bool
        May change while a node runs (``ros2 param set`` applies it on the next
        step).  ``False`` makes the ROS parameter read-only.
    read_only_reason : str
        Why a parameter cannot change live (shown in the descriptor).
    tune : tuple of float, optional
        Search interval of ``windftc tune`` in file units (defaults to the range).
    tune_why : str
        Why ``tune`` is narrower than the range (said once, shown by the tuner).
    """

    name: str
    default: Any
    unit: str = "1"
    doc: str = ""
    low: float = -math.inf
    high: float = math.inf
    file_unit: Optional[str] = None
    scale: float = 1.0
    kind: str = "float"
    choices: Optional[Tuple[Any, ...]] = None
    live: bool = True
    read_only_reason: str = ""
    tune: Optional[Tuple[float, float]] = None
    tune_why: str = ""

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise TypeError(f"{self.name}: unknown kind {self.kind!r}")
        if self.kind in ("float", "int"):
            d = float(self.default)
            if not (self.low <= d <= self.high):
                raise ValueError(f"{self.name}: default {d:g} outside [{self.low:g}, {self.high:g}]")
        if self.choices is not None and self.default not in self.choices:
            raise ValueError(f"{self.name}: default {self.default!r} not in {self.choices}")

    # ------------------------------------------------------------- views
    @property
    def shown_unit(self) -> str:
        """The unit a user types (file unit if any, else SI)."""
        return self.file_unit or self.unit

    def field(self, required: bool = False) -> Field:
        """The :class:`~windftc_interfaces.config.Field` validating this key in a file."""
        return Field(self.kind, required=required, default=None if required else self.default,
                     low=self.low, high=self.high, choices=self.choices, doc=self.doc,
                     unit=self.shown_unit if self.kind in ("float", "int") else "")

    def check(self, value: Any) -> Optional[str]:
        """``None`` if ``value`` (file units) is acceptable, else the reason (names the range)."""
        if self.kind in ("float", "int"):
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                return f"{self.name}: expected a number, got {value!r}"
            x = float(value)
            if not math.isfinite(x):
                return f"{self.name}: must be finite, got {value!r}"
            if self.kind == "int" and x != int(x):
                return f"{self.name}: expected an integer, got {value!r}"
            if not (self.low <= x <= self.high):
                return (f"{self.name}={x:g} {self.shown_unit} outside "
                        f"[{self.low:g}, {self.high:g}] {self.shown_unit}")
        elif self.kind == "bool" and not isinstance(value, bool):
            return f"{self.name}: expected true/false, got {value!r}"
        elif self.kind == "str" and not isinstance(value, str):
            return f"{self.name}: expected a string, got {value!r}"
        if self.choices is not None and value not in self.choices:
            return f"{self.name}: {value!r} not one of {list(self.choices)}"
        return None

    def si(self, value: Any) -> Any:
        """File units -> SI."""
        if self.kind == "float":
            return float(value) * self.scale
        if self.kind == "int":
            return int(value)
        return value

    def from_si(self, value: Any) -> Any:
        """SI -> file units."""
        if self.kind == "float":
            return float(value) / self.scale
        return value

    def descriptor(self) -> Dict[str, Any]:
        """ROS-free ``ParameterDescriptor`` content (see ``rosio.descriptor``)."""
        d: Dict[str, Any] = {
            "description": f"{self.doc} [{self.shown_unit}]",
            "read_only": not self.live,
        }
        if not self.live and self.read_only_reason:
            d["additional_constraints"] = f"read-only: {self.read_only_reason}"
        elif self.choices is not None:
            d["additional_constraints"] = f"one of {', '.join(map(str, self.choices))}"
        if self.kind == "float" and math.isfinite(self.low) and math.isfinite(self.high):
            d["floating_point_range"] = (float(self.low), float(self.high))
        elif self.kind == "int" and math.isfinite(self.low) and math.isfinite(self.high):
            d["integer_range"] = (int(self.low), int(self.high))
        return d

    def bounds(self) -> Tuple[float, float]:
        """Search interval of ``windftc tune`` in file units."""
        return self.tune if self.tune is not None else (float(self.low), float(self.high))

    def with_(self, **changes) -> "Param":
        return replace(self, **changes)


class ParamSchema(Mapping[str, Param]):
    """An ordered set of :class:`Param` (the order of the packed vector)."""

    def __init__(self, params: Iterable[Param], name: str = ""):
        self._p: Dict[str, Param] = {}
        for p in params:
            if p.name in self._p:
                raise ValueError(f"{name}: parameter {p.name!r} declared twice")
            self._p[p.name] = p
        self.name = name

    def __getitem__(self, key: str) -> Param:
        return self._p[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._p)

    def __len__(self) -> int:
        return len(self._p)

    def __repr__(self) -> str:
        return f"ParamSchema({self.name!r}, {list(self._p)})"

    def __add__(self, other: "ParamSchema") -> "ParamSchema":
        return ParamSchema([*self.values(), *other.values()], self.name or other.name)

    def subset(self, names: Sequence[str]) -> "ParamSchema":
        return ParamSchema([self._p[n] for n in names], self.name)

    # ------------------------------------------------------------- files
    def fields(self, required: bool = False) -> Dict[str, Field]:
        """Validation schema (file units) for :func:`~windftc_interfaces.config.validate`."""
        return {n: p.field(required) for n, p in self._p.items()}

    def defaults(self) -> Dict[str, Any]:
        """Defaults in file units."""
        return {n: p.default for n, p in self._p.items()}

    def resolve(self, *layers: Optional[Mapping[str, Any]], file=None, prefix: str = "") -> Dict[str, Any]:
        """Defaults overlaid by each mapping in turn (file units), every value checked.

        Unknown keys and bad values raise :class:`ConfigError` naming ``file``
        and ``prefix.key``.
        """
        out = self.defaults()
        for layer in layers:
            if not layer:
                continue
            for k, v in layer.items():
                key = f"{prefix}.{k}" if prefix else str(k)
                if k not in self._p:
                    raise ConfigError(file, key, f"unknown parameter (known: {', '.join(self._p)})")
                if v is None:
                    continue
                problem = self._p[k].check(v)
                if problem:
                    raise ConfigError(file, key, problem)
                out[k] = int(v) if self._p[k].kind == "int" else v
        return out

    def to_si(self, values: Mapping[str, Any]) -> Dict[str, Any]:
        """File units -> SI, for every declared key present in ``values``."""
        return {k: self._p[k].si(v) for k, v in values.items() if k in self._p}

    def pack(self, values_si: Mapping[str, Any]) -> np.ndarray:
        """The float64 vector a compiled step reads (numeric params, declared order)."""
        out = np.empty(len(self.numeric), dtype=np.float64)
        for i, n in enumerate(self.numeric):
            out[i] = float(values_si[n])
        return out

    @property
    def numeric(self) -> Tuple[str, ...]:
        """Names packed into the parameter vector (float, int, bool), in order."""
        return tuple(n for n, p in self._p.items() if p.kind != "str")

    def index(self, name: str) -> int:
        """Position of ``name`` in the packed vector."""
        return self.numeric.index(name)

    def bounds(self, names: Optional[Sequence[str]] = None) -> Dict[str, Tuple[float, float]]:
        """``{name: (low, high)}`` search bounds in file units."""
        return {n: self._p[n].bounds() for n in (names or self.numeric)}

    def markdown(self) -> str:
        """A Markdown table of the parameters (for the generated docs)."""
        rows = ["| parameter | default | unit | range | live | meaning |", "|---|---|---|---|---|---|"]
        for p in self._p.values():
            rng = (f"[{p.low:g}, {p.high:g}]" if p.kind in ("float", "int") else
                   (", ".join(map(str, p.choices)) if p.choices else ""))
            rows.append(f"| `{p.name}` | {p.default} | {p.shown_unit} | {rng} | "
                        f"{'yes' if p.live else 'no'} | {p.doc} |")
        return "\n".join(rows)
