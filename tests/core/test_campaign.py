"""Parallel closed-loop evaluations and campaigns on the fused loop."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from windftc.campaign import Case, ClosedLoop, Pool, campaign, mean_ci95, parse_severities, wind_for_seed
from windftc_interfaces.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "graph_60s.yaml"


def test_mean_ci95_is_the_student_t_interval():
    x = [1.0, 2.0, 3.0, 4.0]
    m, lo, hi = mean_ci95(x)
    # t_{0.975, 3} = 3.182446305; s = 1.2909944; s/sqrt(4) = 0.6454972
    assert m == 2.5 and hi - m == pytest.approx(3.182446305 * 0.6454972244, rel=1e-9)
    assert m - lo == pytest.approx(hi - m)
    assert np.isnan(mean_ci95([5.0])[1]) and np.isnan(mean_ci95([])[0])


def test_parse_severities():
    assert parse_severities(["F5=0.25,1"]) == [("F5", 0.25), ("F5", 1.0)]
    assert parse_severities([]) == [None]
    with pytest.raises(ValueError):
        parse_severities(["F5"])


def test_wind_seed_changes_the_turbulence_only():
    sc = load_scenario(SCENARIO)
    a, b = wind_for_seed(sc.wind, 1), wind_for_seed(sc.wind, 2)
    assert a["model"]["seed"] == 1 and b["model"]["seed"] == 2
    assert a["model"]["mean"] == sc.wind["model"]["mean"]
    th = load_scenario("thesis_ch4").wind
    w1 = wind_for_seed(th, 3)
    assert Path(w1["profile"]).is_file() and Path(w1["profile"]).read_text() == \
        Path(wind_for_seed(th, 3)["profile"]).read_text()


def test_threads_give_the_serial_results():
    sc = load_scenario(SCENARIO).with_overrides(duration=5.0)
    loop = ClosedLoop(sc, ("truth",))
    gains = [{"kp": 4.0 + i, "ki": 1.0} for i in range(4)]
    serial = [loop.run({"pitch_controller": {"algorithm": "pi", "gains": g}})["truth"].values
              for g in gains]

    def task(g):
        from windftc.campaign import loop_for

        return loop_for("t", sc, ("truth",)).run(
            {"pitch_controller": {"algorithm": "pi", "gains": g}})["truth"].values

    with Pool(2, kind="threads") as pool:
        par = pool.map(task, gains)
    for s, p in zip(serial, par):
        assert np.array_equal(s, p)
    assert not np.array_equal(serial[0], serial[-1])  # the gains did change the loop


def _process_task(g):
    """Module level: a process pool pickles its function by name."""
    from windftc.campaign import loop_for

    sc = load_scenario(SCENARIO).with_overrides(duration=5.0)
    return loop_for("p", sc, ("truth",)).run(
        {"pitch_controller": {"algorithm": "pi", "gains": g}})["truth"].values


def test_processes_give_the_serial_results():
    """The default engine (forked workers) returns the serial runs bit for bit, in task order."""
    sc = load_scenario(SCENARIO).with_overrides(duration=5.0)
    loop = ClosedLoop(sc, ("truth",))
    gains = [{"kp": 4.0 + i, "ki": 1.0} for i in range(5)]
    serial = [loop.run({"pitch_controller": {"algorithm": "pi", "gains": g}})["truth"].values
              for g in gains]
    with Pool(2, kind="processes") as pool:
        assert pool.kind == "2 processes"
        par = pool.map(_process_task, gains)
    for s, p in zip(serial, par):
        assert np.array_equal(s, p)
    with pytest.raises(ValueError, match="pool kind"):
        Pool(2, kind="fibres")


def test_campaign_table(tmp_path):
    base = load_scenario(SCENARIO).with_overrides(duration=10.0)
    with Pool(2) as pool:
        res = campaign(base, ["pi"], [1, 2], [None], pool)
    assert res["cases"] == 2 and len(res["rows"]) == 1
    row = res["rows"][0]
    assert row["runs"] == 2
    m, lo, hi = row["pg_err_l2"]
    assert np.isfinite(m) and lo <= m <= hi
