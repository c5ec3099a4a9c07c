"""The four windftc_* folders are ament_python packages that ``ros2 run`` can use.

Part 1 reads the sources only (``ast`` and ``xml``, never importing the
packages): package.xml manifests, their exec_depends against what the code
imports, and the launch files against the console scripts they name.

Part 2 builds the workspace with the venv's colcon (isolated install, the
colcon default a user gets) into a temporary folder and checks the install
layout ``ros2 run`` / ``ros2 launch`` resolve through the ament index:
``share/ament_index/resource_index/packages/<pkg>``, ``share/<pkg>/package.xml``,
``lib/<pkg>/<executable>``, ``share/<pkg>/{launch,config}``.  Nothing is
written into the repository (build, install and log bases all live in tmp).
"""
from __future__ import annotations

import ast
import re
import importlib.util
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Dict, Iterator, Set

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("windftc_interfaces", "windftc_plant", "windftc_faults", "windftc_control")

#: Console scripts each package must install into lib/<pkg> (what ``ros2 run`` runs).
EXECUTABLES: Dict[str, Dict[str, str]] = {
    "windftc_interfaces": {"container": "windftc_interfaces.container:main"},
    "windftc_plant": {"plant_node": "windftc_plant.plant_node:main"},
    "windftc_faults": {"fault_injector": "windftc_faults.injector_node:main"},
    "windftc_control": {
        "pitch_controller": "windftc_control.pitch_node:main",
        "torque_controller": "windftc_control.torque_node:main",
        "sensor_observer": "windftc_control.observer_node:main",
    },
}

#: Top-level import names that are ROS packages (rosdep key = import name).
ROS_IMPORTS = {
    "rclpy", "std_msgs", "sensor_msgs", "rosgraph_msgs", "diagnostic_msgs",
    "builtin_interfaces", "rcl_interfaces", "geometry_msgs", "ament_index_python",
    "rosbag2_py", "rosidl_runtime_py", "launch", "launch_ros", *PACKAGES,
}

#: Third-party imports with a rosdep key (import name -> key).
PYTHON_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
               "numba": "python3-numba",
               "matplotlib": "python3-matplotlib"}


def console_scripts(pkg: str) -> Dict[str, str]:
    """``{script: "module:func"}`` from the ``entry_points`` literal of ``pkg/setup.py``."""
    tree = ast.parse((REPO / pkg / "setup.py").read_text(), filename=f"{pkg}/setup.py")
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "entry_points":
            entry_points = ast.literal_eval(node.value)
            out = {}
            for spec in entry_points.get("console_scripts", []):
                name, target = (s.strip() for s in spec.split("=", 1))
                out[name] = target
            return out
    return {}


def manifest(pkg: str) -> ET.Element:
    return ET.parse(REPO / pkg / "package.xml").getroot()


def exec_depends(pkg: str) -> Set[str]:
    root = manifest(pkg)
    tags = ("exec_depend", "depend")
    return {e.text.strip() for t in tags for e in root.findall(t) if e.text}


def python_sources(pkg: str) -> Iterator[Path]:
    yield from sorted((REPO / pkg / pkg).rglob("*.py"))


def imported_top_levels(path: Path, lazy: bool = True) -> Set[str]:
    """Absolute top-level module names imported in ``path``.

    ``lazy=True`` includes imports inside functions/classes; ``False`` keeps only
    the ones executed on module import (``if``/``try`` blocks included).
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    names: Set[str] = set()
    if lazy:
        nodes = list(ast.walk(tree))
    else:
        nodes, todo = [], list(tree.body)
        while todo:
            node = todo.pop()
            nodes.append(node)
            if isinstance(node, (ast.If, ast.Try, ast.With)):
                todo.extend(ast.iter_child_nodes(node))
            elif isinstance(node, ast.ExceptHandler):
                todo.extend(node.body)
    for node in nodes:
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def _rel(path: Path) -> str:
    return str(path.relative_to(REPO))


# --------------------------------------------------------------------------
# Part 1: manifests, setup files and launch files, read statically
# --------------------------------------------------------------------------

@pytest.mark.parametrize("pkg", PACKAGES)
def test_manifest_is_format3_ament_python(pkg):
    root = manifest(pkg)
    assert root.tag == "package" and root.get("format") == "3", f"{pkg}/package.xml"
    assert root.findtext("name") == pkg
    assert root.findtext("export/build_type") == "ament_python"
    for tag in ("version", "description", "maintainer", "license"):
        assert (root.findtext(tag) or "").strip(), f"{pkg}/package.xml lacks <{tag}>"
    # colcon takes the version from package.xml, pip from setup.py: keep them equal.
    setup_src = (REPO / pkg / "setup.py").read_text()
    assert f'version="{root.findtext("version")}"' in setup_src


@pytest.mark.parametrize("pkg", PACKAGES)
def test_setup_files_follow_ament_python_conventions(pkg):
    import configparser

    cfg = configparser.ConfigParser()
    cfg.read(REPO / pkg / "setup.cfg")
    # ros2 run looks for executables in <prefix>/lib/<pkg>, not <prefix>/bin.
    assert cfg.get("install", "install_scripts") == f"$base/lib/{pkg}"
    assert cfg.get("develop", "script_dir") == f"$base/lib/{pkg}"
    assert (REPO / pkg / "resource" / pkg).is_file(), "ament index marker missing"
    assert (REPO / pkg / pkg / "__init__.py").is_file()


@pytest.mark.parametrize("pkg", PACKAGES)
def test_console_scripts_point_at_existing_mains(pkg):
    scripts = console_scripts(pkg)
    for name, target in EXECUTABLES[pkg].items():
        assert scripts.get(name) == target, f"{pkg}/setup.py: console script {name!r}"
    for name, target in scripts.items():
        module, _, func = target.partition(":")
        path = REPO / pkg / (module.replace(".", "/") + ".py")
        assert path.is_file(), f"{name} -> {target}: {path} missing"
        body = ast.parse(path.read_text()).body
        defined = {n.name for n in body if isinstance(n, ast.FunctionDef)}
        defined |= {t.id for n in body if isinstance(n, ast.Assign)  # main = block_main("...")
                    for t in n.targets if isinstance(t, ast.Name)}
        assert func in defined, f"{name} -> {target}: no top-level def {func}()"


#: Lazy run-time imports that package.xml cannot declare without a dependency cycle
#: (windftc_plant depends on windftc_faults for scenarios): the injector factory reads
#: the nominal actuator values from the installed turbine file. Known debt: the
#: turbine-file loader belongs in windftc_interfaces.
#: Likewise windftc_interfaces.blocknode loads the scenario (windftc_faults) when a
#: block node starts; the scenario loader belongs in windftc_interfaces too.
RUNTIME_ONLY = {("windftc_faults", "windftc_plant"), ("windftc_interfaces", "windftc_faults")}


@pytest.mark.parametrize("pkg", PACKAGES)
def test_exec_depends_cover_every_import(pkg):
    deps = exec_depends(pkg)
    assert "rclpy" in deps
    missing = {}
    for path in python_sources(pkg):
        # ROS imports count wherever they are; a third-party library imported
        # lazily (matplotlib in an offline tuning report) is optional.
        eager = imported_top_levels(path, lazy=False)
        for name in imported_top_levels(path):
            key = name if name in ROS_IMPORTS else PYTHON_KEYS.get(name) if name in eager else None
            if (pkg, key) in RUNTIME_ONLY and name not in eager:
                continue
            if key and name != pkg and key not in deps:
                missing.setdefault(key, _rel(path))
    assert not missing, f"{pkg}/package.xml lacks exec_depend for (first importer): {missing}"


@pytest.mark.parametrize("pkg", PACKAGES)
def test_exec_depends_exist(pkg):
    python_modules = {key: mod for mod, key in PYTHON_KEYS.items()}
    for dep in sorted(exec_depends(pkg)):
        if dep in PACKAGES:
            assert dep != pkg, f"{pkg} depends on itself"
            assert (REPO / dep / "package.xml").is_file()
        elif dep in python_modules:
            assert importlib.util.find_spec(python_modules[dep]) is not None, dep
        else:
            # A ROS package: the Kilted wheels in the venv provide its Python module,
            # except launch/launch_ros, which only a stock ROS 2 install has (not on PyPI).
            assert dep in ROS_IMPORTS, f"{pkg}: unknown exec_depend {dep!r}"
            if dep not in ("launch", "launch_ros"):
                assert importlib.util.find_spec(dep) is not None, f"{pkg}: {dep} not installed"


def _launch_files():
    return sorted(REPO.glob("windftc_*/launch/*.launch.py"))


EXPECTED_LAUNCH = {"windftc_plant/launch/demo.launch.py", "windftc_plant/launch/plant.launch.py",
                   "windftc_faults/launch/injector.launch.py",
                   "windftc_control/launch/control.launch.py",
                   *(f"windftc_control/launch/{d}.launch.py" for d in ("ch4", "ch4_ftc", "ch5", "ch6")),
                   "windftc_control/launch/ch4_plant_injector.launch.py",
                   "windftc_control/launch/ch6_default.launch.py"}


def test_expected_launch_files_exist():
    assert EXPECTED_LAUNCH <= {_rel(p) for p in _launch_files()}


def _call_name(call: ast.Call) -> str:
    f = call.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""


def _kw(call: ast.Call, name: str):
    return next((k.value for k in call.keywords if k.arg == name), None)


def _launch_calls(path: Path, name: str):
    tree = ast.parse(path.read_text(), filename=str(path))
    return tree, [n for n in ast.walk(tree) if isinstance(n, ast.Call) and _call_name(n) == name]


def _declared_arguments(path: Path) -> Dict[str, object]:
    _, calls = _launch_calls(path, "DeclareLaunchArgument")
    out = {}
    for c in calls:
        default = _kw(c, "default_value")
        out[ast.literal_eval(c.args[0])] = ast.literal_eval(default) if default else None
    return out


def _nodes(path: Path):
    """(package, executable, Node call) of every launch_ros Node in ``path``."""
    _, calls = _launch_calls(path, "Node")
    out = []
    for c in calls:
        pkg, exe = _kw(c, "package"), _kw(c, "executable")
        if isinstance(pkg, ast.Attribute) and isinstance(exe, ast.Attribute):
            continue  # taken from a diagram Block (checked by the diagram tests)
        assert isinstance(pkg, ast.Constant) and isinstance(exe, ast.Constant), \
            f"{_rel(path)}:{c.lineno}: package= and executable= must be literals"
        out.append((pkg.value, exe.value, c))
    return out


@pytest.mark.parametrize("path", _launch_files(), ids=_rel)
def test_launch_file_names_our_console_scripts(path):
    tree, _ = _launch_calls(path, "Node")
    if "diagram_launch(" in path.read_text():
        # derived from a diagram: its nodes are checked against the diagram in test_launch_files.py
        assert re.search(r"^generate_launch_description = diagram_launch\(\"\w+\"(, \"\w+\")?\)$",
                         path.read_text(), re.M), _rel(path)
        return
    top = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in top
    nodes = _nodes(path)
    assert nodes or "DIAGRAM" in path.read_text(), "launch file starts no Node"
    # Dict literals bound to names, so parameters=[common] can be checked too.
    bound = {t.id: v for n in ast.walk(tree) if isinstance(n, ast.Assign)
             for t in n.targets if isinstance(t, ast.Name) and isinstance(v := n.value, ast.Dict)}
    for pkg, exe, call in nodes:
        where = f"{_rel(path)}:{call.lineno}"
        assert pkg in PACKAGES, f"{where}: package {pkg!r} is not ours"
        assert exe in console_scripts(pkg), f"{where}: {exe!r} is not a console script of {pkg}"
        params = _kw(call, "parameters")
        assert isinstance(params, ast.List), f"{where}: parameters=[...] missing"
        keys = set()
        for item in params.elts:
            d = bound.get(item.id) if isinstance(item, ast.Name) else item
            if isinstance(d, ast.Dict):
                keys |= {k.value for k in d.keys if isinstance(k, ast.Constant)}
        assert "scenario" in keys, f"{where}: every windftc node takes the `scenario` parameter"
    args = _declared_arguments(path)
    assert args.get("scenario") == "thesis_ch4", f"{_rel(path)}: scenario argument"


def test_demo_launch_starts_the_whole_graph():
    """The demo launch file builds its nodes from the declared diagram, which covers every executable."""
    from windftc_interfaces.diagram import CH4, DIAGRAMS

    path = REPO / "windftc_plant/launch/demo.launch.py"
    text = path.read_text()
    assert "from windftc_interfaces.diagram import" in text and "DIAGRAM.start_order()" in text
    from windftc_interfaces.launching import CONTAINER

    # every console script is a block of some declared diagram or the container; the demo
    # launches CH4's
    declared = {(b.package, b.executable) for d in DIAGRAMS.values() for b in d.blocks}
    scripts = {(p, e) for p in PACKAGES for e in console_scripts(p)}
    assert scripts == declared | {CONTAINER}
    assert {(p, e) for p in PACKAGES for e in EXECUTABLES[p]} - {CONTAINER} <= \
        {(b.package, b.executable) for b in CH4.blocks}
    assert {"scenario", "pitch_algorithm"} <= set(_declared_arguments(path))


def test_control_launch_shows_the_sensor_remapping():
    from windftc_interfaces.contract import TOPICS

    path = REPO / "windftc_control/launch/control.launch.py"
    observer = [c for p, e, c in _nodes(path) if e == "sensor_observer"]
    assert len(observer) == 1
    remaps = _kw(observer[0], "remappings")
    assert isinstance(remaps, ast.List) and remaps.elts
    sources = {ast.literal_eval(t.elts[0]) for t in remaps.elts if isinstance(t, ast.Tuple)}
    assert TOPICS["sensors"].name in sources  # the observer's input per the contract


# --------------------------------------------------------------------------
# Part 2: colcon build into tmp and the install layout ros2 run uses
# --------------------------------------------------------------------------

def _repo_artifacts() -> Set[str]:
    found = {p for p in ("build", "install", "log") if (REPO / p).exists()}
    for pkg in PACKAGES:
        found |= {_rel(p) for p in (REPO / pkg).glob("*.egg-info")}
        found |= {_rel(p) for p in (REPO / pkg).glob("build")}
    return found


@pytest.fixture(scope="module")
def colcon_install(tmp_path_factory):
    """Isolated-install colcon build of the four packages; returns the install base."""
    assert importlib.util.find_spec("colcon_core") is not None, \
        "colcon-common-extensions missing from the venv (requirements.txt)"
    ws = tmp_path_factory.mktemp("colcon_ws")
    before = _repo_artifacts()
    env = dict(os.environ)
    env["COLCON_HOME"] = str(ws / "colcon_home")  # ignore a user's ~/.colcon/defaults.yaml
    env.pop("COLCON_DEFAULTS_FILE", None)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # setup.py runs in the source folders
    cmd = [sys.executable, "-m", "colcon", "--log-base", str(ws / "log"), "build",
           "--base-paths", *(str(REPO / p) for p in PACKAGES),
           "--build-base", str(ws / "build"), "--install-base", str(ws / "install"),
           "--event-handlers", "console_cohesion+", "desktop_notification-",
           "status-", "terminal_title-"]
    proc = subprocess.run(cmd, cwd=ws, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"colcon build failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    assert _repo_artifacts() == before, "colcon build left artifacts in the repository"
    return ws / "install"


def _site_packages(prefix: Path) -> Path:
    v = sys.version_info
    return prefix / "lib" / f"python{v.major}.{v.minor}" / "site-packages"


@pytest.mark.slow
@pytest.mark.parametrize("pkg", PACKAGES)
def test_install_layout(colcon_install, pkg):
    prefix = colcon_install / pkg
    share = prefix / "share" / pkg
    assert (prefix / "share/ament_index/resource_index/packages" / pkg).is_file()
    assert (share / "package.xml").read_bytes() == (REPO / pkg / "package.xml").read_bytes()
    site = _site_packages(prefix)
    assert (site / pkg / "__init__.py").is_file()
    eggs = list(site.glob(f"{pkg}-*.egg-info")) + list(site.glob(f"{pkg}-*.dist-info"))
    assert len(eggs) == 1, eggs
    entry_points = (eggs[0] / "entry_points.txt").read_text() if EXECUTABLES[pkg] else ""
    for exe, target in EXECUTABLES[pkg].items():
        script = prefix / "lib" / pkg / exe
        assert script.is_file() and os.access(script, os.X_OK), script
        shebang = script.read_text().splitlines()[0]
        assert shebang.startswith("#!") and "python" in shebang, shebang
        # The script resolves its entry point through the installed metadata.
        assert f"{exe} = {target}" in entry_points
        module = target.split(":")[0]
        assert (site / (module.replace(".", "/") + ".py")).is_file(), module
    for src in sorted((REPO / pkg / "launch").glob("*.launch.py")):
        assert (share / "launch" / src.name).is_file(), f"{pkg}: {src.name} not installed"
    for src in sorted((REPO / pkg / "config").rglob("*")):
        if src.is_file() and "__pycache__" not in src.parts and not src.name.startswith("."):
            rel = src.relative_to(REPO / pkg)
            assert (share / rel).is_file(), f"{pkg}: {rel} not installed to share/{pkg}/{rel}"


@pytest.mark.slow
def test_installed_data_the_nodes_need(colcon_install):
    share = lambda pkg: colcon_install / pkg / "share" / pkg  # noqa: E731
    scenarios = {p.stem for p in (share("windftc_faults") / "config/scenarios").glob("*.yaml")}
    assert {"thesis_ch4", "odgaard2013", "fault_free"} <= scenarios
    assert any((share("windftc_plant") / "config/wind").iterdir())
    assert list((share("windftc_plant") / "config").glob("*.yaml"))
    assert list((share("windftc_control") / "config").glob("*.yaml"))
    for launch in EXPECTED_LAUNCH:
        pkg, _, name = launch.split("/")
        assert (share(pkg) / "launch" / name).is_file()


@pytest.mark.slow
def test_ament_index_resolves_the_install(colcon_install):
    """What ``source install/setup.bash`` + ``ros2 run``/``ros2 launch`` do, minus the shell."""
    prefixes = [str(colcon_install / p) for p in PACKAGES]
    env = dict(os.environ)
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(prefixes + [env.get("AMENT_PREFIX_PATH", "")])
    env["PYTHONPATH"] = os.pathsep.join(
        [str(_site_packages(Path(p))) for p in prefixes] + [env.get("PYTHONPATH", "")])
    probe = (
        "import importlib.util, json, sys\n"
        "from ament_index_python.packages import get_package_prefix, get_package_share_directory\n"
        f"pkgs = {list(PACKAGES)!r}\n"
        "out = {p: [get_package_prefix(p), get_package_share_directory(p),\n"
        "           importlib.util.find_spec(p).origin] for p in pkgs}\n"
        "json.dump(out, sys.stdout)\n"
    )
    proc = subprocess.run([sys.executable, "-P", "-c", probe], cwd=colcon_install, env=env,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    import json

    found = json.loads(proc.stdout)
    for pkg in PACKAGES:
        prefix, share, origin = (Path(x) for x in found[pkg])
        assert prefix == colcon_install / pkg
        assert share == colcon_install / pkg / "share" / pkg
        # Installed code, not the source tree or the venv's editable install.
        assert _site_packages(prefix) in origin.parents, origin
        for exe in EXECUTABLES[pkg]:  # ros2 run <pkg> <exe> -> <prefix>/lib/<pkg>/<exe>
            assert (prefix / "lib" / pkg / exe).is_file()
