"""Chapter-4 report figures: power, speeds, pitch, wind, FDI flags, comparisons (PNG).

Built on the generic figure helpers of :mod:`windftc.plots` (decimated
envelopes, shaded fault windows).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

from windftc.metrics import fault_windows, run_param
from windftc.plots import (DEFAULT_MAX_POINTS, envelope, finish_figure, new_figure, plot_latency,
                           shade_faults, signal_of, trace)

from .metrics import optimal_power

def plot_power(run, path: Path, max_points: int = DEFAULT_MAX_POINTS) -> Path:
    """Generated power P_g and the optimum P_g,opt (MW)."""
    truth = run.signals["truth"]
    fig, (ax,) = new_figure()
    t, p_opt, _ = optimal_power(run)
    trace(ax, t, np.asarray(truth["p_g"]), "P_g", 1e-6, max_points)
    trace(ax, t, p_opt, "P_g,opt", 1e-6, max_points, ls="--")
    ax.axhline(run_param(run, "P_r") * 1e-6, color="k", lw=0.6, ls=":", label="P_r")
    ax.set_ylabel("power (MW)")
    shade_faults(ax, fault_windows(run))
    return finish_figure(fig, [ax], path, f"{run.run_id}: generator power")



def plot_speeds(run, path: Path, max_points: int = DEFAULT_MAX_POINTS) -> Path:
    """Generator speed with omega_nom, and rotor speed (rad/s)."""
    truth = run.signals["truth"]
    fig, (a1, a2) = new_figure(2)
    windows = fault_windows(run)
    trace(a1, truth.t, np.asarray(truth["omega_g"]), "omega_g", 1.0, max_points)
    a1.axhline(run_param(run, "omega_nom"), color="k", lw=0.6, ls=":", label="omega_nom")
    a1.set_ylabel("omega_g (rad/s)")
    trace(a2, truth.t, np.asarray(truth["omega_r"]), "omega_r", 1.0, max_points, color="tab:green")
    a2.set_ylabel("omega_r (rad/s)")
    shade_faults(a1, windows)
    shade_faults(a2, windows, label=False)
    return finish_figure(fig, [a1, a2], path, f"{run.run_id}: generator and rotor speed")



def plot_pitch(run, path: Path, max_points: int = DEFAULT_MAX_POINTS) -> Path:
    """True pitch angles of the three blades and their references (deg)."""
    truth = run.signals["truth"]
    fig, (ax,) = new_figure(height=3.6)
    deg = 180.0 / math.pi
    colours = ("tab:blue", "tab:orange", "tab:green")
    for i, c in zip((1, 2, 3), colours):
        trace(ax, truth.t, np.asarray(truth[f"beta{i}"]), f"beta{i}", deg, max_points, color=c)
    cmd = signal_of(run, "cmd_pitch")
    if cmd is not None:
        for i, c in zip((1, 2, 3), colours):
            tm, ym, _, _ = envelope(cmd.t, np.asarray(cmd[f"beta_ref{i}"]), max_points)
            ax.plot(tm, ym * deg, lw=0.7, ls="--", color=c, alpha=0.8, label=f"beta_ref{i}")
    ax.set_ylabel("pitch (deg)")
    shade_faults(ax, fault_windows(run))
    return finish_figure(fig, [ax], path, f"{run.run_id}: pitch angles")



def plot_wind(run, path: Path, max_points: int = DEFAULT_MAX_POINTS) -> Path:
    """Effective rotor wind v_w and hub wind v_hub (m/s)."""
    truth = run.signals["truth"]
    fig, (ax,) = new_figure()
    trace(ax, truth.t, np.asarray(truth["v_w"]), "v_w (effective)", 1.0, max_points)
    if "v_hub" in truth.names:
        tm, ym, _, _ = envelope(truth.t, np.asarray(truth["v_hub"]), max_points)
        ax.plot(tm, ym, lw=0.7, alpha=0.8, label="v_hub")
    ax.set_ylabel("wind (m/s)")
    shade_faults(ax, fault_windows(run))
    return finish_figure(fig, [ax], path, f"{run.run_id}: wind speed")



def plot_fdi(run, path: Path, max_points: int = DEFAULT_MAX_POINTS) -> Optional[Path]:
    """Per-sensor isolation flags as stacked step traces (None if not recorded).

    Decimated by the per-bin maximum, so a flag raised for one sample shows.
    """
    flags = signal_of(run, "fdi_flags")
    if flags is None:
        return None
    names = list(flags.names)
    fig, (ax,) = new_figure(height=0.35 * len(names) + 1.5)
    for k, n in enumerate(names):
        tm, _, _, hi = envelope(flags.t, np.asarray(flags[n]) >= 0.5, max_points)
        ax.step(tm, k + 0.8 * hi, where="post", lw=0.9)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=7)
    ax.set_ylim(-0.3, len(names) + 0.6)  # headroom for the fault labels
    shade_faults(ax, fault_windows(run))
    return finish_figure(fig, [ax], path, f"{run.run_id}: FDI flags (raised = isolated as faulty)",
                   left=0.1)



def make_plots(run, outdir, max_points: int = DEFAULT_MAX_POINTS) -> List[Path]:
    """Write the report PNGs of ``run`` into ``outdir``; return their paths.

    power.png, speeds.png, pitch.png, wind.png and (if recorded) fdi.png.
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [
        plot_power(run, out / "power.png", max_points),
        plot_speeds(run, out / "speeds.png", max_points),
        plot_pitch(run, out / "pitch.png", max_points),
        plot_wind(run, out / "wind.png", max_points),
    ]
    fdi = plot_fdi(run, out / "fdi.png", max_points)
    if fdi is not None:
        paths.append(fdi)
    lat = plot_latency(run, out / "latency.png")
    if lat is not None:
        paths.append(lat)
    return paths



def plot_compare(runs: Sequence, labels: Sequence[str], path: Path,
                 max_points: int = DEFAULT_MAX_POINTS) -> Path:
    """Overlaid generator power (MW) and generator speed of several runs."""
    fig, (a1, a2) = new_figure(2)
    for run, lab in zip(runs, labels):
        truth = run.signals["truth"]
        tm, ym, _, _ = envelope(truth.t, np.asarray(truth["p_g"]), max_points)
        a1.plot(tm, ym * 1e-6, lw=0.8, label=lab)
        tm, ym, _, _ = envelope(truth.t, np.asarray(truth["omega_g"]), max_points)
        a2.plot(tm, ym, lw=0.8, label=lab)
    t, p_opt, _ = optimal_power(runs[0])
    tm, ym, _, _ = envelope(t, p_opt, max_points)
    a1.plot(tm, ym * 1e-6, lw=0.7, ls="--", color="k", label=f"P_g,opt ({labels[0]})")
    a2.axhline(run_param(runs[0], "omega_nom"), color="k", lw=0.6, ls=":", label="omega_nom")
    a1.set_ylabel("P_g (MW)")
    a2.set_ylabel("omega_g (rad/s)")
    windows = fault_windows(runs[0])
    shade_faults(a1, windows)
    shade_faults(a2, windows, label=False)
    return finish_figure(fig, [a1, a2], path, "comparison: " + " vs ".join(labels))
