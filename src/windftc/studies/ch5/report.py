"""Chapter-5 report and comparison (``windftc report`` on a ch5 bag)."""
from __future__ import annotations

from typing import Any, Dict

from .metrics import COMPARE_KEYS, SEED_ETA, metric_rows, compute_metrics_ch5, run_label


def report_ch5(run, outdir, plots: bool = True, **_metric_kw) -> Dict[str, Any]:
    """Metrics, plots and summary of one ch5 run (``windftc report`` on a ch5 bag)."""
    from pathlib import Path

    from .plots import make_plots_ch5
    from windftc.summary import controllers_text, scenario_table, write_page

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    m = compute_metrics_ch5(run)
    pngs = make_plots_ch5(run, out) if plots else []
    sc = run.scenario or {}
    algo = (((run.meta or {}).get("controllers") or sc.get("controllers") or {}).get("torque") or {}).get("algorithm")
    seed = SEED_ETA.get(str(algo))
    intro = [("run", run.run_id),
             ("scenario", f"{sc.get('name', '?')} (diagram ch5, duration {sc.get('duration')} s)"),
             ("controllers", controllers_text(run)),
             ("mode", (run.meta or {}).get("mode", "not recorded")),
             ("thesis eta_aero / eta_elec", f"{seed[0]} / {seed[1]} %" if seed else "—")]
    notes = ["eta_aero = sum P_a / sum P_a*, eta_elec = sum P_e / sum P_a*, P_a* = 1/2 rho pi R^2 v^3 "
             "Cp_max at the true effective wind (eq. ENERGIES__S1_). Tracking statistics skip the first "
             f"{m['settle_s']:g} s; 'after' is from the F2 onset on."]
    tables = [scenario_table(run), ("Chapter-5 metrics", ("metric", "value", "unit"), metric_rows(m))]
    md_path, html_path = write_page(out, "summary", f"windftc run report: {run.run_id}", intro, tables, pngs,
                                    m, notes)
    return {"metrics": m, "plots": pngs, "md": md_path, "html": html_path}


def compare_ch5(runs, labels=None, outdir=".") -> Dict[str, Any]:
    """Side-by-side table of ch5 runs (e.g. SMC vs SOFTSMC vs FNTSMC) with the seed's efficiencies."""
    from pathlib import Path

    from .plots import plot_compare_ch5
    from windftc.summary import write_page

    if labels is None or list(labels) == [r.run_id for r in runs]:
        labels = [run_label(r) for r in runs]
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for run, lab in zip(runs, labels):
        m = compute_metrics_ch5(run)
        seed = SEED_ETA.get(lab.split(" ")[0].lower())
        rows.append({"label": lab, "run_id": run.run_id, **{k: m.get(k) for k in COMPARE_KEYS},
                     "seed_eta_aero": seed[0] if seed else None, "seed_eta_elec": seed[1] if seed else None})
    header = ("controller", "run", "eta_aero %", "eta_elec %", "thesis eta_aero %", "thesis eta_elec %",
              "RMS e before F2", "max |e| after F2", "RMS e_rotor after F2", "chattering dT_ref/dt RMS",
              "T_LS range kN m", "max T_G,ref N m", "E_elec kWh")
    keys = ("label", "run_id", "eta_aero", "eta_elec", "seed_eta_aero", "seed_eta_elec", "e_rms_before",
            "e_max_after", "e_rotor_rms_after", "chatter_ref_rms", "tls_range_kNm", "torque_ref_max",
            "energy_elec_kWh")
    plot = plot_compare_ch5(runs, labels, out / "compare_ch5.png")
    intro = [("runs", ", ".join(f"{lab} = {r.run_id}" for lab, r in zip(labels, runs))),
             ("scenario", (runs[0].scenario or {}).get("name", "?"))]
    md_path, html_path = write_page(out, "compare", "windftc chapter-5 comparison", intro,
                       [("Main metrics", header, [[r[k] for k in keys] for r in rows])], [plot], rows)
    return {"rows": rows, "md": md_path, "html": html_path, "plots": [plot]}
