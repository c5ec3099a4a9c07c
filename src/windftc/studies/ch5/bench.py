"""Chapter 5 rows of ``windftc bench`` (``make bench``): thesis_ch5 in-process and through the graph.

In-process: the whole 1000 s scenario for every law (fused loop, no bag,
after a warm-up run).  Graph: the first ``graph_seconds`` with FNTSMC
(lockstep, one process per block, recorded); stepping time from the plant log.
"""
from __future__ import annotations

import shutil
from pathlib import Path

from windftc_interfaces.scenario import load_scenario


def _with_torque(sc, law: str):
    ctl = dict(sc.controllers)
    ctl["torque"] = {**dict(ctl.get("torque") or {}), "algorithm": law}
    return sc.with_overrides(controllers=ctl)


def ch5_bench(out: Path, graph: bool = True, graph_seconds: float = 20.0) -> dict:
    from windftc.bench import row, stepping_time
    from windftc.study import params_snapshot as _params
    from windftc.graph import run_graph
    from windftc.sim import scenario_diagram, simulate

    graph_seconds = graph_seconds if graph else 0.0
    res: dict = {}
    print("\nchapter 5 (CART 600 kW, F2, region-II torque laws, 100 Hz)")
    base = load_scenario("thesis_ch5")
    for law in ("smc", "softsmc", "fntsmc"):
        sc = _with_torque(base, law)
        simulate(sc.with_overrides(duration=1.0), keep=())
        r = simulate(sc, keep=())
        res[law] = {"in_process": r.realtime_factor}
        row(f"thesis_ch5 {law}: in-process fused ({sc.duration:g} s)",
             f"{r.wall_time:7.2f} s  {r.realtime_factor:9.0f}x real time "
             f"({r.wall_time / r.steps * 1e6:.2f} us/step)")
    if graph_seconds > 0:
        g_sc = _with_torque(base, "fntsmc").with_overrides(duration=graph_seconds)
        gdir = Path(out) / "bench-graph-thesis_ch5"
        shutil.rmtree(gdir, ignore_errors=True)
        run = run_graph(g_sc, gdir, _params(g_sc))
        stepping = stepping_time((gdir / "logs" / "plant.log").read_text().splitlines())
        rtf = g_sc.duration / stepping
        res["graph"] = rtf
        row(f"thesis_ch5 fntsmc: graph lockstep, {len(scenario_diagram(g_sc).blocks)} nodes "
             f"({graph_seconds:g} s)", f"{rtf:7.1f}x real time while stepping ({stepping:.1f} s; "
             f"complete {not run.incomplete})", ">= 1x", rtf >= 1.0)
    return res


def main() -> int:  # python -m windftc.studies.ch5.bench
    ch5_bench(Path(".bench"))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
