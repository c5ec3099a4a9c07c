"""Drills: a killed recorder or a killed launcher, each bounded, no traceback, bag readable."""
from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from rosprobe import GRAPH_60S, wait_run_started

pytestmark = pytest.mark.ros
WINDFTC = [sys.executable, "-m", "windftc.cli"]


def _wait_stepping(bag, proc, timeout=180.0):
    # event: the plant says 'running' on /windftc/run/status
    if not wait_run_started(proc, timeout):
        pytest.fail("graph never started")


def test_killed_recorder_one_line_no_traceback(tmp_path):
    proc = subprocess.Popen([*WINDFTC, "run", str(GRAPH_60S), "--bags", str(tmp_path), "--run-id", "rk"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    bag = tmp_path / "rk"
    _wait_stepping(bag, proc)
    pid = int(subprocess.check_output(["pgrep", "-f", "-n", f"windftc.record {bag}"]).split()[0])
    os.kill(pid, signal.SIGKILL)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, out + err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "recorder" in lines[0] and "SIGKILL" in lines[0], err
    assert "Traceback" not in out + err
    for log in (bag / "logs").glob("*.log"):
        assert "Traceback" not in log.read_text(), log
    assert (bag / "metadata.yaml").is_file()  # recovered
