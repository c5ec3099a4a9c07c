"""Offline analysis of a recorded run: named, unit-annotated arrays straight from the bag.

    >>> import windftc
    >>> run = windftc.open_run("bags/thesis_ch4-graph-...")
    >>> w = run["truth"]["omega_g"]          # ndarray, w.unit == "rad/s"
    >>> t = run["truth"].t                   # seconds
    >>> run.metrics["pg_err_l2"], run.scenario["name"], run.faults[0]

Topics are read lazily and selectively: the first access to ``run["truth"]``
decodes that one topic, vectorised, through the MCAP's chunk and message
indexes (:func:`windftc.bag.read_run`), and keeps it; other topics are not
touched.  Everything comes from the run directory alone (bag, scenario,
parameters, run info), exactly what ``windftc report`` reads.  See
``docs/analysis.md`` for a worked example.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Tuple

import numpy as np
import yaml

from windftc_interfaces.contract import TOPICS


class Quantity(np.ndarray):
    """A NumPy array that knows its channel name and SI unit."""

    name: str
    unit: str

    def __new__(cls, values, name: str = "", unit: str = ""):
        obj = np.asarray(values).view(cls)
        obj.name, obj.unit = name, unit
        return obj

    def __array_finalize__(self, obj):
        self.name = getattr(obj, "name", "")
        self.unit = getattr(obj, "unit", "")

    def __reduce__(self):  # plain arrays when pickled
        return np.asarray(self).__reduce__()


class TopicData(Mapping[str, Quantity]):
    """One recorded vector topic: ``t`` [s] and its channels by name."""

    def __init__(self, key: str, t: np.ndarray, values: np.ndarray):
        self.key = key
        self.topic = TOPICS[key]
        self.t = Quantity(t, "t", "s")
        self.values = values
        self._index = {c.name: i for i, c in enumerate(self.topic.channels)}

    def __getitem__(self, channel: str) -> Quantity:
        try:
            i = self._index[channel]
        except KeyError:
            raise KeyError(f"{self.topic.name} has no channel {channel!r} "
                           f"(channels: {', '.join(self._index)})") from None
        c = self.topic.channels[i]
        return Quantity(self.values[:, i], c.name, c.unit)

    def __iter__(self) -> Iterator[str]:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)

    @property
    def units(self) -> Dict[str, str]:
        return {c.name: c.unit for c in self.topic.channels}

    def window(self, t0: float, t1: float) -> "TopicData":
        """The samples with ``t0 <= t < t1``."""
        m = (self.t >= t0) & (self.t < t1)
        return TopicData(self.key, np.asarray(self.t)[m], self.values[m])

    def __repr__(self) -> str:
        return f"<{self.topic.name}: {len(self.t)} samples x {len(self)} channels>"


class RunData(Mapping[str, TopicData]):
    """A run directory opened for analysis (see :func:`open_run`)."""

    def __init__(self, path: str | Path):
        from .bag import find_mcap, topics_of

        self.path = Path(path)
        if (self.path / "metadata.yaml").is_file() is False and any(self.path.glob("*.mcap")):
            raise FileNotFoundError(f"{self.path}: no metadata.yaml (recover it: windftc recover {self.path})")
        find_mcap(self.path)
        names = topics_of(self.path)
        by_name = {t.name: k for k, t in TOPICS.items() if t.channels}
        self.available: Tuple[str, ...] = tuple(by_name[n] for n in names if n in by_name)
        self._cache: Dict[str, TopicData] = {}
        self._metrics: Optional[dict] = None

        def snap(name):
            p = self.path / name
            return yaml.safe_load(p.read_text()) if p.is_file() else {}

        self.scenario: dict = snap("scenario.yaml")
        self.params: dict = snap("params.yaml")
        self.meta: dict = snap("run.yaml")
        self.run_id = self.path.name

    # ------------------------------------------------------------ topics
    def __getitem__(self, key: str) -> TopicData:
        if key not in self._cache:
            if key not in self.available:
                raise KeyError(f"{self.run_id} has no vector topic {key!r} (has: {', '.join(self.available)})")
            self.load(key)
        return self._cache[key]

    def load(self, *keys: str) -> None:
        """Decode several topics in one pass over the bag."""
        from .bag import read_run

        need = [k for k in keys if k not in self._cache]
        if not need:
            return
        run = read_run(self.path, need)
        for k in need:
            s = run.signals[k]
            self._cache[k] = TopicData(k, s.t, s.values)

    def __iter__(self) -> Iterator[str]:
        return iter(self.available)

    def __len__(self) -> int:
        return len(self.available)

    # ------------------------------------------------------------ derived
    @property
    def metrics(self) -> dict:
        """The report's metrics (``metrics.json`` of a report if present, else computed)."""
        if self._metrics is None:
            from .study import study_for

            st = study_for((self.scenario or {}).get("diagram"))
            self._metrics = st.metrics(self._as_run(topics=tuple(k for k in st.report_topics
                                                                 if k in self.available)))
        return self._metrics

    @property
    def faults(self) -> List[Dict[str, Any]]:
        """The fault windows of the scenario (id, kind, start, end, targets)."""
        from .metrics import fault_windows

        return fault_windows(self._as_run(topics=tuple(k for k in ("fault_state", "truth")
                                                           if k in self.available)))

    def window(self, fault_id: str, index: int = 0) -> Tuple[float, float]:
        """``(start, end)`` of the ``index``-th window of fault class ``fault_id``."""
        ws = [w for w in self.faults if w.get("id") == fault_id]
        if not ws:
            raise KeyError(f"{self.run_id}: no {fault_id} window in the scenario")
        return float(ws[index]["start"]), float(ws[index]["end"])

    def _as_run(self, topics=None):
        from .bag import Run, Signal

        keys = self.available if topics is None else topics
        self.load(*keys)
        sig = {k: Signal(np.asarray(self._cache[k].t), self._cache[k].values, TOPICS[k].channel_names)
               for k in keys}
        return Run(self.run_id, self.path, sig, self.scenario, self.params, self.meta)

    def __repr__(self) -> str:
        return f"<run {self.run_id}: {', '.join(self.available)}>"


def open_run(path: str | Path) -> RunData:
    """Open a run directory (``bags/<run-id>``) for analysis; nothing is decoded yet."""
    return RunData(path)
