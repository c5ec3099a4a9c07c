"""DWPFA tuning of the chapter-6 controllers (the generic windftc.tune on the ch6 study's tunables and
objective, windftc.studies.ch6.tune): objective, tiny run, recorded gains."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from windftc.campaign import ClosedLoop
from windftc.studies.ch6.tune import DIVERGED, SPACES, load_tuned, main, space, tune, tuned_overrides
from windftc.tune import problem

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SHORT = str(HERE / "scenarios" / "graph_ch6_ase_1s.yaml")  # 1 s, all four F3 kinds inside
TUNED = {("current", "ftsmc"): "tuned_ch6_ftsmc.yaml", ("current", "fsmc"): "tuned_ch6_fsmc.yaml",
         ("speed", "ftsmc"): "tuned_ch6_speed.yaml"}
KEYS = {"loop", "kind", "block", "scenario", "duration", "algorithm", "nfe", "pop", "seed", "wall_s",
        "gains", "J", "details", "default_gains", "J_default", "default_details", "fixed", "ranges"}


@pytest.fixture(scope="module")
def short_obj():
    return problem(SHORT, "current", "ftsmc")


def test_search_spaces_fix_normalisations_and_fsmc_structure():
    for (loop, kind), sp in SPACES.items():
        names = [n for n, *_ in sp]
        assert len(set(names)) == len(names)
        assert all(lo < hi and math.isfinite(hi) and reason for _, lo, hi, reason in sp)
        assert "kappa_a" not in names and "kappa_5" not in names and "gamma" not in names
    # FSMC keeps its defining pure sgn and no terminal term; shared gains share their range
    fsmc = {n: (lo, hi) for n, lo, hi, _ in space("current", "fsmc")}
    ftsmc = {n: (lo, hi) for n, lo, hi, _ in space("current", "ftsmc")}
    assert set(fsmc) == {"kappa_b", "eta_a", "eta_b"}
    assert all(ftsmc[n] == fsmc[n] for n in fsmc)
    with pytest.raises(ValueError):
        space("speed", "fsmc")


def test_defaults_and_objective_parts(short_obj):
    o = short_obj
    assert o.start == {"kappa_b": 0.3, "inv_beta": 1e-5, "eta_a": 2e4, "eta_b": 1000.0, "phi": 20.0}
    j, d = o.evaluate([o.start[n] for n in o.names])
    assert 0.0 < j < 10.0
    assert d["missed_windows"] == 0 and d["false_alarm_episodes"] == 0 and d["saturated"] == 0.0
    assert j == pytest.approx(d["qs_rms"] / 100 + d["ps_rms"] / 5000 + 0.1 * d["chatter_v"] / 10)
    assert o.evaluate([o.start[n] for n in o.names])[0] == j  # deterministic


def test_non_finite_and_rejected_gain_sets_score_1e3(short_obj):
    o = short_obj
    x = dict(o.start)
    assert o.evaluate([x[n] if n != "kappa_b" else 1e308 for n in o.names])[0] == DIVERGED  # NaN run
    assert o.evaluate([np.nan] * len(o.names))[0] == DIVERGED
    assert o.evaluate([x[n] if n != "eta_b" else -5.0 for n in o.names])[0] == DIVERGED  # schema rejects
    # a finite but unstable set (every gain at its upper edge) saturates: worst possible, capped at 1e3
    top = [hi for _, _, hi, _ in space("current", "ftsmc")]
    j, d = o.evaluate(top)
    assert j == DIVERGED and d["saturated"] > 0.5


def test_scoring_rejects_non_finite_signals(short_obj):
    o = short_obj
    sig = ClosedLoop(o.sc, record=o.record).run(o.overrides([o.start[n] for n in o.names]))
    assert short_obj.score(sig)[0] < 10.0
    sig["dfig_raw"].values[100, 0] = np.nan
    assert short_obj.score(sig) == (DIVERGED, {})


def test_tiny_dwpfa_run_is_seeded_in_range_and_written(tmp_path):
    out = tmp_path / "tuned_ch6_fsmc.yaml"
    assert main(["--loop", "current", "--kind", "fsmc", "--scenario", SHORT, "--nfe", "10", "--pop", "8",
                 "--seed", "3", "--workers", "1", "--out", str(out)]) == 0
    r = load_tuned(out)
    assert KEYS <= set(r) and r["nfe"] == 10 and r["seed"] == 3 and r["algorithm"] == "dwpfa"
    assert r["scenario"] == "graph_ch6_ase_1s" and r["duration"] == 1.0
    assert set(r["gains"]) == set(r["ranges"]) == {"kappa_b", "eta_a", "eta_b"}
    for n, v in r["gains"].items():
        lo, hi = r["ranges"][n]
        assert math.isfinite(v) and lo <= v <= hi
    assert math.isfinite(r["J"]) and r["J"] <= min(f for _, f in r["history"]) + 1e-12
    assert np.all(np.diff([f for _, f in r["history"]]) <= 0)  # best-so-far never worsens
    again = tune("current", "fsmc", nfe=10, pop=8, seed=3, workers=1, scenario=SHORT)
    assert again["gains"] == r["gains"] and again["J"] == r["J"]
    assert tuned_overrides([r]) == {"dfig_current_controller": {"kind": "fsmc", **r["gains"]}}


@pytest.mark.parametrize("key", list(TUNED))
def test_recorded_tuned_gains_reproduce_and_beat_the_hand_gains(key):
    """The recorded result files: J reproduces on the tuning scenario and is <= the hand gains' J."""
    path = ROOT / "windftc_control" / "config" / TUNED[key]
    r = load_tuned(path)
    assert KEYS <= set(r) and (r["loop"], r["kind"]) == key and r["nfe"] >= 100
    assert set(r["gains"]) == {n for n, *_ in space(*key)}
    for n, v in r["gains"].items():
        lo, hi = r["ranges"][n]
        assert lo <= v <= hi
    o = problem(r["scenario"], r["loop"], r["kind"], duration=r["duration"], fixed=r["fixed"])
    assert o.start == pytest.approx(r["default_gains"])
    j0, _ = o.evaluate([r["default_gains"][n] for n in o.names])
    j1, d1 = o.evaluate([r["gains"][n] for n in o.names])
    assert j0 == pytest.approx(r["J_default"], rel=1e-6)
    assert j1 == pytest.approx(r["J"], rel=1e-6)
    assert j1 <= j0
    assert d1["missed_windows"] == 0 and d1["false_alarm_episodes"] == 0


def test_shipped_scenarios_carry_the_recorded_tuned_gains():
    """Both ch6 scenarios use the recorded DWPFA gains; kind=fsmc selects the FSMC's own tuned set."""
    from windftc_control.dfig_blocks import current_component, speed_component
    from windftc_control.dfig_control import FSMC_PRESET
    from windftc_interfaces.scenario import apply_text_overrides, load_scenario

    cfg = ROOT / "windftc_control" / "config"
    tuned = {k: load_tuned(cfg / f) for k, f in TUNED.items()}
    for name in ("thesis_ch6_ase", "thesis_ch6_smo"):
        sc = load_scenario(name)
        cur = current_component(sc).effective_params()
        assert cur == pytest.approx({**cur, **tuned[("current", "ftsmc")]["gains"]}, rel=1e-12)
        spd = speed_component(sc).effective_params()
        assert spd == pytest.approx({**spd, **tuned[("speed", "ftsmc")]["gains"]}, rel=1e-12)
        fs = current_component(apply_text_overrides(sc, ["controllers.current.kind=fsmc"])).effective_params()
        assert fs == pytest.approx({**fs, **tuned[("current", "fsmc")]["gains"]}, rel=1e-12)
        assert fs["inv_beta"] == FSMC_PRESET["inv_beta"] == 0.0 and fs["phi"] == FSMC_PRESET["phi"] == 0.0


def test_scenario_names_its_tuning_files_and_a_missing_one_is_a_clear_error():
    """The shipped scenarios reference the recorded results (one home for the tuned values);
    a wrong file name fails naming the key."""
    import pytest as _pytest

    from windftc_control.dfig_blocks import current_component, speed_component
    from windftc_interfaces.scenario import load_scenario
    from windftc_interfaces.config import ConfigError

    sc = load_scenario("thesis_ch6_ase")
    assert sc.controllers["current"]["gains"]["ftsmc"] == "tuned_ch6_ftsmc.yaml"
    assert sc.controllers["speed"]["gains"] == "tuned_ch6_speed.yaml"
    ctl = dict(sc.controllers)
    ctl["speed"] = {"gains": "no_such_tuning.yaml"}
    with _pytest.raises(ConfigError, match="controllers.speed.gains"):
        speed_component(sc.with_overrides(controllers=ctl))
    ctl = dict(sc.controllers)
    ctl["current"] = {"kind": "fsmc", "gains": {"fsmc": "missing.yaml"}}
    with _pytest.raises(ConfigError, match="controllers.current.gains.fsmc"):
        current_component(sc.with_overrides(controllers=ctl))
