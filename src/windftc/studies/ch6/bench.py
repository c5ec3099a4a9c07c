"""Chapter 6 rows of ``windftc bench``: thesis_ch6_ase / _smo in-process and through the graph."""
from __future__ import annotations

import shutil
from pathlib import Path

from windftc_interfaces.scenario import load_scenario

from windftc.bench import row, stepping_time
from windftc.sim import scenario_diagram, simulate


#: Simulated seconds through the graph per placement: long enough that start-up and the
#: first intervals do not dominate the stepping time (the separate placement is ~0.1x).
GRAPH_SECONDS = {"default": 5.0, "separate": 1.0}


def ch6_bench(out: Path, graph: bool = True, wall_seconds: float = 60.0) -> dict:
    """Chapter 6 (5 kHz DFIG diagram): real-time factors in-process and through the graph.

    In-process: the whole scenario (fused loop, no bag, after a warm-up run).
    Graph: the first :data:`GRAPH_SECONDS` of it per placement (lockstep, recorded),
    stepping time from the plant log.  Real time at the current-loop rate means 5000
    lockstep samples per wall second (factor >= 1).  Then ``wall_seconds`` of
    ``--clock wall`` in the default placement (:func:`wall_row`).
    """
    from windftc.graph import run_graph
    from windftc.study import params_snapshot as _params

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
        for placement in (GRAPH_SECONDS if graph else ()):
            graph_seconds = GRAPH_SECONDS[placement]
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
    if graph and wall_seconds > 0:
        res["wall"] = wall_row(out, wall_seconds)
    return res


def wall_row(out: Path, seconds: float) -> dict:
    """thesis_ch6_ase through the default placement with ``--clock wall``: the container
    computes each 5 kHz sample on its own wall time; its 'done' line gives the lateness
    of the samples and the 100 Hz frames the speed loop and aero block missed."""
    import re

    from windftc.graph import run_graph
    from windftc.study import params_snapshot as _params

    sc = load_scenario("thesis_ch6_ase").with_overrides(duration=seconds)
    gdir = out / "bench-graph-ch6-wall"
    shutil.rmtree(gdir, ignore_errors=True)
    run_graph(sc, gdir, _params(sc), clock="wall", placement="default",
              timeout=3 * seconds + 240)
    log = (gdir / "logs" / "plant.log").read_text()
    m = re.search(r"lateness p50 (\d+) / p99 (\d+) / max (\d+) us over (\d+) samples", log)
    frames = re.search(r"missed frames: (.*)$", log, re.M)
    missed = sum(int(n) for n in re.findall(r" (\d+)(?:,|$)", frames.group(1))) if frames else -1
    got = {"p50_us": int(m.group(1)), "p99_us": int(m.group(2)), "max_us": int(m.group(3)),
           "samples": int(m.group(4)), "missed": missed} if m else {}
    row(f"thesis_ch6_ase: graph --clock wall, {seconds:g} s at 5 kHz (default placement)",
        f"lateness p50 {got.get('p50_us', '?')} / p99 {got.get('p99_us', '?')} / max "
        f"{got.get('max_us', '?')} us, {missed} missed 100 Hz frames",
        "0 missed 100 Hz frames", bool(got) and missed == 0)
    return got
