"""Chapter 5's tuning objective: the region-II torque laws on the closed loop.

Tuned with the generic command (:mod:`windftc.tune`)::

    windftc tune thesis_ch5 --block torque --law fntsmc --nfe 200 --pop 20 --workers 2 \\
        --out windftc_control/config/tuned_ch5_fntsmc.yaml

Each evaluation is one complete fused-loop run of the scenario (default
``thesis_ch5``: 1000 s, seeded wind, F2 from 600 s) per wind source, with
the law's gains rebuilt from the candidate.  The search ranges are the
``Param.tune`` bounds of the law schemas (:mod:`windftc_control.smc`, each
with its reason).

Objective (lower is better), with e_r = omega_r,ref - omega_r the true rotor
speed error and u = T_G,ref::

    J_w = RMS(e_r; t >= settle) / 0.01 rad/s  +  w_c RMS(du/dt) / 1000 N m/s
          + 10 (fraction of samples with u on a limit)
          + 10 max(0, max|e|(t >= settle) / 0.015 rad/s - 1)      (the stated bound)
          (1e3 for a non-finite run; settle = 50 s, or 0 for a run shorter than that)
    J = sum of J_w over the wind sources (the tunable's variants: measured and EKF estimate)

i.e. the seed's tracking goal (omega_r -> omega_r,opt, eq. ENERGIES__8_)
with a chattering price (w_c = 0.1), over the fault-free and the faulty part
alike (fault tolerance is part of the criterion).  Tuning on the measured
wind alone gives soft laws (gains at the range edges) that go unstable on the
estimated wind; both sources are the default for that reason (docs/ch5.md).

``python -m windftc.studies.ch5.tune --law L [...]`` is kept as a thin
wrapper of ``windftc tune thesis_ch5 --block torque --law L [...]``.
"""
from __future__ import annotations

import argparse
from typing import Dict, List, Optional, Tuple

import numpy as np

#: penalty of a non-finite run / rejected gain set
DIVERGED = 1e3
SETTLE, W_CHATTER = 50.0, 0.1          # s, weight of the chattering term
E_SCALE, DU_SCALE, E_BOUND = 0.01, 1000.0, 0.015   # rad/s, N m/s, rad/s
#: topics the objective reads
RECORD = ("cart_truth", "torque_law", "cmd_torque")
#: the searched gains of each law (bounds: their Param.tune)
KEYS: Dict[str, Tuple[str, ...]] = {
    "smc": ("k", "Phi"),
    "softsmc": ("c1", "c2", "k1", "k2"),
    "fntsmc": ("phi", "alpha2", "psi", "kappa", "G_max", "Phi"),
}
#: wind sources J is summed over (factory arguments of the torque block)
WINDS = (("measured", {"wind": "measured"}), ("estimated", {"wind": "estimated"}))


def run_objective(run) -> Tuple[float, Dict[str, float]]:
    """J_w of one finished run (module docstring)."""
    sig = run.signals
    tr, law, cmd = sig["cart_truth"], sig["torque_law"], sig["cmd_torque"]
    eff = run.params["effective"]["torque_controller"]
    t_lo, t_hi = float(eff["T_g_min"]), float(eff["T_g_max"])
    dt = float(run.scenario["dt"])
    m = tr.t >= SETTLE
    if not m.any():  # a run shorter than the settling time (a quick test): score all of it
        m = np.ones_like(m)
    er = (law["omega_r_ref"] - tr["omega_r"])[m]
    u = cmd["tau_g_ref"]
    du = np.diff(u) / dt
    e = law["e"][m]
    if not (np.all(np.isfinite(er)) and np.all(np.isfinite(u)) and np.all(np.isfinite(e))):
        return DIVERGED, {}
    rms_e = float(np.sqrt(np.mean(er ** 2)))
    chat = float(np.sqrt(np.mean(du ** 2)))
    sat = float(np.mean((u <= t_lo + 1e-9) | (u >= t_hi - 1e-9)))
    emax = float(np.max(np.abs(e)))
    j = (rms_e / E_SCALE + W_CHATTER * chat / DU_SCALE + 10.0 * sat
         + 10.0 * max(0.0, emax / E_BOUND - 1.0))
    return j, {"rms_e_rotor": rms_e, "chatter": chat, "saturated": sat, "max_e": emax}


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m windftc.studies.ch5.tune``: ``windftc tune SCENARIO --block torque`` under its old name."""
    from windftc.cli import main as cli_main

    ap = argparse.ArgumentParser(prog="python -m windftc.studies.ch5.tune",
                                 description="windftc tune --block torque (chapter 5)")
    ap.add_argument("--law", choices=tuple(KEYS), default="fntsmc")
    ap.add_argument("--scenario", default="thesis_ch5")
    a, rest = ap.parse_known_args(argv)
    return cli_main(["tune", a.scenario, "--block", "torque", "--law", a.law, *rest])


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
