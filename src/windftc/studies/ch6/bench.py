"""Chapter 6 rows of ``windftc bench``: thesis_ch6_ase / _smo in-process and through the graph."""
from __future__ import annotations

import shutil
from pathlib import Path

from windftc_interfaces.scenario import load_scenario

from windftc.bench import row, stepping_time
from windftc.sim import scenario_diagram, simulate


def ch6_bench(out: Path, graph: bool = True, graph_seconds: float = 1.0) -> dict:
    """Chapter 6 (5 kHz DFIG diagram): real-time factors in-process and through the graph.

    In-process: the whole scenario (fused loop, no bag, after a warm-up run).
    Graph: the first ``graph_seconds`` of it (lockstep, one process per block,
    recorded), stepping time from the plant log.  Real time at the current-loop
    rate means 5000 lockstep samples per wall second (factor >= 1).
    """
    from windftc.graph import run_graph
    from windftc.study import params_snapshot as _params

    graph_seconds = graph_seconds if graph else 0.0

    res = {}
    print("\nchapter 6 (DFIG, current loop 5 kHz, speed loop 100 Hz inside it)")
    for name in ("thesis_ch6_ase", "thesis_ch6_smo"):
        sc = load_scenario(name)
        simulate(sc.with_overrides(duration=0.1), keep=())
        r = simulate(sc, keep=())
        res[name] = {"in_process": r.realtime_factor}
        row(f"{name}: in-process fused ({sc.duration:g} s)",
             f"{r.wall_time:7.2f} s  {r.realtime_factor:9.1f}x real time "
             f"({r.wall_time / r.steps * 1e6:.2f} us/step)")
        for placement in (("default", "separate") if graph_seconds > 0 else ()):
            g_sc = sc.with_overrides(duration=graph_seconds)
            gdir = out / f"bench-graph-{name}-{placement}"
            shutil.rmtree(gdir, ignore_errors=True)
            run = run_graph(g_sc, gdir, _params(g_sc), placement=placement)
            log = (gdir / "logs" / "plant.log").read_text().splitlines()
            stepping = stepping_time(log)
            rtf = g_sc.duration / stepping
            res[name][f"graph_{placement}"] = rtf
            dia = scenario_diagram(sc)
            procs = dia.processes(placement)
            target = 5.0 if placement == "default" else 1.0
            row(f"{name}: graph lockstep, {placement} placement, {len(procs)} processes "
                f"({graph_seconds:g} s)",
                 f"{rtf:7.3f}x real time while stepping ({stepping:.1f} s, "
                 f"{g_sc.n_steps / stepping:,.0f} samples/s; complete {not run.incomplete})",
                 f">= {target:g}x", rtf >= target)
            timing = [ln.split("per sync interval ", 1)[1] for ln in log if "per sync interval " in ln]
            if timing:  # the container's split of one 10 ms interval
                row("  container, per 100 Hz interval", timing[-1].strip())
    if graph_seconds > 0:
        # issue 17's wall-clock row, measured when the container paces to the wall clock
        row("thesis_ch6_ase: graph --clock wall, 60 s at 5 kHz",
            "not run: the container steps in lockstep only, and separate processes "
            "cannot hold a 200 us period", "0 missed 100 Hz frames", False)
    return res
