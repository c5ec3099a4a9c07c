"""PNG plots of a recorded run (matplotlib, Agg, no pyplot global state).

Long runs are decimated for drawing: a 4400 s run at 0.01 s has 440,000
samples per channel, far more than a figure has pixels.  Each channel is cut
into ``max_points`` bins and drawn as its per-bin mean with the per-bin
min/max envelope shaded, so short spikes (a fault transient, a one-sample
flag) stay visible.  Fault windows from the scenario are shaded and labelled
with their ids on every time plot.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.transforms import blended_transform_factory

from .metrics import fault_windows, optimal_power, run_param

#: Bins per channel when a signal is decimated for drawing.
DEFAULT_MAX_POINTS = 2000
_CATEGORY_COLOUR = {"sensor": "tab:orange", "actuator": "tab:red", "system": "tab:purple",
                    "unknown": "tab:gray"}
_DPI = 110


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = DEFAULT_MAX_POINTS
             ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Decimate ``y(t)`` to at most ``max_points`` bins: ``(t_mean, y_mean, y_min, y_max)``.

    Signals with at most ``2 * max_points`` samples are returned unchanged
    (``y_min = y_max = y``).  NaNs are not expected (the contract rejects them).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.size
    if n <= 2 * max_points:
        return t, y, y, y
    b = int(math.ceil(n / max_points))
    idx = np.arange(0, n, b)
    counts = np.diff(np.append(idx, n)).astype(float)
    return (np.add.reduceat(t, idx) / counts, np.add.reduceat(y, idx) / counts,
            np.minimum.reduceat(y, idx), np.maximum.reduceat(y, idx))


def new_figure(nrows: int = 1, height: float = 3.2):
    fig = Figure(figsize=(10.0, height * nrows), dpi=_DPI)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(nrows, 1, i + 1) for i in range(nrows)]
    return fig, axes


def trace(ax, t, y, label=None, scale=1.0, max_points=DEFAULT_MAX_POINTS, **kw):
    tm, ym, lo, hi = envelope(t, y, max_points)
    line, = ax.plot(tm, ym * scale, lw=0.9, label=label, **kw)
    if lo is not ym:
        ax.fill_between(tm, lo * scale, hi * scale, color=line.get_color(), alpha=0.25, lw=0)
    return line


def shade_faults(ax, windows: Sequence[Dict], label: bool = True) -> None:
    """Shade each fault window on ``ax`` and write its id at the top."""
    seen = set()
    trans = blended_transform_factory(ax.transData, ax.transAxes)
    for j, w in enumerate(sorted(windows, key=lambda w: (w["start"], w["id"]))):
        key = (w["id"], w["start"], w["end"])
        if key in seen:
            continue
        seen.add(key)
        colour = _CATEGORY_COLOUR.get(w.get("category", "unknown"), "tab:gray")
        ax.axvspan(w["start"], w["end"], color=colour, alpha=0.12, lw=0)
        if label:
            # stagger labels so that overlapping windows (F4 with F7) stay legible
            ax.text(w["start"], 0.98 - 0.08 * (len(seen) % 2), w["id"], transform=trans,
                    fontsize=7, va="top", ha="left", color=colour)


def finish_figure(fig, axes, path: Path, title: str, left: float = 0.08) -> Path:
    axes[0].set_title(title, fontsize=10)
    axes[-1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, lw=0.3, alpha=0.5)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best", ncol=4, framealpha=0.7)
    # fixed margins: tight_layout would draw the figure twice (it dominates small plots)
    fig.subplots_adjust(left=left, right=0.985, top=1 - 0.35 / fig.get_figheight(),
                        bottom=0.5 / fig.get_figheight(), hspace=0.25)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def _sig(run, key):
    s = run.signals.get(key)
    return s if s is not None and len(s.t) else None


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
    cmd = _sig(run, "cmd_pitch")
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
    flags = _sig(run, "fdi_flags")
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


def plot_latency(run, path: Path) -> Optional[Path]:
    """Histogram of the sample-to-command latency of a wall-clock run (None without ``applied``)."""
    a = _sig(run, "applied")
    if a is None:
        return None
    lat = np.asarray(a["latency"], dtype=float)
    ms = lat[lat >= 0.0] * 1e3
    if ms.size == 0:
        return None
    fig, (ax,) = new_figure(height=3.0)
    ax.hist(ms, bins=min(100, max(10, ms.size // 50)), color="tab:blue", alpha=0.8)
    for q, ls in ((50, "-"), (99, "--")):
        v = float(np.percentile(ms, q))
        ax.axvline(v, color="k", ls=ls, lw=0.9, label=f"p{q} {v:.2f} ms")
    ax.set_yscale("log")
    ax.set_ylabel("samples")
    fig_title = (f"{run.run_id}: sensor stamp -> command received, {int((lat < 0).sum())} "
                 f"late/missing of {lat.size}")
    out = finish_figure(fig, [ax], path, fig_title)
    ax.set_xlabel("latency (ms)")
    fig.savefig(path)
    return out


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
