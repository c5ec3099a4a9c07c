"""Figure helpers every study's report uses (matplotlib, Agg, no pyplot global state).

The chapter figures live in their studies (:mod:`windftc.studies.ch4.plots`, ...).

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
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.transforms import blended_transform_factory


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


def signal_of(run, key):
    s = run.signals.get(key)
    return s if s is not None and len(s.t) else None



def plot_latency(run, path: Path) -> Optional[Path]:
    """Histogram of the sample-to-command latency of a wall-clock run (None without ``applied``)."""
    a = signal_of(run, "applied")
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


