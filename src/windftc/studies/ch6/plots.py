"""PNG plots of a chapter-6 run (diagram ``ch6``) and of a comparison of runs.

As the seed's figures 6-2..6-5 (sec. 6.4, ASE) and 66-3..66-5 (sec. 6.5, SMO):
rotor speed against its MPPT reference; stator active and reactive power
against their references; rotor currents (true, measured, estimated, used)
with the fault flags; the sliding surfaces.  F3 windows are shaded; traces are
min/max envelopes (:func:`windftc.plots.envelope`), so 5 kHz spikes stay visible.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Sequence

from .metrics import _machine, _windows
from windftc.plots import DEFAULT_MAX_POINTS, finish_figure, new_figure, trace


def _shade(ax, run, channel=None):
    for s0, s1, ch, _k, _v in _windows(run):
        if channel is None or ch == channel:
            ax.axvspan(s0, s1, color="tab:red" if ch == "i_dr" else "tab:purple", alpha=0.08, lw=0)


def make_plots_ch6(run, outdir, max_points: int = DEFAULT_MAX_POINTS) -> List[Path]:
    out = Path(outdir)
    raw, sens = run.signals["dfig_raw"], run.signals["dfig_sensors"]
    est, vr = run.signals["dfig_current_est"], run.signals["dfig_rotor_voltage"]
    cref, sref = run.signals["dfig_current_ref"], run.signals["dfig_speed_ref"]
    mp = max_points
    paths = []
    # fig. 6-2 / 66-3: rotor speed tracking
    fig, (a1, a2) = new_figure(2)
    trace(a1, raw.t, raw["omega_r"], "Omega (generator shaft)", max_points=mp)
    trace(a1, sref.t, sref["omega_ref"], "Omega_ref (MPPT)", max_points=mp, ls="--")
    trace(a2, raw.t, raw["omega_r"] - sref.held(raw.t)["omega_ref"], "Omega - Omega_ref",
          max_points=mp)
    a1.set_ylabel("rad/s")
    a2.set_ylabel("error (rad/s)")
    for a in (a1, a2):
        _shade(a, run)
    paths.append(finish_figure(fig, [a1, a2], out / "ch6_speed.png", "rotor speed tracking"))
    # fig. 6-3 / 66-4: P_s and Q_s
    k = _machine(run)
    a = k["Lm"] * k["Vs"] / k["Ls"]
    fig, (a1, a2) = new_figure(2)
    trace(a1, raw.t, raw["p_s"], "P_s", scale=1e-3, max_points=mp)
    trace(a1, cref.t, -a * cref["i_qr_ref"], "P_s,ref (eq. 6-13)", scale=1e-3, max_points=mp, ls="--")
    trace(a2, raw.t, raw["q_s"], "Q_s (Q_s,ref = 0)", scale=1e-3, max_points=mp)
    a1.set_ylabel("kW (absorbed)")
    a2.set_ylabel("kvar")
    for ax in (a1, a2):
        _shade(ax, run)
    paths.append(finish_figure(fig, [a1, a2], out / "ch6_powers.png", "stator active and reactive power"))
    # fig. 6-4/6-5 / 66-5: rotor currents, estimates, flags
    fig, axes = new_figure(3)
    for ax, c in zip(axes[:2], ("d", "q")):
        trace(ax, raw.t, raw[f"i_{c}r"], f"i_{c}r true", max_points=mp)
        trace(ax, sens.t, sens[f"i_{c}r"], f"i_{c}r measured (F3)", max_points=mp, alpha=0.7)
        trace(ax, est.t, est[f"i_{c}r_hat"], f"i_{c}r estimate", max_points=mp, ls="--")
        trace(ax, est.t, est[f"i_{c}r"], f"i_{c}r used", max_points=mp, ls=":")
        ax.set_ylabel("A")
        _shade(ax, run, f"i_{c}r")
    trace(axes[2], est.t, est["fault_dr"], "flag i_dr", max_points=mp)
    trace(axes[2], est.t, est["fault_qr"] * 0.9, "flag i_qr (x0.9)", max_points=mp)
    axes[2].set_ylabel("flag")
    _shade(axes[2], run)
    paths.append(finish_figure(fig, axes, out / "ch6_currents.png", "rotor currents: true, measured, estimated, used"))
    # sliding surfaces
    fig, (a1, a2) = new_figure(2)
    trace(a1, vr.t, vr["s_1"], "S_1 (i_dr)", max_points=mp)
    trace(a1, vr.t, vr["s_2"], "S_2 (i_qr)", max_points=mp)
    trace(a2, cref.t, cref["s_3"], "S_3 (speed)", max_points=mp)
    a1.set_ylabel("A")
    a2.set_ylabel("rad/s")
    for ax in (a1, a2):
        _shade(ax, run)
    paths.append(finish_figure(fig, [a1, a2], out / "ch6_surfaces.png", "sliding surfaces"))
    return paths


def plot_compare_ch6(runs: Sequence, labels: Sequence[str], path: Path,
                     max_points: int = DEFAULT_MAX_POINTS) -> Path:
    fig, (a1, a2) = new_figure(2)
    for run, lab in zip(runs, labels):
        raw, est = run.signals["dfig_raw"], run.signals["dfig_current_est"]
        trace(a1, raw.t, raw["q_s"], f"Q_s {lab}", scale=1e-3, max_points=max_points)
        trace(a2, est.t, est["i_qr_hat"] - raw["i_qr"][:len(est)], f"i_qr estimate error {lab}",
               max_points=max_points)
    a1.set_ylabel("kvar")
    a2.set_ylabel("A")
    _shade(a1, runs[0])
    _shade(a2, runs[0])
    return finish_figure(fig, [a1, a2], Path(path), "Q_s tracking and i_qr estimation error")
