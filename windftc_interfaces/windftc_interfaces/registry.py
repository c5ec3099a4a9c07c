"""Plug-ins registered by entry point: how diagrams and studies are found without naming
their packages (the packages above register them in their own ``setup.py``/``pyproject.toml``)."""
from __future__ import annotations

from importlib.metadata import entry_points
from typing import Dict, Type, TypeVar

T = TypeVar("T")
_LOADED: Dict[str, Dict[str, object]] = {}


def registered(group: str, kind: Type[T]) -> Dict[str, T]:
    """Every object of entry-point ``group`` by its ``name`` attribute (loaded once per group).

    Raises ``TypeError`` naming the entry point when it is not a ``kind``.
    """
    if group not in _LOADED:
        found: Dict[str, object] = {}
        for ep in entry_points(group=group):
            obj = ep.load()
            if not isinstance(obj, kind):
                raise TypeError(f"entry point {ep.name} = {ep.value} is not a {kind.__name__}")
            found[obj.name] = obj
        _LOADED[group] = found
    return _LOADED[group]  # type: ignore[return-value]
