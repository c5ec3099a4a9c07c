"""``windftc tune`` and ``windftc campaign`` for every chapter: one small case each, as a user runs them.

Each case is a subprocess ``python -m windftc.cli ...``; the tuner's result is
checked against the same evaluation engine in-process (:func:`windftc.tune.problem`):
the start gains' J reproduces, the written best gains reproduce their J and
score no worse than the start gains.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

HERE = Path(__file__).resolve().parent
CH4 = str(HERE / "scenarios" / "graph_60s.yaml")
CH6 = str(HERE / "ch6" / "scenarios" / "graph_ch6_ase_1s.yaml")

#: (scenario, block, law, duration, extra args): tiny budgets, short runs
TUNE = {
    "ch4": ("tune_region3", "pitch", "pi", 10.0, ["--k-max", "20"]),
    "ch5": ("thesis_ch5", "torque", "smc", 60.0, []),
    "ch6": (CH6, "current", "fsmc", None, ["--workers", "1"]),
}
CAMPAIGN = {
    "ch4": (CH4, "pitch", "pi,fopid", 5.0),
    "ch5": ("thesis_ch5", "torque", "smc,fntsmc", 20.0),
    "ch6": (CH6, "current", "ftsmc,fsmc", 0.5),
}


def _cli(*args, cwd):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    p = subprocess.run([sys.executable, "-m", "windftc.cli", *args], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-4000:]
    return p.stdout


@pytest.mark.parametrize("chapter", list(TUNE))
def test_tune_every_chapter(chapter, tmp_path):
    from windftc.tune import problem

    scenario, block, law, duration, extra = TUNE[chapter]
    out = tmp_path / f"tuned_{chapter}.yaml"
    args = ["tune", scenario, "--block", block, "--law", law, "--nfe", "8", "--pop", "8", "--seed", "2",
            "--out", str(out), *extra]
    if duration:
        args += ["--duration", str(duration)]
    stdout = _cli(*args, cwd=tmp_path)
    assert out.is_file() and out.with_suffix(".png").is_file()
    res = json.loads(out.with_suffix(".json").read_text())
    assert res["block"] in stdout and res["nfe"] == 8 and res["law"] == law
    assert set(res["gains"]) == set(res["ranges"]) == set(res["keys"])
    for n, v in res["search_gains"].items():
        lo, hi = res["ranges"][n]
        assert lo <= v <= hi
    assert math.isfinite(res["J"]) and res["J"] <= res["J_default"]
    assert res["J"] == min(res["J_search"], res["J_default"])
    # the same engine in-process: the start gains and the written gains reproduce their J
    prob = problem(scenario, block, law, duration=duration,
                   k_max=20.0 if "--k-max" in extra else None)
    assert prob.start == pytest.approx(res["default_gains"], rel=1e-12)
    assert prob.evaluate_gains(res["default_gains"])[0] == pytest.approx(res["J_default"], rel=1e-9)
    assert prob.evaluate_gains(res["search_gains"])[0] == pytest.approx(res["J_search"], rel=1e-9)
    assert res["J_search"] <= min(f for _, f in res["history"]) + 1e-12
    # the written file is the block's parameter file
    if chapter == "ch4":
        from windftc_control.pitch import load_pitch_params

        params = load_pitch_params(out, preset=law)
        assert params["gains"]["kp"] == pytest.approx(math.radians(res["gains"]["kp"]))
    else:
        rec = yaml.safe_load(out.read_text())
        assert rec["gains"] == pytest.approx(res["gains"]) and rec["J"] == pytest.approx(res["J"])


def test_tune_ch4_controller_alias_and_default_block(tmp_path):
    """``--controller`` is ``--block pitch --law``; a bad block names the study's tunables."""
    out = tmp_path / "p.yaml"
    _cli("tune", "tune_region3", "--controller", "pi", "--duration", "5", "--nfe", "8", "--pop", "8",
         "--k-max", "20", "--out", str(out), cwd=tmp_path)
    res = json.loads(out.with_suffix(".json").read_text())
    assert res["block"] == "pitch_controller" and res["law"] == "pi" and res["study"] == "ch4"
    from windftc.tune import problem

    with pytest.raises(KeyError, match="pitch"):
        problem("tune_region3", "torque")
    assert problem("thesis_ch5").tunable.block == "torque_controller"  # the study's first tunable


@pytest.mark.parametrize("chapter", list(CAMPAIGN))
def test_campaign_every_chapter(chapter, tmp_path):
    scenario, block, laws, duration = CAMPAIGN[chapter]
    out = tmp_path / "camp"
    stdout = _cli("campaign", scenario, "--block", block, "--laws", laws, "--seeds", "2",
                  "--duration", str(duration), "--out", str(out), cwd=tmp_path)
    res = json.loads((out / "campaign.json").read_text())
    assert (out / "campaign.md").is_file() and (out / "campaign.png").is_file()
    laws = laws.split(",")
    assert [r["controller"] for r in res["rows"]] == laws and res["cases"] == 2 * len(laws)
    from windftc.study import study_for

    keys = study_for({"ch4": "ch4", "ch5": "ch5", "ch6": "ch6"}[chapter]).compare_keys
    assert list(keys) == res["metrics"][:len(keys)]
    for r in res["rows"]:
        assert r["runs"] == 2 and r["controller"] in stdout
        m, lo, hi = r[res["metrics"][0]]
        assert math.isfinite(m) and (not math.isfinite(lo) or lo <= m <= hi)
        finite = [k for k in keys if r[k][0] is not None and math.isfinite(r[k][0])]
        assert len(finite) >= len(keys) // 2
    # the law selection reached the runs: the laws differ in some metric
    a, b = res["rows"][:2]
    assert any(a[k][0] != b[k][0] for k in keys if math.isfinite(a[k][0]))


def test_dask_engine_gives_the_thread_results():
    """``--address``: the same search on a Dask cluster (worker processes, pickled tasks) = on threads."""
    distributed = pytest.importorskip("dask.distributed")  # optional third-party engine
    from windftc.campaign import Pool
    from windftc.tune import problem, search

    prob = problem(CH6, "current", "fsmc")
    with Pool(1) as eng:
        a = search(prob, "dwpfa", 8, 8, 1, eng)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cl, Pool(address=cl.scheduler_address) as eng:
        b = search(prob, "dwpfa", 8, 8, 1, eng)
        assert eng.kind.startswith("dask")
    assert a["search_gains"] == b["search_gains"] and a["J_search"] == b["J_search"]
    assert a["history"] == b["history"]


def test_unknown_block_or_law_is_one_error_line(capsys):
    from windftc.cli import main

    assert main(["tune", "thesis_ch5", "--block", "current", "--nfe", "8"]) == 2
    assert "no tunable block 'current' (have torque)" in capsys.readouterr().err
    assert main(["tune", "thesis_ch5", "--block", "torque", "--law", "fsmc"]) == 2
    assert "fsmc" in capsys.readouterr().err
    assert main(["campaign", "thesis_ch6_ase", "--block", "pitch", "--seeds", "1"]) == 2
    assert "have current, speed" in capsys.readouterr().err
