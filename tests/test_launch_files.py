"""Every diagram has a launch file whose nodes are exactly its blocks.

``launch``/``launch_ros`` are not on PyPI, so they are stood in for by
recording fakes (the same call signatures a stock ROS 2 install provides);
the colcon-layout test checks the files' static form on top of this.
"""
from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest

from windftc_interfaces.diagram import diagram, diagrams

REPO = Path(__file__).resolve().parents[1]


class _Rec:
    def __init__(self, *args, **kw):
        self.args, self.kw = args, kw


@pytest.fixture
def fake_launch(monkeypatch):
    mods = {}
    for name, attrs in {"launch": ["LaunchDescription"], "launch.actions": ["DeclareLaunchArgument"],
                        "launch.substitutions": ["LaunchConfiguration"],
                        "launch_ros": [], "launch_ros.actions": ["Node"],
                        "launch_ros.parameter_descriptions": ["ParameterValue"]}.items():
        m = types.ModuleType(name)
        for a in attrs:
            setattr(m, a, type(a, (_Rec,), {}))
        mods[name] = m
        monkeypatch.setitem(sys.modules, name, m)
    return mods


def _load(path):
    spec = importlib.util.spec_from_file_location(path.stem.replace(".", "_"), path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.generate_launch_description()


@pytest.mark.parametrize("name", sorted(diagrams()))
def test_launch_file_per_diagram_starts_every_block(fake_launch, name):
    desc = _load(REPO / "windftc_control" / "launch" / f"{name}.launch.py")
    (items,) = desc.args
    nodes = [i for i in items if type(i).__name__ == "Node"]
    args = {i.args[0]: i.kw["default_value"] for i in items if type(i).__name__ == "DeclareLaunchArgument"}
    dia = diagram(name)
    assert [(n.kw["package"], n.kw["executable"], n.kw["name"]) for n in nodes] == \
        [(b.package, b.executable, b.name) for b in dia.start_order()]
    assert args["scenario"] == dia.default_scenario
    plant = [n for n, b in zip(nodes, dia.start_order()) if b.update_inputs]
    assert len(plant) == 1 and "duration" in plant[0].kw["parameters"][0]
    # the default scenario really is of this diagram (a bare launch runs its own chapter)
    from windftc_interfaces.scenario import load_scenario

    assert diagram(load_scenario(dia.default_scenario).diagram).names == dia.names


PLACED = [(d, p) for d in sorted(diagrams()) for p in diagram(d).placements]


@pytest.mark.parametrize("name,placement", PLACED, ids=[f"{d}-{p}" for d, p in PLACED])
def test_launch_file_per_placement_starts_its_processes(fake_launch, name, placement):
    """A declared placement has its launch file: one container process per group (no node
    name: it would rename every hosted node), the other blocks their own nodes, in the
    launcher's start order; the plant's process takes the run arguments."""
    from windftc_interfaces.launching import CONTAINER, launch_file

    desc = _load(REPO / "windftc_control" / "launch" / launch_file(name, placement))
    (items,) = desc.args
    nodes = [i for i in items if type(i).__name__ == "Node"]
    dia = diagram(name)
    procs = dia.processes(placement)
    assert any(len(g) > 1 for g in procs)
    assert len(nodes) == len(procs)
    for node, group in zip(nodes, procs):
        if len(group) == 1:
            b = dia.block(group[0])
            assert (node.kw["package"], node.kw["executable"], node.kw["name"]) == \
                (b.package, b.executable, b.name)
        else:
            assert (node.kw["package"], node.kw["executable"]) == CONTAINER
            assert "name" not in node.kw
            assert node.kw["arguments"] == ["--blocks", *group]
        has_plant = any(dia.block(b).update_inputs for b in group)
        assert ("duration" in node.kw["parameters"][0]) == has_plant
