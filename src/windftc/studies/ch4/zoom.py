"""Zoomed fault figures: each fault window of a run, a few seconds either side.

The full-run plots of a 4400 s scenario show a 10 s fault as a few pixels;
these are the insets of the thesis' figures.  For every window of
:func:`windftc.metrics.fault_windows` one PNG shows the signals the fault
acts on from ``PAD`` s before its start to ``PAD`` s after its end (long
windows are cut at ``MAX_SPAN`` s after the start, where the transient is),
with the fault window shaded, the detection instant (first rise of the
matching FDI flag) as a vertical line, and the accommodated estimate beside
the faulty reading, so detection and accommodation are both visible.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from windftc.metrics import fault_windows
from windftc.plots import finish_figure, new_figure

#: Seconds shown before a fault starts and after it ends.
PAD = 5.0
#: Longest span shown after the start (s).
MAX_SPAN = 40.0


def _sig(run, key):
    return run.signals.get(key) if hasattr(run.signals, "get") else None


def _cut(sig, t0: float, t1: float):
    t = np.asarray(sig.t)
    m = (t >= t0) & (t <= t1)
    return t[m], m


def detection_instant(run, w: Dict) -> Optional[float]:
    """First time >= the fault start at which the fault's flag rises (None: none).

    Sensor faults: the sensor observer's flag of the target; actuator and system
    faults: the fault diagnoser's isolation flag (``F5_<blade>`` ... ``F8``).
    """
    from .metrics import actuator_flag

    target = w.get("target")
    flags = _sig(run, "fdi_flags")
    name = target if target else None
    if flags is None or name not in flags.names:
        flags, name = _sig(run, "fdi_actuator"), actuator_flag(w)
        if flags is None or name not in flags.names:
            return None
    t = np.asarray(flags.t)
    on = (np.asarray(flags[name]) >= 0.5) & (t >= w["start"] - 1e-9)
    idx = np.flatnonzero(on)
    return float(t[idx[0]]) if idx.size else None


def _series(run, w: Dict) -> List[Tuple[str, str, str, float, str]]:
    """(topic key, channel, label, scale, unit) of what this fault acts on."""
    target = str(w.get("target") or "")
    cat = w.get("category", "")
    deg = 180.0 / np.pi
    if target.startswith("beta") and "_m" in target:  # pitch sensor
        blade = target[4]
        return [("sensors", target, f"{target} (faulty sensor)", deg, "deg"),
                ("truth", f"beta{blade}", f"beta{blade} (true)", deg, "deg"),
                ("estimates", f"beta{blade}", f"beta{blade} estimate (accommodated)", deg, "deg")]
    if target.startswith("omega"):  # speed encoder
        kind = target.split("_m")[0]
        return [("sensors", target, f"{target} (faulty sensor)", 1.0, "rad/s"),
                ("truth", kind, f"{kind} (true)", 1.0, "rad/s"),
                ("estimates", kind, f"{kind} estimate (accommodated)", 1.0, "rad/s")]
    if cat == "actuator" or w.get("id") in ("F5", "F6"):
        b = target if target and target.isdigit() else "1"
        return [("truth", f"beta{b}", f"beta{b} (faulty actuator)", deg, "deg"),
                ("cmd_pitch", f"beta_ref{b}", f"beta_ref{b}", deg, "deg"),
                ("truth", "omega_g", "omega_g", 1.0, "rad/s")]
    return [("truth", "omega_g", "omega_g", 1.0, "rad/s"), ("truth", "p_g", "P_g", 1e-6, "MW"),
            ("truth", "tau_g", "T_g", 1e-3, "kN*m")]


def plot_fault_zoom(run, w: Dict, path: Path) -> Optional[Path]:
    series = [s for s in _series(run, w) if _sig(run, s[0]) is not None and s[1] in _sig(run, s[0]).names]
    if not series:
        return None
    t0 = w["start"] - PAD
    t1 = min(w["end"], w["start"] + MAX_SPAN) + PAD
    units = []
    for s in series:
        if s[4] not in units:
            units.append(s[4])
    fig, axes = new_figure(nrows=len(units), height=2.4)
    det = detection_instant(run, w)
    for ax, unit in zip(axes, units):
        for key, ch, label, scale, u in series:
            if u != unit:
                continue
            sig = _sig(run, key)
            t, m = _cut(sig, t0, t1)
            ax.plot(t, np.asarray(sig[ch])[m] * scale, lw=1.0, label=label)
        ax.axvspan(w["start"], min(w["end"], t1), color="tab:red", alpha=0.10, lw=0)
        if det is not None and det <= t1:
            ax.axvline(det, color="k", ls="--", lw=0.9,
                       label=f"detected +{det - w['start']:.2f} s")
        ax.set_ylabel(unit)
        ax.legend(fontsize=7, loc="best")
        ax.set_xlim(t0, t1)
    title = (f"{run.run_id}: {w['id']} {w.get('kind', '')} on {w.get('target') or '-'} "
             f"({w['start']:g}-{w['end']:g} s)")
    return finish_figure(fig, list(axes), path, title)


def plot_fault_zooms(run, outdir) -> List[Path]:
    """One zoomed PNG per fault window (``zoom_<n>_<id>.png``) in ``outdir``."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for n, w in enumerate(fault_windows(run)):
        tgt = str(w.get("target") or "").replace("/", "_")
        p = plot_fault_zoom(run, w, out / f"zoom_{n:02d}_{w['id']}{'_' + tgt if tgt else ''}.png")
        if p is not None:
            paths.append(p)
    return paths
