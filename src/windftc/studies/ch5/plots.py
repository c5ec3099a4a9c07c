"""PNG plots of a chapter-5 run (diagram ``ch5``) and of a comparison of runs.

The seed's chapter-5 figures: rotor speed against omega_r,opt, tracking
error, generator torque, low-speed-shaft torque, electric power; plus the F2
health indicator zeta_f.  Same decimation and fault shading as
:mod:`windftc.plots`.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Sequence

import numpy as np

from .metrics import fault_onset
from windftc.plots import DEFAULT_MAX_POINTS, finish_figure, new_figure, trace


def _shade(ax, run, t_end):
    t_f = fault_onset(run)
    if t_f is not None:
        ax.axvspan(t_f, t_end, color="tab:red", alpha=0.08, lw=0)


def _pstar(run, v):
    tp = (run.params or {}).get("turbine") or {}
    if "cp_max" not in tp:
        return None
    return 0.5 * tp["air_density"] * math.pi * tp["radius"] ** 2 * v ** 3 * tp["cp_max"]


def make_plots_ch5(run, outdir, max_points: int = DEFAULT_MAX_POINTS) -> List[Path]:
    out = Path(outdir)
    tr = run.signals["cart_truth"]
    law = run.signals.get("torque_law")
    t = tr.t
    t_end = float(t[-1]) if len(t) else 0.0
    paths = []
    # 1: rotor speed vs reference, tracking error
    fig, (a1, a2) = new_figure(2)
    trace(a1, t, tr["omega_r"], "omega_r", max_points=max_points)
    if law is not None:
        trace(a1, law.t, law["omega_r_ref"], "omega_r,opt (prefiltered)", max_points=max_points, ls="--")
        trace(a2, law.t, law["e"], "e (law's speed)", max_points=max_points)
        trace(a2, law.t, law["omega_r_ref"] - tr["omega_r"][:len(law)], "omega_r,ref - omega_r",
               max_points=max_points)
    a1.set_ylabel("rad/s")
    a2.set_ylabel("error (rad/s)")
    for a in (a1, a2):
        _shade(a, run, t_end)
    paths.append(finish_figure(fig, [a1, a2], out / "ch5_speed.png", "rotor speed tracking"))
    # 2: generator torque, zeta_f
    fig, (a1, a2) = new_figure(2)
    cmd = run.signals.get("cmd_torque")
    app = run.signals.get("cmd_torque_applied")
    if cmd is not None:
        trace(a1, cmd.t, cmd["tau_g_ref"], "T_G,ref (law)", max_points=max_points)
    if app is not None:
        trace(a1, app.t, app["tau_g_ref"], "zeta_f T_G,ref (applied)", max_points=max_points)
    trace(a1, t, tr["tau_g"], "T_G", max_points=max_points)
    a1.set_ylabel("N m (high-speed shaft)")
    fs = run.signals.get("fault_state")
    if fs is not None:
        trace(a2, fs.t, 1.0 - fs["F2"], "zeta_f", max_points=max_points)
    a2.set_ylabel("zeta_f")
    for a in (a1, a2):
        _shade(a, run, t_end)
    paths.append(finish_figure(fig, [a1, a2], out / "ch5_torque.png", "generator torque and F2"))
    # 3: low-speed shaft torque, power
    fig, (a1, a2) = new_figure(2)
    trace(a1, t, tr["tau_ls"], "T_LS", scale=1e-3, max_points=max_points)
    a1.set_ylabel("kN m")
    ps = _pstar(run, tr["v_w"])
    if ps is not None:
        trace(a2, t, ps, "P_a* (Cp_max)", scale=1e-3, max_points=max_points, ls="--")
    trace(a2, t, tr["p_a"], "P_a", scale=1e-3, max_points=max_points)
    trace(a2, t, tr["p_e"], "P_e", scale=1e-3, max_points=max_points)
    a2.set_ylabel("kW")
    for a in (a1, a2):
        _shade(a, run, t_end)
    paths.append(finish_figure(fig, [a1, a2], out / "ch5_power.png", "low-speed shaft torque and power"))
    return paths


def plot_compare_ch5(runs: Sequence, labels: Sequence[str], path: Path,
                     max_points: int = DEFAULT_MAX_POINTS) -> Path:
    fig, (a1, a2, a3) = new_figure(3)
    for run, lab in zip(runs, labels):
        tr = run.signals["cart_truth"]
        law = run.signals.get("torque_law")
        if law is not None:
            trace(a1, law.t, law["omega_r_ref"] - tr["omega_r"][:len(law)], lab, max_points=max_points)
        cmd = run.signals.get("cmd_torque")
        if cmd is not None:
            trace(a2, cmd.t, cmd["tau_g_ref"], lab, max_points=max_points)
        trace(a3, tr.t, tr["p_e"], lab, scale=1e-3, max_points=max_points)
    a1.set_ylabel("omega_r,ref - omega_r")
    a2.set_ylabel("T_G,ref (N m)")
    a3.set_ylabel("P_e (kW)")
    t_end = float(runs[0].signals["cart_truth"].t[-1])
    for a in (a1, a2, a3):
        _shade(a, runs[0], t_end)
    return finish_figure(fig, [a1, a2, a3], path, "chapter 5: " + " vs ".join(labels))


__all__ = ["make_plots_ch5", "plot_compare_ch5"]
