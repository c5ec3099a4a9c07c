"""``windftc bench``: speed of every path, measured (prints numbers, asserts nothing).

Each row of the compiled-core issue's table, measured on this machine:

1. JIT compile time: cold (an empty numba cache, in a subprocess) and warm
   (machine code loaded from the on-disk cache);
2. in-process fused loop, 4400 s ``thesis_ch4``, no bag: PI and EM-FOPID;
3. the same with the bag written;
4. per-component cost of one step as a node pays it (one Python call each);
5. the lockstep graph (one OS process per node + recorder) over
   ``--graph-duration`` s, with the recorder's throughput;
6. closed-loop tuning evaluations per second (EM-FOPID on the full scenario)
   on the parallel pool, projected to the 2000 evaluations of a DWPFA run;
7. ``windftc report`` of the full-length bag, and the bag's size.
"""
from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from windftc_interfaces.scenario import load_scenario

from .sim import build_components, sample_times, scenario_diagram, simulate
from .jitter import LOOP_HOPS, SchedulingProbe

TARGETS = {"pi": 10_000.0, "em_fopid": 4_000.0, "bag": 1_000.0, "graph": 20.0,
           "tune_min": 8.0, "report_s": 10.0, "bag_mb": 50.0}


def row(label: str, value: str, target: str = "", ok=None) -> None:
    mark = "" if ok is None else ("  met" if ok else "  NOT met")
    print(f"{label:44s} {value:48s} {target}{mark}")


def _with_pitch(sc, algorithm: str):
    import copy

    ctl = copy.deepcopy(dict(sc.controllers))
    ctl["pitch"] = {**dict(ctl.get("pitch") or {}), "algorithm": algorithm}
    return sc.with_overrides(controllers=ctl)


def jit_times(scenario: str) -> tuple:
    """(cold s, warm s) to build and run one 1 s fused loop in a fresh interpreter."""
    code = ("import time; t=time.perf_counter();"
            "from windftc_interfaces.scenario import load_scenario;"
            "from windftc.sim import simulate;"
            f"simulate(load_scenario({scenario!r}).with_overrides(duration=1.0), keep=());"
            "print(time.perf_counter()-t)")
    out = []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(2):  # first: empty cache (cold); second: the cache just written (warm)
            env = dict(os.environ, NUMBA_CACHE_DIR=d, WINDFTC_CACHE=d)
            r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
            try:
                out.append(float(r.stdout.strip().splitlines()[-1]))
            except (IndexError, ValueError):
                out.append(float("nan"))
                sys.stderr.write(r.stderr[-2000:])
    return tuple(out)


def component_costs(sc, n: int = 20000) -> dict:
    """Mean µs of one Python call of each block's step (what a node pays per message)."""
    from windftc_interfaces.component import port

    dia = scenario_diagram(sc)
    comps = build_components(sc, dia=dia)
    for c in comps.values():
        c.reset()
    ports = {k: port(k) for k in dia.vector_topics}
    times = sample_times(sc)[:n]
    cost = {b.name: 0.0 for b in dia.blocks}
    order = dia.order()
    pc = time.perf_counter
    for k, t in enumerate(times):
        t = float(t)
        for b in order:
            c = comps[b.name]
            a = c.arrays()
            args = [ports[x] for x in (*b.inputs, *b.outputs)]
            t0 = pc()
            c.output_kernel(t, *a, *args)
            cost[b.name] += pc() - t0
        for b in order:
            if b.update_inputs:
                c = comps[b.name]
                a = c.arrays()
                args = [ports[x] for x in b.update_inputs]
                t0 = pc()
                c.update_kernel(t, *a, *args)
                cost[b.name] += pc() - t0
    return {k: v / len(times) * 1e6 for k, v in cost.items()}


def main(args) -> int:
    sc_full = load_scenario(args.scenario)
    sc = sc_full.with_overrides(duration=args.duration) if args.duration else sc_full
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"windftc bench on {platform.node()} ({os.cpu_count()} cores, Python {platform.python_version()})")
    print(f"scenario {sc.name}: {sc.duration:g} s at dt={sc.dt:g} s ({sc.n_steps} steps)\n")

    cold, warm = jit_times(args.scenario)
    row("JIT: cold compile + 1 s run (empty cache)", f"{cold:.1f} s")
    row("JIT: warm start + 1 s run (on-disk cache)", f"{warm:.1f} s")

    simulate(sc.with_overrides(duration=1.0), keep=())  # load the cached machine code here too
    for algo in ("pi", "em_fopid"):
        s2 = _with_pitch(sc, algo)
        simulate(s2.with_overrides(duration=1.0), keep=())
        r = simulate(s2, keep=())
        row(f"in-process fused, {algo}, no bag", f"{r.wall_time:7.2f} s  {r.realtime_factor:9.0f}x real time "
             f"({r.wall_time / r.steps * 1e6:.2f} us/step)", f">= {TARGETS[algo]:.0f}x",
             r.realtime_factor >= TARGETS[algo])

    costs = component_costs(sc)
    print("per-step cost of one node call [us]: " + "  ".join(f"{k} {v:.2f}" for k, v in costs.items()))

    from .bag import BagWriter
    from .study import params_snapshot as _params
    from .graph import run_info, write_snapshots
    from windftc_interfaces.contract import TOPICS
    from windftc_interfaces.diagram import CH4

    bagdir = out / "bench-sim"
    shutil.rmtree(bagdir, ignore_errors=True)
    write_snapshots(bagdir, sc, _params(sc), run_info(sc, "in-process"))
    w = BagWriter(bagdir, [TOPICS[k] for k in CH4.recorded_topics()])
    t0 = time.perf_counter()
    r2 = simulate(sc, writer=w, keep=())
    w.close()
    wall = time.perf_counter() - t0
    rtf = r2.steps * sc.dt / wall
    size = sum(f.stat().st_size for f in bagdir.glob("*.mcap")) / 1e6
    row("in-process fused, bag written", f"{wall:7.2f} s  {rtf:9.0f}x real time "
         f"({w.message_count / wall:,.0f} msg/s)", f">= {TARGETS['bag']:.0f}x", rtf >= TARGETS["bag"])

    from .summary import report_bag

    t0 = time.perf_counter()
    report_bag(bagdir, out / "bench-report")
    rep = time.perf_counter() - t0
    row(f"windftc report of the {sc.duration:g} s bag", f"{rep:7.2f} s", f"<= {TARGETS['report_s']:.0f} s",
         rep <= TARGETS["report_s"])
    from .analysis import open_run

    t0 = time.perf_counter()
    _ = open_run(bagdir)["truth"]["omega_g"]
    one = time.perf_counter() - t0
    row("open_run + one topic's channel, 4400 s", f"{one:7.2f} s", "well under 1 s", one < 1.0)
    row("bag size", f"{size:7.1f} MB", f"<= {TARGETS['bag_mb']:.0f} MB", size <= TARGETS["bag_mb"])

    if args.graph_duration > 0:
        step_us = _graph_bench(sc_full, args.graph_duration, out)
        _placement_rows(sc_full, args.graph_duration, out)
        from .bench_floor import floor_rows  # the per-hop limit of this machine (issue 17)

        floor_rows(row, {sc_full.diagram: step_us})
    from .study import studies

    for st in studies().values():  # each chapter's own rows
        if st.bench is not None:
            st.bench(out, graph=args.graph_duration > 0)
    if args.tuning:
        _tuning_bench(sc_full, args.tuning)
    wallclock_latency_bench(sc_full, getattr(args, "hil_window", 600.0), out)
    from .bench_throughput import throughput_rows  # issue 19: every row of its table

    throughput_rows()
    return 0


def wallclock_latency_bench(sc_full, window: float, out: Path, python: str = sys.executable,
                            realtime_factor: float = 1.0) -> dict:
    """Issue 11 item 2: the graph in wall-clock mode for ``window`` s; latency and deadlines.

    Runs ``windftc run --clock wall`` on ``window`` seconds of the scenario and reads the
    plant's ``/windftc/plant/applied`` back from the bag: per period the wall time from
    publishing sample t_k to receiving the last of its commands, and the periods the
    plant stepped without a fresh command (held the last, counted as missed).
    Targets at 100 Hz: p99 <= 2 ms, 0 missed periods.  Returns the numbers, with the
    machine's scheduling floor measured beside the run (:mod:`windftc.jitter`: ``floor``,
    and ``miss_fraction``, the fraction of periods scheduling alone would miss).
    ``realtime_factor`` < 1 runs the plant slower than real time (period ``dt / factor``).
    """
    import numpy as np

    from .bag import read_run
    from .study import params_snapshot as _params
    from .graph import run_graph

    if not window or window <= 0:
        return {}
    sc = sc_full.with_overrides(duration=window)
    bagdir = out / "bench-wallclock"
    shutil.rmtree(bagdir, ignore_errors=True)
    period = sc.dt / realtime_factor
    stepping = []  # time.monotonic() of the plant's progress lines (its first step, its last)
    with SchedulingProbe(period) as probe:
        run = run_graph(sc, bagdir, _params(sc), clock="wall", python=python,
                        timeout=window * 3 / realtime_factor + 120,
                        plant_params={"realtime_factor": realtime_factor},
                        progress=lambda k, n: stepping.append(time.monotonic()))
    # the floor while the plant stepped (not the start-up of the nodes, the heaviest part)
    floor = probe.floor(*(stepping[0], stepping[-1]) if len(stepping) >= 2 else ())
    applied = read_run(bagdir).signals["applied"]
    lat = applied["latency"]
    lat = lat[lat >= 0] * 1e3
    # the first period has no command yet (the controllers answer sample 0 after it was sent)
    missed = int(applied["missed"][-1]) if len(applied) else -1
    res = {"window_s": window, "periods": len(applied), "missed": missed,
           "p50_ms": float(np.percentile(lat, 50)) if lat.size else float("nan"),
           "p99_ms": float(np.percentile(lat, 99)) if lat.size else float("nan"),
           "max_ms": float(lat.max()) if lat.size else float("nan"),
           "safe_periods": int(applied["safe"].sum()), "interrupted": run.interrupted,
           "realtime_factor": realtime_factor, "floor": floor,
           "miss_fraction": floor.miss_fraction()}
    rf = f" at realtime_factor {realtime_factor:g}" if realtime_factor != 1.0 else ""
    row(f"graph wall clock{rf}: this machine's scheduling floor",
        f"p50 {floor.p50_ms:.2f} / p99 {floor.p99_ms:.2f} ms late, {100 * floor.late_fraction:.1f} % "
        f"> {floor.budget * 1e3:g} ms", f"scheduling alone: {100 * res['miss_fraction']:.2f} % of "
        f"the periods of a {LOOP_HOPS}-hop loop missed")
    row(f"graph wall clock, {window:g} s {sc.name}: sample -> command latency",
         f"p50 {res['p50_ms']:.2f} / p99 {res['p99_ms']:.2f} / max {res['max_ms']:.2f} ms",
         "p99 <= 2 ms", res["p99_ms"] <= 2.0)
    row(f"graph wall clock, {window:g} s: missed periods (held last command)",
         f"{missed} of {len(applied)} ({res['safe_periods']} in the safe state)", "0", missed == 0)
    return res


def _graph_bench(sc_full, duration: float, out: Path) -> float:
    import yaml

    from .study import params_snapshot as _params
    from .graph import run_graph

    g_sc = sc_full.with_overrides(duration=duration)
    gdir = out / "bench-graph"
    shutil.rmtree(gdir, ignore_errors=True)
    run = run_graph(g_sc, gdir, _params(g_sc))
    meta = yaml.safe_load((gdir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    plant_log = (gdir / "logs" / "plant.log").read_text().splitlines()
    stepping = stepping_time(plant_log)
    msgs = meta["message_count"]
    rtf = g_sc.duration / stepping
    n_proc = len(scenario_diagram(g_sc).processes("default"))
    row(f"graph lockstep, default placement, {n_proc} processes, recorded",
        f"{rtf:7.1f}x real time while stepping "
         f"({stepping:.1f} s for {g_sc.duration:g} s)", f">= {TARGETS['graph']:.0f}x", rtf >= TARGETS["graph"])
    row("graph wall incl. start-up / complete", f"{run.wall_time:7.1f} s / {not run.incomplete}")
    row("recorder", f"{msgs:,d} messages, {msgs / stepping:,.0f} msg/s")
    row("per step (stepping wall / steps)", f"{stepping / g_sc.n_steps * 1e3:.3f} ms")
    for node, kv in hop_timing(gdir).items():
        row(f"  hop into {node} [us p50/p99]",
             "latency {} / {}  compute {} / {}  publish {} / {}".format(
                 kv.get("latency us p50", "-"), kv.get("latency us p99", "-"),
                 kv.get("compute us p50", "-"), kv.get("compute us p99", "-"),
                 kv.get("publish us p50", "-"), kv.get("publish us p99", "-")))
    row(f"projected `make demo` ({sc_full.duration:g} s)",
         f"{sc_full.duration / rtf / 60:.1f} min stepping", "<= 4 min", sc_full.duration / rtf <= 240)
    return stepping / g_sc.n_steps * 1e6


def _placement_rows(sc_full, duration: float, out: Path) -> None:
    """The scenario's diagram in each declared placement (the default one is `_graph_bench`)."""
    from .study import params_snapshot as _params
    from .graph import run_graph

    g_sc = sc_full.with_overrides(duration=duration)
    dia = scenario_diagram(g_sc)
    for placement in dia.placements:
        gdir = out / f"bench-graph-{placement}"
        shutil.rmtree(gdir, ignore_errors=True)
        run = run_graph(g_sc, gdir, _params(g_sc), placement=placement)
        stepping = stepping_time((gdir / "logs" / "plant.log").read_text().splitlines())
        rtf = g_sc.duration / stepping
        row(f"graph lockstep, placement {placement}, {len(dia.processes(placement))} processes",
            f"{rtf:7.1f}x real time while stepping ({stepping:.1f} s; complete "
            f"{not run.incomplete})", f">= {TARGETS['graph']:.0f}x", rtf >= TARGETS["graph"])


def hop_timing(bagdir: Path) -> dict:
    """Each node's last published hop timing (from ``/diagnostics`` in the bag).

    latency = the middleware's receive stamp minus the publisher's source stamp
    of the node's input (DDS + wake-up); compute = the node's step incl. message
    conversion; publish = serialising and handing its outputs to every reader.
    """
    from rosbags.typesys import Stores, get_typestore

    from .bag import iter_raw

    ts = get_typestore(Stores.ROS2_KILTED)
    last: dict = {}
    for topic, typ, _t, data in iter_raw(bagdir):
        if topic == "/diagnostics":
            for st in ts.deserialize_cdr(data, typ).status:
                kv = {v.key: v.value for v in st.values}
                if any(" us " in k for k in kv):
                    last[st.name.lstrip("/")] = kv
    return last


def _tuning_bench(sc, n: int) -> None:
    """Closed-loop objective evaluations per second on the thread pool (EM-FOPID)."""
    import yaml

    from .campaign import Pool
    from windftc_control.schemas import LAW_GAINS, LAW_PARAMS
    from .tune import evaluate_gains

    data = sc.to_dict()
    data["_source"] = sc.source
    text = yaml.safe_dump(data)
    keys = tuple(k for k in LAW_GAINS["em_fopid"] if k != "upsilon")  # Table 4-5 (schema defaults)
    base = [LAW_PARAMS["em_fopid"][k].default for k in keys]
    tasks = [(text, "em_fopid", keys, tuple(v * (1 + 0.01 * i) for v in base)) for i in range(n)]
    for workers in (1, 2):
        with Pool(workers) as pool:
            pool.map(evaluate_gains, tasks[:workers])  # build each thread's loop (wind, tables)
            t0 = time.perf_counter()
            pool.map(evaluate_gains, tasks)
            wall = time.perf_counter() - t0
        rate = n / wall
        minutes = 2000 / rate / 60
        row(f"tuning EM-FOPID {sc.duration:g} s runs, {workers} worker(s)",
             f"{rate:7.2f} evals/s -> 2000 in {minutes:.1f} min", f"<= {TARGETS['tune_min']:.0f} min",
             minutes <= TARGETS["tune_min"])


def stepping_time(lines) -> float:
    """Wall time between the plant's 'starting' and 'done' log lines (ROS log stamps)."""
    import re

    def stamp_of(key):
        for ln in lines:
            if key in ln:
                m = re.search(r"\[(\d+\.\d+)\]", ln)
                if m:
                    return float(m.group(1))
        return None

    a, b = stamp_of("graph ready, starting"), stamp_of("done:")
    return (b - a) if a is not None and b is not None else float("nan")
