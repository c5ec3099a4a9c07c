"""Metrics of a chapter-5 run (diagram ``ch5``: CART 600 kW, F2, region-II torque laws).

All from the recorded topics (``cart_truth``, ``torque_law``, ``cmd_torque``,
``fault_state``) and the run's ``params.yaml`` (turbine constants, SI):

* ``eta_aero``, ``eta_elec`` (%), eq. ``ENERGIES__S1_``:
  ``sum P_a / sum P_a*`` and ``sum P_e / sum P_a*`` with
  ``P_a* = 1/2 rho pi R^2 v^3 Cp_max`` at the true effective wind (the ideal
  aerodynamic power), over the whole run and before/after the fault onset;
* the kinetic-energy change of the drivetrain over the run, which is what can
  make ``eta_elec`` exceed ``eta_aero`` over a run (it never can in steady
  energy terms: P_e <= P_a minus the losses);
* rotor-speed tracking: ``e`` (the law's error on its speed) and
  ``e_rotor = omega_r,ref - omega_r`` (true rotor speed), RMS and max|.| on
  ``[settle, t_fault)`` and ``[t_fault, end]``;
* chattering: RMS of ``dT_G,ref/dt`` and of ``dT_G/dt`` (backward differences);
* low-speed-shaft torque min / max / range; torque-limit violations.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional

import numpy as np

#: The seed's efficiencies (eta_aero %, eta_elec %) of eq. ENERGIES__S1_, seed l.2696-2700.
SEED_ETA = {"smc": (72.72, 69.64), "softsmc": (88.18, 94.82), "fntsmc": (91.34, 97.03)}
#: Tracking statistics skip the first SETTLE seconds (start transient).
SETTLE = 100.0
#: What a ch5 report decodes.
REPORT_TOPICS_CH5 = ("cart_truth", "torque_law", "cmd_torque", "cmd_torque_applied", "fault_state")


def params_snapshot(sc, overrides: Optional[Mapping[str, Mapping]] = None) -> dict:
    """``params.yaml`` of a ch5 run: turbine (SI, + Cp_max, lambda_opt), controllers, effective params."""
    from windftc_interfaces.diagram import build_component, diagram

    over = overrides or {}
    dia = diagram(sc.diagram)
    effective = {}
    turbine: Dict[str, Any] = {}
    for b in dia.blocks:
        kw = dict(over.get(b.name, {})) if b.name != "plant" else {}
        comp = build_component(b, sc, **kw)
        effective[b.name] = _plain(comp.effective_params())
        if b.name == "plant":
            turbine = {k: float(v) for k, v in comp.values.items()}
            turbine.update(cp_max=float(comp.cp_max), lambda_opt=float(comp.lambda_opt),
                           J_t=float(comp.J_t), D_t=float(comp.D_t))
    return {"turbine": turbine, "controllers": _plain(dict(sc.controllers)), "effective": effective}


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    return x


def _stats(x: np.ndarray) -> Dict[str, Optional[float]]:
    if x.size == 0:
        return {"rms": None, "max": None}
    return {"rms": float(np.sqrt(np.mean(x * x))), "max": float(np.max(np.abs(x)))}


def fault_onset(run) -> Optional[float]:
    for f in (run.scenario or {}).get("faults", []) or []:
        if f.get("kind") == "torque_loss":
            return float(f["start"])
    return None


def run_label(run) -> str:
    c = ((run.meta or {}).get("controllers") or (run.scenario or {}).get("controllers") or {}).get("torque") or {}
    algo = c.get("algorithm", run.run_id)
    return f"{algo} ({c['wind']} wind)" if c.get("wind") == "estimated" else str(algo)


def compute_metrics_ch5(run, settle: float = SETTLE) -> Dict[str, Any]:
    """The chapter-5 metrics of a run (see the module docstring)."""
    tp = (run.params or {}).get("turbine") or {}
    if "cp_max" not in tp:
        from windftc_plant.cart import CartTurbine

        ct = CartTurbine((run.scenario or {}).get("turbine", "cart_600kw.yaml"))
        tp = {**ct.values, "cp_max": ct.cp_max, "lambda_opt": ct.lambda_opt, "J_t": ct.J_t}
    tr = run.signals["cart_truth"]
    t = tr.t
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.01
    v = tr["v_w"]
    pa, pe = tr["p_a"], tr["p_e"]
    pstar = 0.5 * tp["air_density"] * math.pi * tp["radius"] ** 2 * v ** 3 * tp["cp_max"]
    t_f = fault_onset(run)
    end = float(t[-1]) if len(t) else 0.0

    def eta(mask):
        den = float(pstar[mask].sum())
        if den <= 0.0:
            return None, None
        return 100.0 * float(pa[mask].sum()) / den, 100.0 * float(pe[mask].sum()) / den

    allm = np.ones(len(t), dtype=bool)
    ea, ee = eta(allm)
    out: Dict[str, Any] = {"eta_aero": ea, "eta_elec": ee, "t_fault": t_f, "duration": end,
                           "settle_s": settle}
    if t_f is not None:
        b = eta(t < t_f)
        a = eta(t >= t_f)
        out.update(eta_aero_before=b[0], eta_elec_before=b[1], eta_aero_after=a[0], eta_elec_after=a[1])
    out["energy_aero_kWh"] = float(pa.sum() * dt / 3.6e6)
    out["energy_elec_kWh"] = float(pe.sum() * dt / 3.6e6)
    out["energy_ideal_kWh"] = float(pstar.sum() * dt / 3.6e6)
    wr = tr["omega_r"]
    jt = tp.get("J_t", tp["J_r"] + tp["N_gb"] ** 2 * tp["J_g"])
    out["kinetic_change_kWh"] = float(0.5 * jt * (wr[-1] ** 2 - wr[0] ** 2) / 3.6e6) if len(wr) else None
    # tracking
    law = run.signals.get("torque_law")
    if law is not None and len(law):
        e = law["e"]
        e_rot = law["omega_r_ref"] - wr[:len(e)]
        tl = law.t
        before = (tl >= settle) & ((tl < t_f) if t_f is not None else True)
        after = (tl >= t_f) if t_f is not None else np.zeros(len(tl), dtype=bool)
        for name, x in (("e", e), ("e_rotor", e_rot)):
            sb, sa = _stats(x[before]), _stats(x[after])
            out[f"{name}_rms_before"], out[f"{name}_max_before"] = sb["rms"], sb["max"]
            out[f"{name}_rms_after"], out[f"{name}_max_after"] = sa["rms"], sa["max"]
        out["lambda_mean"] = float(np.mean(tr["lambda"][tl >= min(settle, end)]))
    # chattering and torque
    tg = tr["tau_g"]
    out["chatter_tg_rms"] = float(np.sqrt(np.mean((np.diff(tg) / dt) ** 2))) if len(tg) > 1 else None
    cmd = run.signals.get("cmd_torque")
    if cmd is not None and len(cmd) > 1:
        u = cmd["tau_g_ref"]
        out["chatter_ref_rms"] = float(np.sqrt(np.mean((np.diff(u) / dt) ** 2)))
        lo, hi = tp.get("T_g_min", 0.0), tp.get("T_g_max", 3500.0)
        out["torque_ref_min"], out["torque_ref_max"] = float(u.min()), float(u.max())
        out["torque_limit_violations"] = int(np.sum((u < lo - 1e-9) | (u > hi + 1e-9)))
    tls = tr["tau_ls"]
    out["tls_min_kNm"], out["tls_max_kNm"] = float(tls.min() / 1e3), float(tls.max() / 1e3)
    out["tls_range_kNm"] = out["tls_max_kNm"] - out["tls_min_kNm"]
    out["tg_max"] = float(tg.max())
    fs = run.signals.get("fault_state")
    if fs is not None and len(fs):
        out["zeta_min"] = float(1.0 - fs["F2"].max())
    return out


def metric_rows(m: Mapping[str, Any]):
    """(label, value, unit) rows of the single-run table."""
    keys = [
        ("eta_aero", "eta_aero, eq. ENERGIES__S1_", "%"), ("eta_elec", "eta_elec, eq. ENERGIES__S1_", "%"),
        ("eta_aero_before", "eta_aero before the fault", "%"), ("eta_elec_before", "eta_elec before", "%"),
        ("eta_aero_after", "eta_aero after the fault onset", "%"), ("eta_elec_after", "eta_elec after", "%"),
        ("energy_ideal_kWh", "ideal aerodynamic energy (Cp_max)", "kWh"),
        ("energy_aero_kWh", "aerodynamic energy", "kWh"), ("energy_elec_kWh", "electric energy", "kWh"),
        ("kinetic_change_kWh", "drivetrain kinetic energy change", "kWh"),
        ("e_rms_before", "RMS e (law's speed) settle..fault", "rad/s"),
        ("e_max_before", "max |e| settle..fault", "rad/s"),
        ("e_rms_after", "RMS e after the fault onset", "rad/s"), ("e_max_after", "max |e| after", "rad/s"),
        ("e_rotor_rms_before", "RMS (omega_ref - omega_r) settle..fault", "rad/s"),
        ("e_rotor_max_before", "max |omega_ref - omega_r| settle..fault", "rad/s"),
        ("e_rotor_rms_after", "RMS (omega_ref - omega_r) after", "rad/s"),
        ("e_rotor_max_after", "max |omega_ref - omega_r| after", "rad/s"),
        ("lambda_mean", "mean tip-speed ratio after settle", "1"),
        ("chatter_ref_rms", "chattering RMS dT_G,ref/dt", "N m/s"),
        ("chatter_tg_rms", "RMS dT_G/dt", "N m/s"),
        ("torque_ref_min", "min T_G,ref", "N m"), ("torque_ref_max", "max T_G,ref", "N m"),
        ("torque_limit_violations", "T_G,ref outside the limits", "samples"),
        ("tls_min_kNm", "min T_LS", "kN m"), ("tls_max_kNm", "max T_LS", "kN m"),
        ("tls_range_kNm", "T_LS range", "kN m"), ("zeta_min", "lowest zeta_f", "1"),
    ]
    return [(lab, m.get(k), unit) for k, lab, unit in keys if k in m]


COMPARE_KEYS = ("eta_aero", "eta_elec", "e_rms_before", "e_max_after", "e_rotor_rms_after",
                "chatter_ref_rms", "tls_range_kNm", "torque_ref_max", "energy_elec_kWh")


__all__ = ["compute_metrics_ch5", "params_snapshot", "metric_rows", "SEED_ETA", "REPORT_TOPICS_CH5",
           "COMPARE_KEYS", "fault_onset"]


# --------------------------------------------------------------------------- reports
def run_diagram(run) -> str:
    return str((run.scenario or {}).get("diagram", "ch4"))


