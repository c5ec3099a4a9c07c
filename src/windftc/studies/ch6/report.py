"""Chapter-6 report and comparison (``windftc report`` on a ch6 bag)."""
from __future__ import annotations

from typing import Any, Dict

from .metrics import COMPARE_KEYS, RELEASE_GRACE, fmt4 as _f, metric_rows, compute_metrics_ch6, run_label


def report_ch6(run, outdir, plots: bool = True, **_metric_kw) -> Dict[str, Any]:
    """Metrics, plots and summary of one ch6 run (``windftc report`` on a ch6 bag)."""
    from pathlib import Path

    from .plots import make_plots_ch6
    from windftc.summary import controllers_text, write_page

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    m = compute_metrics_ch6(run)
    pngs = make_plots_ch6(run, out) if plots else []
    sc = run.scenario or {}
    intro = [("run", run.run_id),
             ("scenario", f"{sc.get('name', '?')} (diagram ch6, duration {sc.get('duration')} s, "
                          f"dt {sc.get('dt')} s)"),
             ("controllers", controllers_text(run)),
             ("mode", (run.meta or {}).get("mode", "not recorded"))]
    notes = ["All statistics at the full 5 kHz current-loop rate, skipping the first "
             f"{m['settle_s']:g} s. P_s,ref = -L_m V_s i_qr,ref / L_s (eq. 6-13), Q_s,ref = 0 (eq. 6-18); "
             "motor convention (P_s < 0 generating). A flag still raised within "
             f"{RELEASE_GRACE * 1e3:g} ms after a window's end is its release, not a false alarm."]
    wrows = [(w["channel"], w["kind"], w["value"], w["start"], w["end"], _f(w["delay_ms"]),
              _f(w["coverage"], ".3f"), _f(w["release_ms"]), w["wrong_axis_samples"]) for w in m["windows"]]
    tables = [("F3 windows and detection", ("channel", "kind", "value", "start (s)", "end (s)", "delay (ms)",
                                            "flagged fraction", "release (ms)", "wrong-axis samples"), wrows),
              ("Chapter-6 metrics", ("metric", "value", "unit"), metric_rows(m))]
    md_path, html_path = write_page(out, "summary", f"windftc run report: {run.run_id}", intro, tables, pngs,
                                    m, notes)
    return {"metrics": m, "plots": pngs, "md": md_path, "html": html_path}




def compare_ch6(runs, labels=None, outdir=".") -> Dict[str, Any]:
    """Side-by-side table of ch6 runs (e.g. FSMC, FTSMC+ASE, FTSMC+SMO)."""
    from pathlib import Path

    from .plots import plot_compare_ch6
    from windftc.summary import write_page

    if labels is None or list(labels) == [r.run_id for r in runs]:
        labels = [run_label(r) for r in runs]
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for run, lab in zip(runs, labels):
        mm = compute_metrics_ch6(run)
        rows.append({"label": lab, "run_id": run.run_id, **{k: mm.get(k) for k in COMPARE_KEYS}})
    header = ("controller", "run", "Q_s RMS (var)", "Q_s max (var)", "Q_s RMS in F3 (var)", "P_s err RMS (W)",
              "P_s err max (W)", "P_s err RMS in F3 (W)", "speed err RMS (rad/s)", "i_dr est RMS (A)",
              "i_qr est RMS (A)", "i_dr est max (A)", "i_qr est max (A)", "max delay (ms)", "missed",
              "false alarms", "S_1 RMS (A)", "S_2 RMS (A)")
    keys = ("label", "run_id") + COMPARE_KEYS
    plot = plot_compare_ch6(runs, labels, out / "compare_ch6.png")
    intro = [("runs", ", ".join(f"{lab} = {r.run_id}" for lab, r in zip(labels, runs))),
             ("scenario", ", ".join(sorted({str((r.scenario or {}).get("name", "?")) for r in runs})))]
    table_rows = [[(_f(r[k]) if isinstance(r[k], float) else r[k]) for k in keys] for r in rows]
    md_path, html_path = write_page(out, "compare", "windftc chapter-6 comparison", intro, [("Main metrics", header, table_rows)], [plot], rows)
    return {"rows": rows, "md": md_path, "html": html_path, "plots": [plot]}
