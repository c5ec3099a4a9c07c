"""Markdown + HTML run reports and multi-run comparisons.

The HTML is a single self-contained file (inline CSS, no scripts, no network)
that references the PNGs next to it by relative path, so a report folder can
be moved or zipped as a whole.
"""
from __future__ import annotations

import html
import math
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple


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


def render(title: str, intro: Sequence[Tuple[str, str]], tables: Sequence[Table],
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
def write_page(out: Path, stem: str, title: str, intro: Sequence[Tuple[str, str]],
               tables: Sequence["Table"], plots: Sequence[Path], data: Any,
               notes: Sequence[str] = ()) -> Tuple[Path, Path]:
    """Render and write ``<stem>.md``, ``<stem>.html`` and ``<json>`` of a report page.

    ``stem`` ``summary`` writes ``metrics.json``, ``compare`` writes ``compare.json``.
    """
    import json

    md, page = render(title, intro, tables, plots, out, notes)
    md_path, html_path = out / f"{stem}.md", out / f"{stem}.html"
    md_path.write_text(md)
    html_path.write_text(page)
    (out / ("metrics.json" if stem == "summary" else f"{stem}.json")).write_text(
        json.dumps(data, indent=2, sort_keys=stem == "summary"))
    return md_path, html_path


def _flatten(v: Any, prefix: str = "") -> List[str]:
    if isinstance(v, Mapping):
        out: List[str] = []
        for k in v:
            out += _flatten(v[k], f"{prefix}.{k}" if prefix else str(k))
        return out
    return [f"{prefix}={v}" if prefix else str(v)]


def controllers_text(run) -> str:
    """Controller choice as recorded in the run metadata or the scenario."""
    for src in (run.meta or {}, run.scenario or {}):
        for key in ("controllers", "controller"):
            if src.get(key):
                return ", ".join(_flatten(src[key]))
    return "not recorded"


def _fault_extra(f: Mapping) -> str:
    skip = {"id", "kind", "target", "start", "end"}
    return ", ".join(f"{k}={f[k]}" for k in f if k not in skip)


def scenario_table(run) -> Table:
    rows = [(f.get("id", "?"), f.get("kind", ""), f.get("target", ""), f.get("start"),
             f.get("end"), _fault_extra(f)) for f in (run.scenario or {}).get("faults", []) or []]
    return ("Scenario faults", ("id", "kind", "target", "start (s)", "end (s)", "parameters"), rows)


# --------------------------------------------------------------------------- public


# --------------------------------------------------------------------------- the generic commands
def report(run, outdir, plots: bool = True, **metric_kw) -> Dict[str, Any]:
    """Metrics, plots and summary of one run in ``outdir`` (what ``windftc report`` does).

    The run's study (:func:`windftc.study.study_of_run`) writes them;
    ``metric_kw`` go to its metrics, ``plots=False`` skips the PNGs.  Returns
    ``{'metrics', 'plots', 'md', 'html'}``.
    """
    from .study import study_of_run

    return study_of_run(run).report(run, outdir, plots=plots, **metric_kw)


def report_bag(bagdir, outdir=None, plots: bool = True, **metric_kw) -> Dict[str, Any]:
    """Read ``bags/<run-id>/`` with :func:`windftc.bag.read_run` and :func:`report` it.

    Only the topics the run's study reports on are decoded.  ``outdir``
    defaults to ``reports/<run-id>``.
    """
    import yaml

    from .bag import read_run  # the recorder's reader; only the bag is read
    from .study import study_for
    from .timeline import parameter_changes

    snap = Path(bagdir) / "scenario.yaml"
    sc = (yaml.safe_load(snap.read_text()) or {}) if snap.is_file() else {}
    keys = study_for(sc.get("diagram") if isinstance(sc, dict) else None).report_topics
    run = read_run(bagdir, keys=keys)
    run.meta = {**(run.meta or {}), "parameter_changes": parameter_changes(bagdir)}
    out = outdir if outdir is not None else Path("reports") / run.run_id
    return {**report(run, out, plots=plots, **metric_kw), "scenario": run.scenario,
            "damage": list(run.damage)}


def compare_runs(runs: Sequence, labels: Optional[Sequence[str]] = None, outdir=".",
                 metrics: Optional[Sequence[Mapping[str, Any]]] = None) -> Dict[str, Any]:
    """Side-by-side comparison of several runs of one study (``windftc report --compare``).

    Writes ``compare.md``, ``compare.html``, ``compare.json`` and a figure into
    ``outdir``; the study of the first run decides the table.
    """
    from .study import study_of_run

    if not runs:
        raise ValueError("compare_runs needs at least one run")
    kw = {"metrics": metrics} if metrics is not None else {}
    return study_of_run(runs[0]).compare(runs, labels, outdir, **kw)
