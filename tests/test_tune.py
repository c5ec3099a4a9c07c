"""windftc tune: objective, exact budget, parameter file the pitch controller loads."""
import math

import numpy as np
import pytest

from windftc.studies.ch4.tune import DIVERGED, KEYS, bounds_for, objective, tune, write_params
from windftc_control.factory import build_pitch
from windftc_control.pitch import load_pitch_params
from windftc_interfaces.scenario import load_scenario


@pytest.fixture(scope="module")
def sc():
    return load_scenario("tune_region3").with_overrides(duration=20)


def test_objective_penalises_destabilising_gains(sc):
    good, parts = objective(sc, "pi", {"kp": 4.0, "ki": 1.0})
    assert math.isfinite(good) and parts["itse"] > 0 and parts["effort"] > 0
    # J = ITSE + effort + V_c: the Table 4-5 PI keeps the envelope, so no penalty is added
    assert good == pytest.approx(parts["itse"] + parts["effort"], rel=1e-12)
    assert good < DIVERGED and not parts.get("diverged", False)
    assert 0.0 <= parts["rate_limit_s"] <= sc.duration
    bad, bad_parts = objective(sc, "pi", {"kp": -200.0, "ki": -50.0})  # wrong sign: runs away
    assert bad > good
    assert bad == DIVERGED or bad > 10 * good
    if bad == DIVERGED:  # the penalty V_c is what the run scores, and it says why
        assert bad_parts["diverged"] is True
    else:  # still inside the envelope: it loses on the speed error it makes
        assert bad == pytest.approx(bad_parts["itse"] + bad_parts["effort"], rel=1e-12)
        assert bad_parts["itse"] > 10 * parts["itse"]


def test_search_ranges():
    b = bounds_for("em_fopid", "golden")
    assert b.shape == (len(KEYS["em_fopid"]), 2)
    d = dict(zip(KEYS["em_fopid"], b))
    assert tuple(d["delta"]) == (0.3, 0.95) and tuple(d["kp"]) == (0.0, 500.0)
    assert bounds_for("fopid", "seed")[2][1] == 2.0


def test_tune_exact_budget_and_loadable_file(sc, tmp_path):
    res = tune(sc, "pi", "dwpfa", nfe=8, pop=8, seed=1, k_max=20.0)
    assert res["nfe"] == 8 and len(res["gains"]) == 2
    assert np.all(np.diff([h[1] for h in res["history"]]) <= 0)  # best-so-far never worsens
    again = tune(sc, "pi", "dwpfa", nfe=8, pop=8, seed=1, k_max=20.0)
    assert again["gains"] == res["gains"]  # seeded: identical
    path, ros = write_params(res, tmp_path / "pitch.yaml")
    params = load_pitch_params(path, preset="pi")
    assert params["gains"]["kp"] == pytest.approx(res["gains"]["kp"] * math.pi / 180)
    loop = build_pitch({"pitch": {"algorithm": "pi", "params_file": str(path)}}, sc.dt)
    assert loop.controller.gains["ki"] == pytest.approx(res["gains"]["ki"] * math.pi / 180)
    assert "pitch_controller" in ros.read_text()
