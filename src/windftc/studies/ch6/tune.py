r"""DWPFA tuning of the chapter-6 DFIG controllers (FTSMC/FSMC current loop, FTSMC speed loop).

Each evaluation is one complete fused-loop run of the fault scenario (default
``thesis_ch6_ase``: sec. 6.4, 50 s at 5 kHz, d = 50 % f + 50 % h u, the three
F3 windows on, ~1.1 s per run in-process) with the tuned block rebuilt from the
candidate (:class:`windftc.campaign.ClosedLoop`), on ``--workers`` threads
(the fused loop is ``nogil``).  The metrics are those of the report
(:func:`windftc.studies.ch6.metrics.compute_metrics_ch6`, full rate, first 0.5 s
skipped).  ``thesis_ch6_smo`` (sec. 6.5, 200 s, other windows and fault
kinds) is not used by the tuner: it is the held-out check (``--compare``).

Objective (lower is better; 1e3 for a non-finite run or a rejected gain set, and
J is capped at 1e3 so that no finite run scores worse than a diverged one)::

    current loop (--loop current, FTSMC or FSMC):
      J = RMS(Q_s)/100 var + RMS(P_s - P_s,ref)/5 kW
          + 0.1 [RMS(dv_dr) + RMS(dv_qr)]/10 V   (dv: sample-to-sample rotor voltage, chattering)
          + 10 (fraction of samples with |v_dr| or |v_qr| at u_max)
          + FDI
    speed loop (--loop speed, FTSMC eqs. 6-35..6-37):
      J = RMS(omega_r - omega_ref)/0.01 rad/s + RMS(P_s - P_s,ref)/5 kW
          + 0.1 RMS(dT_em,ref)/100 N m            (dT: per 100 Hz speed sample, chattering)
          + 10 (fraction of samples with |T_em,ref| at t_max)
          + FDI
    FDI = 10 (missed F3 windows + false-alarm episodes)
          + 10 max(0, fault-free max residual / (0.6 T) - 1)     (T = 100 A, the tests' 60 % margin)

i.e. the chapter's goals: P_s/Q_s tracking (Q_s,ref = 0, eq. 6-18; P_s,ref
from the speed loop's i_qr reference, eq. 6-13) for the current loop, MPPT
rotor-speed tracking for the speed loop, a price on voltage (torque)
saturation and chattering, and fault tolerance (the gains must not break the
isolation of the F3 windows).  The scales (100 var, 5 kW, 0.01 rad/s) are
round numbers near the hand-tuned FTSMC levels, so each tracking term counts
about 1 at the hand gains.

FTSMC and FSMC are tuned with the same objective, scenario, budget and seed,
and share the search range of every gain they share, so the comparison is
fair.  The speed loop is tuned in cascade, with the current controller given
by ``--current-gains`` (a ``tuned_ch6_*.yaml`` of the current loop).  Every
controller gain not tuned or given is the hand gain (:func:`hand_scenario`:
schema defaults, FSMC preset), whatever the scenario file ships, so a
recorded ``J_default`` is always the hand gains' J.  The only random stream
is DWPFA's (``--seed``): wind file and plant are deterministic.

Usage::

    python -m windftc.studies.ch6.tune --loop current --kind ftsmc --nfe 200 --pop 20 --seed 0 --workers 1 \
        --out windftc_control/config/tuned_ch6_ftsmc.yaml
    python -m windftc.studies.ch6.tune --loop current --kind fsmc --nfe 200 --pop 20 --seed 0 --workers 1 \
        --out windftc_control/config/tuned_ch6_fsmc.yaml
    python -m windftc.studies.ch6.tune --loop speed --nfe 200 --pop 20 --seed 0 --workers 1 \
        --current-gains windftc_control/config/tuned_ch6_ftsmc.yaml --out windftc_control/config/tuned_ch6_speed.yaml
    python -m windftc.studies.ch6.tune --compare windftc_control/config/tuned_ch6_*.yaml   # hand vs tuned, full runs
"""
from __future__ import annotations

import argparse
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml

#: penalty of a non-finite run / rejected gain set
DIVERGED = 1e3
#: block names in the ch6 diagram
CURRENT_BLOCK, SPEED_BLOCK = "dfig_current_controller", "dfig_speed_controller"
#: topics the objective reads (those of compute_metrics_ch6)
RECORD = ("dfig_raw", "dfig_current_est", "dfig_rotor_voltage", "dfig_current_ref", "dfig_speed_ref")
#: objective scales (see the module docstring)
Q_SCALE, P_SCALE, W_SCALE = 100.0, 5000.0, 0.01        # var, W, rad/s
DV_SCALE, DT_SCALE, W_CHATTER = 10.0, 100.0, 0.1        # V per sample, N m per speed sample
RESIDUAL_MARGIN = 0.6                                    # fault-free residual < 60 % of T

# Search spaces (name, low, high, reason).  The schemas (windftc_control.dfig_control)
# only give [0, inf] for these gains, so the ranges are explicit here.  Fixed, not
# tuned: kappa_a = kappa_5 = 1 (the law is invariant to scaling S with phi, so the
# surface weight of e is a normalisation), gamma = 0.9 and p/q = 5/3 (structural:
# the G-L weights and the odd-integer exponents), u_max, t_max (hardware limits);
# FSMC keeps its defining 1/beta = 0 and phi = 0 (pure sgn, no terminal term).
_KB = ("kappa_b", 0.0, 1.5, "D^gamma e acts as a gain kappa_b dt^-gamma per sample: kappa_b = 5 "
       "destabilises at 5 kHz, ~1.5 is the edge (docs/ch6.md)")
_EA = ("eta_a", 0.0, 1.0e5, "switching gain; 1e5 A/s = 20 A of current per sample of switching")
_EB = ("eta_b", 100.0, 3000.0, "reaching pole; 3000 1/s x 1.5 (d) x dt = 0.9 stays inside the "
       "discrete stability limit, 100 1/s = 10 ms pole")
SPACES: Dict[Tuple[str, str], Tuple[Tuple[str, float, float, str], ...]] = {
    ("current", "ftsmc"): (
        _KB,
        ("inv_beta", 0.0, 1.0e-4, "terminal term; 10x the hand value already saturates u_max at "
                                  "the 650 A steps"),
        _EA, _EB,
        ("phi", 0.5, 100.0, "boundary layer 0.5-100 A (below 0.5 A it is the pure sgn of the FSMC)"),
    ),
    ("current", "fsmc"): (_KB, _EA, _EB),
    ("speed", "ftsmc"): (
        ("kappa_6", 0.0, 1.0, "same dt^-gamma argument at 100 Hz (kappa_6 dt^-gamma = 63 kappa_6 1/s)"),
        ("inv_beta", 0.0, 0.1, "terminal term, 10x the hand value"),
        ("eta_5", 0.0, 5.0, "switching gain, 10x the hand value (0.05 rad/s per speed sample)"),
        ("eta_6", 1.0, 40.0, "speed pole 1-40 1/s (x dt = 0.4 at 100 Hz; the mechanics are seconds)"),
        ("phi", 0.005, 0.5, "boundary layer 0.005-0.5 rad/s (hand 0.05)"),
    ),
}


def space(loop: str, kind: str) -> Tuple[Tuple[str, float, float, str], ...]:
    try:
        return SPACES[(loop, kind)]
    except KeyError:
        raise ValueError(f"no search space for loop={loop!r} kind={kind!r} "
                         f"(have {', '.join('/'.join(k) for k in SPACES)})") from None


def hand_scenario(sc):
    """``sc`` with the hand gains on the ch6 controllers (schema defaults, FSMC preset).

    The tuner and the "hand" rows of ``--compare`` start from these, whatever
    gains the scenario file ships (the shipped scenarios carry the tuned ones),
    so a recorded ``J_default`` stays the hand gains' J.  The observer section
    is kept.
    """
    ctl = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in dict(sc.controllers).items()}
    ctl["current"] = {"kind": str((ctl.get("current") or {}).get("kind", "ftsmc"))}
    ctl["speed"] = {}
    return sc.with_overrides(controllers=ctl)


def load_tuned(path) -> Dict[str, Any]:
    """A ``tuned_ch6_*.yaml`` result (``loop``, ``kind``, ``gains``, ...)."""
    return yaml.safe_load(Path(path).read_text())


def tuned_overrides(results: Sequence[Mapping[str, Any]]) -> Dict[str, Dict[str, Any]]:
    """ClosedLoop overrides that apply tuned results (current: kind + gains, speed: gains)."""
    over: Dict[str, Dict[str, Any]] = {}
    for r in results:
        if r["loop"] == "current":
            over[CURRENT_BLOCK] = {"kind": r["kind"], **r["gains"]}
        else:
            over[SPEED_BLOCK] = dict(r["gains"])
    return over


class Objective:
    """J of a gain vector on the fault scenario (module docstring).

    Parameters
    ----------
    scenario : scenario name or path (``thesis_ch6_ase``)
    loop, kind : ``current`` + ``ftsmc``/``fsmc``, or ``speed`` + ``ftsmc``
    workers : threads, each with its own ClosedLoop
    duration : simulated seconds (None: the scenario's; windows past it are dropped)
    fixed : ClosedLoop overrides held fixed (e.g. the tuned current loop while tuning the speed loop)
    """

    def __init__(self, scenario: str = "thesis_ch6_ase", loop: str = "current", kind: str = "ftsmc",
                 workers: int = 1, duration: Optional[float] = None,
                 fixed: Optional[Mapping[str, Mapping[str, Any]]] = None):
        from windftc_interfaces.scenario import load_scenario

        from windftc.campaign import ClosedLoop
        from .metrics import params_snapshot

        sp = space(loop, kind)
        sc = hand_scenario(load_scenario(scenario))
        if duration:
            sc = sc.with_overrides(duration=float(duration))
        self.sc, self.loop, self.kind = sc, loop, kind
        self.names = [n for n, *_ in sp]
        self.bounds = np.array([[lo, hi] for _, lo, hi, _ in sp])
        self.fixed = {k: dict(v) for k, v in (fixed or {}).items()}
        if loop == "current":
            self.fixed[CURRENT_BLOCK] = {**self.fixed.get(CURRENT_BLOCK, {}), "kind": kind}
        self.block = CURRENT_BLOCK if loop == "current" else SPEED_BLOCK
        self.loops = [ClosedLoop(sc, record=RECORD) for _ in range(max(1, int(workers)))]
        self._free = list(self.loops)
        self._lock = threading.Lock()
        self.pool = ThreadPoolExecutor(max_workers=len(self.loops))
        self._sc_dict = sc.to_dict()
        self._params = params_snapshot(sc, self.fixed)
        eff = self._params["effective"]
        self.u_max = float(eff[CURRENT_BLOCK]["u_max"])
        self.t_max = float(eff[SPEED_BLOCK]["t_max"])
        self.threshold = float(eff["dfig_current_observer"]["threshold"])
        self.defaults = {n: float(eff[self.block][n]) for n in self.names}
        self.nfe = 0

    def gains(self, x: Sequence[float]) -> Dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, x)}

    def overrides(self, x: Sequence[float]) -> Dict[str, Dict[str, Any]]:
        over = {k: dict(v) for k, v in self.fixed.items()}
        over[self.block] = {**over.get(self.block, {}), **self.gains(x)}
        return over

    def evaluate(self, x: Sequence[float]) -> Tuple[float, Dict[str, float]]:
        with self._lock:
            loop = self._free.pop()
        try:
            if not np.all(np.isfinite(np.asarray(x, dtype=float))):
                return DIVERGED, {}
            try:
                sig = loop.run(self.overrides(x))
            except (ValueError, ZeroDivisionError, FloatingPointError):
                return DIVERGED, {}
            return self.score(sig)
        finally:
            with self._lock:
                self._free.append(loop)

    def score(self, sig) -> Tuple[float, Dict[str, float]]:
        """J and its parts from the recorded signals of one run."""
        from windftc.bag import Run
        from .metrics import compute_metrics_ch6

        vr, cref = sig["dfig_rotor_voltage"], sig["dfig_current_ref"]
        for k in RECORD:
            if not np.all(np.isfinite(sig[k].values)):
                return DIVERGED, {}
        run = Run("tune", Path("."), sig, self._sc_dict, self._params, {})
        m = compute_metrics_ch6(run)
        keep = vr.t >= m["settle_s"]
        v = vr.values[keep][:, :2]
        d = {k: float(m[k]) for k in ("qs_rms", "ps_rms", "speed_err_rms", "est_err_rms_dr", "est_err_rms_qr",
                                      "residual_max_healthy") if m.get(k) is not None}
        d["missed_windows"] = int(m["missed_windows"])
        d["false_alarm_episodes"] = int(m["false_alarm_episodes"])
        fdi = 10.0 * (d["missed_windows"] + d["false_alarm_episodes"])
        fdi += 10.0 * max(0.0, d.get("residual_max_healthy", 0.0) / (RESIDUAL_MARGIN * self.threshold) - 1.0)
        if self.loop == "current":
            dv = np.diff(v, axis=0)
            d["chatter_v"] = float(np.sqrt(np.mean(dv[:, 0] ** 2)) + np.sqrt(np.mean(dv[:, 1] ** 2)))
            d["saturated"] = float(np.mean(np.any(np.abs(v) >= self.u_max * (1 - 1e-9), axis=1)))
            j = (d["qs_rms"] / Q_SCALE + d["ps_rms"] / P_SCALE + W_CHATTER * d["chatter_v"] / DV_SCALE
                 + 10.0 * d["saturated"] + fdi)
        else:
            tem = cref["t_em_ref"][keep]
            n_sp = max(1, int(round(float(self._params["effective"][SPEED_BLOCK]["dt"]) / float(self.sc.dt))))
            ts = tem[::n_sp]
            d["chatter_t"] = float(np.sqrt(np.mean(np.diff(ts) ** 2))) if ts.size > 1 else 0.0
            d["saturated"] = float(np.mean(np.abs(tem) >= self.t_max * (1 - 1e-9)))
            j = (d["speed_err_rms"] / W_SCALE + d["ps_rms"] / P_SCALE + W_CHATTER * d["chatter_t"] / DT_SCALE
                 + 10.0 * d["saturated"] + fdi)
        if not math.isfinite(j):
            return DIVERGED, {}
        return min(float(j), DIVERGED), d

    def batch(self, xs: np.ndarray) -> np.ndarray:
        self.nfe += len(xs)
        return np.array([f for f, _ in self.pool.map(self.evaluate, list(xs))])

    def close(self) -> None:
        self.pool.shutdown()


def tune(loop: str = "current", kind: str = "ftsmc", nfe: int = 150, pop: int = 20, seed: int = 0,
         workers: int = 1, scenario: str = "thesis_ch6_ase", duration: Optional[float] = None,
         n_subgroups: int = 4, fixed: Optional[Mapping[str, Mapping[str, Any]]] = None) -> dict:
    """Run DWPFA on :class:`Objective`; the result record written to ``tuned_ch6_*.yaml``."""
    from windftc_control.tuning.firefly import DWPFA

    obj = Objective(scenario, loop, kind, workers, duration, fixed)
    try:
        f0, d0 = obj.evaluate([obj.defaults[n] for n in obj.names])
        t0 = time.perf_counter()
        opt = DWPFA(obj.bounds, pop_size=pop, max_nfe=nfe, seed=seed, n_subgroups=n_subgroups)
        res = opt.minimize(obj.batch)
        wall = time.perf_counter() - t0
        f1, d1 = obj.evaluate(res.x_best)
    finally:
        obj.close()
    fixed_out = {k: dict(v) for k, v in obj.fixed.items()}
    return {"loop": loop, "kind": kind, "block": obj.block, "scenario": obj.sc.name,
            "duration": float(obj.sc.duration), "algorithm": "dwpfa", "nfe": int(res.nfe), "pop": pop,
            "n_subgroups": n_subgroups, "seed": seed, "workers": workers, "wall_s": round(wall, 1),
            "gains": obj.gains(res.x_best), "J": float(f1), "details": d1,
            "default_gains": dict(obj.defaults), "J_default": float(f0), "default_details": d0,
            "fixed": fixed_out,
            "ranges": {n: [lo, hi] for n, lo, hi, _ in space(loop, kind)},
            "history": [[int(n), float(f)] for n, f in res.history]}


# ---------------------------------------------------------------- full-scenario comparison

#: metrics compared by ``--compare`` (keys of compute_metrics_ch6)
COMPARE = ("qs_rms", "qs_max", "ps_rms", "speed_err_rms", "est_err_rms_dr", "est_err_rms_qr",
           "est_err_max_dr", "est_err_max_qr", "detection_delay_ms_max", "missed_windows",
           "false_alarm_episodes", "residual_max_healthy", "s_1_rms", "s_2_rms")


def full_metrics(scenario: str, over: Optional[Mapping[str, Mapping[str, Any]]] = None,
                 observer: Optional[str] = None, hand: bool = True) -> Dict[str, Any]:
    """compute_metrics_ch6 of one full in-process run of ``scenario`` with block overrides.

    ``hand``: start from the hand gains (:func:`hand_scenario`), else from the
    gains the scenario file ships.
    """
    from windftc_interfaces.scenario import load_scenario

    from windftc.bag import Run
    from windftc.campaign import ClosedLoop
    from .metrics import compute_metrics_ch6, params_snapshot

    sc = load_scenario(scenario)
    if hand:
        sc = hand_scenario(sc)
    over = {k: dict(v) for k, v in (over or {}).items()}
    if observer:
        over["dfig_current_observer"] = {**over.get("dfig_current_observer", {}), "kind": observer}
    sig = ClosedLoop(sc, record=RECORD).run(over)
    ctl = {"current": {"kind": over.get(CURRENT_BLOCK, {}).get(
               "kind", (sc.controllers.get("current") or {}).get("kind", "ftsmc"))},
           "observer": {"kind": observer or (sc.controllers.get("observer") or {}).get("kind", "ase")}}
    run = Run("compare", Path("."), sig, sc.to_dict(), params_snapshot(sc, over), {"controllers": ctl})
    return compute_metrics_ch6(run)


def compare(results: Sequence[Mapping[str, Any]],
            scenarios: Sequence[str] = ("thesis_ch6_ase", "thesis_ch6_smo")) -> List[Dict[str, Any]]:
    """Hand vs tuned gains on the full scenarios.

    Per scenario: FTSMC and FSMC x {hand, tuned current loop, tuned current +
    speed loop} with the scenario's observer; FTSMC with the other observer
    (hand and tuned current + speed); and the scenario file as shipped.
    """
    by = {(r["loop"], r["kind"]): r for r in results}
    speed = [by[("speed", "ftsmc")]] if ("speed", "ftsmc") in by else []
    rows = []

    def add(scn, kind, label, over, observer=None, hand=True):
        t0 = time.perf_counter()
        m = full_metrics(scn, over, observer, hand)
        rows.append({"scenario": scn, "kind": kind, "observer": m["label"].split("+")[1].lower(),
                     "gains": label, "wall_s": round(time.perf_counter() - t0, 1),
                     **{k: m.get(k) for k in COMPARE}})

    for scn in scenarios:
        from windftc_interfaces.scenario import load_scenario

        own = str((load_scenario(scn).controllers.get("observer") or {}).get("kind", "ase"))
        other = "smo" if own == "ase" else "ase"
        for kind in ("ftsmc", "fsmc"):
            cur = by.get(("current", kind))
            add(scn, kind, "hand", {CURRENT_BLOCK: {"kind": kind}})
            if cur:
                add(scn, kind, "tuned current", tuned_overrides([cur]))
                if speed:
                    add(scn, kind, "tuned current + speed", tuned_overrides([cur, *speed]))
        add(scn, "ftsmc", "hand", {CURRENT_BLOCK: {"kind": "ftsmc"}}, other)
        if ("current", "ftsmc") in by and speed:
            add(scn, "ftsmc", "tuned current + speed", tuned_overrides([by[("current", "ftsmc")], *speed]), other)
        kind = str((load_scenario(scn).controllers.get("current") or {}).get("kind", "ftsmc"))
        add(scn, kind, "scenario file", {}, hand=False)
    return rows


def format_compare(rows: Sequence[Mapping[str, Any]]) -> str:
    head = ("scenario", "current", "observer", "gains") + COMPARE
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["scenario"], r["kind"].upper(), r["observer"].upper(), r["gains"]]
        for k in COMPARE:
            v = r[k]
            cells.append("—" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v)))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m windftc.studies.ch6.tune", description=__doc__.splitlines()[0])
    ap.add_argument("--loop", choices=("current", "speed"), default="current")
    ap.add_argument("--kind", choices=("ftsmc", "fsmc"), default="ftsmc",
                    help="current law (the speed loop is FTSMC only)")
    ap.add_argument("--scenario", default="thesis_ch6_ase")
    ap.add_argument("--nfe", type=int, default=150)
    ap.add_argument("--pop", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--duration", type=float, help="simulated seconds per evaluation (default: the scenario's)")
    ap.add_argument("--current-gains", help="tuned_ch6 current-loop result held fixed (speed-loop tuning)")
    ap.add_argument("--out", help="YAML file for the result")
    ap.add_argument("--compare", nargs="+", metavar="TUNED_YAML",
                    help="instead of tuning: hand vs tuned gains on the full ch6 scenarios")
    a = ap.parse_args(argv)
    if a.compare:
        rows = compare([load_tuned(p) for p in a.compare])
        print(format_compare(rows))
        if a.out:
            Path(a.out).write_text(yaml.safe_dump(rows, sort_keys=False))
        return 0
    if a.loop == "speed" and a.kind != "ftsmc":
        ap.error("the speed loop is FTSMC only (--kind ftsmc)")
    fixed = tuned_overrides([load_tuned(a.current_gains)]) if a.current_gains else None
    r = tune(a.loop, a.kind, a.nfe, a.pop, a.seed, a.workers, a.scenario, a.duration, fixed=fixed)
    if a.current_gains:
        r["current_gains_file"] = str(a.current_gains)
    from windftc.studies.ch5.tune import emit_result

    emit_result(r, a.out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
