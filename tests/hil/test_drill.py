"""``windftc drill`` against a live graph (issue 20): each drill's verdict is PASS.

The drills run the graph as ``windftc run`` does, in a process of their own (the drill
node needs its own rclpy context).  Every wait is the drill's run ending.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from rosprobe import GRAPH_60S

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("drill,clock", [("stamp", "sim"), ("stamp", "wall"), ("fuzz", "sim"),
                                         ("zero-length", "sim")])
def test_drill_verdict_is_pass(tmp_path, drill, clock):
    r = subprocess.run([sys.executable, "-m", "windftc.cli", "drill", drill, str(GRAPH_60S),
                        "--duration", "4", "--at", "2", "--clock", clock, "--bags", str(tmp_path)],
                       capture_output=True, text=True, timeout=900)
    out = r.stdout
    assert r.returncode == 0 and "verdict: PASS" in out, out + r.stderr[-3000:]
    assert "spans 0.00-4.00 s" in out  # no bogus stamp stretched the bag
    if drill != "zero-length":
        rejected = out.split("rejected by: ")[1].splitlines()[0]
        # the readers of /windftc/sensors: the observer and the diagnoser (and the recorder)
        assert "sensor_observer" in rejected, out


def test_drill_refuses_bad_input_in_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "windftc.cli", "drill", "stamp", str(GRAPH_60S),
                        "--duration", "4", "--at", "5", "--bags", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--at" in r.stderr, r.stderr


def test_drill_loss_lockstep_bit_identical(tmp_path, capsys):
    """10 % of the estimates lost on the way to the pitch controller, lockstep: the re-sends
    make the lossy run bit for bit the clean one."""
    from windftc.drill import run_loss

    rc = run_loss("thesis_ch4", 3.0, "sim", loss=0.1, seed=20, bags=tmp_path, timeout=600)
    out = capsys.readouterr().out
    print(out)
    assert rc == 0 and "verdict: PASS" in out, out
    dropped = int(out.split("(seed 20): ")[1].split()[0])
    assert dropped > 10, out  # ~30 of 300 with seed 20


@pytest.mark.parametrize("clock", ["sim", "wall"])
def test_drill_kill_pitch_controller(tmp_path, capsys, clock):
    """SIGKILL of the pitch controller at t = 2 s: the run ends within the bound with one line
    and a gapless bag; in wall-clock mode the plant is safe within the command timeout."""
    from windftc.drill import run_kill

    rc = run_kill("thesis_ch4", 4.0, 2.0, "pitch_controller", clock, bags=tmp_path, timeout=600)
    out = capsys.readouterr().out
    print(out)
    assert rc == 0 and "verdict: PASS" in out, out
    assert "SIGKILL to pitch_controller" in out and "no gap" in out
    if clock == "wall":
        line = next(ln for ln in out.splitlines() if "safe state at" in ln)
        periods = int(line.split("(")[1].split()[0])
        assert periods <= 10 and "cause 1" in line, line


def test_drill_kill_detects_a_supervisor_that_never_trips(tmp_path, capsys):
    """The wall-clock kill verdict is not vacuous: with a 1000-period timeout (10 s) the plant
    never reaches the safe state within the run, and the drill says FAIL."""
    from windftc.drill import run_kill

    rc = run_kill("thesis_ch4", 4.0, 2.0, "pitch_controller", "wall", bags=tmp_path, timeout=600,
                  plant_params={"timeout_periods": 1000})
    out = capsys.readouterr().out
    print(out)
    assert rc == 1 and "safe state within the timeout" in out.split("verdict: FAIL")[1], out


def test_drill_loss_and_kill_refuse_bad_input(tmp_path):
    for args in (["loss", "--loss", "1.5"], ["loss", "--topic", "sensors"], ["loss", "--node", "nobody"],
                 ["kill", "--node", "nobody"],
                 ["kill", "--bound", "-1"], ["loss", "--timeout-periods", "0"]):
        r = subprocess.run([sys.executable, "-m", "windftc.cli", "drill", args[0], "thesis_ch4",
                            *args[1:], "--duration", "4", "--at", "2", "--bags", str(tmp_path)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, (args, r.stderr)
        assert args[1] in r.stderr, (args, r.stderr)
