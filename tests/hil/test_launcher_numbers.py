"""Issue 20 item 8: bad numbers on the command line are refused by the launcher itself,
before any node starts: one line naming the key, exit status 2, no run directory.
(On main: tracebacks for --duration -5/0/nan/inf, a 9.46 TiB allocation in the plant for
--duration 1e9, --timeout -1 accepted, and 'the plant exited with status 2' for the rest.)"""
from __future__ import annotations

from pathlib import Path

import pytest

from windftc.cli import main

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def _typo_scenario(tmp_path) -> Path:
    from windftc_faults.scenario import load_scenario

    src = load_scenario(str(SCENARIOS / "graph_60s.yaml")).source
    text = Path(src).read_text()
    assert "shear_tower_shadow" in text
    p = tmp_path / "typo.yaml"
    p.write_text(text.replace("shear_tower_shadow", "shear_tower_shadw"))
    return p


@pytest.mark.parametrize("cmd", ["run", "sim"])
@pytest.mark.parametrize("argv,key", [
    (["--duration", "-5"], "--duration"),
    (["--duration", "0"], "--duration"),
    (["--duration", "nan"], "--duration"),
    (["--duration", "inf"], "--duration"),
    (["--duration", "0.005"], "--duration"),               # not a whole number of 10 ms steps
    (["--duration", "1e9"], "duration: 1e+09 s"),          # more than MAX_STEPS steps
    (["--seed", "-1"], "--seed"),
    (["--set", "F7.severity=nan"], "--set F7.severity"),
    (["--set", "duration=-1"], "duration"),
    (["--timeout", "-1"], "--timeout"),
    (["TYPO"], "wind.shear_tower_shadw: unknown key"),
])
def test_bad_number_is_one_line_and_status_2_before_any_node(tmp_path, capsys, cmd, argv, key):
    if cmd == "sim" and argv[0] == "--timeout":
        pytest.skip("sim has no --timeout")
    scenario = str(SCENARIOS / "graph_60s.yaml")
    if argv == ["TYPO"]:
        scenario, argv = str(_typo_scenario(tmp_path)), []
    bags = tmp_path / "bags"
    rc = main([cmd, scenario, *argv, "--bags", str(bags)])
    out, err = capsys.readouterr()
    assert rc == 2, (out, err)
    assert err.startswith("error: ") and err.count("\n") == 1 and key in err, err
    assert not bags.exists()  # refused before a run directory or a node existed

