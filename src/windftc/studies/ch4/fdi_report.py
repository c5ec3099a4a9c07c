"""FDI table of the benchmark faults on both pitch realisations (issues 12, 18).

``python -m windftc.studies.ch4.fdi_report [--out reports/fdi] [--seeds 5] [--duration S]`` runs, in
process (fused loop), ``odgaard2013`` (the benchmark data file's nine faults and the
benchmark model's sensor noise) on both pitch realisations (:data:`REALISATIONS`:
``benchmark`` = the model's tf2ss state switch, ``physical`` = continuous angle), with
the PI and the EM-FOPID pitch laws, over wind seeds 1..``--seeds``; and prints the FDI
table: detection and isolation delay per fault (median and range over the seeds),
false alarms and misses against the benchmark requirement (:data:`windftc.studies.ch4.metrics.REQUIREMENT_TS`),
with the known-signal bound (:func:`pitch_detectability`) beside each pitch fault for
the realisation it applies to.  Markdown + JSON in ``--out``.

``--accommodation`` runs the issue-12 comparison instead: ``odgaard2013`` and
``thesis_ch4`` in the three accommodation modes (:data:`MODES`: ``none`` = PI,
``passive`` = EM-FOPID, ``active`` = EM-FOPID in ``ch4_ftc`` with the diagnoser's
accommodation) with the fault-window metrics, and ``fault_free`` over wind seeds.
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import time
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from windftc_interfaces.scenario import Scenario, load_scenario
from windftc_interfaces.contract import TOPICS

from .metrics import REQUIREMENT_TS, requirement_s

#: Accommodation modes: (pitch law, diagram).
MODES: Mapping[str, Tuple[str, str]] = {
    "none": ("pi", "ch4"),
    "passive": ("em_fopid", "ch4"),
    "active": ("em_fopid", "ch4_ftc"),
}
RECORD = ("truth", "fdi_flags", "fdi_actuator", "fdi_ident", "fault_state", "cmd_pitch")
GRACE_S = 5.0


#: Pitch realisation -> turbine file of the odgaard2013 runs (the same sensor noise, the
#: benchmark model's; only ``pitch.realisation`` differs).
REALISATIONS: Mapping[str, str] = {
    "benchmark": "odgaard2013_4p8mw.yaml",
    "physical": "odgaard2013_physical_4p8mw.yaml",
}
#: Pitch laws of the FDI table: label -> accommodation mode (its law, plain ch4 diagram).
LAWS: Mapping[str, str] = {"PI": "none", "EM-FOPID": "passive"}


def _scenario(name_or_sc, mode: str, seed: Optional[int] = None,
              duration: Optional[float] = None, turbine: Optional[str] = None) -> Scenario:
    from windftc.campaign import wind_for_seed

    sc = load_scenario(name_or_sc) if isinstance(name_or_sc, str) else name_or_sc
    if turbine is not None:
        sc = sc.with_overrides(turbine=turbine)
    if seed is not None:
        sc = sc.with_overrides(seed=seed, wind=wind_for_seed(sc.wind, seed))
    if duration is not None:
        sc = sc.with_overrides(duration=duration)
    law, _ = MODES[mode]
    ctl = copy.deepcopy(dict(sc.controllers))
    ctl["pitch"] = {**dict(ctl.get("pitch") or {}), "algorithm": law}
    return sc.with_overrides(controllers=ctl)


def run_mode(sc: Scenario, mode: str = "none", record: Sequence[str] = RECORD,
             diagnoser: Optional[Mapping[str, Any]] = None) -> Dict[str, np.ndarray]:
    """Run ``sc`` in process with the mode's diagram; returns ``{'t': times, key: samples}``."""
    from windftc_control.ftc import CH4_FTC
    from windftc_interfaces.diagram import CH4, build_component

    from windftc_interfaces.fused import FusedLoop
    from windftc.sim import sample_times

    dia = CH4_FTC if MODES[mode][1] == "ch4_ftc" else CH4
    comps = {}
    for b in dia.blocks:
        kw = {"values": dict(diagnoser)} if (b.name == "fault_diagnoser" and diagnoser) else {}
        comps[b.name] = build_component(b, sc, **kw)
    times = sample_times(sc)
    loop = FusedLoop(dia, comps, times, tuple(record))
    rec = loop.run_chunk(len(times))
    out = {k: v for k, v in rec.items()}
    out["t"] = times[:len(next(iter(rec.values())))]
    return out


# ------------------------------------------------------------------ FDI table
def _windows(sc: Scenario) -> List[Dict[str, Any]]:
    out = []
    for f in sc.faults:
        if f.kind.startswith("sensor"):
            for tg in f.targets:
                out.append(dict(id=f.id, kind=f.kind, start=f.start, end=f.end, target=tg,
                                detect=("fdi_flags", None), isolate=("fdi_flags", tg)))
        elif f.kind in ("pitch_hydraulic", "pitch_air"):
            out.append(dict(id=f.id, kind=f.kind, start=f.start, end=f.end, target=f"blade {f.blade}",
                            detect=("fdi_actuator", f"pitch{f.blade}"),
                            isolate=("fdi_actuator", f"{f.id}_{f.blade}")))
        else:
            out.append(dict(id=f.id, kind=f.kind, start=f.start, end=f.end, target="-",
                            detect=("fdi_actuator", f.id), isolate=("fdi_actuator", f.id)))
    return out


def _first(t, on, start, end, grace=GRACE_S):
    k = np.flatnonzero(on & (t >= start - 1e-9) & (t <= end + grace + 1e-9))
    return float(t[k[0]] - start) if k.size else None


def fdi_table(sc: Scenario, rec: Mapping[str, np.ndarray], grace: float = GRACE_S) -> Dict[str, Any]:
    """Detection / isolation delay per fault window, false alarms per flag channel."""
    t = rec["t"]
    flags = {key: (TOPICS[key].channel_names, rec[key] >= 0.5) for key in ("fdi_flags", "fdi_actuator")
             if key in rec}
    rows = []
    wins = _windows(sc)
    for w in wins:
        key, ch = w["detect"]
        names, on = flags[key]
        det_on = on.any(axis=1) if ch is None else on[:, names.index(ch)]
        ikey, ich = w["isolate"]
        inames, ion = flags[ikey]
        iso_on = ion[:, inames.index(ich)]
        d = _first(t, det_on, w["start"], w["end"], grace)
        i = _first(t, iso_on, w["start"], w["end"], grace)
        req = REQUIREMENT_TS.get(w["id"])
        rows.append(dict(id=w["id"], kind=w["kind"], target=w["target"], start=w["start"], end=w["end"],
                         detection_delay_s=d, isolation_delay_s=i, detected=d is not None,
                         isolated=i is not None,
                         requirement_s=requirement_s(w["id"]),
                         meets_requirement=None if (req is None or i is None)
                         else bool(i <= requirement_s(w["id"]) + 1e-9)))
    false_alarms: Dict[str, int] = {}
    for key, (names, on) in flags.items():
        for j, n in enumerate(names):
            ok = np.zeros(t.size, dtype=bool)
            for w in wins:
                for k2, c2 in (w["detect"], w["isolate"]):
                    if k2 == key and (c2 == n or c2 is None):
                        ok |= (t >= w["start"] - 1e-9) & (t <= w["end"] + grace + 1e-9)
            col = on[:, j]
            edges = np.flatnonzero(col[1:] & ~col[:-1]) + 1
            if col.size and col[0]:
                edges = np.r_[0, edges]
            bad = int((~ok[edges]).sum())
            if bad:
                false_alarms[f"{key}.{n}"] = bad
    return {"faults": rows, "false_alarms": false_alarms,
            "false_alarms_total": int(sum(false_alarms.values())),
            "missed": int(sum(1 for r in rows if not r["detected"]))}


# ------------------------------------------------------------------ detectability bound
#: False-alarm probability per decision of the best-case detector (one decision per window:
#: ~5e4 windows of 8 samples in a 4400 s run, so 1e-6 still allows a false alarm in 5 % of runs).
BOUND_ALPHA = 1e-6


def pitch_detectability(sc: Scenario, rec: Mapping[str, np.ndarray], blade: int, start: float,
                        n_samples: int, alpha: float = BOUND_ALPHA) -> Dict[str, float]:
    """Best-case detectability of a pitch-actuator fault within ``n_samples`` of its onset.

    The *known-signal* bound: a detector that knows the fault exactly (onset,
    omega_n, zeta, the pitch references) decides between "nominal" and
    "faulty" from the two pitch sensors of the blade.  Its signal is the
    noise-free residual ``r_k = beta_faulty,k - beta_nominal,k``: the recorded
    true angle minus the nominal actuator (eq. 4-6, the plant's own step,
    exact ZOH or saturated RK4, and substeps) driven by the recorded references from the true state at
    the onset.  With the mean of the two sensors (noise sigma/sqrt 2) the
    Neyman-Pearson test has deflection ``d = sqrt(sum r_k^2) / (sigma/sqrt 2)``
    and detection probability ``Phi(d - z_alpha)`` at false-alarm probability
    ``alpha``.  No test on these sensors does better, so ``P_D`` well below 1
    proves a requirement unattainable with the benchmark's sensor noise.
    """
    from scipy.stats import norm

    from windftc_plant.kernel import PLANT_SCHEMA
    from windftc_plant.pitch import N_ZOH, pitch_step, zoh_load

    from windftc_interfaces.diagram import CH4, build_component

    plant = build_component(CH4.block("plant"), sc)
    par = plant.arrays()[1]
    ix = PLANT_SCHEMA.index
    n_sub = int(par[ix("substeps")])
    h = sc.dt / n_sub
    lo, hi, rate = par[ix("beta_min_deg")], par[ix("beta_max_deg")], par[ix("rate_max_deg_s")]
    sigma = par[ix("sigma_beta_deg")]
    z = zoh_load(par[ix("omega_n")], par[ix("zeta")], h, np.zeros(N_ZOH), 0)
    names = TOPICS["truth"].channel_names
    t = rec["t"]
    k0 = int(np.flatnonzero(t >= start - 1e-9)[0])
    b = rec["truth"][k0, names.index(f"beta{blade}")]
    v = rec["truth"][k0, names.index(f"beta_dot{blade}")]
    u = rec["cmd_pitch"][:, blade - 1]
    e2 = 0.0
    for k in range(n_samples):
        for _ in range(n_sub):
            b, v = pitch_step(b, v, u[k0 + k], h, z, rate, lo, hi)[:2]
        e2 += (rec["truth"][k0 + k + 1, names.index(f"beta{blade}")] - b) ** 2
    d = math.sqrt(e2) / (sigma / math.sqrt(2.0))
    return {"samples": n_samples, "residual_rms_deg": math.degrees(math.sqrt(e2 / n_samples)),
            "deflection": d, "alpha": alpha, "best_case_pd": float(norm.cdf(d - norm.isf(alpha)))}


def detectability_bounds(sc: Scenario, rec: Mapping[str, np.ndarray]) -> List[Dict[str, Any]]:
    """:func:`pitch_detectability` of every pitch-actuator window within its requirement."""
    out = []
    for f in sc.faults:
        req = REQUIREMENT_TS.get(f.id)
        if f.kind in ("pitch_hydraulic", "pitch_air") and req:
            out.append(dict(id=f.id, start=f.start, blade=f.blade,
                            **pitch_detectability(sc, rec, f.blade, f.start, req)))
    return out


# ------------------------------------------------------------------ window metrics
def _turbine(sc: Scenario):
    from pathlib import Path as _P

    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    base = _P(sc.source).parent if sc.source else None
    return TurbineParams.load(resolve_turbine_file(sc.turbine, base))


def window_metrics(sc: Scenario, rec: Mapping[str, np.ndarray]) -> List[Dict[str, Any]]:
    """||P_g - P_g,opt||_2, RMS of omega_g - omega_nom and pitch travel inside each fault window."""
    from windftc_plant.aero import cp_max_search

    tp = _turbine(sc)
    cp_max, _ = cp_max_search(tp.cp_coefficients)
    names = TOPICS["truth"].channel_names
    tr = rec["truth"]
    t = rec["t"]
    col = {n: tr[:, i] for i, n in enumerate(names)}
    p_opt = np.minimum(tp.P_r, tp.eta_g * 0.5 * tp.air_density * math.pi * tp.radius ** 2
                       * col["v_w"] ** 3 * cp_max)
    out = []
    seen = set()
    for f in sc.faults:
        key = (f.id, f.start, f.end)
        if key in seen:
            continue
        seen.add(key)
        m = (t >= f.start - 1e-9) & (t < f.end - 1e-9)
        idx = np.flatnonzero(m)
        beta = np.stack([col["beta1"], col["beta2"], col["beta3"]], axis=1)
        j0, j1 = idx[0], idx[-1]
        travel = float(np.abs(np.diff(beta[j0:j1 + 1], axis=0)).sum()) * 180.0 / math.pi
        out.append(dict(id=f.id, start=f.start, end=f.end,
                        pg_err_l2=float(np.linalg.norm(col["p_g"][m] - p_opt[m])),
                        speed_rms=float(np.sqrt(np.mean((col["omega_g"][m] - tp.omega_nom) ** 2))),
                        pitch_travel_deg=travel))
    return out


# ------------------------------------------------------------------ the table on both realisations
def realisation_runs(seeds: Sequence[int], realisations: Sequence[str] = tuple(REALISATIONS),
                     laws: Sequence[str] = tuple(LAWS), duration: Optional[float] = None,
                     scenario: str = "odgaard2013", log=print) -> Dict[str, Any]:
    """FDI table and pitch bounds of ``scenario`` per (realisation, law, seed)."""
    out: Dict[str, Any] = {}
    for real in realisations:
        for law in laws:
            for seed in seeds:
                t0 = time.time()
                sc = _scenario(scenario, LAWS[law], seed=seed, duration=duration,
                               turbine=REALISATIONS[real])
                rec = run_mode(sc, LAWS[law])
                out.setdefault(real, {}).setdefault(law, {})[int(seed)] = {
                    "fdi": fdi_table(sc, rec), "bounds": detectability_bounds(sc, rec),
                    "wall_s": time.time() - t0}
                tab = out[real][law][int(seed)]["fdi"]
                log(f"{scenario} {real} {law} seed {seed}: {time.time() - t0:.1f} s, false alarms "
                    f"{tab['false_alarms_total']}, missed {tab['missed']}", flush=True)
    return out


def _stat(xs: Sequence[Optional[float]]) -> str:
    got = sorted(x for x in xs if x is not None)
    if not got:
        return f"none in {len(xs)}/{len(xs)}"
    med = float(np.median(got))
    rng = f" [{got[0]:.2f}, {got[-1]:.2f}]" if len(got) > 1 else ""
    miss = f", none in {len(xs) - len(got)}/{len(xs)}" if len(got) < len(xs) else ""
    return f"{med:.2f}{rng}{miss}"


def _row_key(r: Mapping[str, Any]) -> Tuple[str, str, float]:
    return (r["id"], str(r["target"]), float(r["start"]))


def realisation_markdown(runs: Mapping[str, Any]) -> str:
    """One table per realisation: every fault window, both laws, over the seeds."""
    lines = []
    for real, by_law in runs.items():
        laws = list(by_law)
        seeds = list(next(iter(by_law.values())))
        lines.append(f"### `odgaard2013`, pitch realisation `{real}` ({REALISATIONS[real]}), "
                     f"wind seeds {seeds[0]}-{seeds[-1]}\n")
        lines.append("Delays in s from the onset: median [min, max] over the seeds; 'met' = runs "
                     "whose isolation delay is within the requirement.\n")
        head = "| fault | target | window (s) | requirement (s) |"
        sep = "|---|---|---|---|"
        for law in laws:
            head += f" {law} detection | {law} isolation | {law} met |"
            sep += "---|---|---|"
        lines += [head, sep]
        first = by_law[laws[0]][seeds[0]]["fdi"]["faults"]
        for r0 in first:
            key = _row_key(r0)
            req = r0["requirement_s"]
            row = (f"| {r0['id']} | {r0['target']} | {r0['start']:g}-{r0['end']:g} | "
                   f"{'-' if req is None else f'{req:g}'} |")
            for law in laws:
                rows = [next(r for r in by_law[law][s]["fdi"]["faults"] if _row_key(r) == key)
                        for s in seeds]
                met = [r["meets_requirement"] for r in rows]
                row += (f" {_stat([r['detection_delay_s'] for r in rows])} |"
                        f" {_stat([r['isolation_delay_s'] for r in rows])} |"
                        f" {'-' if req is None else f'{sum(bool(m) for m in met)}/{len(rows)}'} |")
            lines.append(row)
        lines.append("")
        for law in laws:
            fa = {s: by_law[law][s]["fdi"]["false_alarms_total"] for s in seeds}
            ms = {s: by_law[law][s]["fdi"]["missed"] for s in seeds}
            detail = {s: by_law[law][s]["fdi"]["false_alarms"] for s in seeds if fa[s]}
            lines.append(f"* {law}: false alarms {sum(fa.values())} over {len(seeds)} runs"
                         f"{' ' + str(detail) if detail else ''}; missed detections {sum(ms.values())}")
        lines.append("\nKnown-signal bound within the requirement (`pitch_detectability`, the best "
                     f"detector at false-alarm probability {BOUND_ALPHA:g}), this realisation:\n")
        lines.append("| fault | law | samples | deflection d: median [min, max] | best-case P_D: min-max |")
        lines.append("|---|---|---|---|---|")
        for fid in ("F5", "F6"):
            for law in laws:
                bs = [b for s in seeds for b in by_law[law][s]["bounds"] if b["id"] == fid]
                if not bs:
                    continue
                d = sorted(b["deflection"] for b in bs)
                pd = sorted(b["best_case_pd"] for b in bs)
                lines.append(f"| {fid} blade {bs[0]['blade']} | {law} | {bs[0]['samples']} | "
                             f"{np.median(d):.2f} [{d[0]:.2f}, {d[-1]:.2f}] | {pd[0]:.2g}-{pd[-1]:.2g} |")
        lines.append("")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ main
def _fmt(x, nd=2):
    return "-" if x is None else (f"{x:.{nd}f}" if isinstance(x, float) else str(x))


def markdown(results: Mapping[str, Any]) -> str:
    lines = []
    for scen, by_mode in results["scenarios"].items():
        lines.append(f"### FDI table, `{scen}` (mode none = PI)\n")
        tab = by_mode["none"]["fdi"]
        lines.append("| fault | kind | target | window (s) | detection delay (s) | isolation delay (s) "
                     "| benchmark requirement (s) | met |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for r in tab["faults"]:
            met = "-" if r["meets_requirement"] is None else ("yes" if r["meets_requirement"] else "no")
            lines.append(f"| {r['id']} | {r['kind']} | {r['target']} | {r['start']:g}-{r['end']:g} | "
                         f"{_fmt(r['detection_delay_s'])} | {_fmt(r['isolation_delay_s'])} | "
                         f"{_fmt(r['requirement_s'])} | {met} |")
        bounds = [(mode, b) for mode, res in by_mode.items() for b in res.get("bounds", [])]
        if bounds:
            lines.append("\nBest-case (known-signal) detectability within the requirement "
                         f"(`pitch_detectability`, false-alarm probability {BOUND_ALPHA:g}):\n")
            lines.append("| fault | mode | samples | noise-free residual RMS (deg) | deflection d | best-case P_D |")
            lines.append("|---|---|---|---|---|---|")
            for mode, b in bounds:
                lines.append(f"| {b['id']} blade {b['blade']} | {mode} | {b['samples']} | "
                             f"{b['residual_rms_deg']:.4f} | {b['deflection']:.3f} | {b['best_case_pd']:.2e} |")
        for mode, res in by_mode.items():
            lines.append(f"\nfalse alarms ({mode}): {res['fdi']['false_alarms_total']} "
                         f"{res['fdi']['false_alarms'] or ''}; missed: {res['fdi']['missed']}")
        lines.append(f"\n### Fault-window metrics, `{scen}`\n")
        lines.append("| fault | window (s) | mode | ‖P_g − P_g,opt‖₂ (W) | ω_g RMS err (rad/s) | pitch travel (deg) |")
        lines.append("|---|---|---|---|---|---|")
        for i, w in enumerate(by_mode["none"]["windows"]):
            for mode in by_mode:
                x = by_mode[mode]["windows"][i]
                lines.append(f"| {x['id']} | {x['start']:g}-{x['end']:g} | {mode} | {x['pg_err_l2']:.5g} | "
                             f"{x['speed_rms']:.4f} | {x['pitch_travel_deg']:.1f} |")
        lines.append("")
    ff = results.get("fault_free")
    if ff:
        lines.append(f"### fault_free, {len(ff)} wind seeds, {results['fault_free_duration']:g} s each\n")
        lines.append("| seed | false alarms (all flags) | detail |")
        lines.append("|---|---|---|")
        for s, r in ff.items():
            lines.append(f"| {s} | {r['false_alarms_total']} | {r['false_alarms'] or ''} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m windftc.studies.ch4.fdi_report", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="reports/fdi")
    ap.add_argument("--seeds", type=int, default=5, help="wind seeds 1..N")
    ap.add_argument("--duration", type=float, default=None, help="shorten every run (s)")
    ap.add_argument("--realisations", default=",".join(REALISATIONS))
    ap.add_argument("--laws", default=",".join(LAWS))
    ap.add_argument("--accommodation", action="store_true",
                    help="the issue-12 accommodation comparison instead (--scenarios, --modes)")
    ap.add_argument("--scenarios", default="odgaard2013,thesis_ch4")
    ap.add_argument("--modes", default="none,passive,active")
    ap.add_argument("--ff-duration", type=float, default=None)
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if not a.accommodation:
        bad = [x for x in a.realisations.split(",") if x not in REALISATIONS] + \
              [x for x in a.laws.split(",") if x not in LAWS]
        if bad:
            print(f"fdi_report: unknown realisation/law {bad} (known: {list(REALISATIONS)}, {list(LAWS)})")
            return 2
        runs = realisation_runs(range(1, a.seeds + 1), a.realisations.split(","), a.laws.split(","),
                                a.duration)
        (out / "fdi_realisations.json").write_text(json.dumps(runs, indent=1))
        text = realisation_markdown(runs)
        (out / "fdi_realisations.md").write_text(text)
        print(text)
        return 0
    results: Dict[str, Any] = {"scenarios": {}}
    for name in [s for s in a.scenarios.split(",") if s]:
        results["scenarios"][name] = {}
        for mode in a.modes.split(","):
            t0 = time.time()
            sc = _scenario(name, mode)
            rec = run_mode(sc, mode)
            results["scenarios"][name][mode] = {"fdi": fdi_table(sc, rec), "windows": window_metrics(sc, rec),
                                                "bounds": detectability_bounds(sc, rec),
                                                "wall_s": time.time() - t0}
            print(name, mode, f"{time.time() - t0:.1f} s", flush=True)
    results["fault_free"] = {}
    results["fault_free_duration"] = a.ff_duration or load_scenario("fault_free").duration
    for seed in range(1, a.seeds + 1):
        sc = _scenario("fault_free", "none", seed=seed, duration=a.ff_duration)
        rec = run_mode(sc, "none")
        results["fault_free"][seed] = fdi_table(sc, rec)
        print("fault_free seed", seed, results["fault_free"][seed]["false_alarms"], flush=True)
    (out / "fdi.json").write_text(json.dumps(results, indent=1))
    (out / "fdi.md").write_text(markdown(results))
    print(markdown(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
