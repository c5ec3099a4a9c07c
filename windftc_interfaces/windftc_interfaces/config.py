"""Schema-validated YAML parameter and scenario files.

Every file the user hands to windftc (turbine parameters, controller
parameters, scenarios) is checked against a small declarative schema.  Any
problem raises :class:`ConfigError`, which names the file and the dotted key;
the command-line front ends print it as one line and exit with status 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Sequence

import yaml

EXIT_CONFIG_ERROR = 2


class ConfigError(ValueError):
    """A bad parameter/scenario file: carries the file and the offending key."""

    def __init__(self, file: str | Path | None, key: str, problem: str):
        self.file = str(file) if file is not None else "<memory>"
        self.key = key
        self.problem = problem
        super().__init__(f"{self.file}: {key}: {problem}")


@dataclass(frozen=True)
class Field:
    """One key of a schema.

    ``kind`` is ``float``, ``int``, ``str``, ``bool``, ``list`` (of floats, see
    ``length``), ``dict`` (nested ``schema``) or ``items`` (list of dicts with
    ``schema``).
    """

    kind: str = "float"
    required: bool = True
    default: Any = None
    low: float = -math.inf
    high: float = math.inf
    choices: Optional[Sequence[Any]] = None
    length: Optional[int] = None
    schema: Optional[Mapping[str, "Field"]] = None
    check: Optional[Callable[[Any], Optional[str]]] = None
    doc: str = ""


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file; unreadable or malformed files raise :class:`ConfigError`."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(p, "<file>", f"cannot read: {exc.strerror or exc}") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "<yaml>"
        raise ConfigError(p, where, f"invalid YAML: {getattr(exc, 'problem', exc)}") from None


def _number(v: Any, key: str, f: Field, file) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(file, key, f"expected a number, got {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise ConfigError(file, key, f"must be finite, got {v!r}")
    if x < f.low or x > f.high:
        raise ConfigError(file, key, f"{x:g} outside [{f.low:g}, {f.high:g}]")
    if f.kind == "int":
        if int(x) != x:
            raise ConfigError(file, key, f"expected an integer, got {v!r}")
        return int(x)
    return x


def _value(v: Any, key: str, f: Field, file) -> Any:
    if f.kind in ("float", "int"):
        out = _number(v, key, f, file)
    elif f.kind == "str":
        if not isinstance(v, str):
            raise ConfigError(file, key, f"expected a string, got {v!r}")
        out = v
    elif f.kind == "bool":
        if not isinstance(v, bool):
            raise ConfigError(file, key, f"expected true/false, got {v!r}")
        out = v
    elif f.kind == "list":
        if not isinstance(v, (list, tuple)):
            raise ConfigError(file, key, f"expected a list, got {v!r}")
        if f.length is not None and len(v) != f.length:
            raise ConfigError(file, key, f"expected {f.length} values, got {len(v)}")
        out = [_number(x, f"{key}[{i}]", f, file) for i, x in enumerate(v)]
    elif f.kind == "dict":
        out = validate(v, f.schema or {}, file, key)
    elif f.kind == "items":
        if not isinstance(v, list):
            raise ConfigError(file, key, f"expected a list of mappings, got {v!r}")
        out = [validate(x, f.schema or {}, file, f"{key}[{i}]") for i, x in enumerate(v)]
    else:  # pragma: no cover - schema bug
        raise TypeError(f"unknown field kind {f.kind}")
    if f.choices is not None and out not in f.choices:
        raise ConfigError(file, key, f"{out!r} not one of {list(f.choices)}")
    if f.check is not None:
        problem = f.check(out)
        if problem:
            raise ConfigError(file, key, problem)
    return out


def validate(data: Any, schema: Mapping[str, Field], file=None, prefix: str = "") -> Dict[str, Any]:
    """Validate ``data`` against ``schema``; return a dict with defaults filled in.

    Unknown keys are errors (a typo must not silently fall back to a default).
    """
    where = prefix or "<root>"
    if not isinstance(data, Mapping):
        raise ConfigError(file, where, f"expected a mapping, got {type(data).__name__}")
    unknown = sorted(set(map(str, data)) - set(schema))
    if unknown:
        raise ConfigError(file, f"{prefix + '.' if prefix else ''}{unknown[0]}",
                          f"unknown key (allowed: {', '.join(sorted(schema))})")
    out: Dict[str, Any] = {}
    for name, f in schema.items():
        key = f"{prefix}.{name}" if prefix else name
        if name not in data or data[name] is None:
            if f.required and f.default is None:
                raise ConfigError(file, key, "missing required key")
            # A missing sub-mapping still gets its own defaults filled in.
            out[name] = (validate(f.default, f.schema or {}, file, key)
                         if f.kind == "dict" and f.default is not None else f.default)
            continue
        out[name] = _value(data[name], key, f, file)
    return out


def load_validated(path: str | Path, schema: Mapping[str, Field]) -> Dict[str, Any]:
    """``load_yaml`` + ``validate`` in one call."""
    return validate(load_yaml(path), schema, path)
