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
