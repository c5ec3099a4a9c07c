"""Fused loop modes (issue 19 item 1): pruned to what is read, and interpreted without numba."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from windftc_interfaces.fused import FusedLoop, needed_blocks
from windftc.sim import build_components, sample_times
from windftc_faults.scenario import load_scenario
from windftc_interfaces.diagram import CH4, diagram

SCORED = ("truth", "cmd_pitch", "cmd_torque")  # what tuning objectives and campaign metrics read


def _scenario(algo, duration):
    sc = load_scenario("thesis_ch4").with_overrides(duration=duration)
    ctl = dict(sc.controllers)
    ctl["pitch"] = {**dict(ctl.get("pitch") or {}), "algorithm": algo}
    return sc.with_overrides(controllers=ctl)


def test_needed_blocks_follow_the_diagram():
    # the passive chapter-4 loop does not read the diagnoser; its own outputs need it
    assert needed_blocks(CH4, SCORED) == tuple(b for b in CH4.names if b != "fault_diagnoser")
    assert "fault_diagnoser" in needed_blocks(CH4, ("fdi_actuator",))
    # sensors_raw alone: the plant still needs its update inputs, so the loop stays closed
    assert set(needed_blocks(CH4, ("sensors_raw",))) == set(CH4.names) - {"fault_diagnoser"}
    # with accommodation the plant applies the diagnoser's commands: nothing is pruned
    ftc = diagram("ch4_ftc")
    assert needed_blocks(ftc, ("truth",)) == ftc.names
    with pytest.raises(KeyError, match="writes no topic"):
        needed_blocks(CH4, ("dfig_raw",))


@pytest.mark.parametrize("algo", ["pi", "em_fopid"])
def test_pruned_equals_full(algo):
    sc = _scenario(algo, 30.0)
    times = sample_times(sc)
    out = []
    for prune in (False, True):
        comps = build_components(sc)
        inj = comps["fault_injector"]  # live actuator, system and sensor faults
        inj.start("F5", 2.0, severity=1.0, blade=2, duration=10.0)
        inj.start("F7", 3.0, severity=1.0, duration=10.0)
        inj.start("F1", 4.0, duration=5.0)
        loop = FusedLoop(CH4, comps, times, SCORED, prune=prune)
        assert ("fault_diagnoser" in loop.blocks) is not prune
        out.append(loop.run_chunk(len(times)))
    for k in SCORED:
        assert out[0][k].shape == (len(times), out[0][k].shape[1])
        assert np.array_equal(out[0][k], out[1][k]), k  # bit for bit


_CHILD = """
import json, sys
import numpy as np
from windftc_interfaces.fused import FusedLoop
from windftc.sim import build_components, sample_times
from windftc_faults.scenario import load_scenario
from windftc_interfaces.diagram import CH4
sc = load_scenario("thesis_ch4").with_overrides(duration=float(sys.argv[1]))
loop = FusedLoop(CH4, build_components(sc), sample_times(sc), ("truth", "cmd_pitch"))
rec = loop.run_chunk(10**9)
print(json.dumps({"interpreted": loop.interpreted, **{k: v.tolist() for k, v in rec.items()}}))
"""


def _child(duration, disable):
    env = dict(os.environ)
    env.pop("NUMBA_DISABLE_JIT", None)
    if disable:
        env["NUMBA_DISABLE_JIT"] = "1"
    r = subprocess.run([sys.executable, "-c", _CHILD, str(duration)], env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_disable_jit_falls_back_to_python_and_equals_compiled():
    py, jit = _child(2.0, True), _child(2.0, False)
    assert py["interpreted"] and not jit["interpreted"]
    for k in ("truth", "cmd_pitch"):
        a, b = np.asarray(py[k]), np.asarray(jit[k])
        assert a.shape == b.shape == (201, a.shape[1])
        scale = np.maximum(np.abs(b).max(axis=0), 1e-300)
        # libm vs LLVM intrinsics and numpy's vs scipy's BLAS: rounding only
        assert np.all(np.abs(a - b) <= 1e-9 * scale), k


def test_disable_jit_cli_sim_runs(tmp_path):
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    r = subprocess.run([sys.executable, "-m", "windftc.cli", "sim", "thesis_ch4", "--duration", "0.2",
                        "--bags", str(tmp_path)], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert len(list(tmp_path.glob("*/*.mcap"))) == 1
