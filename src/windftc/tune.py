"""``windftc tune``: tune a pitch controller with FA/DWPFA/PSO/GWO/DE on the in-process runner.

Objective (seed Sec. 4.5.2, ITSE plus control effort and a constraint penalty)::

    J = sum_k (t_k * e_k^2 + u_k^2) * dt + V_c

with ``e = omega_g - omega_nom`` (true generator speed, rad/s), ``u`` the pitch
reference (rad), and ``V_c = 1e12`` when a run violates the operating
envelope: non-finite values or omega_g above 1.3 omega_nom (runaway).  The
pitch angle and rate limits (-3..90 deg, +-8 deg/s) are hard limits of the
plant's actuators and of the controller's output stage, so they cannot be
violated; how long the reference rides the rate limit is reported, not
penalised: with the benchmark's speed-sensor noise (sigma 0.05 rad/s) even
the Table 4-5 PI does so most of the time (measured: 39 s of 60 s), so a
penalty on it would rank noise, not control.

Search ranges: the seed's ``0 <= K < 500`` (gains must be non-negative,
Sec. 4.5.2) with ``0 < delta, mu < 2``, or the golden zone ``0.3 < delta, mu
< 0.95``; ``gamma`` in (0, 1).  Gains are in the units of
``config/pitch_controller.yaml`` (deg of pitch per rad/s).

Evaluations of a population run in parallel on the fused compiled loop
(:class:`windftc.campaign.Pool`: threads by default, a Dask cluster with
``--address``); results are identical to serial for the same seeds.
"""
from __future__ import annotations

import copy
import functools
import json
import math
import time
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np
import yaml

from windftc_interfaces.scenario import Scenario, load_scenario, parse_scenario

KEYS = {"pi": ("kp", "ki"), "fopid": ("kp", "ki", "delta", "kd", "mu"),
        "em_fopid": ("kp", "ki", "delta", "kd", "mu", "gamma")}
SEED_TABLE_4_5 = {"pi": {"kp": 4.0, "ki": 1.0},
                  "fopid": {"kp": 8.2, "ki": 3.0, "delta": 0.7, "kd": 2.0, "mu": 0.5},
                  "em_fopid": {"kp": 5.5, "ki": 2.1, "delta": 0.8, "kd": 1.8, "mu": 0.45, "gamma": 0.7}}
DIVERGED = 1e12
#: Golden zone of the fractional orders (Sec. 4.5.2), a narrowing of the schema range.
GOLDEN = (0.3, 0.95)


def bounds_for(controller: str, ranges: str = "golden", k_max: float = 500.0) -> np.ndarray:
    """Search bounds (file units) of ``KEYS[controller]``: the law schema's ``bounds()``
    (:mod:`windftc_control.schemas`, one declaration per parameter), gains capped at
    ``k_max``; ``ranges="golden"`` narrows delta and mu to the golden zone."""
    from windftc_control.schemas import LAW_PARAMS

    if ranges not in ("seed", "golden"):
        raise KeyError(ranges)
    b = LAW_PARAMS[controller].bounds(KEYS[controller])
    out = []
    for k in KEYS[controller]:
        lo, hi = b[k]
        if k in ("kp", "ki", "kd"):
            hi = min(hi, k_max)
        elif k in ("delta", "mu") and ranges == "golden":
            lo, hi = max(lo, GOLDEN[0]), min(hi, GOLDEN[1])
        out.append((lo, hi))
    return np.asarray(out, dtype=float)


@functools.lru_cache(maxsize=4)
def _scenario(text: str) -> Scenario:
    data = yaml.safe_load(text)
    return parse_scenario(data, data.pop("_source", None))


def _with_gains(sc: Scenario, controller: str, gains: Dict[str, float]) -> Scenario:
    ctl = copy.deepcopy(dict(sc.controllers))
    ctl["pitch"] = {"algorithm": controller, "gains": {k: float(v) for k, v in gains.items()}}
    return sc.with_overrides(controllers=ctl)


def _J(sc: Scenario, tr, cp) -> Tuple[float, dict]:
    omega_nom = 162.0
    dt = sc.dt
    w = tr["omega_g"]
    u = cp["beta_ref1"]
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(u))) or w.max() > 1.3 * omega_nom:
        return DIVERGED, {"diverged": True}
    e = w - omega_nom
    itse = float(np.sum(tr.t * e ** 2) * dt)
    effort = float(np.sum(u ** 2) * dt)
    rate_lim = 8.0 * math.pi / 180.0 * dt
    at_rate = float(np.sum(np.abs(np.diff(u)) >= rate_lim * (1 - 1e-9)) * dt)
    return itse + effort, {"itse": itse, "effort": effort, "rate_limit_s": at_rate, "V_c": 0.0}


def objective(sc: Scenario, controller: str, gains: Dict[str, float]) -> Tuple[float, dict]:
    """J for one gain set on one scenario, and its parts (one fused closed-loop run)."""
    from .campaign import loop_for

    loop = loop_for(sc.name + repr(sc.to_dict()), sc, ("truth", "cmd_pitch"))
    sig = loop.run({"pitch_controller": {"algorithm": controller,
                                         "gains": {k: float(v) for k, v in gains.items()}}})
    return _J(sc, sig["truth"], sig["cmd_pitch"])


def _evaluate(task) -> float:
    """Pool worker: (scenario YAML text, controller, key order, x) -> J."""
    text, controller, keys, x = task
    sc = _scenario(text)
    gains = dict(zip(keys, x))
    if "upsilon" not in gains and controller == "em_fopid":
        gains["upsilon"] = 4
    return objective(sc, controller, gains)[0]


def tune(sc: Scenario, controller: str, algorithm: str, nfe: int, pop: int, seed: int,
         ranges: str = "golden", k_max: float = 500.0, engine=None) -> dict:
    """Tune ``controller`` on ``sc``; each population is evaluated in parallel on ``engine``.

    ``engine`` is a :class:`windftc.campaign.Pool` (threads on the fused loop by
    default, or a Dask cluster); the result does not depend on it.
    """
    from windftc_control.tuning import make_optimizer

    from .campaign import Pool

    keys = KEYS[controller]
    bounds = bounds_for(controller, ranges, k_max)
    data = sc.to_dict()
    data["_source"] = sc.source
    text = yaml.safe_dump(data)
    own = engine is None
    eng = engine or Pool(2)
    calls: List[float] = []

    def batch(X: np.ndarray) -> np.ndarray:
        vals = eng.map(_evaluate, [(text, controller, keys, tuple(map(float, x))) for x in X])
        calls.extend(vals)
        return np.asarray(vals, dtype=float)

    opt = make_optimizer(algorithm, bounds, pop_size=pop, max_nfe=nfe, seed=seed)
    t0 = time.perf_counter()
    try:
        res = opt.minimize(batch)
    finally:
        if own:
            eng.close()
    wall = time.perf_counter() - t0
    best = {k: float(v) for k, v in zip(keys, res.x_best)}
    return {"controller": controller, "algorithm": algorithm, "gains": best,
            "J": float(res.f_best), "nfe": int(res.nfe), "history": [list(map(float, h)) for h in res.history],
            "wall_s": wall, "evals_per_s": res.nfe / wall if wall > 0 else float("nan"),
            "bounds": bounds.tolist(), "keys": list(keys), "seed": seed}


def write_params(result: dict, path: Path) -> Tuple[Path, Path]:
    """A pitch_controller.yaml-format file (preset = the controller) and a ROS params file."""
    from windftc_interfaces.paths import config_path

    base = yaml.safe_load(config_path("windftc_control", "pitch_controller.yaml").read_text())
    gains = dict(result["gains"])
    if result["controller"] == "em_fopid":
        gains.setdefault("upsilon", 4)
    base["presets"][result["controller"]] = gains
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        fh.write(f"# Tuned by windftc tune ({result['algorithm']}, NFE {result['nfe']}, "
                 f"J = {result['J']:.6g}); gains in {base.get('gain_unit', 'deg')} per rad/s.\n")
        yaml.safe_dump(base, fh, sort_keys=False)
    ros = path.with_name(path.stem + "_ros.yaml")
    with open(ros, "w") as fh:
        yaml.safe_dump({"/pitch_controller": {"ros__parameters": {
            "algorithm": result["controller"], **{k: (int(v) if k == "upsilon" else float(v))
                                                  for k, v in gains.items()}}}}, fh, sort_keys=False)
    return path, ros


def compare_with_seed(sc: Scenario, result: dict) -> dict:
    """||P_g - P_g,opt||_2 and J of the tuned gains and of Table 4-5 on the tuning scenario."""
    from .bag import Run
    from .study import params_snapshot as _params
    from .metrics import compute_metrics
    from .sim import simulate

    out = {}
    for label, gains in (("tuned", result["gains"]), ("table_4_5", SEED_TABLE_4_5[result["controller"]])):
        g = dict(gains)
        if result["controller"] == "em_fopid":
            g.setdefault("upsilon", 4)
        s2 = _with_gains(sc, result["controller"], g)
        r = simulate(s2)
        m = compute_metrics(Run(label, None, r.signals, s2.to_dict(), _params(s2), {}))
        out[label] = {"gains": g, "J": objective(sc, result["controller"], g)[0],
                      "pg_err_l2": m["pg_err_l2"], "omega_g_rms_err": m["omega_g_rms_err"]}
    return out


def main(args) -> int:
    from .campaign import Pool

    sc = load_scenario(args.scenario)
    if args.duration:
        sc = sc.with_overrides(duration=args.duration)
    eng = Pool(1 if args.engine == "serial" else args.workers, args.address)
    try:
        res = tune(sc, args.controller, args.algorithm, args.nfe, args.pop, args.seed, args.ranges,
                   args.k_max, eng)
    finally:
        eng.close()
    p, ros = write_params(res, Path(args.out))
    print(f"{res['algorithm']} on {sc.name} ({sc.duration:g} s): NFE {res['nfe']}, best J {res['J']:.6g}, "
          f"{res['evals_per_s']:.2f} evaluations/s")
    print("gains: " + ", ".join(f"{k}={v:.4g}" for k, v in res["gains"].items()))
    print(f"parameter file: {p}  (scenario controllers.pitch.params_file, or ros2 run ... --params-file {ros})")
    print("J history (nfe, best J): " + ", ".join(f"({int(n)}, {f:.4g})" for n, f in res["history"][:: max(1, len(res['history']) // 10)]))
    cmp = compare_with_seed(sc, res)
    for label, c in cmp.items():
        print(f"  {label:10s} J {c['J']:.6g}  ||P_g - P_g,opt||_2 {c['pg_err_l2']:.4e}  "
              f"RMS omega_g err {c['omega_g_rms_err']:.3f} rad/s  gains {c['gains']}")
    Path(args.out).with_suffix(".json").write_text(json.dumps({**res, "comparison": cmp}, indent=1))
    _plot_history(res, Path(args.out).with_suffix(".png"))
    return 0


def _plot_history(res: dict, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 3.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    h = np.asarray(res["history"])
    if len(h):
        ax.semilogy(h[:, 0], h[:, 1])
    ax.set_xlabel("objective evaluations")
    ax.set_ylabel("best J")
    ax.set_title(f"{res['algorithm']} tuning {res['controller']}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
