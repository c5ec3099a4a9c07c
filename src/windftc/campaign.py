"""Closed-loop evaluations at scale: many fused-loop runs in parallel, and campaigns.

``windftc tune`` and ``windftc campaign`` both need thousands of complete
closed-loop runs.  A :class:`ClosedLoop` holds one scenario's components and
runs the fused loop (:mod:`windftc_interfaces.fused`) with some blocks rebuilt from
factory overrides (a new gain set, another pitch law).  :class:`Pool` runs
the tasks on ``workers`` forked processes (default, :data:`DEFAULT_KIND`) or
threads (the fused loop is compiled with ``nogil=True``, but building a run's
blocks and scoring it hold the GIL), one ClosedLoop per worker; the same
tasks can go to a Dask cluster instead (``--address``), each worker building
its own ClosedLoops.  Measured on the shared 2-core machine (``windftc bench``,
rows "engine"; 2026-12-21, load 6-24): processes faster in 3 of 6 A/B pairs
(campaign runs, whose per-run block building holds the GIL: 39-46 s vs 57-64 s
for 9 full runs at load 11), tied in 1, threads faster in 2 (short or heavily
oversubscribed runs).  Processes are the default; ``kind="threads"`` (``--engine
threads``) stays.  A candidate axis through every kernel (one loop stepping the
whole population) was not built.

``windftc campaign`` crosses wind seeds x fault severities x the laws of one
tunable block of the scenario's study (``--block``, ``--laws``; chapter 4's
pitch laws by default on its scenarios, ``--block current --laws ftsmc,fsmc``
on chapter 6's), computes the study's metrics of every run in memory, and
prints the mean and 95 % confidence interval (Student t over the seeds) of
each of the study's compare keys (plus the detection rates where the study
reports fault detection) per (law, severity), with a plot.  This goes beyond the thesis' single
runs: a controller ranking that holds over seeds, not one wind realisation.
"""
from __future__ import annotations

import argparse
import copy
import itertools
import json
import math
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from windftc_interfaces.scenario import Scenario

from .bag import Run, Signal
from windftc_interfaces.fused import FusedLoop
from .sim import build_components, sample_times, scenario_diagram


class ClosedLoop:
    """One scenario's diagram, ready to run again and again in the fused loop.

    Parameters
    ----------
    sc : Scenario
    record : topic keys returned by :meth:`run`
    """

    def __init__(self, sc: Scenario, record: Sequence[str] = ("truth", "cmd_pitch")):
        self.sc = sc
        self.diagram = scenario_diagram(sc)
        self.record = tuple(record)
        self.times = sample_times(sc)
        self.components = build_components(sc, dia=self.diagram)

    def run(self, overrides: Optional[Mapping[str, Mapping]] = None) -> Dict[str, Signal]:
        """Run the whole scenario; blocks named in ``overrides`` are rebuilt with those arguments."""
        from windftc_interfaces.diagram import build_component

        comps = dict(self.components)
        for name, kw in (overrides or {}).items():
            comps[name] = build_component(self.diagram.block(name), self.sc, **dict(kw))
        for c in comps.values():
            c.reset()
        # only the blocks on paths to what is recorded: an objective reads nothing else
        loop = FusedLoop(self.diagram, comps, self.times, self.record, prune=True)
        rec = loop.run_chunk(len(self.times))
        from windftc_interfaces.contract import TOPICS

        return {k: Signal(self.times[:len(v)], v, TOPICS[k].channel_names) for k, v in rec.items()}


#: Local engines of :class:`Pool`.  ``threads``: one ClosedLoop per thread, the
#: compiled loop releases the GIL (``nogil=True``) but everything around it
#: (building blocks and tables, metrics, the objective) holds it; ``processes``:
#: one ClosedLoop per forked worker process, nothing shared.
KINDS = ("threads", "processes")
#: The default local engine (``python -m windftc.bench_throughput --engines`` measures both).
DEFAULT_KIND = "processes"


class Pool:
    """Evaluate tasks on ClosedLoops: local threads or processes, or a Dask cluster.

    Parameters
    ----------
    workers : threads / processes (local) or ignored with ``address``
    address : Dask scheduler (``tcp://host:8786``); None = local
    kind : {'threads', 'processes'}, default :data:`DEFAULT_KIND`
        Local engine.  ``processes`` forks its workers (they inherit the
        compiled code already loaded) on the first :meth:`map` and keeps them:
        tasks and results are pickled, so ``fn`` must be a module-level
        function; ``workers == 1`` runs in this process.
    """

    def __init__(self, workers: int = 2, address: Optional[str] = None, kind: Optional[str] = None):
        self.workers = max(1, int(workers))
        self.address = address
        self._client = None
        self._local = threading.local()
        self._tp = None
        self._pp = None
        self.local_kind = kind or DEFAULT_KIND
        if self.local_kind not in KINDS:
            raise ValueError(f"pool kind must be one of {', '.join(KINDS)}, got {kind!r}")
        if address:
            from dask.distributed import Client

            self._client = Client(address)
        elif self.local_kind == "threads" or self.workers == 1:
            self._tp = ThreadPoolExecutor(self.workers, thread_name_prefix="windftc-eval")

    @property
    def kind(self) -> str:
        if self.address:
            return f"dask {self.address}"
        if self._tp is not None:
            return f"{self.workers} thread{'s' if self.workers > 1 else ''}"
        return f"{self.workers} processes"

    def map(self, fn: Callable[..., Any], tasks: Sequence[Any]) -> List[Any]:
        """``[fn(task) for task in tasks]`` in parallel, results in task order."""
        if self._client is not None:
            futs = self._client.map(fn, list(tasks), pure=False)
            return self._client.gather(futs)
        if self._tp is not None:
            return list(self._tp.map(fn, tasks))
        if self._pp is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self._pp = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("fork"))
        tasks = list(tasks)
        # four chunks per worker: few pickling round trips, the cores kept busy to the end
        chunk = max(1, len(tasks) // (4 * self.workers))
        return list(self._pp.map(fn, tasks, chunksize=chunk))

    def close(self) -> None:
        if self._tp is not None:
            self._tp.shutdown()
        if self._pp is not None:
            self._pp.shutdown()
        if self._client is not None:
            self._client.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_LOOPS = threading.local()


def loop_for(sc_key: str, sc: Scenario, record: Sequence[str]) -> ClosedLoop:
    """This thread's ClosedLoop for a scenario (built once per thread)."""
    cache = getattr(_LOOPS, "cache", None)
    if cache is None:
        cache = _LOOPS.cache = {}
    key = (sc_key, tuple(record))
    if key not in cache:
        cache[key] = ClosedLoop(sc, record)
    return cache[key]


# ---------------------------------------------------------------- statistics

def mean_ci95(x: Sequence[float]) -> Tuple[float, float, float]:
    """Mean and the 95 % Student-t confidence interval of the mean ``(mean, lo, hi)``."""
    a = np.asarray([v for v in x if v is not None and np.isfinite(v)], dtype=float)
    if a.size == 0:
        return math.nan, math.nan, math.nan
    m = float(a.mean())
    if a.size < 2:
        return m, math.nan, math.nan
    from scipy import stats

    h = float(stats.t.ppf(0.975, a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))
    return m, m - h, m + h


# ---------------------------------------------------------------- campaign

@dataclass(frozen=True)
class Case:
    controller: str                        # the law of the campaign's block
    seed: int
    severity: Optional[Tuple[str, float]]  # (fault id, severity) or None


def wind_for_seed(wind: Mapping[str, Any], seed: int) -> Dict[str, Any]:
    """The scenario's wind with its turbulence drawn from ``seed``.

    A stochastic ``model`` gets the seed; the shipped chapter-4 profile is
    regenerated by the same documented generator with that seed (cached as a
    CSV); a constant wind has no turbulence to reseed.
    """
    from windftc_plant.wind import THESIS_PROFILE_NAME, thesis_profile_text

    from windftc_interfaces.jit import cache_root

    w = copy.deepcopy(dict(wind))
    if w.get("model"):
        w["model"] = {**dict(w["model"]), "seed": int(seed)}
    elif w.get("profile") and Path(str(w["profile"])).name == THESIS_PROFILE_NAME:
        path = cache_root() / "wind" / f"thesis_ch4_seed{int(seed)}.csv"
        if not path.is_file():
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{threading.get_ident()}.tmp")
            tmp.write_text(thesis_profile_text(int(seed)))
            tmp.replace(path)
        w["profile"] = str(path)
    return w


def _case_scenario(base: Scenario, case: Case, block: Optional[str] = None) -> Scenario:
    """The case's scenario: seed (wind and noise), fault severity, the block's law (its selection)."""
    from windftc_interfaces.scenario import apply_text_overrides

    from .study import scenario_section, study_of_scenario, tunable_of

    sc = base.with_overrides(seed=case.seed, wind=wind_for_seed(base.wind, case.seed))
    if case.severity is not None:
        fid, sev = case.severity
        sc = apply_text_overrides(sc, [f"{fid}.severity={sev}"])
    _, t = tunable_of(study_of_scenario(sc), block)
    if case.controller not in t.laws:
        raise ValueError(f"{t.block}: unknown law {case.controller!r} (have {', '.join(t.laws)})")
    if not t.selection:
        return sc
    ctl = copy.deepcopy(dict(sc.controllers))
    sec = scenario_section(t)
    ctl[sec] = {**dict(ctl.get(sec) or {}), t.selection: case.controller}
    return sc.with_overrides(controllers=ctl)


#: Fault-detection metrics a campaign adds to the study's compare keys when the
#: study's metrics have a ``detection`` section (dotted paths into its result).
DETECTION_METRICS = ("detection.rate", "detection.swept_rate", "detection.swept_delay_s",
                     "detection.false_alarms_total")


def detection_rate(metrics: Mapping) -> Optional[float]:
    """Fraction of the run's observable fault windows that were detected (None: none observable)."""
    faults = [f for f in (metrics.get("detection") or {}).get("faults", [])
              if f.get("status") in ("detected", "missed")]
    return (sum(1 for f in faults if f.get("detected")) / len(faults)) if faults else None


def swept_detection(metrics: Mapping, fault_id: Optional[str]) -> Tuple[Optional[float], Optional[float]]:
    """(detected fraction, mean isolation delay of the detected) of the swept fault's windows."""
    if fault_id is None:
        return None, None
    rows = [f for f in (metrics.get("detection") or {}).get("faults", [])
            if f.get("id") == fault_id and f.get("status") in ("detected", "missed")]
    if not rows:
        return None, None
    hit = [f for f in rows if f.get("detected")]
    delays = [f["delay_s"] for f in hit if f.get("delay_s") is not None]
    return len(hit) / len(rows), (float(np.mean(delays)) if delays else None)


def _dig(d: Mapping, path: str) -> Optional[float]:
    if path == "detection.rate":
        return detection_rate(d)
    if path in ("detection.swept_rate", "detection.swept_delay_s"):
        return d.get("_swept", {}).get(path)
    cur: Any = d
    for part in path.split("."):
        if not isinstance(cur, Mapping) or part not in cur:
            return None
        cur = cur[part]
    return float(cur) if isinstance(cur, (int, float)) and not isinstance(cur, bool) else None


def run_case(base: Scenario, case: Case, block: Optional[str] = None) -> Dict[str, Any]:
    """One campaign run in memory: the study's metrics of its signals."""
    from .study import study_of_scenario

    sc = _case_scenario(base, case, block)
    st = study_of_scenario(sc)
    dia = scenario_diagram(sc)
    record = [k for k in dia.vector_topics if k in st.report_topics] or list(dia.vector_topics)
    signals = ClosedLoop(sc, record=record).run()
    run = Run(f"{case.controller}-s{case.seed}", Path("."), signals, sc.to_dict(),
              st.params_snapshot(sc, None), {"mode": "campaign"})
    m = dict(st.metrics(run))
    rate, delay = swept_detection(m, case.severity[0] if case.severity else None)
    m["_swept"] = {"detection.swept_rate": rate, "detection.swept_delay_s": delay}
    return m


def _case_task(task) -> Dict[str, Any]:
    """Pool worker ``(base, case, block) -> metrics`` (module level: picklable)."""
    return run_case(*task)


def campaign_metrics(base: Scenario, results: Sequence[Mapping[str, Any]]) -> List[str]:
    """What a campaign tabulates: the study's compare keys and the detection metrics where the
    results have them."""
    from .study import study_of_scenario

    keys = list(study_of_scenario(base).compare_keys)
    for k in DETECTION_METRICS:
        if k not in keys and any(_dig(r, k) is not None for r in results):
            keys.append(k)
    return keys


def campaign(base: Scenario, controllers: Sequence[str], seeds: Sequence[int],
             severities: Sequence[Optional[Tuple[str, float]]], pool: Pool,
             metrics: Optional[Sequence[str]] = None, block: Optional[str] = None) -> Dict[str, Any]:
    """Run every (law, seed, severity) case of ``block`` (default: the study's first tunable);
    tabulate mean and 95 % CI of each metric (default: :func:`campaign_metrics`)."""
    from .study import study_of_scenario, tunable_of

    tname, t = tunable_of(study_of_scenario(base), block)
    cases = [Case(c, s, v) for c, v, s in itertools.product(controllers, severities, seeds)]
    t0 = time.perf_counter()
    results = pool.map(_case_task, [(base, case, tname) for case in cases])
    wall = time.perf_counter() - t0
    metrics = list(metrics) if metrics else campaign_metrics(base, results)
    rows = []
    for c, v in itertools.product(controllers, severities):
        sel = [r for case, r in zip(cases, results) if case.controller == c and case.severity == v]
        row = {"controller": c, "block": t.block, "fault": v[0] if v else "-",
               "severity": v[1] if v else None, "runs": len(sel)}
        for m in metrics:
            row[m] = mean_ci95([_dig(r, m) for r in sel])
        rows.append(row)
    return {"scenario": base.name, "study": study_of_scenario(base).name, "block": t.block,
            "cases": len(cases), "wall_s": wall, "rows": rows, "metrics": list(metrics), "workers": pool.kind}


def format_table(res: Mapping[str, Any]) -> str:
    head = ["controller", "fault", "severity", "runs"] + [m for m in res["metrics"]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in res["rows"]:
        cells = [r["controller"], r["fault"], "-" if r["severity"] is None else f"{r['severity']:g}",
                 str(r["runs"])]
        for m in res["metrics"]:
            mean, lo, hi = r[m]
            cells.append("n/a" if not np.isfinite(mean) else
                         (f"{mean:.4g}" if not np.isfinite(lo) else f"{mean:.4g} [{lo:.4g}, {hi:.4g}]"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _plot(res: Mapping[str, Any], metric: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ctrls = sorted({r["controller"] for r in res["rows"]})
    for c in ctrls:
        rows = [r for r in res["rows"] if r["controller"] == c]
        x = [r["severity"] if r["severity"] is not None else 0.0 for r in rows]
        m = np.array([r[metric][0] for r in rows])
        lo = np.array([r[metric][1] for r in rows])
        hi = np.array([r[metric][2] for r in rows])
        ax.errorbar(x, m, yerr=[np.nan_to_num(m - lo), np.nan_to_num(hi - m)], marker="o",
                    capsize=4, label=c)
    ax.set_xlabel("fault severity" if any(r["severity"] is not None for r in res["rows"]) else "")
    ax.set_ylabel(metric)
    ax.set_title(f"{res['scenario']}: mean and 95 % CI over wind seeds")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def parse_severities(items: Sequence[str]) -> List[Optional[Tuple[str, float]]]:
    """``["F5=0.25,0.5,1"]`` -> ``[("F5", 0.25), ("F5", 0.5), ("F5", 1.0)]``; empty -> ``[None]``."""
    out: List[Optional[Tuple[str, float]]] = []
    for item in items or []:
        fid, sep, vals = item.partition("=")
        if not sep or not vals:
            raise ValueError(f"expected FAULT=s1,s2,..., got {item!r}")
        for v in vals.split(","):
            x = float(v)
            if not (0.0 <= x <= 10.0):
                raise ValueError(f"severity {x:g} outside [0, 10]")
            out.append((fid.strip().upper(), x))
    return out or [None]


def main(args) -> int:
    from windftc_interfaces.scenario import apply_text_overrides, load_scenario

    from .study import study_of_scenario, tunable_of

    base = load_scenario(args.scenario)
    if args.duration:
        base = base.with_overrides(duration=args.duration)
    if args.set:
        base = apply_text_overrides(base, args.set)
    seeds = list(range(args.seed0, args.seed0 + args.seeds))
    sev = parse_severities(args.severity)
    try:
        name, t = tunable_of(study_of_scenario(base), args.block)
    except KeyError as exc:
        print(f"error: {exc.args[0]}", file=sys.stderr)
        return 2
    laws = args.laws or args.controllers
    if laws:
        ctrls = [c.strip() for c in laws.split(",") if c.strip()]
    else:  # the scenario's own law
        from windftc_interfaces.diagram import build_component

        comp = build_component(scenario_diagram(base).block(t.block), base)
        ctrls = [comp.selections()[t.selection] if t.selection else t.laws[0]]
    metrics = [m.strip() for m in args.metrics.split(",")] if args.metrics else None
    with Pool(args.workers, args.address, kind=args.engine) as pool:
        res = campaign(base, ctrls, seeds, sev, pool, metrics, name)
    out = Path(args.out or f"reports/campaign-{base.name}-{time.strftime('%Y%m%d-%H%M%S')}")
    out.mkdir(parents=True, exist_ok=True)
    (out / "campaign.json").write_text(json.dumps(res, indent=1, default=float))
    table = format_table(res)
    (out / "campaign.md").write_text(f"# Campaign {base.name} ({res['block']})\n\n{table}\n")
    _plot(res, res["metrics"][0], out / "campaign.png")
    print(table)
    print(f"{res['cases']} runs in {res['wall_s']:.1f} s on {res['workers']}; results in {out}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="wind seeds x fault severities x laws of a block, "
                                        "mean and 95 %% CI of each metric")
    p.add_argument("scenario")
    p.add_argument("--block", help="block whose laws are compared (default: the study's first tunable: "
                                   "pitch, torque, current, ...)")
    p.add_argument("--laws", help="comma list of the block's laws (default: the scenario's), "
                                  "e.g. pi,fopid,em_fopid or ftsmc,fsmc")
    p.add_argument("--controllers", help="chapter-4 spelling of --laws (pitch laws)")
    p.add_argument("--seeds", type=int, default=5, help="number of wind/noise seeds")
    p.add_argument("--seed0", type=int, default=1, help="first seed")
    p.add_argument("--severity", action="append", metavar="FAULT=S1,S2,...",
                   help="fault severities to sweep, e.g. F7=0.05,0.5,1")
    p.add_argument("--metrics", help="comma list of metrics (dotted paths) instead of the study's "
                                     "compare keys")
    p.add_argument("--duration", type=float, help="simulated seconds per run")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="scenario override (as windftc sim --set)")
    p.add_argument("--workers", type=int, default=2, help="local workers")
    p.add_argument("--engine", choices=KINDS, default=None,
                   help="local workers: threads or forked processes (default DEFAULT_KIND, the faster "
                        "on 2 cores in `windftc bench`)")
    p.add_argument("--address", help="Dask scheduler address (tcp://host:8786) instead of local workers")
    p.add_argument("--out", help="output folder (default reports/campaign-...)")
    p.set_defaults(func=main)
