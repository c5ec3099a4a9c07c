"""Chapter 4's tuning objective (seed Sec. 4.5.2) and its pitch-parameter file.

Objective (ITSE plus control effort and a constraint penalty)::

    J = sum_k (t_k * e_k^2 + u_k^2) * dt + V_c

with ``e = omega_g - omega_nom`` (true generator speed, rad/s), ``u`` the pitch
reference (rad), and ``V_c = 1e12`` when a run violates the operating
envelope: non-finite values or omega_g above 1.3 omega_nom (runaway).  The
pitch angle and rate limits (-3..90 deg, +-8 deg/s) are hard limits of the
plant's actuators and of the controller's output stage, so they cannot be
violated; how long the reference rides the rate limit is reported, not
penalised: with the benchmark's speed-sensor noise (sigma 0.05 rad/s) even
the Table 4-5 PI does so most of the time (measured: 39 s of 60 s), so a
penalty on it would rank noise, not control.

Search ranges: the pitch schemas' ``Param.tune`` (the seed's ``0 <= K < 500``,
gains non-negative, Sec. 4.5.2, with ``0 < delta, mu < 2``; ``gamma`` in (0, 1)),
by default narrowed to the golden zone ``0.3 < delta, mu < 0.95``
(``--ranges golden``; ``--ranges seed`` searches the schema ranges).  Gains are
in the units of ``config/pitch_controller.yaml`` (deg of pitch per rad/s).

The search itself is the generic ``windftc tune`` (:mod:`windftc.tune`); the
functions :func:`objective` and :func:`tune` below are its chapter-4 calls
with the pitch law named as before (``controller``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import yaml

from windftc_control.schemas import LAW_GAINS, LAW_PARAMS

#: The tuned gains of each pitch law (``upsilon``, an integer memory length, is not searched).
KEYS = {law: tuple(k for k in keys if k != "upsilon") for law, keys in LAW_GAINS.items()}
#: Table 4-5 (seed l.2256): the schema defaults of each law's gains, their one home
#: (:mod:`windftc_control.schemas`).
SEED_TABLE_4_5 = {law: {k: LAW_PARAMS[law][k].default for k in keys if k != "upsilon"}
                  for law, keys in LAW_GAINS.items()}
DIVERGED = 1e12
#: Golden zone of the fractional orders (Sec. 4.5.2), a narrowing of the schema range.
GOLDEN = (0.3, 0.95)
#: Named narrowings of the schema's tune bounds (``windftc tune --ranges``); the first is the default.
RANGES = {"golden": {"delta": GOLDEN, "mu": GOLDEN}, "seed": {}}


def bounds_for(controller: str, ranges: str = "golden", k_max: float = 500.0) -> np.ndarray:
    """Search bounds (file units) of ``KEYS[controller]``: the law schema's ``bounds()``
    (:mod:`windftc_control.schemas`, one declaration per parameter), every upper bound
    capped at ``k_max``, narrowed by ``RANGES[ranges]``."""
    from windftc_control.schemas import LAW_PARAMS

    from windftc.tune import narrow_bounds

    if ranges not in RANGES:
        raise KeyError(ranges)
    b = narrow_bounds(LAW_PARAMS[controller].bounds(KEYS[controller]), RANGES[ranges], k_max)
    return np.asarray([b[k] for k in KEYS[controller]], dtype=float)


def run_objective(run) -> Tuple[float, dict]:
    """J of one finished run (module docstring) from its ``truth`` and ``cmd_pitch``."""
    tr, cp = run.signals["truth"], run.signals["cmd_pitch"]
    eff = ((run.params or {}).get("effective") or {}).get("pitch_controller") or {}
    omega_nom = float(eff.get("omega_nom", 162.0))
    rate = float(eff.get("rate_max_deg_s", 8.0))
    dt = float(run.scenario["dt"])
    w = tr["omega_g"]
    u = cp["beta_ref1"]
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(u))) or w.max() > 1.3 * omega_nom:
        return DIVERGED, {"diverged": True}
    e = w - omega_nom
    itse = float(np.sum(tr.t * e ** 2) * dt)
    effort = float(np.sum(u ** 2) * dt)
    rate_lim = rate * math.pi / 180.0 * dt
    at_rate = float(np.sum(np.abs(np.diff(u)) >= rate_lim * (1 - 1e-9)) * dt)
    return itse + effort, {"itse": itse, "effort": effort, "rate_limit_s": at_rate, "V_c": 0.0}


def objective(sc, controller: str, gains: Dict[str, float]) -> Tuple[float, dict]:
    """J for one gain set of ``controller`` on ``sc``, and its parts (one fused closed-loop run)."""
    from windftc.tune import problem

    return problem(sc, "pitch", controller, hand=False).evaluate_gains(gains)


def tune(sc, controller: str, algorithm: str = "dwpfa", nfe: int = 400, pop: int = 20, seed: int = 0,
         ranges: str = "golden", k_max: Optional[float] = 500.0, engine=None) -> dict:
    """Tune the pitch law ``controller`` on ``sc`` with the generic tuner (:func:`windftc.tune.search`)."""
    from windftc.tune import problem, search

    return search(problem(sc, "pitch", controller, ranges=ranges, k_max=k_max, hand=False),
                  algorithm, nfe, pop, seed, engine)


def write_params(result: dict, path: Path) -> List[Path]:
    """A pitch_controller.yaml-format file (preset = the law) and a ROS params file."""
    from windftc_interfaces.paths import config_path

    law = result.get("law") or result["controller"]
    base = yaml.safe_load(config_path("windftc_control", "pitch_controller.yaml").read_text())
    gains = dict(result["gains"])
    if law == "em_fopid":
        gains.setdefault("upsilon", 4)
    base["presets"][law] = gains
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        fh.write(f"# Tuned by windftc tune ({result['algorithm']}, NFE {result['nfe']}, "
                 f"J = {result['J']:.6g}); gains in {base.get('gain_unit', 'deg')} per rad/s.\n")
        yaml.safe_dump(base, fh, sort_keys=False)
    ros = path.with_name(path.stem + "_ros.yaml")
    with open(ros, "w") as fh:
        yaml.safe_dump({"/pitch_controller": {"ros__parameters": {
            "algorithm": law, **{k: (int(v) if k == "upsilon" else float(v))
                                 for k, v in gains.items()}}}}, fh, sort_keys=False)
    return [path, ros]


__all__ = ["KEYS", "SEED_TABLE_4_5", "DIVERGED", "GOLDEN", "RANGES", "bounds_for", "run_objective",
           "objective", "tune", "write_params"]
