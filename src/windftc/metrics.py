"""What every study's metrics share: the sample convention, parameter look-up, fault windows, HIL.

The chapter metrics live in their studies (:mod:`windftc.studies.ch4.metrics`,
``ch5``, ``ch6``).  Everything here reads only a :class:`windftc.bag.Run` (or any object of the
same shape: ``run_id``, ``signals`` mapping contract keys to signals with
``t``, ``values``, ``names`` and column access by channel name, ``scenario``,
``params``, ``meta``).  All numbers are SI (W, rad, rad/s, s) unless a key says
otherwise (``*_deg``, ``*_MWh``).  The result of :func:`compute_metrics` is a
plain dict of floats/ints/strings/lists/None, i.e. JSON-serialisable (so are the
results here).

Sample convention
-----------------
Signals are sampled at the control period (0.01 s).  A sample ``k`` is taken to
hold over ``[t_k, t_{k+1})`` (zero-order hold, as the discrete controllers see
it); the last sample holds for the nominal period.  Time integrals are
therefore ``sum_k x_k * dt_k`` and a run of N samples lasts ``N * dt``.
"""
from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Optional

import numpy as np


SENSOR_FAULT_PREFIX = "sensor"
_ACTUATOR_PREFIXES = ("pitch", "actuator", "converter", "generator")


# --------------------------------------------------------------------------- helpers
def _f(x: Any) -> Optional[float]:
    """Plain float, or None for NaN/inf (JSON has neither)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def sample_durations(t: np.ndarray, dt: Optional[float] = None) -> np.ndarray:
    """Zero-order-hold duration of each sample (last one = nominal ``dt``).

    ``dt`` defaults to the median sample spacing.
    """
    t = np.asarray(t, dtype=float)
    n = t.size
    if n == 0:
        return np.zeros(0)
    if n == 1:
        return np.array([float(dt) if dt else 0.0])
    d = np.diff(t)
    last = float(dt) if dt else float(np.median(d))
    return np.append(d, last)


def rising_edges(mask: np.ndarray) -> np.ndarray:
    """Indices where a boolean mask becomes True (index 0 counts if True)."""
    m = np.asarray(mask, dtype=bool)
    if m.size == 0:
        return np.zeros(0, dtype=int)
    prev = np.concatenate(([False], m[:-1]))
    return np.flatnonzero(m & ~prev)


def _episodes(mask: np.ndarray, dur: np.ndarray) -> Dict[str, Any]:
    m = np.asarray(mask, dtype=bool)
    return {
        "samples": int(m.sum()),
        "episodes": int(rising_edges(m).size),
        "duration_s": float(dur[m].sum()) if m.size else 0.0,
    }


def _has(run, key: str) -> bool:
    sig = run.signals.get(key) if hasattr(run.signals, "get") else None
    return sig is not None and len(sig.t) > 0


def _col(sig, name: str) -> np.ndarray:
    return np.asarray(sig[name], dtype=float)


#: Other spellings of a report parameter (``TurbineParams.as_dict`` uses the long ones).
_PARAM_ALIASES = {"R": ("radius",), "rho": ("air_density",)}


def _param(run, key: str, default: Any = None) -> Any:
    """``run.params[key]`` (or an alias), also one level down (``params['turbine'][key]``)."""
    params = run.params or {}
    names = (key,) + _PARAM_ALIASES.get(key, ())
    levels = [params] + [sub for sub in params.values() if isinstance(sub, Mapping)]
    v = next((lv[n] for lv in levels for n in names if lv.get(n) is not None), None)
    if v is None:
        v = default
    if v is None:
        raise KeyError(f"run parameters lack '{key}' (needed for the report)")
    return v


def run_param(run, key: str, default: Any = None) -> float:
    """A turbine parameter of the run as float (see :func:`_param` for lookup)."""
    return float(_param(run, key, default))


def nominal_dt(run) -> Optional[float]:
    """The run's control period: scenario ``dt`` if recorded, else None."""
    dt = (run.scenario or {}).get("dt")
    return float(dt) if dt else None


# --------------------------------------------------------------------------- faults
def fault_category(kind: str) -> str:
    """'sensor', 'actuator' or 'system' from a scenario fault ``kind``."""
    k = (kind or "").lower()
    if k.startswith(SENSOR_FAULT_PREFIX):
        return "sensor"
    if k.startswith(_ACTUATOR_PREFIXES):
        return "actuator"
    return "system"


def _targets(target: Any) -> List[str]:
    if target is None:
        return []
    if isinstance(target, (list, tuple)):
        return [str(x) for x in target]
    return [str(target)]  # a channel name, or a blade number for pitch faults


def fault_windows(run) -> List[Dict[str, Any]]:
    """One entry per (fault, target, time window), times in s.

    Read from ``scenario['faults']`` (``id, kind, target, start, end``; a
    missing ``end`` means until the end of the run, a list-valued ``target``
    gives one entry per target).  If the scenario lists no faults but the run
    recorded 'fault_state' (live injection), windows are derived from where
    each fault's activation is > 0 (kind and target then unknown).
    """
    t_end = _run_end(run)
    out: List[Dict[str, Any]] = []
    for f in (run.scenario or {}).get("faults", []) or []:
        start = float(f.get("start", 0.0))
        end = f.get("end")
        end = t_end if end is None else float(end)
        kind = str(f.get("kind", ""))
        tg = _targets(f.get("target")) or [None]
        for target in tg:
            out.append({"id": str(f.get("id", "?")), "kind": kind, "category": fault_category(kind),
                        "target": target, "start": start, "end": end})
    if out or not _has(run, "fault_state"):
        return out
    fs = run.signals["fault_state"]
    ft = np.asarray(fs.t, dtype=float)
    dur = sample_durations(ft, nominal_dt(run))
    for name in fs.names:
        on = _col(fs, name) > 0.0
        for k in rising_edges(on):
            j = k
            while j < on.size and on[j]:
                j += 1
            out.append({"id": name, "kind": "", "category": "unknown", "target": None,
                        "start": float(ft[k]), "end": float(ft[j - 1] + dur[j - 1])})
    return out


def _run_end(run) -> float:
    ends = [float(s.t[-1]) for s in run.signals.values() if s is not None and len(s.t)]
    if ends:
        return max(ends)
    return float((run.scenario or {}).get("duration", 0.0))


# --------------------------------------------------------------------------- HIL
def hil_metrics(run) -> Dict[str, Any]:
    """Wall-clock runs: sample-to-command latency, missed periods, supervisor time.

    From the plant's ``applied`` topic: ``latency`` is the wall time from
    publishing a sample to receiving its last command (-1 when none arrived
    before the step, counted as a missed period).
    """
    a = run.signals["applied"]
    lat = np.asarray(a["latency"], dtype=float)
    ok = lat >= 0.0
    dur = sample_durations(np.asarray(a.t, dtype=float), nominal_dt(run))
    out: Dict[str, Any] = {"samples": int(lat.size), "late_or_missing": int((~ok).sum()),
                           "missed_periods": int(np.max(a["missed"])) if lat.size else 0,
                           "safe_time_s": float(dur[np.asarray(a["safe"]) >= 0.5].sum())}
    if ok.any():
        ms = lat[ok] * 1e3
        out.update(latency_ms_p50=float(np.percentile(ms, 50)), latency_ms_p99=float(np.percentile(ms, 99)),
                   latency_ms_max=float(ms.max()))
    return out


