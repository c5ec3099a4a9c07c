"""Scenario files: a run's duration, wind, turbine, controllers and fault timeline.

A scenario is a YAML file validated with :mod:`windftc_interfaces.config`
(unknown keys are errors, every error names the file and the dotted key,
e.g. ``faults[2].start``).  Layout::

    name: thesis_ch4
    description: ...
    duration: 4400          # s
    dt: 0.01                # s (default)
    seed: 1                 # every random stream of the run derives from it
    wind: {profile: thesis_ch4_4400s.csv, shear_tower_shadow: true}   # plant validates
    turbine: benchmark_4p8mw.yaml                                      # default
    controllers: {pitch: {algorithm: pi}}                              # default; passed through
    faults:
      - {id: F1, kind: sensor_fixed, target: beta1_m1, value: 5, start: 2000, end: 2100}
      - {id: F5, kind: pitch_hydraulic, target: 2, severity: 1.0, start: 2900, end: 3000}

Fault entry keys: ``id`` (F1..F7), ``kind`` (see :data:`~windftc_faults.models.KINDS`),
``target`` (sensor channel name or list of names for sensor faults, blade
1..3 for pitch faults, absent for ``drivetrain_friction``), ``value``
(``sensor_fixed``; degrees on pitch channels, SI otherwise), ``gain``
(``sensor_gain``), ``severity`` (pitch: fault indicator f in [0, 1], default
1; friction: relative increase, required), ``start``, ``end`` [s], ``ramp``,
``ramp_out`` [s] (default 0), ``omega_nf``/``zeta_f`` (pitch, override the
faulty end point) and a free-text ``note``.

Chapter 6 (``diagram: ch6``, docs/ch6.md) adds two optional keys:
``plant`` (a mapping of DFIG parameter overrides, e.g. ``{d_f: 0.5, d_h: 0.5}``
for the lumped uncertainty of eq. 6-14; validated by the plant factory against
``windftc_plant.dfig.SCHEMA``) and ``current_faults``, the F3 rotor-current
sensor-fault windows::

    current_faults:
      - {channel: i_dr, kind: bias, value: 300, start: 25, end: 35}   # A
      - {channel: i_qr, kind: gain, value: 0.5, start: 15, end: 20}
      - {channel: i_qr, kind: stuck, value: -1000, start: 35, end: 45}  # A
      - {channel: i_dr, kind: loss, start: 120, end: 140}
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import yaml

from .config import ConfigError, Field, load_yaml, validate
from .contract import CONTROL_DT, FAULT_IDS
from .paths import config_path, share_dir
from .faultspec import (
    ANGLE_CHANNELS,
    KINDS,
    PITCH_KINDS,
    SENSOR_KINDS,
    SENSOR_NAMES,
    TIME_EPS,
    FaultSpec,
)

#: the package whose share/config/scenarios holds the shipped scenarios (data, not code)
PACKAGE = "windftc_faults"
DEFAULT_TURBINE = "benchmark_4p8mw.yaml"
DEFAULT_CONTROLLERS: Mapping[str, Any] = {"pitch": {"algorithm": "pi"}}


def _positive(x: float) -> Optional[str]:
    return None if x > 0 else f"must be > 0, got {x:g}"


_TOP_SCHEMA: Dict[str, Field] = {
    "name": Field("str", doc="scenario name (used for run ids)"),
    "description": Field("str", required=False, default="", doc="free text"),
    "duration": Field("float", check=_positive, doc="simulated time", unit="s"),
    "dt": Field("float", required=False, default=CONTROL_DT, check=_positive, doc="sample time", unit="s"),
    "seed": Field("int", low=0, doc="root seed of every random stream of the run"),
    "turbine": Field("str", required=False, default=DEFAULT_TURBINE, doc="turbine parameter file"),
    "diagram": Field("str", required=False, default="ch4",
                     doc="the declared diagram the run uses (windftc_interfaces.diagram.DIAGRAMS)"),
}
#: Keys passed through as mappings (validated by their consumers).
_PASS_THROUGH = ("wind", "controllers")
_TOP_KEYS = tuple(_TOP_SCHEMA) + _PASS_THROUGH + ("faults", "plant", "current_faults", "blocks")

#: F3 rotor-current sensor-fault window of chapter 6 (``current_faults`` entries).
_CURRENT_FAULT_SCHEMA: Dict[str, Field] = {
    "channel": Field("str", choices=("i_dr", "i_qr"), doc="faulty rotor-current sensor"),
    "kind": Field("str", choices=("bias", "gain", "stuck", "loss"),
                  doc="y = i + value | value * i | value | 0"),
    "value": Field("float", required=False, default=0.0, doc="bias/stuck [A], gain [1]"),
    "start": Field("float", low=0.0, doc="onset", unit="s"),
    "end": Field("float", low=0.0, doc="end, exclusive", unit="s"),
    "note": Field("str", required=False, default="", doc="free text"),
}

_FAULT_SCHEMA: Dict[str, Field] = {
    "id": Field("str", choices=FAULT_IDS, doc="ground-truth class F1..F8"),
    "kind": Field("str", choices=KINDS),
    "value": Field("float", required=False, doc="sensor_fixed: stuck value (deg on pitch channels); "
                                                "converter_offset: torque offset [N*m]; "
                                                "drivetrain_efficiency: the faulty eta_dt"),
    "gain": Field("float", required=False, doc="sensor_gain: gain factor"),
    "severity": Field("float", required=False, doc="pitch: indicator f in [0,1]; friction: +x"),
    "start": Field("float", low=0.0, doc="onset", unit="s"),
    "end": Field("float", low=0.0, doc="end, exclusive", unit="s"),
    "ramp": Field("float", required=False, default=0.0, low=0.0, doc="linear onset", unit="s"),
    "ramp_out": Field("float", required=False, default=0.0, low=0.0, doc="linear fade ending at end", unit="s"),
    "omega_nf": Field("float", required=False, low=1e-3, doc="pitch: faulty natural frequency", unit="rad/s"),
    "zeta_f": Field("float", required=False, low=1e-3, doc="pitch: faulty damping ratio"),
    "note": Field("str", required=False, default="", doc="free text, e.g. source of the entry"),
}
_FAULT_KEYS = tuple(_FAULT_SCHEMA) + ("target",)
#: Keys each kind uses; any other optional key given is an error (it would be ignored).
_KIND_KEYS = {
    "sensor_fixed": {"target", "value"},
    "sensor_gain": {"target", "gain"},
    "pitch_hydraulic": {"target", "severity", "omega_nf", "zeta_f"},
    "pitch_air": {"target", "severity", "omega_nf", "zeta_f"},
    "drivetrain_friction": {"severity"},
    "converter_offset": {"value"},  # F8 (issue 12): benchmark fault 8
    "drivetrain_efficiency": {"value"},  # F7 class (issue 18): benchmark fault 9
    "torque_loss": {"severity"},  # chapter 5 (issue 8): F2 of the ch5 diagram
}
_KIND_SPECIFIC = set().union(*_KIND_KEYS.values())


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; all fault values in SI (see module docstring for the file)."""

    name: str
    duration: float
    seed: int
    wind: Mapping[str, Any]
    faults: Tuple[FaultSpec, ...] = ()
    description: str = ""
    dt: float = CONTROL_DT
    turbine: str = DEFAULT_TURBINE
    controllers: Mapping[str, Any] = field(default_factory=lambda: copy.deepcopy(dict(DEFAULT_CONTROLLERS)))
    source: Optional[str] = field(default=None, compare=False)
    diagram: str = "ch4"
    #: chapter 6: DFIG parameter overrides (``{d_f: 0.5, d_h: 0.5}``), validated by the plant factory
    plant: Mapping[str, Any] = field(default_factory=dict)
    #: chapter 6: F3 windows ``(start, end, channel, kind, value)`` (SI; see the module docstring)
    current_faults: Tuple[Tuple[float, float, str, str, float], ...] = ()
    #: per-block parameter values (file units) by block name, ``{pitch_controller: {kp: 5.0}}``:
    #: passed to the block's factory by name, as a node's start-up ``-p`` values are
    #: (``--set pitch_controller.kp=5``); checked against the block's schema when built
    blocks: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        """Number of samples ``t_k = k*dt``, ``k = 0 .. n_steps-1``."""
        return int(round(self.duration / self.dt))

    def fault_ids(self) -> Tuple[str, ...]:
        """Fault classes present, in ``F1..F7`` order."""
        present = {f.id for f in self.faults}
        return tuple(f for f in FAULT_IDS if f in present)

    def faults_of(self, fault_id: str) -> Tuple[FaultSpec, ...]:
        return tuple(f for f in self.faults if f.id == fault_id)

    # -------------------------------------------------------------- overrides
    def with_overrides(
        self,
        *,
        name: Optional[str] = None,
        duration: Optional[float] = None,
        dt: Optional[float] = None,
        seed: Optional[int] = None,
        wind: Optional[Mapping[str, Any]] = None,
        turbine: Optional[str] = None,
        controllers: Optional[Mapping[str, Any]] = None,
        faults: Optional[Sequence[FaultSpec]] = None,
        fault_params: Optional[Mapping[str, Mapping[str, Any]]] = None,
        drop: Iterable[str] = (),
        blocks: Optional[Mapping[str, Mapping[str, Any]]] = None,
    ) -> "Scenario":
        """A modified copy (the original is unchanged).

        Parameters
        ----------
        duration : float, optional
            New duration; fault windows starting at or after it are dropped,
            windows running past it are clipped to end at it (their
            ``ramp_out`` fade is then dropped: the run just stops).
        fault_params : mapping, optional
            ``{fault_id: {field: value}}`` in SI applied to every window of that
            class, e.g. ``{"F7": {"severity": 1.0}}`` for +100 % friction or
            ``{"F5": {"severity": 0.5, "blade": 1}}``.
        drop : iterable of str
            Fault classes to remove.
        faults : sequence of FaultSpec, optional
            Replace the whole timeline (applied before the other fault edits).
        blocks : mapping, optional
            ``{block: {param: value}}`` merged over the scenario's ``blocks``.

        Raises
        ------
        ValueError
            If an override makes a fault window or the scenario inconsistent.
        """
        drop = {d.upper() for d in drop}
        bad = drop - set(FAULT_IDS)
        if bad:
            raise ValueError(f"drop: unknown fault ids {sorted(bad)}")
        new_faults = list(self.faults if faults is None else faults)
        new_faults = [f for f in new_faults if f.id not in drop]
        for fid, params in (fault_params or {}).items():
            fid = fid.upper()
            if fid not in FAULT_IDS:
                raise ValueError(f"fault_params: unknown fault id {fid!r}")
            if not any(f.id == fid for f in new_faults):
                raise ValueError(f"fault_params: scenario {self.name!r} has no fault {fid}")
            p = dict(params)
            if "target" in p:
                tg = p.pop("target")
                if isinstance(tg, int):
                    p["blade"] = tg
                else:
                    p["targets"] = (tg,) if isinstance(tg, str) else tuple(tg)
            unknown = set(p) - set(FaultSpec.__dataclass_fields__)
            if unknown or "id" in p:
                raise ValueError(f"fault_params[{fid}]: cannot set {sorted(unknown | ({'id'} & set(p)))}")
            new_faults = [f.with_(**p) if f.id == fid else f for f in new_faults]
        dur = self.duration if duration is None else float(duration)
        if not dur > 0:
            raise ValueError(f"duration must be > 0, got {dur:g}")
        clipped = []
        for f in new_faults:
            if f.start >= dur - TIME_EPS:
                continue
            if f.end > dur + TIME_EPS:
                f = f.with_(end=dur, ramp_out=0.0, ramp=min(f.ramp, dur - f.start))
            clipped.append(f)
        out = replace(
            self,
            name=self.name if name is None else name,
            duration=dur,
            dt=self.dt if dt is None else float(dt),
            seed=self.seed if seed is None else int(seed),
            wind=copy.deepcopy(dict(self.wind if wind is None else wind)),
            turbine=self.turbine if turbine is None else turbine,
            controllers=copy.deepcopy(dict(self.controllers if controllers is None else controllers)),
            faults=tuple(clipped),
            current_faults=tuple((s, min(e, dur), c, k, v) for s, e, c, k, v in self.current_faults
                                 if s < dur - TIME_EPS),
            blocks={b: {**dict(self.blocks.get(b, {})), **dict((blocks or {}).get(b, {}))}
                    for b in {*self.blocks, *(blocks or {})}},
        )
        problem = _check_timing(out.duration, out.dt)
        if problem:
            raise ValueError(problem)
        return out

    # ------------------------------------------------------------ round trip
    def to_dict(self) -> Dict[str, Any]:
        """Plain data in file units (degrees on pitch channels): ``parse_scenario`` reads it back."""
        faults = []
        for f in self.faults:
            d: Dict[str, Any] = {"id": f.id, "kind": f.kind}
            if f.kind in SENSOR_KINDS:
                d["target"] = f.targets[0] if len(f.targets) == 1 else list(f.targets)
            elif f.kind in PITCH_KINDS:
                d["target"] = f.blade
            if f.kind == "sensor_fixed":
                d["value"] = _to_file_units(f.targets, f.value)
            if f.kind == "sensor_gain":
                d["gain"] = f.gain
            if f.kind in ("converter_offset", "drivetrain_efficiency"):
                d["value"] = f.value
            elif f.kind not in SENSOR_KINDS:
                d["severity"] = f.severity
            d["start"], d["end"] = f.start, f.end
            if f.ramp:
                d["ramp"] = f.ramp
            if f.ramp_out:
                d["ramp_out"] = f.ramp_out
            if f.omega_nf is not None:
                d["omega_nf"] = f.omega_nf
            if f.zeta_f is not None:
                d["zeta_f"] = f.zeta_f
            if f.label:
                d["note"] = f.label
            faults.append(d)
        return {
            "name": self.name, "description": self.description, "duration": self.duration,
            "dt": self.dt, "seed": self.seed, "wind": copy.deepcopy(dict(self.wind)),
            "turbine": self.turbine, "controllers": copy.deepcopy(dict(self.controllers)),
            "faults": faults, **({"diagram": self.diagram} if self.diagram != "ch4" else {}),
            **({"plant": copy.deepcopy(dict(self.plant))} if self.plant else {}),
            **({"blocks": copy.deepcopy({b: dict(v) for b, v in self.blocks.items()})} if self.blocks else {}),
            **({"current_faults": [{"channel": c, "kind": k, "value": v, "start": s, "end": e}
                                   for s, e, c, k, v in self.current_faults]}
               if self.current_faults else {}),
        }

    def dump(self, path: Union[str, Path]) -> Path:
        """Write the scenario as YAML (e.g. next to a recorded bag)."""
        p = Path(path)
        p.write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))
        return p


def _to_file_units(targets: Sequence[str], value: float) -> float:
    return math.degrees(value) if all(n in ANGLE_CHANNELS for n in targets) else value


def _check_timing(duration: float, dt: float) -> Optional[str]:
    if not dt > 0:
        return f"dt must be > 0, got {dt:g}"
    n = duration / dt
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        return f"duration {duration:g} s is not a whole number of dt = {dt:g} s steps"
    return None


def _mapping(data: Mapping[str, Any], key: str, default: Any, file) -> Dict[str, Any]:
    v = data.get(key)
    if v is None:
        if default is None:
            raise ConfigError(file, key, "missing required key")
        return copy.deepcopy(dict(default))
    if not isinstance(v, Mapping):
        raise ConfigError(file, key, f"expected a mapping, got {v!r}")
    return copy.deepcopy(dict(v))


def _parse_target(entry: Mapping[str, Any], kind: str, key: str, file):
    """-> (targets, blade) for a fault entry."""
    tg = entry.get("target")
    if kind in ("drivetrain_friction", "torque_loss", "converter_offset", "drivetrain_efficiency"):
        return (), None
    if tg is None:
        raise ConfigError(file, key, "missing required key")
    if kind in SENSOR_KINDS:
        names = [tg] if isinstance(tg, str) else tg
        if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
            raise ConfigError(file, key, f"expected a sensor channel name or a list of names, got {tg!r}")
        for j, n in enumerate(names):
            if n not in SENSOR_NAMES:
                where = key if isinstance(tg, str) else f"{key}[{j}]"
                raise ConfigError(file, where, f"unknown sensor channel {n!r} (known: {', '.join(SENSOR_NAMES)})")
        if len(set(names)) != len(names):
            raise ConfigError(file, key, "a channel is listed twice")
        return tuple(names), None
    if isinstance(tg, bool) or not isinstance(tg, int) or tg not in (1, 2, 3):
        raise ConfigError(file, key, f"expected the pitch actuator (blade) 1, 2 or 3, got {tg!r}")
    return (), tg


def _parse_fault(entry: Any, i: int, duration: float, file) -> FaultSpec:
    pre = f"faults[{i}]"
    if not isinstance(entry, Mapping):
        raise ConfigError(file, pre, f"expected a mapping, got {type(entry).__name__}")
    unknown = sorted(set(map(str, entry)) - set(_FAULT_KEYS))
    if unknown:
        raise ConfigError(file, f"{pre}.{unknown[0]}", f"unknown key (allowed: {', '.join(sorted(_FAULT_KEYS))})")
    d = validate({k: v for k, v in entry.items() if k != "target"}, _FAULT_SCHEMA, file, pre)
    kind = d["kind"]
    extra = sorted(k for k in _KIND_SPECIFIC - _KIND_KEYS[kind] if entry.get(k) is not None)
    if extra:
        raise ConfigError(file, f"{pre}.{extra[0]}", f"not used by kind {kind} "
                                                      f"(uses: {', '.join(sorted(_KIND_KEYS[kind]))})")
    targets, blade = _parse_target(entry, kind, f"{pre}.target", file)
    value = gain = severity = None
    if kind == "sensor_fixed":
        if d["value"] is None:
            raise ConfigError(file, f"{pre}.value", "missing required key (sensor_fixed)")
        if any(n in ANGLE_CHANNELS for n in targets) and not all(n in ANGLE_CHANNELS for n in targets):
            raise ConfigError(file, f"{pre}.target", "mixes angle and non-angle channels: value unit ambiguous")
        value = math.radians(d["value"]) if targets[0] in ANGLE_CHANNELS else d["value"]
    elif kind == "sensor_gain":
        if d["gain"] is None:
            raise ConfigError(file, f"{pre}.gain", "missing required key (sensor_gain)")
        gain = d["gain"]
    elif kind in PITCH_KINDS:
        severity = 1.0 if d["severity"] is None else d["severity"]
        if not 0.0 <= severity <= 1.0:
            raise ConfigError(file, f"{pre}.severity", f"fault indicator f must be in [0, 1], got {severity:g}")
    elif kind == "converter_offset":
        if d["value"] is None:
            raise ConfigError(file, f"{pre}.value", "missing required key (converter_offset: offset [N*m])")
        value = d["value"]
        if abs(value) > 1e4:
            raise ConfigError(file, f"{pre}.value", f"|offset| must be <= 1e4 N*m, got {value:g}")
    elif kind == "drivetrain_efficiency":
        if d["value"] is None or not 0.1 <= d["value"] <= 1.0:
            raise ConfigError(file, f"{pre}.value", "needs the faulty eta_dt in [0.1, 1] "
                                                    f"(drivetrain_efficiency), got {d['value']!r}")
        value = d["value"]
    elif kind == "torque_loss":
        severity = 1.0 if d["severity"] is None else d["severity"]
        if not 0.0 <= severity <= 1.0:
            raise ConfigError(file, f"{pre}.severity", f"torque_loss scale must be in [0, 1], got {severity:g}")
    else:
        if d["severity"] is None:
            raise ConfigError(file, f"{pre}.severity", "missing required key (drivetrain_friction: +x, 0.5 = +50 %)")
        severity = d["severity"]
        if severity < -0.9:
            raise ConfigError(file, f"{pre}.severity", f"friction_factor 1 + severity must be >= 0.1, got {severity:g}")
    start, end = d["start"], d["end"]
    if not end > start:
        raise ConfigError(file, f"{pre}.end", f"must be > start ({end:g} <= {start:g})")
    if end > duration + TIME_EPS:
        raise ConfigError(file, f"{pre}.end", f"{end:g} s is after the scenario duration {duration:g} s")
    if d["ramp"] + d["ramp_out"] > end - start + TIME_EPS:
        raise ConfigError(file, f"{pre}.ramp", f"ramp + ramp_out = {d['ramp'] + d['ramp_out']:g} s "
                                               f"longer than the window {end - start:g} s")
    try:
        return FaultSpec(d["id"], kind, start, end, targets, blade, value, gain, severity,
                         d["ramp"], d["ramp_out"], d["omega_nf"], d["zeta_f"], label=d["note"])
    except ValueError as exc:  # pragma: no cover - the checks above should catch everything
        raise ConfigError(file, pre, str(exc)) from None


def parse_scenario(data: Any, file: Union[str, Path, None] = None) -> Scenario:
    """Validate already-loaded YAML data (``file`` is only used in error messages)."""
    if not isinstance(data, Mapping):
        raise ConfigError(file, "<root>", f"expected a mapping, got {type(data).__name__}")
    unknown = sorted(set(map(str, data)) - set(_TOP_KEYS))
    if unknown:
        raise ConfigError(file, unknown[0], f"unknown key (allowed: {', '.join(sorted(_TOP_KEYS))})")
    top = validate({k: v for k, v in data.items() if k in _TOP_SCHEMA}, _TOP_SCHEMA, file)
    problem = _check_timing(top["duration"], top["dt"])
    if problem:
        raise ConfigError(file, "duration", problem)
    wind = _mapping(data, "wind", None, file)
    controllers = _mapping(data, "controllers", DEFAULT_CONTROLLERS, file)
    if "faults" not in data:
        raise ConfigError(file, "faults", "missing required key (use 'faults: []' for none)")
    raw_faults = data["faults"] if data["faults"] is not None else []
    if not isinstance(raw_faults, list):
        raise ConfigError(file, "faults", f"expected a list of mappings, got {raw_faults!r}")
    faults = tuple(_parse_fault(e, i, top["duration"], file) for i, e in enumerate(raw_faults))
    plant = _mapping(data, "plant", {}, file)
    blocks = _mapping(data, "blocks", {}, file)
    for b, v in blocks.items():
        if not isinstance(v, Mapping):
            raise ConfigError(file, f"blocks.{b}", "expected a mapping of parameter names to values")
    current_faults = _parse_current_faults(data.get("current_faults"), top["duration"], file)
    return Scenario(
        name=top["name"], duration=top["duration"], seed=top["seed"], wind=wind, faults=faults,
        description=top["description"], dt=top["dt"], turbine=top["turbine"],
        controllers=controllers, source=str(file) if file is not None else None,
        diagram=top["diagram"], plant=plant, current_faults=current_faults,
        blocks={str(b): dict(v) for b, v in blocks.items()},
    )


def _parse_current_faults(raw: Any, duration: float, file) -> Tuple[Tuple[float, float, str, str, float], ...]:
    """The chapter-6 F3 windows (``current_faults``), validated, in file order."""
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise ConfigError(file, "current_faults", f"expected a list of mappings, got {raw!r}")
    out = []
    for i, e in enumerate(raw):
        pre = f"current_faults[{i}]"
        if not isinstance(e, Mapping):
            raise ConfigError(file, pre, f"expected a mapping, got {type(e).__name__}")
        d = validate(dict(e), _CURRENT_FAULT_SCHEMA, file, pre)
        if not d["end"] > d["start"]:
            raise ConfigError(file, f"{pre}.end", f"must be > start ({d['end']:g} <= {d['start']:g})")
        if d["end"] > duration + TIME_EPS:
            raise ConfigError(file, f"{pre}.end", f"{d['end']:g} s is after the scenario duration {duration:g} s")
        out.append((d["start"], d["end"], d["channel"], d["kind"], d["value"]))
    return tuple(out)


def scenario_dir() -> Path:
    """Folder of the shipped scenario files."""
    return share_dir(PACKAGE) / "config" / "scenarios"


def scenario_names() -> Tuple[str, ...]:
    """Names of the shipped scenarios (``load_scenario`` accepts them)."""
    return tuple(sorted(p.stem for p in scenario_dir().glob("*.yaml")))


def resolve_scenario(path_or_name: Union[str, Path]) -> Path:
    """A path (anything with a suffix or a separator, or an existing file) or a shipped name."""
    p = Path(path_or_name)
    if isinstance(path_or_name, Path) or p.suffix or len(p.parts) > 1 or p.is_file():
        return p
    return config_path(PACKAGE, "scenarios", f"{path_or_name}.yaml")


def load_scenario(path_or_name: Union[str, Path]) -> Scenario:
    """Load and validate a scenario file, or a shipped one by name (``'thesis_ch4'``).

    Raises
    ------
    ConfigError
        Naming the file and the dotted key of the first problem.
    """
    path = resolve_scenario(path_or_name)
    if not path.is_file() and not isinstance(path_or_name, Path) and path.parent == scenario_dir():
        raise ConfigError(path, "<file>", f"no shipped scenario {str(path_or_name)!r} "
                                          f"(shipped: {', '.join(scenario_names())})")
    return parse_scenario(load_yaml(path), path)


def parse_value(text: str) -> Any:
    """A command-line value as YAML, with ``1e5``-style numbers read as numbers.

    YAML 1.1 (PyYAML) reads an exponent without a dot (``1e5``) as a string; a
    user typing ``--set plant.J_r=1e5`` means the number.
    """
    value = yaml.safe_load(text)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    return value


def apply_text_overrides(scenario: Scenario, items: Sequence[str]) -> Scenario:
    """Apply command-line style overrides, in file units.

    ``duration=600``, ``seed=3``, ``dt=0.01``, ``name=x``, ``turbine=x.yaml``,
    ``drop=F4``, ``controllers.current.kind=fsmc`` (any nested controllers key, YAML value) and ``F7.severity=1.0``, ``F5.target=1``, ``F1.value=10``
    (degrees on pitch channels, as in the files), ``F2.kind=sensor_gain`` with
    ``F2.gain=1.2``.  Raises ``ValueError`` naming the bad item.
    """
    top: Dict[str, Any] = {}
    fp: Dict[str, Dict[str, Any]] = {}
    blk: Dict[str, Dict[str, Any]] = {}
    drop: List[str] = []
    for item in items:
        key, sep, val = item.partition("=")
        key = key.strip()
        if not sep:
            raise ValueError(f"override {item!r}: expected key=value")
        head = key.partition(".")[0]
        if "." in key and head in _block_names(scenario):
            # <block>.<param>=<yaml value>: a block parameter by its schema name (file units)
            blk.setdefault(head, {})[key.partition(".")[2]] = parse_value(val)
        elif key.startswith("controllers.") and key.count(".") >= 2:
            # controllers.<section>.<key>=<yaml value>, e.g. controllers.current.kind=fsmc (chapter 6)
            ctl = copy.deepcopy(dict(top.get("controllers", scenario.controllers)))
            node = ctl
            *path, leaf = key.split(".")[1:]
            for part in path:
                node[part] = dict(node.get(part) or {})
                node = node[part]
            node[leaf] = parse_value(val)
            top["controllers"] = ctl
        elif "." in key:
            fid, _, fld = key.partition(".")
            fid = fid.upper()
            if fid not in FAULT_IDS:
                raise ValueError(f"override {item!r}: {key.partition('.')[0]!r} is neither a block of "
                                 f"diagram {scenario.diagram} ({', '.join(_block_names(scenario))}) "
                                 f"nor a fault id ({', '.join(FAULT_IDS)})")
            if fld == "kind":
                fp.setdefault(fid, {})["kind"] = val
            elif fld == "target":
                fp.setdefault(fid, {})["target"] = int(val) if val.isdigit() else tuple(val.split(","))
            elif fld in ("value", "gain", "severity", "start", "end", "ramp", "ramp_out", "omega_nf", "zeta_f"):
                try:
                    x = float(val)
                except ValueError:
                    raise ValueError(f"override {item!r}: expected a number") from None
                if fld == "value":
                    tg = fp.get(fid, {}).get("target")
                    targets = tg if isinstance(tg, tuple) else tuple(
                        n for f in scenario.faults_of(fid) for n in f.targets)
                    if targets and all(n in ANGLE_CHANNELS for n in targets):
                        x = math.radians(x)
                fp.setdefault(fid, {})[fld] = x
            else:
                raise ValueError(f"override {item!r}: unknown fault field {fld!r}")
        elif key in ("duration", "dt"):
            top[key] = float(val)
        elif key == "seed":
            top[key] = int(val)
        elif key in ("name", "turbine"):
            top[key] = val
        elif key == "drop":
            drop.extend(v for v in val.split(",") if v)
        else:
            raise ValueError(f"override {item!r}: unknown key {key!r}")
    return scenario.with_overrides(fault_params=fp or None, drop=drop, blocks=blk or None, **top)


def _block_names(scenario: Scenario) -> Tuple[str, ...]:
    from .diagram import diagram

    try:
        return diagram(scenario.diagram).names
    except KeyError:
        return ()


def sample_times(sc: Scenario, t0: float = 0.0) -> np.ndarray:
    """``t0 + k dt`` for k = 0..n, rounded to whole nanoseconds as every message stamp is."""
    k = np.arange(sc.n_steps + 1, dtype=np.float64)
    ns = np.rint((t0 + k * sc.dt) * 1e9).astype(np.int64)
    return ns.astype(np.float64) * 1e-9
