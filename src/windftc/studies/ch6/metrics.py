"""Chapter-6 metrics (DFIG, F3 rotor-current sensor faults, ASE/SMO, FTSMC/FSMC).

Computed from the recorded topics of a ``ch6`` run (bag or in-process
signals), at the full current-loop rate (5 kHz) unless stated:

* rotor-speed tracking ``Omega - Omega_ref`` (RMS, max);
* ``P_s`` and ``Q_s`` tracking, RMS and max, overall and inside the F3
  windows.  References: ``Q_s,ref = 0`` (eq. 6-18), ``P_s,ref`` from the speed
  loop's torque reference through eq. 6-13
  (``P_s,ref = L_m V_s i_qr,ref / L_s``... with the sign of eq. 6-13: ``-a i_qr,ref``);
* current estimation error of the observer (``i_hat - i_true``) and of the
  validated current used by the controller (``i_used - i_true``);
* detection: per F3 window, the delay from onset to the first flag on the
  right axis, wrong-axis flags, the release delay; false alarms (flagged
  samples / episodes outside every window);
* the sliding surfaces ``S_1, S_2`` (current loop) and ``S_3`` (speed loop): RMS.

Metrics skip the first ``settle`` seconds (0.5 s: start-up of the observers).
"""
from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

SETTLE = 0.5  # [s] start-up excluded from the metrics


def params_snapshot(sc, over: Optional[Mapping[str, Mapping]] = None) -> dict:
    """Parameter snapshot of a ch6 run: the effective parameters of every block (plant included)."""
    from windftc_interfaces.diagram import build_component

    from windftc.study import plain as _plain
    from windftc.sim import scenario_diagram

    over = over or {}
    effective = {b.name: _plain(build_component(b, sc, **dict(over.get(b.name, {}))).effective_params())
                 for b in scenario_diagram(sc).blocks}
    return {"turbine": {"file": sc.turbine, **effective["plant"]},
            "controllers": _plain(dict(sc.controllers)), "effective": effective}


#: topics a ch6 report reads
REPORT_TOPICS_CH6 = ("dfig_raw", "dfig_sensors", "dfig_fault_state", "dfig_current_est",
                     "dfig_rotor_voltage", "dfig_current_ref", "dfig_speed_ref")
#: grace after a window's end during which a still-raised flag is a release, not a false alarm [s]
RELEASE_GRACE = 0.05


def _rms(x) -> Optional[float]:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else None


def _max(x) -> Optional[float]:
    x = np.asarray(x, dtype=float)
    return float(np.max(np.abs(x))) if x.size else None


def _windows(run) -> List[Tuple[float, float, str, str, float]]:
    out = []
    for w in (run.scenario or {}).get("current_faults") or []:
        out.append((float(w["start"]), float(w["end"]), str(w["channel"]), str(w["kind"]),
                    float(w.get("value", 0.0))))
    return sorted(out)


def _machine(run) -> Dict[str, float]:
    from windftc_plant import dfig as D

    eff = ((run.params or {}).get("effective") or {}).get("plant") or {}
    vals = {k: v for k, v in eff.items() if k in D.SCHEMA}
    vals = D.SCHEMA.resolve(vals, {}, prefix="dfig")
    return D.constants(D.SCHEMA.pack(D.SCHEMA.to_si(vals)))


def _episodes(mask: np.ndarray) -> int:
    m = np.asarray(mask, dtype=bool)
    return int(np.count_nonzero(m[1:] & ~m[:-1]) + (1 if m.size and m[0] else 0))


def run_label(run) -> str:
    ctl = (run.meta or {}).get("controllers") or (run.scenario or {}).get("controllers") or {}
    cur = str(((ctl.get("current") or {}).get("kind")) or "ftsmc").upper()
    obs = str(((ctl.get("observer") or {}).get("kind")) or "ase").upper()
    return f"{cur}+{obs}"


def compute_metrics_ch6(run, settle: float = SETTLE) -> Dict[str, Any]:
    """The chapter-6 metrics of one run (see the module docstring); plain JSON-able dict."""
    raw, est = run.signals["dfig_raw"], run.signals["dfig_current_est"]
    vr = run.signals["dfig_rotor_voltage"]
    # the 100 Hz topics carry one message per speed-loop period: held onto the 5 kHz samples
    cref, sref = (run.signals[k].held(raw.t) for k in ("dfig_current_ref", "dfig_speed_ref"))
    t = raw.t
    n = min(len(t), len(est.t), len(vr.t), len(cref.t), len(sref.t))
    t = t[:n]
    keep = t >= settle
    k = _machine(run)
    a = k["Lm"] * k["Vs"] / k["Ls"]
    i_true = {ax: raw[f"i_{ax}r"][:n] for ax in ("d", "q")}
    p_s, q_s = raw["p_s"][:n], raw["q_s"][:n]
    p_ref = -a * cref["i_qr_ref"][:n]          # eq. 6-13 with the speed loop's i_qr reference
    e_p, e_q = p_s - p_ref, q_s                # Q_s,ref = 0 (eq. 6-18)
    e_w = raw["omega_r"][:n] - sref["omega_ref"][:n]
    wins = _windows(run)
    in_any = np.zeros(n, dtype=bool)
    for s0, s1, *_ in wins:
        in_any |= (t >= s0) & (t < s1)
    m: Dict[str, Any] = {"settle_s": settle, "samples": int(n), "dt": float(t[1] - t[0]) if n > 1 else None,
                         "label": run_label(run)}
    m["speed_err_rms"], m["speed_err_max"] = _rms(e_w[keep]), _max(e_w[keep])
    for name, e in (("ps", e_p), ("qs", e_q)):
        m[f"{name}_rms"], m[f"{name}_max"] = _rms(e[keep]), _max(e[keep])
        m[f"{name}_rms_faults"], m[f"{name}_max_faults"] = _rms(e[keep & in_any]), _max(e[keep & in_any])
        m[f"{name}_rms_healthy"] = _rms(e[keep & ~in_any])
    # estimation error of the observer and of the validated (used) current
    for ax in ("d", "q"):
        hat = est[f"i_{ax}r_hat"][:n] - i_true[ax]
        used = est[f"i_{ax}r"][:n] - i_true[ax]
        m[f"est_err_rms_{ax}r"], m[f"est_err_max_{ax}r"] = _rms(hat[keep]), _max(hat[keep])
        m[f"est_err_rms_{ax}r_healthy"] = _rms(hat[keep & ~in_any])
        m[f"used_err_rms_{ax}r"], m[f"used_err_max_{ax}r"] = _rms(used[keep]), _max(used[keep])
        m[f"used_err_max_{ax}r_faults"] = _max(used[keep & in_any])
    # detection against the F3 windows (ground truth from the scenario, checked in dfig_fault_state)
    flags = {ax: est[f"fault_{ax}r"][:n] > 0.5 for ax in ("d", "q")}
    truth = {ax: np.zeros(n, dtype=bool) for ax in ("d", "q")}
    grace = {ax: np.zeros(n, dtype=bool) for ax in ("d", "q")}
    rows = []
    for s0, s1, ch, kind, val in wins:
        ax = ch[2]
        w = (t >= s0) & (t < s1)
        truth[ax] |= w
        grace[ax] |= (t >= s1) & (t < s1 + RELEASE_GRACE)
        on = t[w & flags[ax]]
        after = t[(t >= s1) & ~flags[ax]]
        other = "q" if ax == "d" else "d"
        rows.append({"channel": ch, "kind": kind, "value": val, "start": s0, "end": s1,
                     "detected": bool(len(on)), "delay_ms": round(float((on[0] - s0) * 1e3), 6) if len(on) else None,
                     "coverage": float(np.mean(flags[ax][w])) if np.any(w) else None,
                     "release_ms": round(float((after[0] - s1) * 1e3), 6) if len(after) else None,
                     "wrong_axis_samples": int(np.count_nonzero(w & flags[other]))})
    m["windows"] = rows
    fa_samples = fa_episodes = 0
    for ax in ("d", "q"):
        fa = flags[ax] & ~truth[ax] & ~grace[ax] & keep
        fa_samples += int(np.count_nonzero(fa))
        fa_episodes += _episodes(fa)
    # wrong-axis flags during another axis' window count as false alarms too (isolation errors)
    m["false_alarm_samples"], m["false_alarm_episodes"] = fa_samples, fa_episodes
    delays = [r["delay_ms"] for r in rows if r["delay_ms"] is not None]
    m["detection_delay_ms_max"] = max(delays) if delays else None
    m["missed_windows"] = sum(1 for r in rows if not r["detected"])
    healthy = keep & ~truth["d"] & ~truth["q"] & ~grace["d"] & ~grace["q"]
    m["residual_max_healthy"] = _max(np.maximum(est["r_dr"][:n], est["r_qr"][:n])[healthy])
    # sliding surfaces
    for name, sig in (("s_1", vr["s_1"][:n]), ("s_2", vr["s_2"][:n]), ("s_3", cref["s_3"][:n])):
        m[f"{name}_rms"], m[f"{name}_max"] = _rms(sig[keep]), _max(sig[keep])
    return m


def metric_rows(m: Mapping[str, Any]) -> List[Tuple[str, Any, str]]:
    rows = [("rotor (generator) speed error RMS / max", f"{fmt4(m['speed_err_rms'])} / {fmt4(m['speed_err_max'])}", "rad/s")]
    for name, unit in (("ps", "W"), ("qs", "var")):
        lab = {"ps": "P_s - P_s,ref", "qs": "Q_s - Q_s,ref (= Q_s)"}[name]
        rows.append((f"{lab} RMS / max, overall", f"{fmt4(m[f'{name}_rms'])} / {fmt4(m[f'{name}_max'])}", unit))
        rows.append((f"{lab} RMS / max, inside F3 windows",
                     f"{fmt4(m[f'{name}_rms_faults'])} / {fmt4(m[f'{name}_max_faults'])}", unit))
    for ax in ("d", "q"):
        rows.append((f"i_{ax}r estimate error RMS / max (observer)",
                     f"{fmt4(m[f'est_err_rms_{ax}r'])} / {fmt4(m[f'est_err_max_{ax}r'])}", "A"))
        rows.append((f"i_{ax}r used by the controller: error RMS / max",
                     f"{fmt4(m[f'used_err_rms_{ax}r'])} / {fmt4(m[f'used_err_max_{ax}r'])}", "A"))
    rows += [("detection delay, max over windows", fmt4(m["detection_delay_ms_max"]), "ms"),
             ("missed windows", m["missed_windows"], ""),
             ("false alarms (episodes / samples)", f"{m['false_alarm_episodes']} / {m['false_alarm_samples']}", ""),
             ("max residual, fault-free samples", fmt4(m["residual_max_healthy"]), "A")]
    for s in ("s_1", "s_2", "s_3"):
        rows.append((f"sliding surface {s} RMS / max", f"{fmt4(m[f'{s}_rms'])} / {fmt4(m[f'{s}_max'])}",
                     "rad/s" if s == "s_3" else "A"))
    return rows


def fmt4(x, spec=".4g") -> str:
    return "—" if x is None else format(x, spec)

COMPARE_KEYS = ("qs_rms", "qs_max", "qs_rms_faults", "ps_rms", "ps_max", "ps_rms_faults", "speed_err_rms",
                "est_err_rms_dr", "est_err_rms_qr", "est_err_max_dr", "est_err_max_qr",
                "detection_delay_ms_max", "missed_windows", "false_alarm_episodes", "s_1_rms", "s_2_rms")
