"""``windftc tune``: tune any study's tunable block with FA/DWPFA/PSO/GWO/DE on the in-process loop.

The scenario's diagram names its study (:func:`windftc.study.study_of_scenario`);
the study declares its tunable blocks (:class:`windftc.study.Tunable`: block,
law selection, searched parameters per law, where the gains go in the
scenario) and its objective (a function of one finished run, lower is better).
Nothing here knows a chapter:

* **search space**: the ``Param.tune`` bounds of the block's schema for the
  chosen law (:meth:`ParamSchema.bounds`), optionally narrowed by a named
  range of the tunable (``--ranges``) or capped (``--k-max``);
* **start ("hand") gains**: the tuned block's section of ``controllers`` and
  those of the study's other tunable blocks lose their ``gains`` (a shipped
  scenario carries tuned sets), so every gain not searched is the schema
  default / preset, and the start point is the block's effective values;
  ``--set`` items are applied after that (e.g. a tuned current loop held
  fixed while tuning the speed loop);
* **evaluation**: one candidate = one complete fused-loop run
  (:class:`windftc.campaign.ClosedLoop`) with the block rebuilt from the
  candidate's gains, one run per variant of the tunable (J summed), on
  :class:`windftc.campaign.Pool` (threads by default, Dask with
  ``--address``); results do not depend on the engine.

The result keeps the best gains found, or the start gains when the search
did not beat them (``source``), with the J of both, evaluated by the same
engine.  It is written with the tunable's own writer (chapter 4: a
``pitch_controller.yaml``) or as a YAML record that scenarios can name as a
gain file (``tuned_ch5_*.yaml``, ``tuned_ch6_*.yaml``), plus ``.json`` and a
convergence plot.
"""
from __future__ import annotations

import copy
import functools
import json
import math
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

from windftc_interfaces.scenario import Scenario, load_scenario, parse_scenario

from .study import Study, Tunable, scenario_section, studies, study_of_scenario, tunable_of


# ---------------------------------------------------------------- problem

def narrow_bounds(bounds: Mapping[str, Tuple[float, float]], narrowing: Mapping[str, Tuple[float, float]] = (),
                  k_max: Optional[float] = None) -> Dict[str, Tuple[float, float]]:
    """Schema bounds intersected with a named narrowing and every upper bound capped at ``k_max``."""
    out = {}
    narrowing = dict(narrowing or {})
    for k, (lo, hi) in bounds.items():
        lo, hi = float(lo), float(hi)
        if k_max is not None:
            hi = min(hi, float(k_max))
        if k in narrowing:
            lo, hi = max(lo, float(narrowing[k][0])), min(hi, float(narrowing[k][1]))
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"search bounds of {k!r} are [{lo:g}, {hi:g}]: give the schema Param a "
                             "finite tune=(low, high)")
        out[k] = (lo, hi)
    return out


def hand_scenario(sc: Scenario, study: Study, name: Optional[str] = None, law: Optional[str] = None) -> Scenario:
    """``sc`` with the ``gains`` of every tunable block's section dropped; ``name``'s law set to ``law``."""
    ctl = copy.deepcopy(dict(sc.controllers))
    for n, t in study.tunables.items():
        sec = dict(ctl.get(scenario_section(t)) or {})
        sec.pop("gains", None)
        if n == name and law is not None and t.selection:
            sec[t.selection] = law
        ctl[scenario_section(t)] = sec
    return sc.with_overrides(controllers=ctl)


def _text(sc: Scenario) -> str:
    data = sc.to_dict()
    data["_source"] = sc.source
    return yaml.safe_dump(data)


@functools.lru_cache(maxsize=8)
def _scenario(text: str) -> Scenario:
    data = yaml.safe_load(text)
    return parse_scenario(data, data.pop("_source", None))


@dataclass(frozen=True)
class Spec:
    """Everything a worker needs to evaluate a candidate (picklable for Dask)."""

    text: str                       # scenario YAML
    study: str
    tunable: str
    law: str
    names: Tuple[str, ...]
    fixed: str = "{}"               # JSON of ClosedLoop overrides held fixed

    @property
    def key(self) -> str:
        return json.dumps([self.text, self.study, self.tunable, self.law, self.fixed])


_PARAMS: Dict[str, dict] = {}
_PLOCK = threading.Lock()


def _objects(spec: Spec):
    sc = _scenario(spec.text)
    st = studies()[spec.study]
    t = st.tunables[spec.tunable]
    return sc, st, t


def base_overrides(spec: Spec) -> Dict[str, Dict[str, Any]]:
    """The fixed ClosedLoop overrides plus the tuned block's law selection."""
    _, _, t = _objects(spec)
    over = {k: dict(v) for k, v in json.loads(spec.fixed).items()}
    if t.selection:
        over[t.block] = {**over.get(t.block, {}), t.selection: spec.law}
    return over


def _candidate_overrides(spec: Spec, gains: Mapping[str, float]) -> Dict[str, Dict[str, Any]]:
    """The ClosedLoop overrides of one candidate's gains (first variant)."""
    _, _, t = _objects(spec)
    over = base_overrides(spec)
    vkw = dict(t.variants[0][1]) if t.variants else {}
    over[t.block] = {**over.get(t.block, {}), **vkw, **dict(gains)}
    return over


def _params(spec: Spec) -> dict:
    """The run's parameter snapshot (built once per problem, with the fixed overrides)."""
    with _PLOCK:
        if spec.key not in _PARAMS:
            sc, st, _ = _objects(spec)
            _PARAMS[spec.key] = st.params_snapshot(sc, base_overrides(spec))
        return _PARAMS[spec.key]


def _record(spec: Spec) -> Tuple[str, ...]:
    from .sim import scenario_diagram

    sc, _, t = _objects(spec)
    return tuple(t.record) or tuple(scenario_diagram(sc).vector_topics)


def evaluate(spec: Spec, x: Sequence[float]) -> Tuple[float, Dict[str, Any]]:
    """J and its parts of one candidate ``x`` (values of ``spec.names``): one run per variant."""
    from .bag import Run
    from .campaign import loop_for

    sc, st, t = _objects(spec)
    obj = t.objective or st.objective
    if obj is None:
        raise ValueError(f"study {st.name} declares no objective for {spec.tunable}")
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        return t.penalty, {}
    gains = {n: float(v) for n, v in zip(spec.names, x)}
    params = _params(spec)
    loop = loop_for(spec.text, sc, _record(spec))
    variants = tuple(t.variants) or (("", {}),)
    total, details = 0.0, {}
    for vname, vkw in variants:
        over = base_overrides(spec)
        over[t.block] = {**over.get(t.block, {}), **dict(vkw), **gains}
        try:
            sig = loop.run(over)
        except (ValueError, ZeroDivisionError, FloatingPointError):
            return t.penalty, {}
        j, d = score(spec, sig, vname)
        total += j
        details.update({(f"{k}_{vname}" if vname else k): v for k, v in (d or {}).items()})
    return total, details


def score(spec: Spec, sig, variant: str = "") -> Tuple[float, Dict[str, Any]]:
    """The objective of one finished run's recorded signals (``penalty`` if not finite)."""
    from .bag import Run

    sc, st, t = _objects(spec)
    obj = t.objective or st.objective
    run = Run("tune", Path("."), sig, sc.to_dict(), _params(spec),
              {"mode": "tune", "block": t.block, "law": spec.law, "variant": variant})
    out = obj(run)
    j, d = out if isinstance(out, tuple) else (out, {})
    if not math.isfinite(j):
        return t.penalty, {}
    return float(j), dict(d or {})


def evaluate_gains(task) -> float:
    """Pool worker ``(scenario YAML, law, names, x) -> J`` (``windftc bench``'s tuning rows):
    the tunable of the scenario's study that has ``law``."""
    text, law, keys, x = task
    sc = _scenario(text)
    st = study_of_scenario(sc)
    name = next(n for n, t in st.tunables.items() if law in t.laws)
    return evaluate(Spec(text, st.name, name, law, tuple(keys)), x)[0]


def _task(task) -> Tuple[float, Dict[str, Any]]:
    """Pool worker: ``(spec, x)`` -> ``(J, details)``."""
    spec, x = task
    return evaluate(spec, x)


@dataclass
class Problem:
    """One tuning problem: a study's tunable block and law on a scenario (see :func:`problem`)."""

    spec: Spec
    sc: Scenario
    study: Study
    name: str
    tunable: Tunable
    law: str
    bounds: Dict[str, Tuple[float, float]]
    start: Dict[str, float]
    fixed: Dict[str, Dict[str, Any]] = field(default_factory=dict)
    sets: Tuple[str, ...] = ()

    @property
    def names(self) -> Tuple[str, ...]:
        return self.spec.names

    @property
    def bounds_array(self) -> np.ndarray:
        return np.asarray([self.bounds[n] for n in self.names], dtype=float)

    def gains(self, x: Sequence[float]) -> Dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, x)}

    def overrides(self, x: Sequence[float]) -> Dict[str, Dict[str, Any]]:
        """The ClosedLoop overrides of candidate ``x`` (first variant)."""
        return _candidate_overrides(self.spec, self.gains(x))

    def evaluate(self, x: Sequence[float]) -> Tuple[float, Dict[str, Any]]:
        return evaluate(self.spec, x)

    def score(self, sig, variant: str = "") -> Tuple[float, Dict[str, Any]]:
        """The objective of recorded signals (e.g. of ``ClosedLoop(sc, record).run(overrides(x))``)."""
        return score(self.spec, sig, variant)

    @property
    def record(self) -> Tuple[str, ...]:
        return _record(self.spec)

    def evaluate_gains(self, gains: Mapping[str, float]) -> Tuple[float, Dict[str, Any]]:
        """J of a gain mapping (missing names: the start values)."""
        g = {**self.start, **{k: float(v) for k, v in gains.items()}}
        extra = set(g) - set(self.names)
        if extra:
            raise KeyError(f"not searched for {self.law}: {sorted(extra)} (searched: {', '.join(self.names)})")
        return self.evaluate([g[n] for n in self.names])

    def map(self, engine, xs: Sequence[Sequence[float]]) -> List[Tuple[float, Dict[str, Any]]]:
        return engine.map(_task, [(self.spec, tuple(map(float, x))) for x in xs])


def problem(scenario, block: Optional[str] = None, law: Optional[str] = None, *, sets: Sequence[str] = (),
            duration: Optional[float] = None, ranges: Optional[str] = None, k_max: Optional[float] = None,
            fixed: Optional[Mapping[str, Mapping[str, Any]]] = None, hand: bool = True) -> Problem:
    """The tuning problem of ``block``/``law`` on ``scenario`` (name, path or :class:`Scenario`).

    ``sets``: ``--set`` items applied after the hand reset; ``ranges``: a named
    narrowing of the tunable (None: its first, if any); ``fixed``: ClosedLoop
    overrides held fixed in every run; ``hand=False`` keeps the scenario's gains.
    """
    from windftc_interfaces.scenario import apply_text_overrides
    from windftc_interfaces.component import block_values
    from windftc_interfaces.diagram import build_component

    from .sim import scenario_diagram

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    st = study_of_scenario(sc)
    name, t = tunable_of(st, block)
    dia = scenario_diagram(sc)
    if law is None:
        law = (build_component(dia.block(t.block), sc).selections().get(t.selection)
               if t.selection else t.laws[0])
    if law not in t.laws:
        raise KeyError(f"{name}: law {law!r} is not tunable (have {', '.join(t.laws)})")
    if hand:
        sc = hand_scenario(sc, st, name, law)
    if sets:
        sc = apply_text_overrides(sc, list(sets))
    if duration:
        sc = sc.with_overrides(duration=float(duration))
    names = tuple(t.params[law])
    fixed = {k: dict(v) for k, v in (fixed or {}).items()}
    spec = Spec(_text(sc), st.name, name, law, names, json.dumps(fixed, sort_keys=True))
    comp = build_component(dia.block(t.block), sc, **base_overrides(spec).get(t.block, {}))
    if ranges is None:
        ranges = next(iter(t.ranges), None)
    if ranges is not None and ranges not in t.ranges:
        raise KeyError(f"{name}: no range {ranges!r} (have {', '.join(t.ranges) or 'none'})")
    bounds = narrow_bounds(comp.SCHEMA.bounds(names), t.ranges.get(ranges, {}) if ranges else {}, k_max)
    vals = block_values(comp)
    start = {n: float(vals[n]) for n in names}
    return Problem(spec, sc, st, name, t, law, bounds, start, fixed, tuple(sets))


# ---------------------------------------------------------------- search

def search(prob: Problem, algorithm: str = "dwpfa", nfe: int = 200, pop: int = 20, seed: int = 0,
           engine=None, **opt_kw) -> dict:
    """Minimise the study's objective over ``prob``'s bounds; populations evaluated on ``engine``.

    ``engine`` is a :class:`windftc.campaign.Pool` (default: 2 workers of its default kind); the
    result does not depend on it.  ``nfe`` is the exact search budget; the
    start gains and the best are evaluated once more (not counted).
    """
    from windftc_control.tuning import make_optimizer

    from .campaign import Pool

    own = engine is None
    eng = engine or Pool(2)
    names = prob.names
    b = prob.bounds_array

    def batch(X: np.ndarray) -> np.ndarray:
        return np.asarray([j for j, _ in prob.map(eng, X)], dtype=float)

    opt = make_optimizer(algorithm, b, pop_size=pop, max_nfe=nfe, seed=seed, **opt_kw)
    try:
        (j0, d0), = prob.map(eng, [[prob.start[n] for n in names]])
        t0 = time.perf_counter()
        res = opt.minimize(batch)
        wall = time.perf_counter() - t0
        (j1, d1), = prob.map(eng, [res.x_best])
    finally:
        if own:
            eng.close()
    best = prob.gains(res.x_best)
    source = "search"
    j, d, gains = float(j1), d1, best
    if j0 < j1:  # the search did not beat the start gains: keep them
        source, j, d, gains = "start", float(j0), d0, dict(prob.start)
    t = prob.tunable
    return {"study": prob.study.name, "tunable": prob.name, "block": t.block, "selection": t.selection,
            "law": prob.law, "controller": prob.law, "scenario": prob.sc.name,
            "duration": float(prob.sc.duration), "algorithm": algorithm, "nfe": int(res.nfe), "pop": pop,
            "seed": seed, "workers": getattr(eng, "kind", ""), "wall_s": round(wall, 3),
            "evals_per_s": res.nfe / wall if wall > 0 else float("nan"),
            "gains": gains, "J": j, "details": _plain(d), "source": source,
            "J_search": float(j1), "search_gains": best,
            "default_gains": dict(prob.start), "J_default": float(j0), "default_details": _plain(d0),
            "fixed": {k: dict(v) for k, v in prob.fixed.items()}, "sets": list(prob.sets),
            "ranges": {n: list(prob.bounds[n]) for n in names}, "keys": list(names),
            "bounds": b.tolist(), "history": [[int(h[0]), float(h[1])] for h in res.history]}


def _plain(d):
    from .study import plain

    return plain(dict(d or {}))


def _compare_task(task) -> Tuple[str, Dict[str, Any]]:
    """Pool worker ``(spec, label, gains) -> (label, compare keys)`` of one full run (module
    level: picklable)."""
    from .bag import Run
    from .campaign import ClosedLoop
    from .sim import scenario_diagram

    spec, label, gains = task
    sc, st, t = _objects(spec)
    over = _candidate_overrides(spec, gains)
    sig = ClosedLoop(sc, scenario_diagram(sc).vector_topics).run(over)
    run = Run(label, Path("."), sig, sc.to_dict(), st.params_snapshot(sc, over), {"mode": "tune"})
    m = st.metrics(run)
    return label, {k: m.get(k) for k in st.compare_keys}


def compare_start(prob: Problem, result: Mapping[str, Any], engine) -> Dict[str, Dict[str, Any]]:
    """The study's compare keys of full runs with the start and the tuned gains (in memory)."""
    labels = (("start", result["default_gains"]), ("tuned", result["gains"]))
    tasks = [(prob.spec, label, prob.gains([g[n] for n in prob.names])) for label, g in labels]
    return {label: {"gains": dict(g), **vals}
            for (label, vals), (_, g) in zip(engine.map(_compare_task, tasks), labels)}


def write_result(result: Mapping[str, Any], path) -> List[Path]:
    """The result record as YAML (folders created); scenarios can name it as a gain file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(_plain(result), sort_keys=False))
    return [path]


def main(args) -> int:
    from .campaign import Pool

    sc = load_scenario(args.scenario)
    block, law = args.block, args.law
    if getattr(args, "controller", None):  # chapter-4 spelling: --controller em_fopid
        block, law = block or "pitch", law or args.controller
    try:
        prob = problem(sc, block, law, sets=args.set or (), duration=args.duration, ranges=args.ranges,
                       k_max=args.k_max)
    except (KeyError, ValueError) as exc:  # unknown block / law / range, bad --set
        print(f"error: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        return 2
    engine = getattr(args, "engine", None)
    workers = 1 if engine == "serial" else args.workers
    with Pool(workers, args.address, kind=None if engine in (None, "serial") else engine) as eng:
        res = search(prob, args.algorithm, args.nfe, args.pop, args.seed, eng)
        cmp = compare_start(prob, res, eng) if prob.study.compare_keys else {}
    out = Path(args.out or f"tuned/{prob.study.name}_{prob.name}_{prob.law}.yaml")
    files = (prob.tunable.write or write_result)(res, out)
    print(f"{res['algorithm']} on {prob.sc.name} ({prob.sc.duration:g} s), block {prob.tunable.block} "
          f"law {prob.law}: NFE {res['nfe']}, best J {res['J_search']:.6g} (start {res['J_default']:.6g}), "
          f"{res['evals_per_s']:.2f} evaluations/s on {res['workers']}")
    if res["source"] == "start":
        print("the search did not beat the start gains: they are kept")
    print("gains: " + ", ".join(f"{k}={v:.4g}" for k, v in res["gains"].items()))
    print("J history (nfe, best J): " + ", ".join(
        f"({int(n)}, {f:.4g})" for n, f in res["history"][:: max(1, len(res['history']) // 10)]))
    for label, c in cmp.items():
        print(f"  {label:6s} " + "  ".join(f"{k} {_fmt(c.get(k))}" for k in prob.study.compare_keys))
    out.with_suffix(".json").write_text(json.dumps(_plain({**res, "comparison": cmp}), indent=1))
    _plot_history(res, out.with_suffix(".png"))
    print("result: " + ", ".join(str(f) for f in files))
    return 0


def _fmt(v) -> str:
    return "n/a" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))


def _plot_history(res: Mapping[str, Any], path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 3.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    h = np.asarray(res["history"])
    if len(h):
        ax.semilogy(h[:, 0], h[:, 1])
    ax.axhline(res["J_default"], color="k", ls="--", lw=0.8, label="start gains")
    ax.set_xlabel("objective evaluations")
    ax.set_ylabel("best J")
    ax.set_title(f"{res['algorithm']} tuning {res['block']} ({res['law']})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def add_parser(sub) -> None:
    p = sub.add_parser("tune", help="tune a study's controller block (DWPFA, FA, PSO, GWO, DE) in-process")
    p.add_argument("scenario", nargs="?", default="tune_region3",
                   help="scenario to tune on (default tune_region3: 300 s above rated with F5); "
                        "its diagram's study declares the tunable blocks and the objective")
    p.add_argument("--block", help="tunable block (default: the study's first: pitch, torque, current, ...)")
    p.add_argument("--law", help="law of the block (default: the scenario's)")
    p.add_argument("--controller", choices=("pi", "fopid", "em_fopid"),
                   help="chapter 4: same as --block pitch --law CONTROLLER")
    p.add_argument("--algorithm", choices=("dwpfa", "fa", "pso", "gwo", "de"), default="dwpfa")
    p.add_argument("--nfe", type=int, default=400, help="objective evaluations (exact budget)")
    p.add_argument("--pop", type=int, default=20, help="population size")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--duration", type=float, help="use only the first DURATION s of the scenario")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="scenario override after the hand reset (as windftc sim --set)")
    p.add_argument("--ranges", help="named narrowing of the schema's tune bounds (chapter 4: "
                                    "golden 0.3..0.95 (default) or seed 0..2)")
    p.add_argument("--k-max", type=float, help="cap every searched upper bound at K_MAX")
    p.add_argument("--engine", choices=("serial", "threads", "processes"), default=None,
                   help="evaluate populations serially, on local threads (the compiled fused loop "
                        "releases the GIL) or on forked worker processes (default: "
                        "windftc.campaign.DEFAULT_KIND, the faster on 2 cores in `windftc bench`)")
    p.add_argument("--address", help="evaluate on a Dask scheduler instead (tcp://host:port)")
    p.add_argument("--workers", type=int, default=2, help="local workers (threads or processes)")
    p.add_argument("--out", help="result file (default tuned/<study>_<block>_<law>.yaml; "
                                 "chapter 4 writes a pitch_controller.yaml)")
    p.set_defaults(func=main)


__all__ = ["Problem", "Spec", "problem", "search", "evaluate", "hand_scenario", "narrow_bounds",
           "tunable_of", "scenario_section", "write_result", "compare_start", "main", "add_parser"]
