"""Markdown + HTML run reports and multi-run comparisons.

The HTML is a single self-contained file (inline CSS, no scripts, no network)
that references the PNGs next to it by relative path, so a report folder can
be moved or zipped as a whole.
"""
from __future__ import annotations

import html
import json
import math
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from .metrics import SEED_PG_ERR_L2, compute_metrics, seed_reference
from .plots import make_plots, plot_compare

#: Contract topics a single-run report reads (metrics and plots use no others);
#: :func:`report_bag` decodes only these.
REPORT_TOPICS = ("truth", "cmd_pitch", "fdi_flags", "fault_state", "sensors", "estimates",
                 "fdi_actuator", "applied")

_CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:3px 8px;
font-size:0.9em;text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}
img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}code{background:#f4f4f4}"""


# --------------------------------------------------------------------------- formatting
def fmt(x: Any, spec: str = ".5g") -> str:
    """Number formatting for tables: None -> '—', ints as ints."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, (list, tuple)):
        return ", ".join(fmt(v, spec) for v in x)
    if isinstance(x, float):
        if not math.isfinite(x):
            return "—"
        return format(x, spec)
    return str(x)


Table = Tuple[str, Sequence[str], List[Sequence[Any]]]  # (title, header, rows)


def _md_cell(x: Any) -> str:
    # a literal '|' (as in ||P_g - P_g,opt||_2) would split the Markdown cell
    return fmt(x).replace("|", "\\|")


def _md_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _html_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(fmt(c))}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _render(title: str, intro: Sequence[Tuple[str, str]], tables: Sequence[Table],
            plots: Sequence[Path], outdir: Path, notes: Sequence[str] = ()) -> Tuple[str, str]:
    md = [f"# {title}", ""]
    md += [f"- **{k}**: {v}" for k, v in intro]
    hb = [f"<h1>{html.escape(title)}</h1><ul>"]
    hb += [f"<li><b>{html.escape(k)}</b>: {html.escape(str(v))}</li>" for k, v in intro]
    hb.append("</ul>")
    for note in notes:
        md += ["", note]
        hb.append(f"<p>{html.escape(note)}</p>")
    for name, header, rows in tables:
        md += ["", f"## {name}", "", _md_table(header, rows)]
        hb.append(f"<h2>{html.escape(name)}</h2>" + _html_table(header, rows))
    if plots:
        md += ["", "## Plots", ""]
        hb.append("<h2>Plots</h2>")
        for p in plots:
            rel = os.path.relpath(Path(p), outdir).replace(os.sep, "/")
            md.append(f"![{Path(p).stem}]({rel})")
            hb.append(f'<p><img src="{html.escape(rel)}" alt="{html.escape(Path(p).stem)}"></p>')
    md.append("")
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
            + "\n".join(hb) + "</body></html>\n")
    return "\n".join(md), page


# --------------------------------------------------------------------------- tables
def _flatten(v: Any, prefix: str = "") -> List[str]:
    if isinstance(v, Mapping):
        out: List[str] = []
        for k in v:
            out += _flatten(v[k], f"{prefix}.{k}" if prefix else str(k))
        return out
    return [f"{prefix}={v}" if prefix else str(v)]


def _controllers(run) -> str:
    """Controller choice as recorded in the run metadata or the scenario."""
    for src in (run.meta or {}, run.scenario or {}):
        for key in ("controllers", "controller"):
            if src.get(key):
                return ", ".join(_flatten(src[key]))
    return "not recorded"


def _fault_extra(f: Mapping) -> str:
    skip = {"id", "kind", "target", "start", "end"}
    return ", ".join(f"{k}={f[k]}" for k in f if k not in skip)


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


def _scenario_table(run) -> Table:
    rows = [(f.get("id", "?"), f.get("kind", ""), f.get("target", ""), f.get("start"),
             f.get("end"), _fault_extra(f)) for f in (run.scenario or {}).get("faults", []) or []]
    return ("Scenario faults", ("id", "kind", "target", "start (s)", "end (s)", "parameters"), rows)


# --------------------------------------------------------------------------- public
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
        ("controllers", _controllers(run)),
        ("mode", (run.meta or {}).get("mode", "not recorded")),
        ("software", "windftc " + str((run.meta or {}).get("windftc_version", (run.meta or {}).get("version", "not recorded")))),
    ]
    notes = ["P_g,opt = min(P_r, eta_g 1/2 rho pi R^2 v_w^3 Cp_max) with the true effective wind; "
             "region III is where P_g,opt = P_r. ||.||_2 is the plain 2-norm of the sampled error "
             "vector, as the thesis reports it (seed l.2300)."]
    tables = [_scenario_table(run)] + metric_tables(run, metrics)
    md, page = _render(f"windftc run report: {run.run_id}", intro, tables, plots, out, notes)
    md_path, html_path = out / "summary.md", out / "summary.html"
    md_path.write_text(md)
    html_path.write_text(page)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True))
    return md_path, html_path


def report(run, outdir, plots: bool = True, **metric_kw) -> Dict[str, Any]:
    """Metrics, plots and summary of one run in ``outdir`` (what ``windftc report`` does).

    ``metric_kw`` go to :func:`compute_metrics` (``grace``, ``overspeed_factor``);
    ``plots=False`` skips the PNGs (~0.5 s each).  Returns
    ``{'metrics', 'plots', 'md', 'html'}``.
    """
    if (run.scenario or {}).get("diagram") == "ch5":  # chapter 5 (issue 8)
        from .metrics_ch5 import report_ch5

        return report_ch5(run, outdir, plots=plots)
    if (run.scenario or {}).get("diagram") == "ch6":  # chapter 6 (issue 9)
        from .metrics_ch6 import report_ch6

        return report_ch6(run, outdir, plots=plots)
    metrics = compute_metrics(run, **metric_kw)
    if plots:
        from .zoom import plot_fault_zooms

        plots = make_plots(run, outdir) + plot_fault_zooms(run, outdir)
    else:
        plots = []
    md, page = write_summary(run, metrics, plots, outdir)
    return {"metrics": metrics, "plots": plots, "md": md, "html": page}


def report_bag(bagdir, outdir=None, plots: bool = True, **metric_kw) -> Dict[str, Any]:
    """Read ``bags/<run-id>/`` with :func:`windftc.bag.read_run` and :func:`report` it.

    ``outdir`` defaults to ``reports/<run-id>``.
    """
    from .bag import read_run  # the recorder's reader; only the bag is read

    keys = REPORT_TOPICS
    snap = Path(bagdir) / "scenario.yaml"
    if snap.is_file() and "diagram: ch5" in snap.read_text():  # chapter 5 (issue 8)
        from .metrics_ch5 import REPORT_TOPICS_CH5 as keys
    if snap.is_file() and "diagram: ch6" in snap.read_text():  # chapter 6 (issue 9)
        from .metrics_ch6 import REPORT_TOPICS_CH6 as keys
    run = read_run(bagdir, keys=keys)
    from .timeline import parameter_changes

    run.meta = {**(run.meta or {}), "parameter_changes": parameter_changes(bagdir)}
    out = outdir if outdir is not None else Path("reports") / run.run_id
    return {**report(run, out, plots=plots, **metric_kw), "damage": list(run.damage)}


def compare_runs(runs: Sequence, labels: Optional[Sequence[str]] = None, outdir=".",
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
    if (runs[0].scenario or {}).get("diagram") == "ch5":  # chapter 5 (issue 8)
        from .metrics_ch5 import compare_ch5

        return compare_ch5(runs, labels, outdir)
    if (runs[0].scenario or {}).get("diagram") == "ch6":  # chapter 6 (issue 9)
        from .metrics_ch6 import compare_ch6

        return compare_ch6(runs, labels, outdir)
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
    md, page = _render("windftc comparison", intro,
                       [("Main metrics", header, [[r[k] for k in keys] for r in rows])],
                       [plot], out)
    md_path, html_path = out / "compare.md", out / "compare.html"
    md_path.write_text(md)
    html_path.write_text(page)
    (out / "compare.json").write_text(json.dumps(rows, indent=2))
    return {"rows": rows, "md": md_path, "html": html_path, "plots": [plot]}
