"""Collective pitch control for region III (SPEC C1, seed sec. 4.2.2 and 4.4).

The pitch controller regulates the generator speed to its nominal value
``omega_nom`` above rated wind by turning all three blades alike.  It is split
in two parts:

* a *pitch law*: ``reset()`` and ``step(error) -> beta_ref`` [rad].  The law
  owns its dynamics (integrators, fractional memories), its output limits and
  its anti-windup.  Laws are built by factories ``make(gains, dt, u_min,
  u_max)`` registered in :data:`PITCH_LAWS` ("pi" here; "fopid" and
  "em_fopid" in :mod:`windftc_control.fopid`, imported lazily);
* the :class:`PitchController`: forms the speed error from the observer's
  estimates, calls the law and applies the actuator envelope of Remark 4-2
  (angle -3..90 deg, rate +-8 deg/s) to the reference it publishes.

Sign convention (seed erratum)
------------------------------
The thesis (text above eq. ``GrindEQ__4-21_``) writes ``e = omega_nom -
omega_g``.  With the positive gains of Table 4-5 that *decreases* pitch when
the rotor over-speeds, which raises the aerodynamic torque and runs away.
Here ``e = omega_g - omega_nom``: over-speed -> more pitch -> less
aerodynamic torque (dCp/dbeta < 0 above rated), which is the stable sign and
the one of the Odgaard et al. (2013) benchmark controller.

Gain units
----------
Table 4-5 gains (Kp = 4, Ki = 1, from Odgaard 2013) are in degrees of pitch
per rad/s of *generator* speed error.  Check against the plant sensitivity
(Cp of eq. ``Equation_4_``, Table 4-4): dT_a/dbeta = -1.2e5 .. -3.7e5 N*m/deg
for v = 12..20 m/s at rated speed, so the proportional loop pole is
|dT_a/dbeta| * Kp * N_GB / J_tot = 0.8 .. 2.4 rad/s (J_tot = J_R + N_GB^2 J_G),
well inside the 11.1 rad/s pitch actuator.  Read as rad/(rad/s) the same
gains would put it at 45 .. 137 rad/s, far beyond the actuator and the 8 deg/s
rate limit; read per rad/s of rotor speed it would be 95x too slow.  The
preset file therefore states them in deg and :func:`load_pitch_params`
converts them once to rad/(rad/s).

Compiled core
-------------
Every law and the envelope are numba kernels over float64 arrays; the
:class:`PitchComponent` (the diagram's ``pitch_controller`` block) runs them
per sample, and :class:`PILaw` / :class:`PitchController` are thin wrappers
over the same kernels.  The parameters are declared once in
:mod:`windftc_control.schemas`.
"""
from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Protocol, Sequence, Tuple

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.config import ConfigError, Field, load_validated
from windftc_interfaces.contract import DEG, ESTIMATE_CHANNELS

from .schemas import LAW_GAINS, LAW_PARAMS, PITCH_ENVELOPE, PITCH_TURBINE_FACTS, law_fields, required_fields

#: Index of the generator speed estimate in ``ESTIMATE_CHANNELS``.
_I_OMEGA_G = [c.name for c in ESTIMATE_CHANNELS].index("omega_g")
assert [c.name for c in ESTIMATE_CHANNELS][:3] == ["beta1", "beta2", "beta3"] and _I_OMEGA_G == 4


class PitchLaw(Protocol):
    """What :class:`PitchController` needs from a pitch law."""

    def reset(self) -> None: ...

    def step(self, error: float) -> float: ...


class PitchLawUnavailable(ImportError):
    """A registered pitch law whose implementing module cannot be imported."""


# --------------------------------------------------------------------------- kernels
from .pitch_stage import (N_STATE, P_BETA_FINE, P_BETA_MAX, P_BETA_MIN, P_DELTA, P_DT,  # noqa: E402,F401
                          P_GAMMA, P_KD, P_KI, P_KP, P_MU, P_OMEGA_NOM, P_RATE, P_T_TRACK, P_TU_EM,
                          P_TU_FOPID, ST_HAS_PREV, ST_LAW, ST_PREV, ST_SAT, ST_STARTED,
                          pitch_envelope, pitch_seed, start_stage)


@njit(cache=True)
def pi_law_step(e, st, i, kp, ki, dt, u_min, u_max, t_track):
    """PI law of :class:`PILaw` on the integrator ``st[i]``; returns the clamped output."""
    tt = dt if t_track <= 0.0 else t_track
    ic = st[i] + ki * dt * e
    v = kp * e + ic
    u = u_max if v > u_max else (u_min if v < u_min else v)
    st[i] = ic + (dt / tt) * (u - v)
    return u


@njit(cache=True)
def pi_output(t, state, params, est, out):
    """``pitch_controller`` with the PI law: estimates -> cmd_pitch."""
    start_stage(state, params, est, True)
    e = est[4] - params[P_OMEGA_NOM]  # e = omega_g - omega_nom (stable sign)
    u = pi_law_step(e, state, ST_LAW, params[P_KP], params[P_KI], params[P_DT],
                    params[P_BETA_FINE], params[P_BETA_MAX], params[P_T_TRACK])
    u = pitch_envelope(u, state, params)
    out[0] = u
    out[1] = u
    out[2] = u


def _fopid_kernels():
    try:
        from . import fopid
    except ModuleNotFoundError as exc:  # pragma: no cover - module shipped
        raise PitchLawUnavailable("fractional pitch laws need module windftc_control.fopid") from exc
    return fopid


# --------------------------------------------------------------------------- PI


class PILaw:
    """Discrete PI pitch law with output limits and anti-windup (Table 4-5 row 1).

    Positional form with a backward-Euler integrator (sample time ``dt`` is
    explicit, the gains are continuous-time)::

        I_c = I + Ki*dt*e_k
        v   = Kp*e_k + I_c                     (unsaturated output)
        u_k = clamp(v, u_min, u_max)
        I   = I_c + (dt/Tt)*(u_k - v)          (back-calculation)

    For a constant error E from rest, ``u_k = Kp*E + Ki*dt*E*(k+1)`` until a
    limit is hit: a ramp of slope ``Ki*E`` per second offset by ``Kp*E``.
    With the tracking time ``Tt = dt`` (default) the back-calculation is
    exact clamping, ``I = u_k - Kp*e_k``, i.e. the incremental (velocity) form
    ``u_k = sat(u_{k-1} + Kp*(e_k - e_{k-1}) + Ki*dt*e_k)`` of the Odgaard
    benchmark: the output leaves a limit on the first sample the error
    changes sign.  ``Tt > dt`` gives the softer textbook back-calculation.
    The arithmetic is the compiled :func:`pi_law_step` the pitch component runs.

    Parameters
    ----------
    kp, ki : float
        Proportional [rad per rad/s] and integral [rad per rad] gains.
    dt : float
        Sample time [s].
    u_min, u_max : float
        Output limits [rad].
    t_track : float, optional
        Back-calculation tracking time [s], ``>= dt``; default ``dt``.
    """

    def __init__(self, kp: float, ki: float, dt: float, u_min: float, u_max: float,
                 t_track: Optional[float] = None):
        if dt <= 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if not u_min < u_max:
            raise ValueError(f"need u_min < u_max, got {u_min}, {u_max}")
        t_track = dt if t_track is None or t_track == 0.0 else float(t_track)
        if t_track < dt:
            raise ValueError(f"t_track must be >= dt ({dt}), got {t_track}")
        self.kp, self.ki, self.dt = float(kp), float(ki), float(dt)
        self.u_min, self.u_max = float(u_min), float(u_max)
        self.t_track = t_track
        self._st = np.zeros(1)
        self.reset()

    @property
    def integral(self) -> float:
        return float(self._st[0])

    @integral.setter
    def integral(self, value: float) -> None:
        self._st[0] = float(value)

    def reset(self) -> None:
        """Integrator at the lower limit (fine pitch): start in region II."""
        self.integral = self.u_min

    def set_output(self, u: float) -> None:
        """Bumpless start at output ``u`` for zero error (integrator = u)."""
        self.integral = min(max(float(u), self.u_min), self.u_max)

    def step(self, error: float) -> float:
        return pi_law_step(float(error), self._st, 0, self.kp, self.ki, self.dt,
                           self.u_min, self.u_max, self.t_track)


def make_pi(gains: Mapping[str, float], dt: float, u_min: float, u_max: float) -> PILaw:
    """Factory of the ``"pi"`` law; ``gains``: ``kp``, ``ki`` [SI], optional ``t_track`` [s]."""
    return PILaw(gains["kp"], gains["ki"], dt, u_min, u_max, gains.get("t_track"))


def _lazy_factory(module: str, attr: str) -> Callable[..., PitchLaw]:
    """Factory that imports ``module.attr`` only when a law is actually built."""

    def make(gains: Mapping[str, float], dt: float, u_min: float, u_max: float) -> PitchLaw:
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            raise PitchLawUnavailable(
                f"pitch law '{attr}' needs module {module}, which is not available") from exc
        fn = getattr(mod, attr, None)
        if fn is None:
            raise PitchLawUnavailable(f"{module} has no factory '{attr}(gains, dt, u_min, u_max)'")
        return fn(gains, dt, u_min, u_max)

    make.__name__ = attr
    make.__doc__ = f"Lazy factory of {module}.{attr}(gains, dt, u_min, u_max)."
    return make


#: name -> factory ``make(gains, dt, u_min, u_max) -> PitchLaw`` (stand-alone law objects).
PITCH_LAWS: Dict[str, Callable[..., PitchLaw]] = {
    "pi": make_pi,
    "fopid": _lazy_factory("windftc_control.fopid", "make_fopid"),
    "em_fopid": _lazy_factory("windftc_control.fopid", "make_em_fopid"),
}

#: SI keyword of each envelope parameter (file key ``beta_min_deg`` -> ``beta_min``).
_ENV_KW = {"dt": "dt", "omega_nom": "omega_nom", "beta_min_deg": "beta_min", "beta_max_deg": "beta_max",
           "beta_fine_deg": "beta_fine", "rate_max_deg_s": "rate_max"}


# -------------------------------------------------------------------- component


class PitchComponent(Component):
    """The ``pitch_controller`` block: estimates in, three equal pitch references out.

    ``arrays()`` (see :mod:`windftc_interfaces.component`):

    * ``pi``: ``(state, params)``
    * ``fopid``: ``(state, params, int_tab, int_mem, der_tab, der_mem)``
    * ``em_fopid``: ``(state, params, int_tab, int_mem, der_tab, der_mem, mem_w, u_mem)``

    ``state = [started, has_prev, prev, law, saturated]`` (``law``: the PI
    integrator or the FOPID output ``u``); ``params`` = ``SCHEMA.pack`` of the
    envelope followed by the law (SI); ``*_tab`` / ``*_mem``: constant table and
    state (ring buffer / Tustin sections) of the fractional integral and
    derivative (:mod:`windftc_control.fractional`); ``mem_w``: EM memory weights
    ``c_1..c_Upsilon``; ``u_mem``: past clamped outputs, newest first.

    On the first sample after :meth:`reset` the controller starts bumplessly:
    rate limiter (and PI integrator) at the measured mean pitch.

    Parameters
    ----------
    algorithm : {'pi', 'fopid', 'em_fopid'}
    law : mapping, optional
        Law parameters in SI (missing keys: the schema default).
    envelope : mapping, optional
        Envelope parameters in SI, keyed as :data:`~windftc_control.schemas.PITCH_ENVELOPE`.
    """

    NAME = "pitch_controller"
    INPUTS = ("estimates",)
    OUTPUTS = ("cmd_pitch",)

    def __init__(self, algorithm: str = "pi", law: Optional[Mapping[str, Any]] = None,
                 envelope: Optional[Mapping[str, Any]] = None):
        if algorithm not in LAW_PARAMS:
            raise ValueError(f"unknown pitch algorithm '{algorithm}' (known: {', '.join(LAW_PARAMS)})")
        self.algorithm = algorithm
        self.law_schema = LAW_PARAMS[algorithm]
        self.SCHEMA = PITCH_ENVELOPE + self.law_schema
        values = {**self.SCHEMA.to_si(self.SCHEMA.defaults()),
                  **{k: v for k, v in (envelope or {}).items() if v is not None},
                  **{k: v for k, v in (law or {}).items() if v is not None}}
        unknown = set(values) - set(self.SCHEMA)
        if unknown:
            raise ValueError(f"{algorithm}: unknown parameters {sorted(unknown)}")
        if not values["beta_min_deg"] <= values["beta_fine_deg"] < values["beta_max_deg"]:
            raise ValueError("need beta_min <= beta_fine < beta_max")
        if values["rate_max_deg_s"] <= 0.0 or values["dt"] <= 0.0:
            raise ValueError("rate_max and dt must be > 0")
        self._values = values
        self._state = np.zeros(N_STATE)
        self._params = self.SCHEMA.pack(values)
        if algorithm == "pi":
            if 0.0 < values["t_track"] < values["dt"]:
                raise ValueError(f"t_track must be >= dt ({values['dt']}), got {values['t_track']}")
            self._arrays: Tuple[np.ndarray, ...] = (self._state, self._params)
            self.output_kernel = pi_output
        else:
            fo = _fopid_kernels()
            opts = fo._options(values)
            integ, deriv = fo.term_operators(values["delta"], values["mu"], values["dt"], opts["method"],
                                             opts["memory"], opts["wb"], opts["wh"], opts["N"])
            tabs = []
            for op in (integ, deriv):
                tab, st = (op.tab, op.st) if op is not None else fo.none_tables(0.0)
                tabs += [tab.copy(), st.copy()]
            if algorithm == "fopid":
                self._arrays = (self._state, self._params, *tabs)
                self.output_kernel = fo.fopid_output
            else:
                mw = fo.em_weights(values["gamma"], values["upsilon"])
                self._arrays = (self._state, self._params, *tabs, mw, np.zeros(len(mw)))
                self.output_kernel = fo.em_fopid_output
        self.reset()

    def arrays(self) -> Tuple[np.ndarray, ...]:
        return self._arrays

    def reset(self) -> None:
        self._state[:] = 0.0
        for a in self._arrays[3::2]:  # operator memories (and the EM output memory)
            a[:] = 0.0

    def seed(self, beta0: Optional[float]) -> None:
        """Reset; start at pitch ``beta0`` [rad], or (``None``) with no rate-limiter history."""
        self.reset()
        if beta0 is None:
            self._state[ST_STARTED] = 1.0
        else:
            pitch_seed(self._state, self._params, float(beta0), self.algorithm == "pi")

    def set_param(self, name: str, value_si: float) -> None:
        """Change a live parameter (gains, limits) for the next step."""
        p = self.SCHEMA[name]
        if not p.live:
            raise ValueError(f"{name} is read-only: {p.read_only_reason}")
        super().set_param(name, value_si)
        self._values[name] = float(value_si)

    @property
    def gains(self) -> Dict[str, Any]:
        """The law's parameters in SI."""
        return {k: self._values[k] for k in self.law_schema}

    def selections(self) -> Dict[str, str]:
        """The law and its operator choices (string parameters of the law's schema)."""
        return {"algorithm": self.algorithm,
                **{k: str(self._values[k]) for k, p in self.law_schema.items() if p.kind == "str"}}

    def effective_params(self) -> Dict[str, Any]:
        """The parameters in effect, in file units (``algorithm``, envelope, ``gains``)."""
        v = {**self._values, **{n: self._params[i] for i, n in enumerate(self.SCHEMA.numeric)}}
        out: Dict[str, Any] = {"algorithm": self.algorithm}
        out.update({k: _plain(PITCH_ENVELOPE[k].from_si(v[k])) for k in PITCH_ENVELOPE})
        out["gains"] = {k: _plain(p.from_si(v[k]) if p.kind == "float" else
                                  (int(v[k]) if p.kind == "int" else v[k]))
                        for k, p in self.law_schema.items()}
        return out


def _plain(x):
    return float(x) if isinstance(x, (float, np.floating)) else x


# -------------------------------------------------------------------- controller


class PitchController:
    """Collective pitch controller: estimates in, three equal pitch references out.

    A thin wrapper over :class:`PitchComponent` (same kernels) with the
    tuple API; it does *not* start bumplessly by itself (use
    :meth:`reset` with ``beta0``).

    Parameters
    ----------
    algorithm : str
        Key of :data:`PITCH_LAWS`.
    gains : dict, optional
        Law gains in SI units (rad per rad/s of generator speed error); default
        the preset of ``algorithm`` in ``config/pitch_controller.yaml``.
    dt : float
        Sample time [s] (0.01 s benchmark rate).
    beta_min, beta_max : float
        Pitch angle envelope [rad] (Remark 4-2: -3..90 deg).
    rate_max : float
        Pitch rate limit [rad/s] (Remark 4-2: 8 deg/s).
    omega_nom : float
        Nominal generator speed [rad/s] (Table 4-4).
    beta_fine : float
        Fine pitch [rad]: the law's lower output limit.  Below rated speed the
        error is negative and the anti-windup parks the reference here (region
        II, MPPT at Cp_max, which Equation_4_ reaches at beta = 0), instead of
        at ``beta_min``.
    **law_kwargs
        Extra entries merged into ``gains`` (e.g. ``t_track=0.5``).

    Notes
    -----
    The speed error is ``e = omega_g - omega_nom`` (see the module docstring
    for why not the thesis' ``omega_nom - omega_g``).  The rate limit acts on
    the published reference after the law; the law's own limits are the angle
    limits, so the law cannot wind up against them.
    """

    def __init__(self, algorithm: str = "pi", gains: Optional[Mapping[str, float]] = None,
                 dt: float = 0.01, beta_min: float = -3.0 * DEG, beta_max: float = 90.0 * DEG,
                 rate_max: float = 8.0 * DEG, omega_nom: float = 162.0,
                 beta_fine: float = 0.0, **law_kwargs: float):
        if algorithm not in PITCH_LAWS:
            raise ValueError(f"unknown pitch algorithm '{algorithm}' (known: {', '.join(PITCH_LAWS)})")
        if algorithm != "pi":
            _fopid_kernels()
        if gains is None:
            gains = load_pitch_params(preset=algorithm)["gains"]
        self.algorithm = algorithm
        self.gains = {**dict(gains), **law_kwargs}
        self.dt = float(dt)
        self.beta_min, self.beta_max = float(beta_min), float(beta_max)
        self.beta_fine = float(beta_fine)
        self.rate_max = float(rate_max)
        self.omega_nom = float(omega_nom)
        env = dict(dt=self.dt, omega_nom=self.omega_nom, beta_min_deg=self.beta_min,
                   beta_max_deg=self.beta_max, beta_fine_deg=self.beta_fine, rate_max_deg_s=self.rate_max)
        self.component = PitchComponent(algorithm, self.gains, env)
        self._est = np.zeros(len(ESTIMATE_CHANNELS))
        self._out = np.zeros(3)
        self.reset()

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> "PitchController":
        """Build from the dict returned by :func:`load_pitch_params`."""
        keys = ("dt", "beta_min", "beta_max", "rate_max", "omega_nom", "beta_fine")
        return cls(params["algorithm"], params["gains"], **{k: params[k] for k in keys})

    @classmethod
    def from_config(cls, path: str | Path | None = None, preset: str = "pi") -> "PitchController":
        return cls.from_params(load_pitch_params(path, preset))

    def reset(self, beta0: Optional[float] = None) -> None:
        """Reset the law; ``beta0`` [rad] (e.g. the plant's initial pitch) seeds the
        rate limiter and, for the PI law, its integrator."""
        self.component.seed(beta0)

    def error(self, estimates: Sequence[float]) -> float:
        """Speed error ``omega_g - omega_nom`` [rad/s] (positive = over-speed)."""
        return estimates[_I_OMEGA_G] - self.omega_nom

    def step(self, estimates: Sequence[float]) -> Tuple[float, float, float]:
        """``ESTIMATE_CHANNELS`` tuple in, ``PITCH_CMD_CHANNELS`` tuple out [rad]."""
        self._est[:] = estimates
        c = self.component
        c.output_kernel(0.0, *c.arrays(), self._est, self._out)
        u = float(self._out[0])
        return (u, u, u)


# ---------------------------------------------------------------------- config

#: Validation of ``config/pitch_controller.yaml`` (file units), from the one schema of
#: each parameter (:mod:`windftc_control.schemas`).
PITCH_SCHEMA: Dict[str, Field] = {
    # the turbine facts and dt are optional here: the scenario's turbine file and dt give them
    **required_fields(PITCH_ENVELOPE, [n for n in PITCH_ENVELOPE if n not in PITCH_TURBINE_FACTS
                                       and n != "dt"]),
    "gain_unit": Field(kind="str", required=False, default="deg", choices=("deg",),
                       doc="unit of kp/ki/kd in this file: deg of pitch per rad/s of generator "
                           "speed error (the schema's file_unit)"),
    # optional: a law without a preset runs with its schema defaults, Table 4-5 (l.2256),
    # whose one home is windftc_control.schemas; a preset here (windftc tune writes one) wins
    "presets": Field(kind="dict", required=False, default={}, schema={
        name: Field(kind="dict", required=False, schema=law_fields(name, required=True))
        for name in LAW_PARAMS
    }, doc="per-law gains overriding Table 4-5"),
}


def default_config_path() -> Path:
    """``share/windftc_control/config/pitch_controller.yaml`` (or the source tree)."""
    from windftc_interfaces.paths import config_path

    return config_path("windftc_control", "pitch_controller.yaml")


def load_pitch_file(path: str | Path | None = None) -> Dict[str, Any]:
    """The validated pitch controller file, in file units."""
    path = default_config_path() if path is None else Path(path)
    cfg = load_validated(path, PITCH_SCHEMA)
    if not cfg["beta_min_deg"] <= cfg["beta_fine_deg"] < cfg["beta_max_deg"]:
        raise ConfigError(path, "beta_fine_deg", "need beta_min_deg <= beta_fine_deg < beta_max_deg")
    cfg["_path"] = path
    return cfg


def file_preset(cfg: Mapping[str, Any], preset: str) -> Dict[str, Any]:
    """One preset of a validated file (file units, given keys only).

    A law the file gives no preset for runs with its schema defaults: the gains of
    Table 4-5 (l.2256), said once in :mod:`windftc_control.schemas`.
    """
    path = cfg.get("_path")
    if preset not in LAW_PARAMS:
        raise ConfigError(path, f"presets.{preset}", f"unknown preset (known: {', '.join(LAW_PARAMS)})")
    raw = (cfg.get("presets") or {}).get(preset)
    if raw is None:
        return {k: LAW_PARAMS[preset][k].default for k in LAW_GAINS[preset]}
    return {k: v for k, v in raw.items() if v is not None}


def load_pitch_params(path: str | Path | None = None, preset: str = "pi") -> Dict[str, Any]:
    """Load and validate the pitch controller file; return one preset in SI units.

    Returns
    -------
    dict
        ``algorithm``, ``gains`` (kp, ki, kd in rad per rad/s; delta, mu, gamma,
        upsilon as given; the keys of :mod:`windftc_control.fopid`),
        ``dt`` [s], ``omega_nom`` [rad/s], ``beta_min``, ``beta_max``,
        ``beta_fine`` [rad], ``rate_max`` [rad/s].

    Raises
    ------
    ConfigError
        Naming the file and the dotted key of the first problem.
    """
    cfg = load_pitch_file(path)
    gains = LAW_PARAMS[preset].to_si(file_preset(cfg, preset)) if preset in LAW_PARAMS else \
        file_preset(cfg, preset)
    env = PITCH_ENVELOPE.to_si({k: cfg[k] for k in PITCH_ENVELOPE})
    return {"algorithm": preset, "gains": gains, **{_ENV_KW[k]: v for k, v in env.items()}}


def envelope_file_values(cfg: Mapping[str, Any]) -> Dict[str, Any]:
    """The envelope entries of a validated file (file units)."""
    return {k: cfg[k] for k in PITCH_ENVELOPE}


__all__ = [
    "PITCH_LAWS", "PITCH_SCHEMA", "PILaw", "PitchComponent", "PitchController", "PitchLaw",
    "PitchLawUnavailable", "default_config_path", "load_pitch_params", "load_pitch_file",
    "file_preset", "make_pi", "pi_output", "pi_law_step", "pitch_envelope", "pitch_seed",
]
