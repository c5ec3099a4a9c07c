"""Issue 20 item 9: a parameter of the wrong type is one line and exit 2, never a traceback;
an integer for a float gain is taken (``-p kp:=5``)."""
from __future__ import annotations

import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("module,param", [
    ("windftc_control.pitch_node", "diagnostics_period:=abc"),
    ("windftc_control.pitch_node", "max_stamp_jump:=abc"),
    ("windftc_control.pitch_node", "kp:=abc"),
    ("windftc_plant.plant_node", "lockstep:=maybe"),
    ("windftc_plant.plant_node", "duration:=abc"),
])
def test_wrong_type_is_one_line_exit_2(module, param):
    proc = subprocess.run([sys.executable, "-m", module, "--ros-args", "-p", param],
                          capture_output=True, text=True, timeout=180)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out[-2000:]
    assert "Traceback" not in out, out[-2000:]
    errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1 and param.split(":=")[0] in errors[0], proc.stderr[-2000:]
