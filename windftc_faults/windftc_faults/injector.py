"""The fault injector core: raw sensors in, faulty sensors + plant parameters out.

Sits between the plant and everything that reads sensors (Section
``sec:4.2.4`` of the thesis): sensor faults (F1-F4) are applied to the raw
duplicated sensors, actuator faults (F5, F6) become the pitch actuators'
``omega_n, zeta`` (eq. ``GrindEQ__4-FF1_``) and the system fault (F7) the
drivetrain friction factor, all published per step; the ground-truth
activation of every fault class is published for the report.

A :class:`~windftc_interfaces.component.Component`: the per-step work is the
numba kernel :func:`injector_output` over three arrays,

``state`` (:data:`STATE_LEN` float64)
    ``[t_last, n_windows, lo]``: the time cursor (a step back in time
    rewinds), the number of used rows of the table and the first row that may
    still be alive (every row before it has ended).
``params`` (``SCHEMA.pack``)
    ``[omega_n0, zeta0]``: the nominal pitch actuator, from the turbine file
    (:func:`injector_component`).  The faulty slopes of eq.
    ``GrindEQ__4-FF1_`` are computed from them in the kernel, so a live
    change of a nominal applies to active faults too.
``table`` (``capacity x N_COLS`` float64)
    One row per fault window, sorted by start (ties in insertion order):
    columns :data:`COLUMNS` (start, end, ramp, ramp_out, code, parameter,
    blade, omega_nf, zeta_f, fault-id index, target count, target sensor
    indices).  Rows past ``n_windows`` are spare capacity for live windows;
    :meth:`FaultInjector.start` / :meth:`~FaultInjector.stop` edit the table
    in place.

Windows are evaluated in table order (the order the former pure-Python
injector activated them), with the same floating-point operations, so the
numbers are bit-identical to it.
"""
from __future__ import annotations

import math
import shlex
from bisect import bisect_right
from pathlib import Path
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import (
    FAULT_IDS,
    FAULT_STATE_CHANNELS,
    PLANT_PARAM_CHANNELS,
    SENSOR_CHANNELS,
)
from windftc_interfaces.schema import Param, ParamSchema

from .models import (
    ANGLE_CHANNELS,
    KINDS,
    OMEGA_N0,
    PITCH_KINDS,
    SENSOR_KINDS,
    SENSOR_NAMES,
    TIME_EPS,
    ZETA0,
    FaultSpec,
    default_templates,
)

_SENSOR_INDEX = {n: i for i, n in enumerate(SENSOR_NAMES)}
_ID_INDEX = {f: i for i, f in enumerate(FAULT_IDS)}
_N_SENSORS = len(SENSOR_CHANNELS)
_N_IDS = len(FAULT_STATE_CHANNELS)
assert len(PLANT_PARAM_CHANNELS) == 9  # omega_n1..3, zeta1..3, friction_factor, tau_g_offset, eta_dt_factor

#: Window codes (column ``code``).
FIXED, GAIN, PITCH, FRICTION, CONVERTER, EFFICIENCY = 0, 1, 2, 3, 4, 5
_CODES = {"sensor_fixed": FIXED, "sensor_gain": GAIN, "pitch_hydraulic": PITCH,
          "pitch_air": PITCH, "drivetrain_friction": FRICTION, "converter_offset": CONVERTER,
          "drivetrain_efficiency": EFFICIENCY}

#: Columns of the window table.
C_START, C_END, C_RAMP, C_RAMP_OUT, C_CODE, C_PAR, C_BLADE, C_WF, C_ZF, C_ID, C_NTGT, C_TGT = range(12)
#: Most target channels of one window.
MAX_TARGETS = _N_SENSORS
N_COLS = C_TGT + MAX_TARGETS
COLUMNS: Tuple[str, ...] = ("start", "end", "ramp", "ramp_out", "code", "parameter", "blade",
                            "omega_nf", "zeta_f", "fault_id", "n_targets",
                            *(f"target{i}" for i in range(MAX_TARGETS)))
#: State vector: time cursor, used rows, first possibly-alive row.
S_TLAST, S_COUNT, S_LO = 0, 1, 2
STATE_LEN = 3
#: Default spare rows for live windows (the table grows, reallocated, past them).
DEFAULT_SPARE = 32

SCHEMA = ParamSchema([
    Param("omega_n0", OMEGA_N0, unit="rad/s", low=0.01, high=1000.0,
          doc="nominal (fault-free) pitch actuator natural frequency, eq. GrindEQ__4-FF1_; "
              "default: the turbine file's pitch.omega_n"),
    Param("zeta0", ZETA0, unit="1", low=0.001, high=100.0,
          doc="nominal (fault-free) pitch actuator damping ratio, eq. GrindEQ__4-FF1_; "
              "default: the turbine file's pitch.zeta"),
    Param("eta_dt0", 0.97, unit="1", low=0.1, high=1.0,
          doc="nominal drivetrain efficiency (drivetrain_efficiency faults, benchmark fault 9); "
              "default: the turbine file's drivetrain.eta_dt"),
], name="fault_injector")
P_OMEGA_N0, P_ZETA0, P_ETA0 = SCHEMA.index("omega_n0"), SCHEMA.index("zeta0"), SCHEMA.index("eta_dt0")


@njit(cache=True)
def injector_output(t, state, params, table, raw, sensors, plant_params, fault_state):
    """Outputs of sample ``t`` (see the module docstring for the arrays).

    ``raw`` in ``SENSOR_CHANNELS`` order; writes ``sensors``, ``plant_params``
    and ``fault_state``; advances the time cursor of ``state``.  Returns the
    number of windows alive at ``t`` (0: the outputs are the raw sensors, the
    nominal parameters and zeros).
    """
    for i in range(sensors.shape[0]):
        sensors[i] = raw[i]
    for i in range(fault_state.shape[0]):
        fault_state[i] = 0.0
    if t < state[S_TLAST]:  # a step back in time: replay from the first row
        state[S_LO] = 0.0
    state[S_TLAST] = t
    te = t + TIME_EPS
    n = int(state[S_COUNT])
    lo = int(state[S_LO])
    while lo < n and te >= table[lo, C_END]:
        lo += 1
    state[S_LO] = lo
    w0 = params[P_OMEGA_N0]
    z0 = params[P_ZETA0]
    w0sq = w0 * w0
    zw0 = z0 * w0
    dw2_0 = 0.0
    dw2_1 = 0.0
    dw2_2 = 0.0
    dzw_0 = 0.0
    dzw_1 = 0.0
    dzw_2 = 0.0
    pitch = False
    fric = 1.0
    offset = 0.0
    eff = 1.0
    alive = 0
    for r in range(lo, n):
        start = table[r, C_START]
        if start > te:
            break  # sorted by start: nothing later has begun
        end = table[r, C_END]
        if te >= end:
            continue
        alive += 1
        ramp = table[r, C_RAMP]
        ramp_out = table[r, C_RAMP_OUT]
        a = 1.0
        if ramp > 0.0:
            x = (t - start) / ramp
            if x < a:
                a = x if x > 0.0 else 0.0
        if ramp_out > 0.0:
            x = (end - t) / ramp_out
            if x < a:
                a = x if x > 0.0 else 0.0
        fid = int(table[r, C_ID])
        if a > fault_state[fid]:
            fault_state[fid] = a
        code = int(table[r, C_CODE])
        par = table[r, C_PAR]
        if code == FIXED:
            nt = int(table[r, C_NTGT])
            if a == 1.0:  # exactly the stuck value, not s + (v - s)
                for j in range(nt):
                    sensors[int(table[r, C_TGT + j])] = par
            else:
                for j in range(nt):
                    i = int(table[r, C_TGT + j])
                    sensors[i] += a * (par - sensors[i])
        elif code == GAIN:
            nt = int(table[r, C_NTGT])
            g = par if a == 1.0 else 1.0 + a * (par - 1.0)
            for j in range(nt):
                sensors[int(table[r, C_TGT + j])] *= g
        elif code == PITCH:
            # eq. GrindEQ__4-FF1_ is affine in f for omega_n^2 and zeta*omega_n.
            wf = table[r, C_WF]
            zf = table[r, C_ZF]
            d2 = a * (par * (wf * wf - w0sq))
            dz = a * (par * (zf * wf - zw0))
            b = int(table[r, C_BLADE])
            if b == 0:
                dw2_0 += d2
                dzw_0 += dz
            elif b == 1:
                dw2_1 += d2
                dzw_1 += dz
            else:
                dw2_2 += d2
                dzw_2 += dz
            pitch = True
        elif code == CONVERTER:
            offset += a * par
        elif code == EFFICIENCY:
            eff += a * (par / params[P_ETA0] - 1.0)
        else:
            fric += a * par
    if pitch:
        # Superpose faults on one blade in (omega_n^2, zeta*omega_n), where
        # eq. GrindEQ__4-FF1_ is linear; keep omega_n^2 positive.
        wn1 = math.sqrt(max(w0sq + dw2_0, 1e-6))
        wn2 = math.sqrt(max(w0sq + dw2_1, 1e-6))
        wn3 = math.sqrt(max(w0sq + dw2_2, 1e-6))
        plant_params[0] = wn1
        plant_params[1] = wn2
        plant_params[2] = wn3
        plant_params[3] = (zw0 + dzw_0) / wn1
        plant_params[4] = (zw0 + dzw_1) / wn2
        plant_params[5] = (zw0 + dzw_2) / wn3
    else:
        for i in range(3):
            plant_params[i] = w0
            plant_params[3 + i] = z0
    plant_params[6] = fric
    plant_params[7] = offset
    plant_params[8] = eff
    return alive


def _row(spec: FaultSpec) -> np.ndarray:
    """The table row of one window."""
    row = np.zeros(N_COLS, dtype=np.float64)
    row[C_START], row[C_END] = spec.start, spec.end
    row[C_RAMP], row[C_RAMP_OUT] = spec.ramp, spec.ramp_out
    row[C_CODE] = _CODES[spec.kind]
    row[C_ID] = _ID_INDEX[spec.id]
    row[C_BLADE] = -1.0
    if spec.kind in SENSOR_KINDS:
        if len(spec.targets) > MAX_TARGETS:
            raise ValueError(f"fault {spec.id}: more than {MAX_TARGETS} targets")
        row[C_PAR] = spec.value if spec.kind == "sensor_fixed" else spec.gain
        row[C_NTGT] = len(spec.targets)
        for j, name in enumerate(spec.targets):
            row[C_TGT + j] = _SENSOR_INDEX[name]
    elif spec.kind in PITCH_KINDS:
        wf, zf = spec.faulty_point
        row[C_PAR], row[C_BLADE], row[C_WF], row[C_ZF] = spec.severity, spec.blade - 1, wf, zf
    elif spec.kind in ("converter_offset", "drivetrain_efficiency"):
        row[C_PAR] = spec.value
    else:
        row[C_PAR] = spec.severity
    return row


def _activation(start: float, end: float, ramp: float, ramp_out: float, t: float) -> float:
    """Activation of a table row at ``t`` inside its window (the kernel's formula)."""
    a = 1.0
    if ramp > 0.0:
        r = (t - start) / ramp
        if r < a:
            a = r if r > 0.0 else 0.0
    if ramp_out > 0.0:
        r = (end - t) / ramp_out
        if r < a:
            a = r if r > 0.0 else 0.0
    return a


class FaultInjector(Component):
    """Apply a fault timeline to raw sensors and publish plant fault parameters.

    Parameters
    ----------
    faults : sequence of FaultSpec
        The scheduled fault windows (e.g. ``Scenario.faults``).
    omega_n0, zeta0 : float
        Nominal pitch actuator natural frequency [rad/s] and damping ratio
        (published when no pitch fault is active).  Build the injector of a
        scenario with :func:`injector_component`, which takes them from the
        scenario's turbine file; the defaults here are the benchmark's.
    spare : int
        Spare table rows for live windows (:meth:`start`).

    Notes
    -----
    ``step`` expects non-decreasing ``t``; a step back in time (replay from an
    earlier point) replays the table from its first row, so results depend on
    ``t`` only.  Live faults (:meth:`start`) survive such a rewind but not
    :meth:`reset`.  Live windows beyond the spare rows reallocate the table
    (``arrays()`` then returns the new one: a fused loop holding the old
    table must be rebuilt).
    """

    NAME = "fault_injector"
    INPUTS = ("sensors_raw",)
    OUTPUTS = ("sensors", "plant_params", "fault_state")
    SCHEMA = SCHEMA
    output_kernel = staticmethod(injector_output)  # a dispatcher would bind as a method

    def __init__(self, faults: Sequence[FaultSpec] = (), omega_n0: float = OMEGA_N0,
                 zeta0: float = ZETA0, spare: int = DEFAULT_SPARE, eta_dt0: float = 0.97):
        if not (omega_n0 > 0.0 and zeta0 > 0.0 and eta_dt0 > 0.0):
            raise ValueError("omega_n0, zeta0 and eta_dt0 must be > 0")
        self._specs: Tuple[FaultSpec, ...] = tuple(faults)
        for s in self._specs:
            if not isinstance(s, FaultSpec):
                raise TypeError(f"expected FaultSpec, got {type(s).__name__}")
        self._params = SCHEMA.pack({"omega_n0": float(omega_n0), "zeta0": float(zeta0),
                                    "eta_dt0": float(eta_dt0)})
        self._state = np.zeros(STATE_LEN, dtype=np.float64)
        self._table = np.zeros((len(self._specs) + max(int(spare), 1), N_COLS), dtype=np.float64)
        self._raw = np.zeros(_N_SENSORS, dtype=np.float64)
        self._nominal_key: tuple = ()
        self._nominal: tuple = ()
        self._zero_state = (0.0,) * _N_IDS
        self.reset()

    # ------------------------------------------------------------------ state
    def arrays(self) -> Tuple[np.ndarray, ...]:
        return (self._state, self._params, self._table)

    def reset(self) -> None:
        """Back to the scheduled timeline at t = -inf: live faults and stops are discarded."""
        order = sorted(self._specs, key=lambda s: s.start)  # stable: ties keep file order
        self._rows: List[FaultSpec] = list(order)
        self._table[:] = 0.0
        for r, spec in enumerate(order):
            self._table[r] = _row(spec)
        self._state[S_TLAST] = -math.inf
        self._state[S_COUNT] = len(order)
        self._state[S_LO] = 0.0

    @property
    def omega_n0(self) -> float:
        """Nominal pitch natural frequency [rad/s] (``params``)."""
        return float(self._params[P_OMEGA_N0])

    @property
    def zeta0(self) -> float:
        """Nominal pitch damping ratio (``params``)."""
        return float(self._params[P_ZETA0])

    @property
    def faults(self) -> Tuple[FaultSpec, ...]:
        """Scheduled (scenario) fault windows."""
        return self._specs

    @property
    def table(self) -> np.ndarray:
        """The used rows of the window table (a view)."""
        return self._table[: self._n]

    @property
    def _n(self) -> int:
        return int(self._state[S_COUNT])

    def _windows(self) -> Iterator[Tuple[FaultSpec, float, float, float, float]]:
        """``(spec, start, end, ramp, ramp_out)`` of every used row (end/ramp_out as cut by stop)."""
        tb = self._table
        for r in range(self._n):
            yield (self._rows[r], tb[r, C_START], tb[r, C_END], tb[r, C_RAMP], tb[r, C_RAMP_OUT])

    # ------------------------------------------------------------------- step
    def step(self, t: float, raw_sensors: Sequence[float]) -> Tuple[tuple, tuple, tuple]:
        """Advance to sample time ``t``.

        Parameters
        ----------
        t : float
            Sample time [s].
        raw_sensors : sequence of float
            Fault-free sensors in ``SENSOR_CHANNELS`` order.

        Returns
        -------
        (sensors, plant_params, fault_state) : tuple of tuples
            ``SENSOR_CHANNELS``, ``PLANT_PARAM_CHANNELS`` and
            ``FAULT_STATE_CHANNELS`` order (fresh tuples; :meth:`step_arrays`
            returns the port buffers instead).
        """
        raw = self._raw
        raw[:] = raw_sensors
        s, p, f = self._buffers()
        if injector_output(float(t), self._state, self._params, self._table, raw, s, p, f):
            return tuple(s.tolist()), tuple(p.tolist()), tuple(f.tolist())
        # Nothing alive: the raw tuple itself, the (cached) nominal tuple, zeros.
        key = (self._params[P_OMEGA_N0], self._params[P_ZETA0])
        if key != self._nominal_key:
            self._nominal_key, self._nominal = key, tuple(p.tolist())
        return (raw_sensors if type(raw_sensors) is tuple else tuple(s.tolist()),
                self._nominal, self._zero_state)

    def step_arrays(self, t: float, raw_sensors: np.ndarray) -> Tuple[np.ndarray, ...]:
        """The protocol's :meth:`Component.step`: float64 ``raw`` in, the output buffers out."""
        return Component.step(self, t, raw_sensors)

    # ------------------------------------------------------- live injection
    def _templates(self, fault_id: str) -> Tuple[FaultSpec, ...]:
        """Distinct faults of class ``fault_id`` in the scenario, else the thesis defaults."""
        seen: Dict[tuple, FaultSpec] = {}
        for s in self._specs:
            if s.id == fault_id:
                key = (s.kind, s.targets, s.blade, s.value, s.gain, s.severity,
                       s.omega_nf, s.zeta_f)
                seen.setdefault(key, s)
        return tuple(seen.values()) or default_templates(fault_id)

    def start(self, fault_id_or_spec: Union[str, FaultSpec], t: float, **overrides) -> List[FaultSpec]:
        """Start a fault now (at sample time ``t``), live.

        Parameters
        ----------
        fault_id_or_spec : str or FaultSpec
            A class id (``'F5'``): every distinct scenario fault of that class
            (or the thesis' Table ``tab:4-1`` default) is started open-ended,
            until :meth:`stop`.  A :class:`FaultSpec`: it is shifted to start at
            ``t``, keeping its duration.
        t : float
            Start time [s].
        **overrides
            FaultSpec fields in SI (``severity``, ``blade``, ``targets``,
            ``value``, ``gain``, ``ramp``, ``ramp_out``, ``kind``, ``omega_nf``,
            ``zeta_f``), plus ``duration`` (s from ``t``) or ``end`` (absolute).

        Returns
        -------
        list of FaultSpec
            The windows that were added.
        """
        ov = dict(overrides)
        duration = ov.pop("duration", None)
        end = ov.pop("end", None)
        if "target" in ov:
            tg = ov.pop("target")
            ov["targets"] = (tg,) if isinstance(tg, str) else tuple(tg)
        if "targets" in ov:
            tg = ov["targets"]
            ov["targets"] = (tg,) if isinstance(tg, str) else tuple(tg)
        if "blade" in ov:
            ov["blade"] = int(ov["blade"])
        unknown = set(ov) - set(FaultSpec.__dataclass_fields__) - {"duration", "end"}
        if unknown or "id" in ov or "start" in ov:
            raise ValueError(f"cannot override {sorted(unknown | ({'id', 'start'} & set(ov)))}")
        if isinstance(fault_id_or_spec, FaultSpec):
            base = [fault_id_or_spec]
            default_end = [t + (fault_id_or_spec.end - fault_id_or_spec.start)]
        else:
            base = list(self._templates(str(fault_id_or_spec).upper()))
            default_end = [math.inf] * len(base)
        added = []
        for spec, e in zip(base, default_end):
            if end is not None:
                e = float(end)
            elif duration is not None:
                e = t + float(duration)
            kw = dict(ov)
            if math.isinf(e):
                kw["ramp_out"] = 0.0  # a fade needs a known end
            kind = kw.get("kind", spec.kind)
            if kind not in KINDS:
                raise ValueError(f"unknown kind {kind!r}")
            if kind in SENSOR_KINDS and "blade" in kw:
                raise ValueError("blade= applies to pitch faults only; use target=")
            if kind not in SENSOR_KINDS and "targets" in kw:
                raise ValueError("target= applies to sensor faults only")
            added.append(spec.with_(start=float(t), end=e, **kw))
        rows = [_row(spec) for spec in added]  # validate all before editing the table
        for spec, row in zip(added, rows):
            self._insert(spec, row)
        return added

    def _insert(self, spec: FaultSpec, row: np.ndarray) -> None:
        """Insert a row keeping the table sorted by start (after equal starts)."""
        n = self._n
        if n >= self._table.shape[0]:
            grown = np.zeros((2 * self._table.shape[0], N_COLS), dtype=np.float64)
            grown[:n] = self._table[:n]
            self._table = grown
        tb = self._table
        pos = bisect_right(tb[:n, C_START].tolist(), spec.start)
        tb[pos + 1:n + 1] = tb[pos:n].copy()
        tb[pos] = row
        self._rows.insert(pos, spec)
        self._state[S_COUNT] = n + 1
        if pos < self._state[S_LO]:
            self._state[S_LO] = pos

    def stop(self, fault_id: str, t: float) -> int:
        """End, at ``t``, every window of class ``fault_id`` that has started by ``t``.

        Scheduled windows that begin later are untouched.  ``fault_id='all'``
        stops every class.  Returns the number of windows cut.
        """
        fid = fault_id.upper()
        tb = self._table
        n = 0
        for r in range(self._n):
            if ((fid == "ALL" or self._rows[r].id == fid) and tb[r, C_START] <= t + TIME_EPS
                    and t + TIME_EPS < tb[r, C_END]):
                tb[r, C_END] = float(t)  # abrupt: the activation is 0 from t on
                tb[r, C_RAMP_OUT] = 0.0
                n += 1
        return n

    def parse_command(self, text: str, t: float) -> str:
        """Execute a text command (the ``fault_command`` topic) and describe the result.

        Grammar::

            start <F1..F8> [key=value ...]     keys: blade, target (a,b,..), value,
                                               gain, severity, ramp, ramp_out,
                                               duration, end, kind, omega_nf, zeta_f
            stop  <F1..F8|all>
            status

        ``value`` of a ``sensor_fixed`` fault on a pitch channel is in degrees,
        like the scenario files; everything else is SI (``start F8 value=100``:
        a 100 N*m converter torque offset).

        Raises
        ------
        ValueError
            On any malformed command (the message says what is wrong).
        """
        try:
            words = shlex.split(text)
        except ValueError as exc:
            raise ValueError(f"cannot parse {text!r}: {exc}") from None
        if not words:
            raise ValueError("empty fault command")
        verb = words[0].lower()
        if verb == "status":
            if len(words) != 1:
                raise ValueError("status takes no arguments")
            on = [self._current(spec, end, ramp_out).describe()
                  for spec, start, end, _ramp, ramp_out in self._windows()
                  if start <= t + TIME_EPS < end]
            return "active: " + ("; ".join(on) if on else "none")
        if verb not in ("start", "stop") or len(words) < 2:
            raise ValueError(f"expected 'start F<n> [key=value ...]', 'stop F<n>' or 'status', got {text!r}")
        fid = words[1].upper()
        if fid not in FAULT_IDS and not (verb == "stop" and fid == "ALL"):
            raise ValueError(f"unknown fault id {words[1]!r} (known: {', '.join(FAULT_IDS)})")
        if verb == "stop":
            if len(words) > 2:
                raise ValueError("stop takes only a fault id")
            n = self.stop(fid, t)
            return f"stopped {n} window(s) of {fid} at t={t:g} s" if n else f"{fid} was not active at t={t:g} s"
        ov = {}
        for word in words[2:]:
            key, sep, val = word.partition("=")
            key = key.strip().lower()
            if not sep or not val:
                raise ValueError(f"expected key=value, got {word!r}")
            if key in ("target", "targets"):
                names = tuple(v for v in val.split(",") if v)
                bad = [n for n in names if n not in _SENSOR_INDEX]
                if bad:
                    raise ValueError(f"unknown sensor channel(s) {bad}")
                ov["targets"] = names
            elif key == "kind":
                if val not in KINDS:
                    raise ValueError(f"unknown kind {val!r} (known: {', '.join(KINDS)})")
                ov["kind"] = val
            elif key in ("blade", "value", "gain", "severity", "ramp", "ramp_out",
                         "duration", "end", "omega_nf", "zeta_f"):
                try:
                    x = float(val)
                except ValueError:
                    raise ValueError(f"{key}: expected a number, got {val!r}") from None
                if not math.isfinite(x):
                    raise ValueError(f"{key}: must be finite")
                if key == "blade":
                    if x not in (1.0, 2.0, 3.0):
                        raise ValueError("blade must be 1, 2 or 3")
                    x = int(x)
                ov[key] = x
            else:
                raise ValueError(f"unknown key {key!r}")
        if "value" in ov:
            targets = ov.get("targets") or tuple(
                n for s in self._templates(fid) for n in s.targets)
            if targets and all(n in ANGLE_CHANNELS for n in targets):
                ov["value"] = math.radians(ov["value"])
            elif any(n in ANGLE_CHANNELS for n in targets):
                raise ValueError("value= on a mix of angle and non-angle channels is ambiguous")
        try:
            added = self.start(fid, t, **ov)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"cannot start {fid}: {exc}") from None
        return "started " + "; ".join(s.describe() for s in added)

    # ------------------------------------------------------------- queries
    @staticmethod
    def _current(spec: FaultSpec, end: float, ramp_out: float) -> FaultSpec:
        """``spec`` as the table has it now (a stop cuts ``end`` and drops the fade)."""
        if end == spec.end and ramp_out == spec.ramp_out:
            return spec
        try:
            return spec.with_(end=float(end), ramp_out=float(ramp_out))
        except ValueError:  # cut inside its onset ramp: the ramp no longer fits
            return spec.with_(end=float(end), ramp_out=0.0, ramp=min(spec.ramp, end - spec.start))

    def affected_channels(self, fault_id: str) -> Tuple[str, ...]:
        """Channels a fault class acts on (scenario + live windows, else thesis default).

        Sensor faults name ``SENSOR_CHANNELS``; actuator and system faults name
        the ``PLANT_PARAM_CHANNELS`` they change (``omega_n2``, ``zeta2``,
        ``friction_factor``).  Used by the report's detection-delay metric.
        """
        fid = fault_id.upper()
        specs: Iterable[FaultSpec] = [s for s in self._rows[: self._n] if s.id == fid]
        if not specs:
            specs = default_templates(fid)
        out: List[str] = []
        for s in specs:
            for n in s.affected:
                if n not in out:
                    out.append(n)
        return tuple(out)

    def active_faults(self, t: float) -> Tuple[FaultSpec, ...]:
        """Windows (scheduled or live) whose activation is non-zero at ``t``."""
        return tuple(self._current(spec, end, ramp_out)
                     for spec, start, end, ramp, ramp_out in self._windows()
                     if start - TIME_EPS <= t < end - TIME_EPS
                     and _activation(start, end, ramp, ramp_out, t) > 0.0)


# ---------------------------------------------------------------- factory
def injector_component(scenario, *, spare: int = DEFAULT_SPARE, **overrides: Any) -> FaultInjector:
    """The fault injector of a scenario's fault windows.

    The diagram's ``fault_injector`` block is
    :func:`windftc_control.factory.injector_component`, which passes the
    nominal pitch actuator and drivetrain efficiency of the scenario's turbine
    file (the plant's facts).

    Parameters
    ----------
    scenario : Scenario
        Its ``faults`` are the scheduled windows.
    spare : int
        Spare table rows for live windows.
    **overrides
        :data:`SCHEMA` parameters (``omega_n0``, ``zeta0``, ``eta_dt0``; default:
        the schema's, Table 4-FF2); unknown names or out-of-range values raise
        :class:`~windftc_interfaces.config.ConfigError`.
    """
    values = SCHEMA.resolve(overrides, file=getattr(scenario, "source", None), prefix="fault_injector")
    si = SCHEMA.to_si(values)
    return FaultInjector(scenario.faults, omega_n0=si["omega_n0"], zeta0=si["zeta0"], spare=spare,
                         eta_dt0=si["eta_dt0"])


__all__ = ["FaultInjector", "SCHEMA", "COLUMNS", "injector_output", "injector_component"]
