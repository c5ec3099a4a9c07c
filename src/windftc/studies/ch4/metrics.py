"""Chapter-4 metrics of a recorded run: power, speed, pitch, constraints, fault detection.

The metrics of the 4.8 MW benchmark turbine study (:mod:`windftc.studies.ch4`):
||P_g - P_g,opt||_2 against the thesis (Table 4-33), region-III speed error,
pitch travel and rate, constraint violations and the fault diagnoser's
detection delays against the benchmark's requirements.  They read a
:class:`windftc.bag.Run` only; the sample convention and the helpers shared by
every study are in :mod:`windftc.metrics`.  :func:`compute_metrics` returns a
JSON-serialisable dict (SI units unless a key says otherwise).
"""
from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from windftc.metrics import (_col, _episodes, _f, _has, _param, fault_windows, hil_metrics, nominal_dt,
                             rising_edges, sample_durations)

#: ||P_g - P_g,opt||_2 reported by the thesis for the chapter-4 scenario
#: (seed l.2300 and Table tab:4-33, DWPFA-tuned rows).
SEED_PG_ERR_L2: Dict[str, float] = {"PI": 1.6814e8, "FOPID": 1.4923e8, "EM-FOPID": 1.4591e8}



#: Default time after a fault's end during which its flag may still be set
#: without counting as a false alarm, and during which a late detection counts.
DEFAULT_GRACE_S = 5.0



#: Overspeed threshold as a multiple of the nominal generator speed.
DEFAULT_OVERSPEED_FACTOR = 1.1



#: Tolerances for constraint checks: a plant that clamps exactly at the limit
#: must not be reported as violating it because of float round-off.
BETA_TOL_RAD = 1e-6



RATE_TOL_REL = 1e-6



RATE_TOL_ABS = 1e-9



#: |beta_dot| within this fraction of the rate limit counts as "at the limit".
RATE_AT_LIMIT_REL = 1e-3



# --------------------------------------------------------------------------- power
def available_power(run, v_w: np.ndarray) -> np.ndarray:
    """Optimum electrical power in the wind, eta_g * 1/2 rho pi R^2 v^3 Cp_max (W)."""
    eta_g = float(_param(run, "eta_g"))
    rho = float(_param(run, "rho"))
    radius = float(_param(run, "R"))
    cp_max = float(_param(run, "cp_max"))
    v = np.asarray(v_w, dtype=float)
    return eta_g * 0.5 * rho * math.pi * radius**2 * cp_max * v**3



def optimal_power(run) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, P_g_opt, region3)`` on the 'truth' time base.

    ``P_g,opt = min(P_r, eta_g * 0.5 rho pi R^2 v_w^3 Cp_max)`` with the *true*
    effective rotor wind ``v_w`` (eq. GrindEQ__4-27_): the available optimum in
    region II, rated power in region III.  ``region3`` is where the available
    optimum reaches P_r, i.e. where ``P_g,opt == P_r``.
    """
    truth = run.signals["truth"]
    p_r = float(_param(run, "P_r"))
    avail = available_power(run, _col(truth, "v_w"))
    region3 = avail >= p_r
    return np.asarray(truth.t, dtype=float), np.minimum(avail, p_r), region3



def power_metrics(run) -> Dict[str, Any]:
    """Power tracking and energy.

    ``pg_err_l2`` is the plain Euclidean norm of the sampled error vector,
    ``sqrt(sum_k (P_g[k] - P_g,opt[k])^2)`` over every 'truth' sample of the
    run (dt = 0.01 s), which is how the thesis reports
    ||P_g - P_g,opt||_2 (seed l.2300: PI 1.6814e8, FOPID 1.4923e8, EM-FOPID
    1.4591e8).  It therefore scales with sqrt(number of samples); the
    sample-rate independent time-integral form ``sqrt(int e^2 dt)`` is
    ``pg_err_l2_time`` (W*sqrt(s)).  ``pg_err_l2_rated`` is the same vector
    norm against the constant target P_r (the thesis' "maintain 4.8e6 W at all
    times" reading), reported because the seed does not say which one it used.
    P_g is the true electrical power (channel ``p_g`` of 'truth').
    """
    truth = run.signals["truth"]
    t, p_opt, region3 = optimal_power(run)
    p_g = _col(truth, "p_g")
    dur = sample_durations(t, nominal_dt(run))
    err = p_g - p_opt
    p_r = float(_param(run, "P_r"))
    total = float(dur.sum())
    energy_j = float(np.sum(p_g * dur))
    return {
        "pg_err_l2": float(np.sqrt(np.sum(err * err))),
        "pg_err_l2_time": float(np.sqrt(np.sum(err * err * dur))),
        "pg_err_rms": _f(np.sqrt(np.sum(err * err * dur) / total)) if total > 0 else None,
        "pg_err_l2_rated": float(np.linalg.norm(p_g - p_r)),
        "samples": int(t.size),
        "duration_s": total,
        "region3_fraction": _f(float(dur[region3].sum()) / total) if total > 0 else None,
        "energy_MWh": energy_j / 3.6e9,
        "energy_opt_MWh": float(np.sum(p_opt * dur)) / 3.6e9,
        "mean_power_W": _f(energy_j / total) if total > 0 else None,
    }



# --------------------------------------------------------------------------- speed
def speed_metrics(run) -> Dict[str, Any]:
    """RMS of the generator-speed error ``omega_g - omega_nom``.

    ``omega_g_rms_err`` is over region III only (``P_g,opt == P_r``, see
    :func:`optimal_power`), where the pitch loop regulates omega_g to
    omega_nom; ``omega_g_rms_err_all`` over the whole run (in region II the
    speed is deliberately below nominal, so that number mixes in the tracking
    of the optimal tip-speed ratio).  Time-weighted RMS, true speed.
    """
    truth = run.signals["truth"]
    t, _, region3 = optimal_power(run)
    w_nom = float(_param(run, "omega_nom"))
    e = _col(truth, "omega_g") - w_nom
    dur = sample_durations(t, nominal_dt(run))

    def rms(mask):
        d = dur[mask]
        return _f(np.sqrt(np.sum(e[mask] ** 2 * d) / d.sum())) if d.sum() > 0 else None

    all_mask = np.ones_like(region3)
    return {
        "omega_g_rms_err": rms(region3),
        "omega_g_rms_err_all": rms(all_mask),
        "omega_g_max": _f(np.max(e) + w_nom) if e.size else None,
        "omega_nom": w_nom,
    }



# --------------------------------------------------------------------------- pitch
def _blade_rates(truth, i: int, beta: np.ndarray, t: np.ndarray) -> np.ndarray:
    name = f"beta_dot{i}"
    if name in truth.names:
        return _col(truth, name)
    return np.gradient(beta, t) if beta.size > 1 else np.zeros_like(beta)



def pitch_metrics(run) -> Dict[str, Any]:
    """Pitch travel, peak rate and rate-limit usage per blade (true angles).

    travel = sum_k |beta[k+1] - beta[k]|; rates from the true ``beta_dot{i}``
    channels (finite differences if absent); ``rate_limit_fraction`` is the
    fraction of samples with |beta_dot| >= (1 - 1e-3) * beta_rate_max.
    """
    truth = run.signals["truth"]
    t = np.asarray(truth.t, dtype=float)
    rate_max = float(_param(run, "beta_rate_max"))
    blades: Dict[str, Any] = {}
    total = 0.0
    for i in (1, 2, 3):
        beta = _col(truth, f"beta{i}")
        rate = np.abs(_blade_rates(truth, i, beta, t))
        travel = float(np.sum(np.abs(np.diff(beta))))
        total += travel
        at_lim = rate >= rate_max * (1.0 - RATE_AT_LIMIT_REL)
        blades[f"beta{i}"] = {
            "travel_rad": travel,
            "travel_deg": math.degrees(travel),
            "max_rate_rad_s": float(rate.max()) if rate.size else 0.0,
            "max_rate_deg_s": math.degrees(float(rate.max())) if rate.size else 0.0,
            "rate_limit_fraction": float(at_lim.mean()) if rate.size else 0.0,
        }
    return {"blades": blades, "travel_total_rad": total, "travel_total_deg": math.degrees(total),
            "beta_rate_max": rate_max}



def violation_metrics(run, overspeed_factor: float = DEFAULT_OVERSPEED_FACTOR) -> Dict[str, Any]:
    """Constraint violations of the true plant.

    Each entry counts samples, episodes (rising edges) and duration (s) where
    *any* blade (for pitch) breaks the constraint, plus the worst value:
    ``beta_below_min`` (beta < beta_min - 1e-6 rad), ``beta_above_max``,
    ``beta_rate`` (|beta_dot| > beta_rate_max * (1 + 1e-6) + 1e-9) and
    ``overspeed`` (omega_g > overspeed_factor * omega_nom).
    """
    truth = run.signals["truth"]
    t = np.asarray(truth.t, dtype=float)
    dur = sample_durations(t, nominal_dt(run))
    b_min = float(_param(run, "beta_min"))
    b_max = float(_param(run, "beta_max"))
    rate_max = float(_param(run, "beta_rate_max"))
    w_lim = overspeed_factor * float(_param(run, "omega_nom"))
    betas = np.column_stack([_col(truth, f"beta{i}") for i in (1, 2, 3)])
    rates = np.column_stack([np.abs(_blade_rates(truth, i, betas[:, i - 1], t)) for i in (1, 2, 3)])
    omega_g = _col(truth, "omega_g")
    bmin_all = betas.min(axis=1)
    bmax_all = betas.max(axis=1)
    rmax_all = rates.max(axis=1)
    out = {}
    below = bmin_all < b_min - BETA_TOL_RAD
    out["beta_below_min"] = {**_episodes(below, dur), "limit": b_min,
                             "worst": _f(bmin_all.min()) if below.any() else None}
    above = bmax_all > b_max + BETA_TOL_RAD
    out["beta_above_max"] = {**_episodes(above, dur), "limit": b_max,
                             "worst": _f(bmax_all.max()) if above.any() else None}
    fast = rmax_all > rate_max * (1.0 + RATE_TOL_REL) + RATE_TOL_ABS
    out["beta_rate"] = {**_episodes(fast, dur), "limit": rate_max,
                        "worst": _f(rmax_all.max()) if fast.any() else None}
    over = omega_g > w_lim
    out["overspeed"] = {**_episodes(over, dur), "limit": w_lim,
                        "worst": _f(omega_g.max()) if over.any() else None}
    return out



def actuator_flag(w: Mapping[str, Any]) -> Optional[str]:
    """The fault diagnoser's isolation flag of an actuator/system fault window."""
    if w.get("id") in ("F5", "F6") and w.get("target") is not None:
        return f"{w['id']}_{w['target']}"
    if w.get("id") in ("F7", "F8"):
        return str(w["id"])
    return None



#: Detection-time requirements of the benchmark per fault class, in samples of Ts = 0.01 s,
#: the one home of these numbers: sensor faults 10 Ts, pressure drop 8 Ts, air content
#: 600 Ts, converter offset 3 Ts, none for the drivetrain.  RECALLED from the 2013 paper
#: (Odgaard, Stoustrup & Kinnaert, IEEE TCST 21(4)), NOT VERIFIED: its table could not be
#: read here, and the benchmark's data file ([A] in docs/seed-notes.md) states none.
#: Keyed by the thesis class the report scores (benchmark 6 -> F5, 7 -> F6, 8 -> F8).
REQUIREMENT_TS: Dict[str, Optional[int]] = {
    "F1": 10, "F2": 10, "F3": 10, "F4": 10, "F5": 8, "F6": 600, "F7": None, "F8": 3,
}



BENCHMARK_TS = 0.01



def requirement_s(fault_id: str) -> Optional[float]:
    """The benchmark's detection-time requirement of a fault class (s), None where none is stated."""
    n = REQUIREMENT_TS.get(fault_id)
    return None if n is None else n * BENCHMARK_TS



def detection_metrics(run, grace: float = DEFAULT_GRACE_S) -> Dict[str, Any]:
    """Detection delay per sensor fault and false alarms per flag channel.

    For each scenario fault window whose category is 'sensor' and whose target
    is an 'fdi_flags' channel: ``delay_s`` = first flag sample (value >= 0.5)
    with ``start <= t <= end + grace`` minus ``start`` (None if never), and
    ``coverage`` = fraction of ``[start, end]`` with the flag set.  Sensor
    faults on channels without a flag are listed as 'no flag channel';
    actuator and system faults (F5-F8) are scored on the fault diagnoser's
    isolation flags (``fdi_actuator``: ``F5_<blade>``, ``F6_<blade>``, ``F7``,
    ``F8``; ``detect_delay_s`` from its first alarm for that actuator) when
    they are recorded, else listed as 'not observed by the sensor observer'.

    A false alarm is a rising edge of a flag channel outside every
    ``[start, end + grace]`` window of the sensor faults targeting that
    channel; ``false_alarm_time_s`` is the time the flag is set outside those
    windows.  Edges that fall inside an actuator/system fault window are also
    counted in ``during_other_fault`` (the alarm is still false: the sensor is
    healthy, but the cause is visible).
    """
    windows = fault_windows(run)
    have_flags = _has(run, "fdi_flags")
    faults: List[Dict[str, Any]] = []
    flags = run.signals["fdi_flags"] if have_flags else None
    ft = np.asarray(flags.t, dtype=float) if have_flags else np.zeros(0)
    fdur = sample_durations(ft, nominal_dt(run)) if have_flags else np.zeros(0)
    names = tuple(flags.names) if have_flags else ()
    on = {n: _col(flags, n) >= 0.5 for n in names}

    have_act = _has(run, "fdi_actuator")
    act = run.signals["fdi_actuator"] if have_act else None
    at = np.asarray(act.t, dtype=float) if have_act else np.zeros(0)
    adur = sample_durations(at, nominal_dt(run)) if have_act else np.zeros(0)
    act_on = {n: _col(act, n) >= 0.5 for n in act.names} if have_act else {}

    for w in windows:
        row = {k: w[k] for k in ("id", "kind", "category", "target", "start", "end")}
        row.update(delay_s=None, detected=False, coverage=None)
        if w["category"] == "sensor" and w["target"] in on:
            flag = on[w["target"]]
            cand = np.flatnonzero(flag & (ft >= w["start"] - 1e-9) & (ft <= w["end"] + grace + 1e-9))
            if cand.size:
                row["delay_s"] = float(ft[cand[0]] - w["start"])
                row["detected"] = True
            inside = (ft >= w["start"] - 1e-9) & (ft < w["end"] - 1e-9)
            d_in = fdur[inside].sum()
            row["coverage"] = _f(fdur[inside & flag].sum() / d_in) if d_in > 0 else None
            row["status"] = "detected" if row["detected"] else "missed"
        elif w["category"] == "sensor":
            row["status"] = "no fdi_flags recorded" if not have_flags else "no flag channel"
        elif actuator_flag(w) in act_on:
            # the fault diagnoser's isolation flag (F5_b, F6_b, F7, F8); detection = its
            # first alarm of any class for the same actuator (pitch<b>, or the flag itself)
            flag = act_on[actuator_flag(w)]
            cand = np.flatnonzero(flag & (at >= w["start"] - 1e-9) & (at <= w["end"] + grace + 1e-9))
            if cand.size:
                row["delay_s"] = float(at[cand[0]] - w["start"])
                row["detected"] = True
            det = act_on.get(f"pitch{w['target']}") if w["id"] in ("F5", "F6") else flag
            dc = np.flatnonzero(det & (at >= w["start"] - 1e-9) & (at <= w["end"] + grace + 1e-9))
            row["detect_delay_s"] = float(at[dc[0]] - w["start"]) if dc.size else None
            inside = (at >= w["start"] - 1e-9) & (at < w["end"] - 1e-9)
            d_in = adur[inside].sum()
            row["coverage"] = _f(adur[inside & flag].sum() / d_in) if d_in > 0 else None
            row["status"] = "detected" if row["detected"] else "missed"
        else:
            row["status"] = "not observed by the sensor observer"
        row["requirement_s"] = requirement_s(w["id"])
        row["meets_requirement"] = (None if row["requirement_s"] is None or not row["detected"]
                                    else bool(row["delay_s"] <= row["requirement_s"] + 1e-9))
        faults.append(row)

    other = [w for w in windows if w["category"] != "sensor"]
    false_alarms: Dict[str, Any] = {}
    for n in names:
        ok = np.zeros(ft.size, dtype=bool)
        for w in windows:
            if w["category"] == "sensor" and w["target"] == n:
                ok |= (ft >= w["start"] - 1e-9) & (ft <= w["end"] + grace + 1e-9)
        edges = rising_edges(on[n])
        bad = edges[~ok[edges]]
        in_other = sum(1 for k in bad if any(o["start"] <= ft[k] <= o["end"] + grace for o in other))
        false_alarms[n] = {
            "count": int(bad.size),
            "false_alarm_time_s": float(fdur[on[n] & ~ok].sum()),
            "first_times_s": [float(ft[k]) for k in bad[:10]],
            "during_other_fault": int(in_other),
        }
    # the diagnoser's flags: an alarm outside every window of the faults it names is false
    for n, flag in act_on.items():
        mine = [w for w in windows if w["category"] != "sensor" and
                (actuator_flag(w) == n or (n.startswith("pitch") and w["id"] in ("F5", "F6")
                                           and n == f"pitch{w['target']}"))]
        ok = np.zeros(at.size, dtype=bool)
        for w in mine:
            ok |= (at >= w["start"] - 1e-9) & (at <= w["end"] + grace + 1e-9)
        edges = rising_edges(flag)
        bad = edges[~ok[edges]]
        false_alarms[f"diagnoser:{n}"] = {
            "count": int(bad.size), "false_alarm_time_s": float(adur[flag & ~ok].sum()),
            "first_times_s": [float(at[k]) for k in bad[:10]], "during_other_fault": 0}
    return {
        "grace_s": float(grace),
        "faults": faults,
        "false_alarms": false_alarms,
        "false_alarms_total": int(sum(v["count"] for v in false_alarms.values())),
        "false_alarm_time_total_s": float(sum(v["false_alarm_time_s"] for v in false_alarms.values())),
        "flags_recorded": bool(have_flags),
    }



# --------------------------------------------------------------------------- all
def compute_metrics(run, *, grace: float = DEFAULT_GRACE_S,
                    overspeed_factor: float = DEFAULT_OVERSPEED_FACTOR) -> Dict[str, Any]:
    """All metrics of one run as a JSON-serialisable dict (SI units).

    Top-level keys: ``run_id``, the power metrics (``pg_err_l2``,
    ``pg_err_l2_time``, ``pg_err_rms``, ``pg_err_l2_rated``, ``energy_MWh``,
    ``mean_power_W``, ...), the speed metrics (``omega_g_rms_err`` in region
    III, ``omega_g_rms_err_all``), ``pitch`` (per-blade travel/rate),
    ``violations`` and ``detection``.  See the per-group functions for the
    exact definitions.
    """
    if not _has(run, "truth"):
        raise ValueError(f"run '{getattr(run, 'run_id', '?')}' has no 'truth' samples")
    out: Dict[str, Any] = {"run_id": str(run.run_id)}
    out.update(power_metrics(run))
    out.update(speed_metrics(run))
    out["pitch"] = pitch_metrics(run)
    out["violations"] = violation_metrics(run, overspeed_factor)
    out["detection"] = detection_metrics(run, grace)
    if _has(run, "applied"):
        out["hil"] = hil_metrics(run)
    return out



def seed_reference(label: str) -> Optional[float]:
    """Thesis ||P_g - P_g,opt||_2 for a controller label (PI, FOPID/OFOPID, EM-FOPID/EM-OFOPID)."""
    key = "".join(ch for ch in str(label).upper() if ch.isalnum())
    key = key.replace("OFOPID", "FOPID")
    table = {"PI": "PI", "FOPID": "FOPID", "EMFOPID": "EM-FOPID"}
    return SEED_PG_ERR_L2.get(table.get(key, ""), None)
