"""Evaluation throughput rows of ``windftc bench`` (issue 19), each printed beside its target.

Rows (measured on this machine; nothing is asserted):

* in-process 4400 s ``thesis_ch4``, no bag, PI and EM-FOPID: the full
  diagram, and pruned to what a tuning objective or campaign metric reads
  (``truth``, ``cmd_pitch``: :func:`windftc_interfaces.fused.needed_blocks` drops the
  fault diagnoser of the passive loop);
* the evaluation engines: the same full EM-FOPID evaluations serially, on 2
  threads and on 2 forked processes (:class:`windftc.campaign.Pool`);
* DWPFA, EM-FOPID on the full ``thesis_ch4``, 2000 evaluations: extrapolated
  from 8 measured on the default engine (printed as such), and the 45-run
  campaign (5 seeds x 3 pitch laws x 3 F7 severities) run in full;
* in-process ``thesis_ch6_ase`` (5 kHz) in multiples of real time;
* cold start: per diagram, in a fresh interpreter with an empty numba cache
  (a temporary ``NUMBA_CACHE_DIR``), the time to import, build the blocks
  (compiles the kernels they call from Python), and compile + run the first
  sample of the fused loop; then the same with the cache just written (warm).

``python -m windftc.bench_throughput`` prints the rows;
``python -m windftc.bench_throughput --warm`` compiles every shipped
diagram's loops into this machine's cache (:mod:`windftc_interfaces.jit`),
so the first real run on a fresh machine starts warm.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from typing import Callable, List, Optional, Sequence

#: The issue's targets (issue 19, "Why" table).
TARGETS = {"pi": 10_000.0, "em_fopid": 4_000.0, "dwpfa_min": 8.0, "campaign_s": 60.0,
           "ch6_ase": 150.0, "cold_s": 5.0}
#: What tuning objectives and campaign metrics read of a chapter-4 run.
SCORED = ("truth", "cmd_pitch")
#: One scenario (and pitch law) per compiled diagram: the cold-start rows.
COLD = (("thesis_ch4", "pi"), ("thesis_ch4", "em_fopid"), ("thesis_ch5", None),
        ("thesis_ch6_ase", None))
#: What :func:`warm` compiles: every shipped pitch law of chapter 4 and the other diagrams.
WARM = (*COLD, ("thesis_ch4", "fopid"))


@dataclass
class Row:
    label: str
    value: str
    target: str = ""
    ok: Optional[bool] = None

    def __str__(self) -> str:
        mark = "" if self.ok is None else ("  met" if self.ok else "  NOT met")
        return f"{self.label:56s} {self.value:50s} {self.target}{mark}"


def _scenario(name: str, algorithm: Optional[str] = None, duration: Optional[float] = None):
    from windftc_faults.scenario import load_scenario

    sc = load_scenario(name)
    if algorithm is not None:
        ctl = dict(sc.controllers)
        ctl["pitch"] = {**dict(ctl.get("pitch") or {}), "algorithm": algorithm}
        sc = sc.with_overrides(controllers=ctl)
    return sc.with_overrides(duration=duration) if duration else sc


def best_run(sc, repeat: int = 2, keep: Sequence[str] = (), prune: bool = False):
    """Fastest of ``repeat`` in-process runs (after a 1 s warm-up that loads the machine code).

    Returns ``(SimResult, cpu_s)``: the run and the CPU time this process spent
    in it, which a busy shared machine inflates far less than the wall time.
    """
    from .sim import simulate

    simulate(sc.with_overrides(duration=min(1.0, sc.duration)), keep=keep, prune=prune)
    runs = []
    for _ in range(max(1, repeat)):
        c0 = time.process_time()
        r = simulate(sc, keep=keep, prune=prune)
        runs.append((r, time.process_time() - c0))
    return min(runs, key=lambda rc: rc[0].wall_time)


def _rate(r, cpu: float, per: str = "step") -> str:
    """``wall x (us/step), CPU x``: real-time factor per wall and per CPU second."""
    sim_s = r.steps * r.scenario.dt
    return (f"{r.realtime_factor:7.0f}x ({r.wall_time / r.steps * 1e6:.2f} us/{per}), "
            f"CPU {sim_s / cpu if cpu > 0 else float('inf'):.0f}x")


def in_process_rows(repeat: int = 2) -> List[Row]:
    """4400 s ``thesis_ch4`` without a bag, PI and EM-FOPID, full and pruned.

    Ends with the DWPFA time projected from the pruned EM-FOPID run on two
    ideally scaling threads: what tuning would take once its closed loops prune.
    """
    rows = []
    for algo in ("pi", "em_fopid"):
        sc = _scenario("thesis_ch4", algo)
        for prune, keep in ((False, ()), (True, SCORED)):
            r, cpu = best_run(sc, repeat, keep, prune)
            what = f"pruned ({', '.join(keep)})" if prune else "all blocks"
            rows.append(Row(f"in-process {sc.duration:g} s thesis_ch4, {algo}, {what}", _rate(r, cpu),
                            f">= {TARGETS[algo]:.0f}x", r.realtime_factor >= TARGETS[algo]))
    dw = 2000 * cpu / 2 / 60
    rows.append(Row("  -> DWPFA 2000 pruned EM-FOPID runs, 2 ideal cores",
                    f"{dw:8.1f} min (from its CPU time; projection)", f"<= {TARGETS['dwpfa_min']:.0f} min",
                    dw <= TARGETS["dwpfa_min"]))
    return rows


def _tasks(n: int):
    """``n`` EM-FOPID candidates on the full ``thesis_ch4`` (Table 4-5 gains, +1 % steps) as
    picklable :func:`windftc.tune.evaluate_gains` tasks."""
    import yaml

    from windftc_control.schemas import LAW_GAINS, LAW_PARAMS

    sc = _scenario("thesis_ch4")
    data = sc.to_dict()
    data["_source"] = sc.source
    text = yaml.safe_dump(data)
    keys = tuple(k for k in LAW_GAINS["em_fopid"] if k != "upsilon")  # Table 4-5 (schema defaults)
    base = [LAW_PARAMS["em_fopid"][k].default for k in keys]
    return sc, [(text, "em_fopid", keys, tuple(v * (1 + 0.01 * i) for v in base)) for i in range(n)]


def _timed_map(kind: str, workers: int, tasks, warm: int):
    """Wall time of ``Pool.map(evaluate_gains, tasks)`` after ``warm`` tasks that build each
    worker's loop, and the CPU seconds per evaluation of all ``warm + len(tasks)`` (this
    process and its worker processes, counted once they have exited)."""
    from .campaign import Pool
    from .tune import evaluate_gains

    c0 = _cpu()
    with Pool(workers, kind=kind) as pool:
        pool.map(evaluate_gains, tasks[:warm])
        t0 = time.perf_counter()
        pool.map(evaluate_gains, tasks)
        wall = time.perf_counter() - t0
    return wall, (_cpu() - c0) / (warm + len(tasks))


def _cpu() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def engine_rows(n: int = 8, workers: int = 2) -> List[Row]:
    """The evaluation engines side by side: ``n`` full EM-FOPID runs serially, on ``workers``
    threads and on ``workers`` forked processes (issue 19 item 4).  Prints which one is faster;
    :data:`windftc.campaign.DEFAULT_KIND` is the engine's default."""
    from .campaign import DEFAULT_KIND

    sc, tasks = _tasks(n)
    rows, rates = [], {}
    for kind, w in (("threads", 1), ("threads", workers), ("processes", workers)):
        # processes: warm 2 tasks per worker so that every worker has built its loop
        wall, cpu = _timed_map(kind, w, tasks, w if kind == "threads" else 2 * w)
        rates[(kind, w)] = n / wall
        label = "serial" if w == 1 else f"{w} {kind}"
        rows.append(Row(f"engine: {n} x {sc.duration:g} s EM-FOPID runs, {label}",
                        f"{wall:6.1f} s, {n / wall:.2f} evals/s, {cpu:.2f} CPU s each"))
    best = max(((k, w) for k, w in rates if w == workers), key=rates.get)[0]
    rows.append(Row("  -> faster on this machine now", f"{best} (default: {DEFAULT_KIND})"))
    return rows


def tuning_rows(n: int = 8, workers: int = 2) -> List[Row]:
    """DWPFA 2000 evaluations and the 45-run campaign on the default engine.

    DWPFA: ``n`` full EM-FOPID evaluations measured, 2000 extrapolated from
    their rate (printed as such).  Campaign: ``windftc campaign thesis_ch4
    --seeds 5`` x pi, fopid, em_fopid x F7 severities 0.05, 0.5, 1 run in full.
    """
    from .campaign import DEFAULT_KIND, Pool, campaign, parse_severities

    sc, tasks = _tasks(n)
    wall, cpu = _timed_map(DEFAULT_KIND, workers, tasks, 2 * workers)
    per = wall / n
    dw = 2000 * per / 60
    rows = [Row(f"DWPFA EM-FOPID, 2000 x {sc.duration:g} s runs, {workers} {DEFAULT_KIND}",
                f"{dw:8.1f} min extrapolated from {n} measured ({n / wall:.2f} evals/s, "
                f"{cpu:.2f} CPU s each)",
                f"<= {TARGETS['dwpfa_min']:.0f} min", dw <= TARGETS["dwpfa_min"])]
    base = _scenario("thesis_ch4")
    with Pool(workers, kind=DEFAULT_KIND) as pool:
        t0, c0 = time.perf_counter(), _cpu()
        res = campaign(base, ["pi", "fopid", "em_fopid"], [1, 2, 3, 4, 5],
                       parse_severities(["F7=0.05,0.5,1"]), pool)
        camp = time.perf_counter() - t0
    ccpu = _cpu() - c0  # the workers' CPU counts once they have exited
    rows.append(Row(f"campaign thesis_ch4 5 seeds x 3 laws x 3 F7 ({res['cases']} runs, measured)",
                    f"{camp:8.1f} s on {res['workers']} ({ccpu / res['cases']:.2f} CPU s per run)",
                    f"<= {TARGETS['campaign_s']:.0f} s", camp <= TARGETS["campaign_s"]))
    return rows


def ch6_rows(repeat: int = 2) -> List[Row]:
    sc = _scenario("thesis_ch6_ase")
    r, cpu = best_run(sc, repeat)
    return [Row(f"in-process {sc.duration:g} s thesis_ch6_ase (5 kHz)", _rate(r, cpu, "sample"),
                f">= {TARGETS['ch6_ase']:.0f}x", r.realtime_factor >= TARGETS["ch6_ase"])]


#: Child of :func:`cold_start`: phases of the first run of one diagram, as JSON.
_CHILD = """
import json, sys, time
t0 = time.perf_counter()
from windftc.bench_throughput import _scenario
from windftc_interfaces.fused import FusedLoop
from windftc.sim import build_components, sample_times, scenario_diagram
t1 = time.perf_counter()
sc = _scenario(sys.argv[1], sys.argv[2] or None, 0.05)
dia = scenario_diagram(sc)
comps = build_components(sc, dia=dia)
t2 = time.perf_counter()
kernels = {}
if sys.argv[3] == "1":  # compile each block's kernels alone (on copies, zero ports) to time them
    from windftc_interfaces.component import port
    ports = {k: port(k) for k in dia.vector_topics}
    for b in dia.order():
        c = comps[b.name]
        arrs = [a.copy() for a in c.arrays()]
        tk = time.perf_counter()
        for fn, keys in ((c.output_kernel, (*b.inputs, *b.outputs)),
                         (c.update_kernel if b.update_inputs else None, b.update_inputs)):
            if fn is not None:
                try:
                    fn(0.0, *arrs, *(ports[x] for x in keys))
                except ValueError:  # zero ports are not valid inputs of every kernel
                    pass
        kernels[b.name] = time.perf_counter() - tk
t3 = time.perf_counter()
FusedLoop(dia, comps, sample_times(sc), ()).run_chunk(2)
t4 = time.perf_counter()
print(json.dumps({"diagram": dia.name, "import": t1 - t0, "build": t2 - t1, "kernels": kernels,
                  "loop": t4 - t3, "total": t4 - t0}))
"""


def cold_start(scenario: str, algorithm: Optional[str] = None, python: str = sys.executable,
               per_block: bool = False) -> dict:
    """``{"cold": phases, "warm": phases}`` of one diagram's first run in a fresh interpreter.

    Cold: an empty temporary numba and windftc cache; warm: the same cache
    again, as every later run on the machine finds it.  ``per_block``: compile
    each block's kernels separately first (phase ``kernels``, seconds per
    block), so ``loop`` is the fused loop's own compile.
    """
    out = {}
    with tempfile.TemporaryDirectory(prefix="windftc-cold-") as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d, WINDFTC_CACHE=d)
        env.pop("NUMBA_DISABLE_JIT", None)
        for phase in ("cold", "warm"):
            r = subprocess.run([python, "-c", _CHILD, scenario, algorithm or "", str(int(per_block))],
                               env=env, capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError(f"cold-start child failed: {r.stderr.strip().splitlines()[-1:]}")
            out[phase] = json.loads(r.stdout.strip().splitlines()[-1])
    return out


def cold_rows(cases: Sequence = COLD) -> List[Row]:
    rows = []
    for scenario, algo in cases:
        res = cold_start(scenario, algo, per_block=True)
        c, w = res["cold"], res["warm"]
        kern = sum(c["kernels"].values())
        rows.append(Row(f"cold start {c['diagram']} ({scenario}{', ' + algo if algo else ''})",
                        f"{c['total']:6.1f} s (import {c['import']:.1f}, blocks {c['build']:.1f}, "
                        f"kernels {kern:.1f}, loop {c['loop']:.1f})", f"<= {TARGETS['cold_s']:.0f} s",
                        c["total"] <= TARGETS["cold_s"]))
        rows.append(Row("  kernels compiled per block [s]",
                        " ".join(f"{k} {v:.1f}" for k, v in c["kernels"].items())))
        rows.append(Row("  warm start, same (on-disk cache)",
                        f"{w['total']:6.1f} s (import {w['import']:.1f}, blocks {w['build']:.1f}, "
                        f"kernels {sum(w['kernels'].values()):.1f}, loop {w['loop']:.1f})",
                        f"<= {TARGETS['cold_s']:.0f} s",
                        w["total"] <= TARGETS["cold_s"]))
    return rows


def warm(cases: Sequence = WARM) -> List[str]:
    """Compile every diagram's loop (ch4 also pruned) into this machine's cache; returns what was warmed."""
    from windftc_interfaces.fused import FusedLoop
    from .sim import build_components, sample_times, scenario_diagram

    done = []
    for scenario, algo in cases:
        sc = _scenario(scenario, algo, 0.05)
        dia = scenario_diagram(sc)
        FusedLoop(dia, build_components(sc, dia=dia), sample_times(sc), ()).run_chunk(2)
        if dia.name == "ch4":
            FusedLoop(dia, build_components(sc, dia=dia), sample_times(sc), SCORED,
                      prune=True).run_chunk(2)
        done.append(dia.name + (f" ({algo})" if algo else ""))
    return done


def throughput_rows(cold: bool = True, tuning: bool = True, repeat: int = 2,
                    emit: Callable[[Row], None] = print) -> List[Row]:
    """Every row of the issue's table, each passed to ``emit`` as soon as it is measured."""
    rows: List[Row] = []
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nevaluation throughput (issue 19; load average {load:.1f} on {os.cpu_count()} cores: "
          "wall-time rows are only comparable on an idle machine, CPU ones less affected)")
    steps = [lambda: in_process_rows(repeat)]
    if tuning:
        steps.append(engine_rows)
        steps.append(tuning_rows)
    steps.append(lambda: ch6_rows(repeat))
    if cold:
        steps.append(cold_rows)
    for step in steps:
        for r in step():
            emit(r)
            rows.append(r)
    return rows


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m windftc.bench_throughput", description=__doc__.split("\n")[0])
    ap.add_argument("--warm", action="store_true", help="only compile every diagram into this machine's cache")
    ap.add_argument("--no-cold", action="store_true", help="skip the cold-start rows (minutes on a busy machine)")
    ap.add_argument("--no-tuning", action="store_true", help="skip the engines, DWPFA and campaign rows")
    ap.add_argument("--engines", action="store_true", help="only the evaluation-engine rows")
    ap.add_argument("--repeat", type=int, default=2, help="runs per in-process row (fastest counts)")
    a = ap.parse_args(argv)
    if a.warm:
        t0 = time.perf_counter()
        names = warm()
        print(f"compiled {', '.join(names)} into the machine cache in {time.perf_counter() - t0:.1f} s")
        return 0
    if a.engines:
        for r in engine_rows():
            print(r)
        return 0
    throughput_rows(cold=not a.no_cold, tuning=not a.no_tuning, repeat=a.repeat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
