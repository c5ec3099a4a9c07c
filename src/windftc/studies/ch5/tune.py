"""DWPFA tuning of the chapter-5 region-II torque laws on the closed loop.

Each evaluation is one complete fused-loop run of the scenario (default
``thesis_ch5``: 1000 s, seeded wind, F2 from 600 s) with the law's gains
rebuilt from the candidate (:class:`windftc.campaign.ClosedLoop`), on
``--workers`` threads (the fused loop is ``nogil``).

Objective (lower is better), with e_r = omega_r,ref - omega_r the true rotor
speed error and u = T_G,ref::

    J_w = RMS(e_r; t >= settle) / 0.01 rad/s  +  w_c RMS(du/dt) / 1000 N m/s
          + 10 (fraction of samples with u on a limit)
          + 10 max(0, max|e|(t >= settle) / 0.015 rad/s - 1)      (the stated bound)
          (1e3 for a non-finite run)
    J = sum of J_w over the wind sources (``--wind both``: measured and EKF estimate)

i.e. the seed's tracking goal (omega_r -> omega_r,opt, eq. ENERGIES__8_)
with a chattering price (w_c = 0.1 by default), over the fault-free and the
faulty part alike (fault tolerance is part of the criterion).  Tuning on the
measured wind alone gives soft laws (gains at the range edges) that go
unstable on the estimated wind; ``both`` is the default for that reason
(docs/ch5.md).

Usage::

    python -m windftc.studies.ch5.tune --law fntsmc --nfe 200 --pop 20 --workers 2 --out tuned/ch5_fntsmc.yaml
"""
from __future__ import annotations

import argparse
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import yaml

#: Tuned gains and their search ranges per law (file units = SI here).
SPACES: Dict[str, Tuple[Tuple[str, float, float], ...]] = {
    "smc": (("k", 0.01, 5.0), ("Phi", 0.002, 0.1)),
    "softsmc": (("c1", 0.05, 5.0), ("c2", 0.0, 2.0), ("k1", 0.2, 10.0), ("k2", 0.0, 2.0)),
    "fntsmc": (("phi", 0.1, 5.0), ("alpha2", 0.2, 10.0), ("psi", 0.05, 5.0), ("kappa", 0.0, 5.0),
               ("G_max", 0.01, 3.0), ("Phi", 0.005, 0.1)),
}


class Objective:
    def __init__(self, scenario: str = "thesis_ch5", law: str = "fntsmc", wind: str = "measured",
                 workers: int = 2, settle: float = 50.0, w_chatter: float = 0.1,
                 duration: Optional[float] = None):
        from windftc_interfaces.scenario import load_scenario

        from windftc.campaign import ClosedLoop

        sc0 = load_scenario(scenario)
        self.winds = ("measured", "estimated") if wind == "both" else (wind,)
        rec = ("cart_truth", "torque_law", "cmd_torque")
        scs = []
        for w in self.winds:
            ctl = dict(sc0.controllers)
            ctl["torque"] = {**dict(ctl.get("torque") or {}), "algorithm": law, "wind": w}
            ctl["torque"].pop("gains", None)
            scs.append(sc0.with_overrides(controllers=ctl, **({"duration": duration} if duration else {})))
        sc = scs[0]
        self.sc, self.law, self.settle, self.w_chatter = sc, law, settle, w_chatter
        self.names = [n for n, _, _ in SPACES[law]]
        self.bounds = np.array([[lo, hi] for _, lo, hi in SPACES[law]])
        self.loops = [[ClosedLoop(x, record=rec) for x in scs] for _ in range(max(1, workers))]
        self._free = list(self.loops)
        self._lock = threading.Lock()
        self.pool = ThreadPoolExecutor(max_workers=len(self.loops))
        tv = self.loops[0][0].components["plant"].values
        self.t_lo, self.t_hi = tv["T_g_min"], tv["T_g_max"]
        self.nfe = 0

    def gains(self, x: Sequence[float]) -> Dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, x)}

    def evaluate(self, x: Sequence[float]) -> Tuple[float, Dict[str, float]]:
        with self._lock:
            loops = self._free.pop()
        total, details = 0.0, {}
        try:
            for w, loop in zip(self.winds, loops):
                try:
                    sig = loop.run({"torque_controller": {"gains": self.gains(x)}})
                except (ValueError, ZeroDivisionError):
                    return 1e3, {}
                j, d = self._score(sig)
                total += j
                details.update({f"{k}_{w}": v for k, v in d.items()})
        finally:
            with self._lock:
                self._free.append(loops)
        return total, details

    def _score(self, sig) -> Tuple[float, Dict[str, float]]:
        tr, law, cmd = sig["cart_truth"], sig["torque_law"], sig["cmd_torque"]
        m = tr.t >= self.settle
        er = (law["omega_r_ref"] - tr["omega_r"])[m]
        u = cmd["tau_g_ref"]
        du = np.diff(u) / 0.01
        e = law["e"][m]
        if not (np.all(np.isfinite(er)) and np.all(np.isfinite(u)) and np.all(np.isfinite(e))):
            return 1e3, {}
        rms_e = float(np.sqrt(np.mean(er ** 2)))
        chat = float(np.sqrt(np.mean(du ** 2)))
        sat = float(np.mean((u <= self.t_lo + 1e-9) | (u >= self.t_hi - 1e-9)))
        emax = float(np.max(np.abs(e)))
        j = (rms_e / 0.01 + self.w_chatter * chat / 1000.0 + 10.0 * sat
             + 10.0 * max(0.0, emax / 0.015 - 1.0))
        return j, {"rms_e_rotor": rms_e, "chatter": chat, "saturated": sat, "max_e": emax}

    def batch(self, xs: np.ndarray) -> np.ndarray:
        self.nfe += len(xs)
        return np.array([f for f, _ in self.pool.map(self.evaluate, list(xs))])


def tune(law: str, nfe: int = 200, pop: int = 20, seed: int = 0, workers: int = 2,
         scenario: str = "thesis_ch5", duration: Optional[float] = None, wind: str = "both",
         n_subgroups: int = 4) -> dict:
    from windftc_control.tuning.firefly import DWPFA

    obj = Objective(scenario, law, wind, workers, duration=duration)
    from windftc_control.smc import LAWS

    defaults = {n: float(LAWS[law].__dict__["SCHEMA"][n].default) for n in obj.names}
    f0, d0 = obj.evaluate([defaults[n] for n in obj.names])
    t0 = time.perf_counter()
    opt = DWPFA(obj.bounds, pop_size=pop, max_nfe=nfe, seed=seed, n_subgroups=n_subgroups)
    res = opt.minimize(obj.batch)
    wall = time.perf_counter() - t0
    f1, d1 = obj.evaluate(res.x_best)
    obj.pool.shutdown()
    return {"law": law, "scenario": obj.sc.name, "duration": obj.sc.duration, "wind": wind,
            "algorithm": "dwpfa", "nfe": int(res.nfe), "pop": pop, "seed": seed,
            "wall_s": round(wall, 1), "gains": obj.gains(res.x_best), "J": float(f1), "details": d1,
            "default_gains": defaults, "J_default": float(f0), "default_details": d0,
            "ranges": {n: [lo, hi] for n, lo, hi in SPACES[law]}}


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m windftc.studies.ch5.tune", description=__doc__.splitlines()[0])
    ap.add_argument("--law", choices=tuple(SPACES), default="fntsmc")
    ap.add_argument("--scenario", default="thesis_ch5")
    ap.add_argument("--nfe", type=int, default=200)
    ap.add_argument("--pop", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--duration", type=float)
    ap.add_argument("--wind", choices=("measured", "estimated", "both"), default="both")
    ap.add_argument("--out", help="YAML file for the result")
    a = ap.parse_args(argv)
    emit_result(tune(a.law, a.nfe, a.pop, a.seed, a.workers, a.scenario, a.duration, a.wind), a.out)
    return 0


def emit_result(result: dict, out: Optional[str]) -> None:
    """Print a tuning result as YAML and, with ``out``, write it there (folders created)."""
    text = yaml.safe_dump(result, sort_keys=False)
    print(text)
    if out:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(text)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
