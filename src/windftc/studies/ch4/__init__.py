"""The chapter-4 study: the 4.8 MW benchmark turbine with pitch FTC (diagrams ``ch4``, ``ch4_ftc``).

What the generic commands need of chapter 4: the report topics, the
metrics (:func:`.metrics.compute_metrics`), the figures (:mod:`.plots`), the single-run report and
the comparison table against the thesis' ||P_g - P_g,opt||_2 (Table 4-33),
the parameter snapshot, and the tunable pitch laws (Table 4-5, Sec. 4.5.2).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from windftc.study import Option, Study, Tunable, effective_params, plain
from windftc.summary import Table, controllers_text, fmt, scenario_table, write_page

from .metrics import SEED_PG_ERR_L2, compute_metrics, seed_reference
from .plots import make_plots, plot_compare
from .tune import run_objective

#: Contract topics a single-run report reads (metrics and plots use no others);
#: :func:`report_bag` decodes only these.
REPORT_TOPICS = ("truth", "cmd_pitch", "fdi_flags", "fault_state", "sensors", "estimates",
                 "fdi_actuator", "applied")


def metric_tables(run, m: Mapping[str, Any]) -> List[Table]:
    """The tables of a single-run report, built from :func:`compute_metrics` output."""
    deg = 180.0 / math.pi
    perf = [
        ("||P_g - P_g,opt||_2 (sample vector, W)", m["pg_err_l2"]),
        ("sqrt(int (P_g - P_g,opt)^2 dt) (W s^0.5)", m["pg_err_l2_time"]),
        ("RMS(P_g - P_g,opt) (W)", m["pg_err_rms"]),
        ("||P_g - P_r||_2 (sample vector, W)", m["pg_err_l2_rated"]),
        ("energy produced (MWh)", m["energy_MWh"]),
        ("energy available at P_g,opt (MWh)", m["energy_opt_MWh"]),
        ("mean power (W)", m["mean_power_W"]),
        ("RMS(omega_g - omega_nom), region III (rad/s)", m["omega_g_rms_err"]),
        ("RMS(omega_g - omega_nom), whole run (rad/s)", m["omega_g_rms_err_all"]),
        ("max omega_g (rad/s)", m["omega_g_max"]),
        ("region III time fraction", m["region3_fraction"]),
        ("duration (s) / samples", f"{fmt(m['duration_s'])} / {m['samples']}"),
    ]
    pitch = [(b, v["travel_rad"], v["travel_deg"], v["max_rate_deg_s"], v["rate_limit_fraction"])
             for b, v in m["pitch"]["blades"].items()]
    viol = [(k, v["samples"], v["episodes"], v["duration_s"], v["limit"], v["worst"])
            for k, v in m["violations"].items()]
    det = m["detection"]
    drows = [(f["id"], f["kind"], f["target"] or "—", f["start"], f["end"], f["status"],
              f["delay_s"], f.get("requirement_s"),
              "—" if f.get("meets_requirement") is None else ("yes" if f["meets_requirement"] else "no"),
              f["coverage"]) for f in det["faults"]]
    frows = [(n, v["count"], v["false_alarm_time_s"], v["during_other_fault"],
              ", ".join(fmt(t, ".2f") for t in v["first_times_s"]) or "—")
             for n, v in det["false_alarms"].items()]
    tables: List[Table] = [
        ("Performance", ("metric", "value"), perf),
        (f"Pitch (rate limit {fmt(m['pitch']['beta_rate_max'] * deg)} deg/s)",
         ("blade", "travel (rad)", "travel (deg)", "max rate (deg/s)", "fraction at rate limit"),
         pitch),
        ("Constraint violations",
         ("constraint", "samples", "episodes", "duration (s)", "limit (SI)", "worst (SI)"), viol),
        (f"Fault detection (grace {fmt(det['grace_s'])} s after each fault end)",
         ("fault", "kind", "target", "start (s)", "end (s)", "status", "delay (s)",
          "benchmark requirement (s, recalled)", "met", "coverage"),
         drows),
    ]
    if det["flags_recorded"]:
        tables.append(("False alarms per flag",
                       ("flag", "count", "time (s)", "during actuator/system fault", "first at (s)"),
                       frows))
    changes = (getattr(run, "meta", None) or {}).get("parameter_changes") or []
    if changes:
        tables.append(("Live parameter changes (accepted ros2 param set)", ("t (s)", "node", "change"),
                       [(c["t"], c["node"], c["change"]) for c in changes]))
    if "hil" in m:  # wall-clock runs: what the plant actually got, when
        h = m["hil"]
        tables.append(("Wall clock: latency and deadlines", ("metric", "value"), [
            ("sensor stamp -> command, p50 / p99 / max (ms)",
             " / ".join(fmt(h.get(k), ".3g") for k in ("latency_ms_p50", "latency_ms_p99",
                                                        "latency_ms_max"))),
            ("periods with a late or missing command", h["late_or_missing"]),
            ("missed periods (commands held)", h["missed_periods"]),
            ("time in the supervisor's safe state (s)", h["safe_time_s"]),
        ]))
    return tables


def write_summary(run, metrics: Mapping[str, Any], plots: Sequence[Path], outdir
                  ) -> Tuple[Path, Path]:
    """Write ``summary.md``, ``summary.html`` and ``metrics.json`` into ``outdir``.

    Returns ``(md_path, html_path)``.  Images are referenced relative to
    ``outdir``.
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    sc = run.scenario or {}
    intro = [
        ("run", run.run_id),
        ("scenario", f"{sc.get('name', '?')} (duration {fmt(sc.get('duration'))} s, "
                     f"dt {fmt(sc.get('dt'))} s)"),
        ("controllers", controllers_text(run)),
        ("mode", (run.meta or {}).get("mode", "not recorded")),
        ("software", "windftc " + str((run.meta or {}).get("windftc_version", (run.meta or {}).get("version", "not recorded")))),
    ]
    notes = ["P_g,opt = min(P_r, eta_g 1/2 rho pi R^2 v_w^3 Cp_max) with the true effective wind; "
             "region III is where P_g,opt = P_r. ||.||_2 is the plain 2-norm of the sampled error "
             "vector, as the thesis reports it (seed l.2300)."]
    tables = [scenario_table(run)] + metric_tables(run, metrics)
    md_path, html_path = write_page(out, "summary", f"windftc run report: {run.run_id}", intro, tables, plots,
                                    metrics, notes)
    return md_path, html_path


def report(run, outdir, plots: bool = True, **metric_kw) -> Dict[str, Any]:
    """Metrics, plots and summary of one run in ``outdir`` (what ``windftc report`` does).

    ``metric_kw`` go to :func:`compute_metrics` (``grace``, ``overspeed_factor``);
    ``plots=False`` skips the PNGs (~0.5 s each).  Returns
    ``{'metrics', 'plots', 'md', 'html'}``.
    """
    metrics = compute_metrics(run, **metric_kw)
    if plots:
        from .zoom import plot_fault_zooms

        plots = make_plots(run, outdir) + plot_fault_zooms(run, outdir)
    else:
        plots = []
    md, page = write_summary(run, metrics, plots, outdir)
    return {"metrics": metrics, "plots": plots, "md": md, "html": page}


def compare(runs: Sequence, labels: Optional[Sequence[str]] = None, outdir=".",
                 metrics: Optional[Sequence[Mapping[str, Any]]] = None) -> Dict[str, Any]:
    """Side-by-side comparison of several runs (e.g. PI vs FOPID vs EM-FOPID).

    Writes ``compare.md``, ``compare.html``, ``compare.json`` and
    ``compare_power.png`` into ``outdir``.  The table lists the main metrics
    and, for labels the thesis reports (PI, FOPID/OFOPID, EM-FOPID/EM-OFOPID),
    its ||P_g - P_g,opt||_2 (seed l.2300) and our value relative to it.
    Returns ``{'rows', 'md', 'html', 'plots'}``.
    """
    if not runs:
        raise ValueError("compare_runs needs at least one run")
    labels = list(labels) if labels is not None else [r.run_id for r in runs]
    if len(labels) != len(runs):
        raise ValueError(f"{len(runs)} runs but {len(labels)} labels")
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    ms = list(metrics) if metrics is not None else [compute_metrics(r) for r in runs]
    rows = []
    for run, lab, m in zip(runs, labels, ms):
        seed = seed_reference(lab)
        rows.append({
            "label": lab, "run_id": run.run_id, "pg_err_l2": m["pg_err_l2"],
            "seed_pg_err_l2": seed,
            "ratio_to_seed": (m["pg_err_l2"] / seed) if seed else None,
            "pg_err_l2_time": m["pg_err_l2_time"], "pg_err_l2_rated": m["pg_err_l2_rated"],
            "omega_g_rms_err": m["omega_g_rms_err"], "energy_MWh": m["energy_MWh"],
            "pitch_travel_deg": m["pitch"]["travel_total_deg"],
            "violation_samples": sum(v["samples"] for v in m["violations"].values()),
            "false_alarms": m["detection"]["false_alarms_total"],
        })
    # ranking by the thesis' criterion (lower is better), as in Table tab:4-33
    order = sorted(range(len(rows)), key=lambda i: rows[i]["pg_err_l2"])
    for rank, i in enumerate(order, 1):
        rows[i]["rank"] = rank
    header = ("controller", "run", "||P_g-P_g,opt||_2 (W)", "thesis (W)", "ratio", "rank",
              "sqrt(int e^2 dt)", "||P_g-P_r||_2", "RMS omega_g err III (rad/s)",
              "energy (MWh)", "pitch travel (deg)", "violation samples", "false alarms")
    keys = ("label", "run_id", "pg_err_l2", "seed_pg_err_l2", "ratio_to_seed", "rank",
            "pg_err_l2_time", "pg_err_l2_rated", "omega_g_rms_err", "energy_MWh",
            "pitch_travel_deg", "violation_samples", "false_alarms")
    plot = plot_compare(runs, labels, out / "compare_power.png")
    intro = [("runs", ", ".join(f"{lab} = {r.run_id}" for lab, r in zip(labels, runs))),
             ("scenario", (runs[0].scenario or {}).get("name", "?")),
             ("thesis values", ", ".join(f"{k} {v:.4e}" for k, v in SEED_PG_ERR_L2.items()))]
    md_path, html_path = write_page(out, "compare", "windftc comparison", intro,
                       [("Main metrics", header, [[r[k] for k in keys] for r in rows])],
                       [plot], rows)
    return {"rows": rows, "md": md_path, "html": html_path, "plots": [plot]}


def params_snapshot(sc, overrides: Optional[Mapping[str, Mapping[str, Any]]] = None) -> Dict[str, Any]:
    """``params.yaml`` of a chapter-4 run: turbine (SI) and the effective parameters of every block."""
    from windftc_control.factory import controllers_config
    from windftc_plant.factory import resolve_turbine_file
    from windftc_plant.params import TurbineParams

    base = Path(sc.source).parent if sc.source else None
    tp = TurbineParams.load(resolve_turbine_file(sc.turbine, base)).as_dict()
    return {"turbine": plain(tp), "controllers": plain(controllers_config(sc.controllers, sc.source)),
            "effective": effective_params(sc, overrides, skip=("plant",))}


def _pitch_tunable() -> Tunable:
    """The pitch laws of Table 4-5, their searched gains, J of Sec. 4.5.2 (:mod:`.tune`)."""
    from .tune import DIVERGED, KEYS, RANGES, write_params

    return Tunable("pitch_controller", "algorithm", tuple(KEYS), dict(KEYS), "controllers.pitch",
                   record=("truth", "cmd_pitch"), penalty=DIVERGED, ranges=RANGES, write=write_params)


def headline(m: Mapping[str, Any]) -> str:
    """The line ``windftc report`` prints (a run that never reaches region III has no speed error)."""
    return (f"||P_g - P_g,opt||_2 = {fmt(m.get('pg_err_l2'), '.4e')} W   RMS omega_g error (region III) = "
            f"{fmt(m.get('omega_g_rms_err'), '.3f') if m.get('omega_g_rms_err') is not None else 'n/a (never in region III)'} rad/s   energy = {fmt(m.get('energy_MWh'), '.3f')} MWh")


def _options() -> Tuple[Option, ...]:
    from windftc_control.schemas import LAW_PARAMS

    return (Option("--pitch", "controllers.pitch.algorithm", "pitch law of a chapter-4 scenario "
                   "(controllers.pitch.algorithm)", tuple(LAW_PARAMS)),
            Option("--no-observer", "controllers.observer.enabled=false",
                   "chapter 4: controllers read sensor 1 directly (no FDI)"))


def label(run) -> str:
    """A run's label in a comparison: its pitch law."""
    return (run.meta.get("controllers", {}).get("pitch", {}).get("algorithm")
            or (run.scenario or {}).get("controllers", {}).get("pitch", {}).get("algorithm") or run.run_id)


STUDY = Study(
    name="ch4", diagrams=("ch4", "ch4_ftc"), report_topics=REPORT_TOPICS,
    metrics=compute_metrics, report=report, compare=compare, params_snapshot=params_snapshot,
    compare_keys=("pg_err_l2", "omega_g_rms_err", "energy_MWh"),
    tunables={"pitch": _pitch_tunable()},
    objective=run_objective,
    headline=headline, options=_options(), label=label,
)
