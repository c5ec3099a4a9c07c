r"""Chapter 6's tuning objective: the DFIG controllers (FTSMC/FSMC current loop, FTSMC speed loop).

Tuned with the generic command (:mod:`windftc.tune`)::

    windftc tune thesis_ch6_ase --block current --law ftsmc --nfe 200 --pop 20 --seed 0 --workers 1 \
        --out windftc_control/config/tuned_ch6_ftsmc.yaml
    windftc tune thesis_ch6_ase --block current --law fsmc --nfe 200 --pop 20 --seed 0 --workers 1 \
        --out windftc_control/config/tuned_ch6_fsmc.yaml
    windftc tune thesis_ch6_ase --block speed --nfe 200 --pop 20 --seed 0 --workers 1 \
        --set controllers.current.gains.ftsmc=tuned_ch6_ftsmc.yaml --out windftc_control/config/tuned_ch6_speed.yaml
    python -m windftc.studies.ch6.tune --compare windftc_control/config/tuned_ch6_*.yaml   # hand vs tuned, full runs

Each evaluation is one complete fused-loop run of the fault scenario (default
``thesis_ch6_ase``: sec. 6.4, 50 s at 5 kHz, d = 50 % f + 50 % h u, the three
F3 windows on, ~1.1 s per run in-process) with the tuned block rebuilt from the
candidate.  The metrics are those of the report
(:func:`windftc.studies.ch6.metrics.compute_metrics_ch6`, full rate, first 0.5 s
skipped).  ``thesis_ch6_smo`` (sec. 6.5, 200 s, other windows and fault
kinds) is not used by the tuner: it is the held-out check (``--compare``).

Objective (lower is better; 1e3 for a non-finite run or a rejected gain set, and
J is capped at 1e3 so that no finite run scores worse than a diverged one)::

    current loop (--block current, FTSMC or FSMC):
      J = RMS(Q_s)/100 var + RMS(P_s - P_s,ref)/5 kW
          + 0.1 [RMS(dv_dr) + RMS(dv_qr)]/10 V   (dv: sample-to-sample rotor voltage, chattering)
          + 10 (fraction of samples with |v_dr| or |v_qr| at u_max)
          + FDI
    speed loop (--block speed, FTSMC eqs. 6-35..6-37):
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

Search ranges: the ``Param.tune`` bounds of :mod:`windftc_control.dfig_control`
(each with its reason, ``Param.tune_why``; :data:`SPACES` lists them).  FTSMC
and FSMC share one schema, so every gain they share has one range, and are
tuned with the same objective, scenario, budget and seed: the comparison is
fair.  Fixed, not tuned: kappa_a = kappa_5 = 1 (the law is invariant to
scaling S with phi, so the surface weight of e is a normalisation), gamma =
0.9 and p/q = 5/3 (structural: the G-L weights and the odd-integer
exponents), u_max, t_max (hardware limits); FSMC keeps its defining
1/beta = 0 and phi = 0 (pure sgn, no terminal term).  The speed loop is tuned
in cascade, with the current controller held at a tuned set.  Every
controller gain not tuned or given is the hand gain (the generic tuner drops
the tunable sections' ``gains``: schema defaults, FSMC preset), whatever the
scenario file ships, so a recorded ``J_default`` is always the hand gains' J.
The only random stream is DWPFA's (``--seed``): wind file and plant are
deterministic.

``python -m windftc.studies.ch6.tune --loop L --kind K [...]`` is kept as a
thin wrapper of ``windftc tune SCENARIO --block L --law K [...]``
(``--current-gains FILE``: the current loop held fixed), plus ``--compare``.
"""
from __future__ import annotations

import argparse
import math
import time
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

#: The searched gains per (loop, law); their ranges are the schemas' Param.tune.
KEYS: Dict[Tuple[str, str], Tuple[str, ...]] = {
    ("current", "ftsmc"): ("kappa_b", "inv_beta", "eta_a", "eta_b", "phi"),
    ("current", "fsmc"): ("kappa_b", "eta_a", "eta_b"),
    ("speed", "ftsmc"): ("kappa_6", "inv_beta", "eta_5", "eta_6", "phi"),
}


def _spaces() -> Dict[Tuple[str, str], Tuple[Tuple[str, float, float, str], ...]]:
    from windftc_control.dfig_control import CURRENT_SCHEMA, SPEED_SCHEMA

    schema = {"current": CURRENT_SCHEMA, "speed": SPEED_SCHEMA}
    return {(loop, kind): tuple((n, *schema[loop][n].bounds(), schema[loop][n].tune_why) for n in names)
            for (loop, kind), names in KEYS.items()}


#: ``(name, low, high, reason)`` per (loop, law), read from the schemas (one declaration each).
SPACES = _spaces()


def space(loop: str, kind: str) -> Tuple[Tuple[str, float, float, str], ...]:
    try:
        return SPACES[(loop, kind)]
    except KeyError:
        raise ValueError(f"no search space for loop={loop!r} kind={kind!r} "
                         f"(have {', '.join('/'.join(k) for k in SPACES)})") from None


def hand_scenario(sc):
    """``sc`` with the hand gains on the ch6 controllers (schema defaults, FSMC preset).

    The "hand" rows of ``--compare`` start from these, whatever gains the
    scenario file ships (the shipped scenarios carry the tuned ones); the
    tuner's own hand reset (:func:`windftc.tune.hand_scenario`) is the same.
    The observer section is kept.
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


def run_objective(run) -> Tuple[float, Dict[str, float]]:
    """J and its parts of one finished run (module docstring); the tuned block is ``run.meta['block']``."""
    from .metrics import compute_metrics_ch6

    sig = run.signals
    vr = sig["dfig_rotor_voltage"]
    cref = sig["dfig_current_ref"].held(vr.t)  # 100 Hz: one message per speed-loop period in a bag
    for k in RECORD:
        if not np.all(np.isfinite(sig[k].values)):
            return DIVERGED, {}
    eff = run.params["effective"]
    u_max = float(eff[CURRENT_BLOCK]["u_max"])
    t_max = float(eff[SPEED_BLOCK]["t_max"])
    threshold = float(eff["dfig_current_observer"]["threshold"])
    m = compute_metrics_ch6(run)
    keep = vr.t >= m["settle_s"]
    v = vr.values[keep][:, :2]
    d = {k: float(m[k]) for k in ("qs_rms", "ps_rms", "speed_err_rms", "est_err_rms_dr", "est_err_rms_qr",
                                  "residual_max_healthy") if m.get(k) is not None}
    d["missed_windows"] = int(m["missed_windows"])
    d["false_alarm_episodes"] = int(m["false_alarm_episodes"])
    fdi = 10.0 * (d["missed_windows"] + d["false_alarm_episodes"])
    fdi += 10.0 * max(0.0, d.get("residual_max_healthy", 0.0) / (RESIDUAL_MARGIN * threshold) - 1.0)
    if (run.meta or {}).get("block", CURRENT_BLOCK) == CURRENT_BLOCK:
        dv = np.diff(v, axis=0)
        d["chatter_v"] = float(np.sqrt(np.mean(dv[:, 0] ** 2)) + np.sqrt(np.mean(dv[:, 1] ** 2)))
        d["saturated"] = float(np.mean(np.any(np.abs(v) >= u_max * (1 - 1e-9), axis=1)))
        j = (d["qs_rms"] / Q_SCALE + d["ps_rms"] / P_SCALE + W_CHATTER * d["chatter_v"] / DV_SCALE
             + 10.0 * d["saturated"] + fdi)
    else:
        tem = cref["t_em_ref"][keep]
        n_sp = max(1, int(round(float(eff[SPEED_BLOCK]["dt"]) / float(run.scenario["dt"]))))
        ts = tem[::n_sp]
        d["chatter_t"] = float(np.sqrt(np.mean(np.diff(ts) ** 2))) if ts.size > 1 else 0.0
        d["saturated"] = float(np.mean(np.abs(tem) >= t_max * (1 - 1e-9)))
        j = (d["speed_err_rms"] / W_SCALE + d["ps_rms"] / P_SCALE + W_CHATTER * d["chatter_t"] / DT_SCALE
             + 10.0 * d["saturated"] + fdi)
    if not math.isfinite(j):
        return DIVERGED, {}
    return min(float(j), DIVERGED), d


def write_tuned(result: Mapping[str, Any], path) -> List[Path]:
    """The ``tuned_ch6_*.yaml`` record: the generic result plus ``loop`` and ``kind``."""
    from windftc.tune import write_result

    return write_result({"loop": result["tunable"], "kind": result["law"], **result}, path)


def tune(loop: str = "current", kind: str = "ftsmc", nfe: int = 150, pop: int = 20, seed: int = 0,
         workers: int = 1, scenario: str = "thesis_ch6_ase", duration: Optional[float] = None,
         n_subgroups: int = 4, fixed: Optional[Mapping[str, Mapping[str, Any]]] = None) -> dict:
    """The generic tuner (:func:`windftc.tune.search`, DWPFA) on ``loop``/``kind``; the record
    written to ``tuned_ch6_*.yaml``."""
    from windftc.campaign import Pool
    from windftc.tune import problem, search

    prob = problem(scenario, loop, kind, duration=duration, fixed=fixed)
    with Pool(workers) as eng:
        r = search(prob, "dwpfa", nfe, pop, seed, eng, n_subgroups=n_subgroups)
    return {"loop": loop, "kind": kind, "n_subgroups": n_subgroups, **r}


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
    """``--compare``, or ``windftc tune SCENARIO --block LOOP --law KIND`` under the old option names."""
    ap = argparse.ArgumentParser(prog="python -m windftc.studies.ch6.tune",
                                 description="windftc tune for the chapter-6 loops, and --compare")
    ap.add_argument("--loop", choices=("current", "speed"), default="current")
    ap.add_argument("--kind", choices=("ftsmc", "fsmc"), default="ftsmc",
                    help="current law (the speed loop is FTSMC only)")
    ap.add_argument("--scenario", default="thesis_ch6_ase")
    ap.add_argument("--current-gains", help="tuned_ch6 current-loop result held fixed (speed-loop tuning)")
    ap.add_argument("--compare", nargs="+", metavar="TUNED_YAML",
                    help="instead of tuning: hand vs tuned gains on the full ch6 scenarios")
    ap.add_argument("--out", help="result file")
    a, rest = ap.parse_known_args(argv)
    if a.compare:
        rows = compare([load_tuned(p) for p in a.compare])
        print(format_compare(rows))
        if a.out:
            Path(a.out).write_text(yaml.safe_dump(rows, sort_keys=False))
        return 0
    if a.loop == "speed" and a.kind != "ftsmc":
        ap.error("the speed loop is FTSMC only (--kind ftsmc)")
    from windftc.cli import main as cli_main

    cmd = ["tune", a.scenario, "--block", a.loop, "--law", a.kind, "--algorithm", "dwpfa", *rest]
    if a.out:
        cmd += ["--out", a.out]
    if a.current_gains:
        r = load_tuned(a.current_gains)
        cmd += ["--set", f"controllers.current.kind={r['kind']}",
                "--set", f"controllers.current.gains={{{r['kind']}: {Path(a.current_gains).resolve()}}}"]
    return cli_main(cmd)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
