"""The 4.8 MW benchmark turbine: aerodynamics, 3 pitch actuators, drivetrain,
converter, sensors and the effective wind composed into one stepped plant.

Integration scheme (see also docs/seed-notes.md)
-------------------------------------------------
One call of :meth:`BenchmarkTurbine.step` advances exactly ``dt`` (0.01 s, the
benchmark sample time) with the commands held (ZOH), in ``substeps`` equal
steps of ``h = dt/substeps`` (default 1):

* converter (eq. ``GrindEQ__4-9_``): exact exponential solution, so its 20 ms
  lag imposes no step-size limit (explicit RK4 would need h < 0.0557 s);
* pitch actuators (eq. ``GrindEQ__4-6_``): RK4 with rate/angle saturation that
  can never be exceeded (:mod:`windftc_plant.pitch`); omega_n h = 0.11;
* drivetrain (eq. ``GrindEQ__4-7_``) + rotor azimuth: RK4 whose stages use the
  pitch/converter values at the same stage times, i.e. one RK4 of the whole
  coupled system (pitch and converter do not depend on the drivetrain).  The
  torsional mode (28.16 rad/s) has omega h = 0.28, well inside RK4's
  imaginary-axis stability bound 2.83; RK4's numerical damping there is
  |R| - 1 ~ -(omega h)^6/144 = -3.4e-6 per step, i.e. 3.4e-4 1/s, a few times
  the (tiny) physical shaft damping zeta omega = 1.1e-4 1/s: use
  ``substeps=2`` (1e-5 1/s) when the shaft mode itself is studied.

The aerodynamic torque at the state reached by a step is evaluated once; it
is the first RK4 stage of the next step and the ``tau_aero`` truth channel.

Compiled core: the step is :func:`windftc_plant.kernel.advance`, a numba
function over array state (no ``fastmath``, fixed evaluation order: the same
seed, wind and commands give bit-identical outputs in a node and in-process).
:class:`TurbineComponent` is the plant as a
:class:`~windftc_interfaces.component.Component`; :class:`BenchmarkTurbine` is
the tuple API over the same arrays.
"""
from __future__ import annotations

import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from windftc_interfaces.component import Component, port

from . import kernel as K
from .aero import Aerodynamics
from .converter import GeneratorConverter
from .drivetrain import TwoMassDrivetrain
from .kernel import PLANT_SCHEMA
from .params import REALISATIONS, TurbineParams
from .pitch import PitchActuator
from .sensors import noise_table
from .wind import WindField

_TWO_PI = 2.0 * math.pi


# ============================================================ operating points


def _balance_torque(p: TurbineParams, aero: Aerodynamics, omega_r: float, v: float,
                    beta: float) -> Tuple[float, float]:
    """Generator torque that holds ``omega_r`` at pitch ``beta`` (and T_a)."""
    t_a = aero.torque(omega_r, v, beta, beta, beta)[0]
    omega_g = p.N_gb * omega_r
    return p.eta_dt / p.N_gb * (t_a - p.B_r * omega_r) - p.B_g * omega_g, t_a


def _k_opt_equilibrium(p: TurbineParams, aero: Aerodynamics, v: float, k_opt: float) -> float | None:
    """omega_r at which T_g = k_opt omega_g^2 balances the plant at beta = 0 (None: no root).

    The balance ``eta_dt/N (T_a - B_r w) - B_g N w - k_opt (N w)^2`` is positive
    at low speed (large Cp/lambda, small demanded torque) and negative above the
    equilibrium; bisection on [0.55, 1.1] x lambda_opt v / R (below that the Cp fit
    falls to zero and the balance turns negative again).
    """
    def bal(w):
        ta = aero.torque(w, v, 0.0, 0.0, 0.0)[0]
        return p.eta_dt / p.N_gb * (ta - p.B_r * w) - p.B_g * p.N_gb * w - k_opt * (p.N_gb * w) ** 2

    w_opt = p.lambda_opt * v / p.radius
    lo, hi = 0.55 * w_opt, 1.1 * w_opt
    if not (bal(lo) > 0.0 > bal(hi)):
        return None
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if bal(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def operating_point(p: TurbineParams, v: float, aero: Aerodynamics | None = None,
                    k_opt: float | None = None) -> Dict[str, float]:
    """Steady state of the plant at effective wind ``v`` (m/s).

    Region II: omega_r = lambda_opt v / R (capped at omega_nom/N), beta = 0
    and the generator torque that balances the aerodynamic torque; with
    ``k_opt`` given, instead the equilibrium of the closed loop under the
    region-II law T_g = k_opt omega_g^2 (which the benchmark's friction puts
    below lambda_opt: lambda ~ 7.05), so a run starts where the K_opt law
    holds it and opens with no transient.  Region III
    (that torque would exceed the rated T_g = P_r/(eta_g omega_nom)): rated
    speed and torque, pitch solved (bisection) so that the torques balance.

    Returns
    -------
    dict
        region (2 or 3), omega_r, omega_g, theta, beta, tau_g, tau_aero, p_g.
    """
    aero = aero or Aerodynamics(p.radius, p.air_density, p.cp_coefficients)
    w_nom = p.omega_r_nom
    w = p.lambda_opt * v / p.radius
    if k_opt is not None:
        w_eq = _k_opt_equilibrium(p, aero, v, k_opt)
        w = w if w_eq is None else w_eq
    w = min(w, w_nom)
    beta, region = 0.0, 2
    tau_g, t_a = _balance_torque(p, aero, w, v, 0.0)
    if tau_g > p.tau_g_rated:
        region, w, tau_g = 3, w_nom, p.tau_g_rated
        # Aerodynamic torque needed at rated speed and torque.
        need = p.N_gb / p.eta_dt * (p.B_g * p.N_gb * w + tau_g) + p.B_r * w
        lo, hi = 0.0, p.beta_max
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if aero.torque(w, v, mid, mid, mid)[0] > need:
                lo = mid
            else:
                hi = mid
        beta = 0.5 * (lo + hi)
        t_a = aero.torque(w, v, beta, beta, beta)[0]
    theta = (t_a - p.B_r * w) / p.K_ls
    omega_g = p.N_gb * w
    return dict(region=region, omega_r=w, omega_g=omega_g, theta=theta, beta=beta,
                tau_g=tau_g, tau_aero=t_a, p_g=p.eta_g * tau_g * omega_g)


def rated_wind_speed(p: TurbineParams) -> float:
    """Effective wind (m/s) at which region III starts (rated speed, beta = 0, rated T_g)."""
    aero = Aerodynamics(p.radius, p.air_density, p.cp_coefficients)
    lo, hi = 3.0, 30.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if _balance_torque(p, aero, p.omega_r_nom, mid, 0.0)[0] > p.tau_g_rated:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


# ============================================================ the component

#: Samples of table kept beyond the requested ones when the tables grow on demand.
GROW = 4096


class TurbineComponent(Component):
    """The benchmark turbine as a compiled component (plant of the ``ch4`` diagram).

    ``arrays() = (state, params, noise, hub, shear)`` (layouts in
    :mod:`windftc_plant.kernel`); ``output_kernel(t, *arrays, out_sensors_raw,
    out_truth)`` and ``update_kernel(t, *arrays, cmd_pitch, cmd_torque,
    plant_params)``.  The tables cover samples ``0 .. n_samples-1``; the
    kernels raise ``IndexError`` past them: :meth:`extend` grows them (values
    unchanged, new arrays: fetch :meth:`arrays` again afterwards).

    Parameters
    ----------
    params : TurbineParams
    wind : WindField
        Its shear/tower-shadow geometry is rebuilt from ``params``.
    seed : int
        Seed of the sensor noise (PCG64, the stream of :class:`~.sensors.SensorSuite`).
    dt : float
        Step (s).
    substeps : int
        Internal integration steps per ``dt``.
    n_samples : int
        Initial table length (samples ``t_0 .. t_{n-1}``).
    t0 : float
        Start time of :meth:`reset`.
    """

    NAME = "plant"
    INPUTS = ()
    OUTPUTS = ("sensors_raw", "truth")
    UPDATE_INPUTS = ("cmd_pitch", "cmd_torque", "plant_params")
    SCHEMA = PLANT_SCHEMA
    output_kernel = staticmethod(K.plant_output)
    update_kernel = staticmethod(K.plant_update)

    def __init__(self, params: TurbineParams, wind: WindField, seed: int = 0,
                 dt: float = 0.01, substeps: int = 1, n_samples: int = GROW, t0: float = 0.0):
        if dt <= 0.0 or substeps < 1:
            raise ValueError("need dt > 0 and substeps >= 1")
        self.turbine_params = p = params
        self.wind = wind.with_geometry(p.radius, p.hub_height, p.tower_radius, p.tower_distance)
        self.seed = int(seed)
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.aero = Aerodynamics(p.radius, p.air_density, p.cp_coefficients)
        self._mean_factor = self.wind.mean_factor()
        self._params = PLANT_SCHEMA.pack({**p.si_values(), "dt": self.dt,
                                          "substeps": self.substeps,
                                          "pitch_benchmark": REALISATIONS.index(p.pitch_realisation)})
        self._state = np.zeros(K.N_STATE)
        self._shear = self.wind.shear_table
        self._gen = np.random.default_rng(self.seed)
        self._noise = noise_table(self._gen, 0)
        self._rows = 0
        self.t0 = float(t0)
        self._hub_t0 = self.t0
        self._hub = self.wind.hub_table(self.t0, self.dt, self.substeps, 0, 0)
        self.extend(max(int(n_samples), 2))
        self.reset(self.t0)

    # ------------------------------------------------------------ protocol
    def arrays(self) -> Tuple[np.ndarray, ...]:
        return (self._state, self._params, self._noise, self._hub, self._shear)

    def reset(self, t0: Optional[float] = None) -> None:
        """Operating point of the (azimuth-averaged) wind at ``t0`` (default: the last t0).

        Nominal actuator dynamics and friction; sample counter 0, so the noise
        stream restarts from the seed.  Arrays are rewritten in place.
        """
        if t0 is not None:
            self.t0 = float(t0)
        if self.t0 != self._hub_t0:  # the hub table depends on t0: recompute in place
            self._hub[...] = self.wind.hub_table(self.t0, self.dt, self.substeps, 0,
                                                 self._hub.shape[0])
            self._hub_t0 = self.t0
        p = self.turbine_params
        # the closed-loop equilibrium of the benchmark's K_opt law (Table 4-4) in region II
        op = operating_point(p, self.wind.hub(self.t0) * self._mean_factor, self.aero,
                             k_opt=p.k_opt_table)
        self.operating_point = op
        s = self._state
        s[:] = 0.0
        s[K.S_T0] = self.t0
        s[K.S_BETA:K.S_BETA + 3] = min(max(op["beta"], p.beta_min), p.beta_max)
        s[K.S_TAU_G] = op["tau_g"]
        s[K.S_OMEGA_R], s[K.S_OMEGA_G], s[K.S_THETA] = op["omega_r"], op["omega_g"], op["theta"]
        s[K.S_OMEGA_N:K.S_OMEGA_N + 3] = p.omega_n
        s[K.S_ZETA:K.S_ZETA + 3] = p.zeta
        s[K.S_FRICTION] = 1.0
        s[K.S_ETA_FACTOR] = 1.0
        K.refresh(s, self._params, self._hub, self._shear)

    def selections(self):
        """The pitch model's realisation (``pitch.realisation`` of the turbine file)."""
        return {"realisation": self.turbine_params.pitch_realisation}

    # ------------------------------------------------------------ tables
    @property
    def n_samples(self) -> int:
        """Samples the tables cover (outputs of ``t_0 .. t_{n-1}``, updates to ``t_{n-1}``)."""
        return self._rows

    def extend(self, n_samples: int) -> None:
        """Grow the noise and hub-wind tables to cover ``n_samples`` samples.

        Values already there are unchanged and the new rows are those a
        longer table would have had from the start (the noise continues the
        seeded stream, the hub wind is a function of t_k only).  The arrays
        are replaced: re-fetch :meth:`arrays`.
        """
        have = self.n_samples
        n = int(n_samples)
        if n <= have:
            return
        self._noise = np.concatenate([self._noise, noise_table(self._gen, n - have)])
        self._hub = np.concatenate([self._hub, self.wind.hub_table(
            self._hub_t0, self.dt, self.substeps, have, n)])
        self._rows = n

    def ensure(self, k: int) -> None:
        """Make sure sample ``k`` and the update from it are covered (grows by :data:`GROW`)."""
        if k + 1 >= self._rows:
            self.extend(k + 2 + GROW)

    # ------------------------------------------------------------ conveniences
    @property
    def state(self) -> np.ndarray:
        return self._state

    @property
    def k(self) -> int:
        return int(self._state[K.S_K])

    @property
    def t(self) -> float:
        """Time of the current sample, ``t0 + k dt``."""
        return self.t0 + int(self._state[K.S_K]) * self.dt

    def plant_params(self) -> np.ndarray:
        """The plant parameters in force (``plant_params`` channel order), a copy."""
        return self._state[K.S_OMEGA_N:K.S_ETA_FACTOR + 1].copy()

    def hold_inputs(self):
        """Update inputs that keep the present pitch, torque and dynamics (``UPDATE_INPUTS`` order)."""
        s = self._state
        return (s[K.S_BETA:K.S_BETA + 3].copy(), s[K.S_TAU_G:K.S_TAU_G + 1].copy(),
                self.plant_params())

    def advance(self, r1: float, r2: float, r3: float, tau_ref: float) -> None:
        """Integrate one step with the pitch dynamics/friction in the state (grows the tables)."""
        s = self._state
        if int(s[K.S_K]) + 1 >= self._rows:
            self.ensure(int(s[K.S_K]))
        K.advance(s, self._params, self._hub, self._shear, r1, r2, r3, tau_ref)

    def refresh(self) -> None:
        """Recompute the cached aerodynamics after the state was written."""
        self.ensure(self.k)
        K.refresh(self._state, self._params, self._hub, self._shear)


# ============================================================ the tuple API


class BenchmarkTurbine:
    """The 4.8 MW benchmark wind turbine plant (thesis section 4.2.1).

    A thin wrapper of :class:`TurbineComponent` with the tuple API
    (``measure()``, ``truth()``, ``step(beta_ref, tau_g_ref)``).

    Parameters
    ----------
    params : TurbineParams
    wind : WindField
        Its shear/tower-shadow geometry is rebuilt from ``params``.
    seed : int
        Seed of the sensor noise.
    dt : float
        Step of :meth:`step` (s).
    substeps : int
        Internal integration steps per ``dt``.
    component : TurbineComponent, optional
        Wrap this component instead of building one.
    """

    def __init__(self, params: TurbineParams, wind: WindField, seed: int = 0,
                 dt: float = 0.01, substeps: int = 1,
                 component: Optional[TurbineComponent] = None):
        self.component = c = component or TurbineComponent(params, wind, seed, dt, substeps)
        self.params = p = c.turbine_params
        self.wind = c.wind
        self.seed, self.dt, self.substeps = c.seed, c.dt, c.substeps
        self.aero = c.aero
        self._pitch = tuple(PitchActuator(p.omega_n, p.zeta, p.beta_min, p.beta_max,
                                          p.beta_rate_max, p.pitch_realisation) for _ in range(3))
        self._converter = GeneratorConverter(p.alpha_gc, p.eta_g)
        self._drivetrain = TwoMassDrivetrain.from_params(p)
        self._raw, self._tru = port("sensors_raw"), port("truth")
        self._out_key = None
        self._meas: Tuple[float, ...] = ()
        self._truth: Tuple[float, ...] = ()
        self._ver = 0
        self._pp = None
        self.reset()

    # ------------------------------------------------------------ state
    def reset(self, t0: float = 0.0) -> None:
        """Start at the operating point for the (azimuth-averaged) wind at ``t0``.

        Nominal actuator dynamics and friction are restored and the sensor
        noise stream restarts from the seed.
        """
        self.component.reset(t0)
        self._ver += 1
        self._pp = None

    @property
    def operating_point(self) -> Dict[str, float]:
        return self.component.operating_point

    @property
    def t0(self) -> float:
        return self.component.t0

    @property
    def k(self) -> int:
        return self.component.k

    @property
    def t(self) -> float:
        return self.component.t

    @property
    def psi(self) -> float:
        return float(self.component.state[K.S_PSI])

    def state(self) -> Dict[str, object]:
        """Complete dynamic state (for tests and checkpoints)."""
        s = self.component.state.tolist()

        def three(i):
            return s[i:i + 3]
        return dict(
            t0=self.t0, k=int(s[K.S_K]), psi=s[K.S_PSI],
            beta=three(K.S_BETA), beta_dot=three(K.S_BETA_DOT),
            omega_n=three(K.S_OMEGA_N), zeta=three(K.S_ZETA),
            tau_g=s[K.S_TAU_G], omega_r=s[K.S_OMEGA_R], omega_g=s[K.S_OMEGA_G],
            theta=s[K.S_THETA], friction_factor=s[K.S_FRICTION],
        )

    def set_state(self, s: Dict[str, object]) -> None:
        """Restore a :meth:`state` (missing keys keep their current value).

        The sensor noise of a sample is a function of the seed and ``k``, so
        no noise-generator state is needed.
        """
        cur = self.state()
        cur.update(s)
        c = self.component
        if float(cur["t0"]) != c.t0:
            c.t0 = float(cur["t0"])
            c.reset()  # rebuilds the hub table for t0; the state is written below
        for i in range(3):
            if not (float(cur["omega_n"][i]) > 0.0 and float(cur["zeta"][i]) > 0.0):
                raise ValueError("omega_n and zeta must be > 0")
        if not float(cur["friction_factor"]) > 0.0:
            raise ValueError("friction factor must be > 0")
        st = c.state
        st[K.S_K] = int(cur["k"])
        st[K.S_PSI] = float(cur["psi"])
        for i in range(3):
            st[K.S_OMEGA_N + i] = float(cur["omega_n"][i])
            st[K.S_ZETA + i] = float(cur["zeta"][i])
            st[K.S_BETA + i] = float(cur["beta"][i])
            st[K.S_BETA_DOT + i] = float(cur["beta_dot"][i])
        st[K.S_TAU_G] = float(cur["tau_g"])
        st[K.S_OMEGA_R], st[K.S_OMEGA_G] = float(cur["omega_r"]), float(cur["omega_g"])
        st[K.S_THETA] = float(cur["theta"])
        st[K.S_FRICTION] = float(cur["friction_factor"])
        c.refresh()
        self._ver += 1
        self._pp = None

    # ------------------------------------------------------------ inputs
    def apply_params(self, plant_params: Sequence[float]) -> None:
        """Set fault parameters, ``PLANT_PARAM_CHANNELS`` order: omega_n1..3, zeta1..3,
        friction_factor[, tau_g_offset (N m, default 0)[, eta_dt_factor (default 1)]]."""
        pp = tuple(plant_params)
        if pp == self._pp:
            return
        pp = tuple(float(x) for x in pp)
        if len(pp) == 7:
            pp = pp + (0.0,)
        if len(pp) == 8:
            pp = pp + (1.0,)
        if len(pp) != K.N_PLANT_PARAMS:
            raise ValueError(f"expected {K.N_PLANT_PARAMS} plant parameters, got {len(pp)}")
        if not all(x > 0.0 for x in pp[:7]):
            raise ValueError(f"omega_n, zeta and friction factor must be > 0, got {pp}")
        c = self.component
        if K.set_plant_params(c.state, c.arrays()[1], np.asarray(pp, dtype=np.float64)):
            c.refresh()
            self._ver += 1
        self._pp = pp

    # ------------------------------------------------------------ dynamics
    def step(self, beta_ref: Sequence[float], tau_g_ref: float) -> None:
        """Advance exactly ``dt`` with the commands held (ZOH)."""
        r1, r2, r3 = beta_ref
        self.component.advance(float(r1), float(r2), float(r3), float(tau_g_ref))

    # ------------------------------------------------------------ outputs
    def _outputs(self) -> None:
        key = (self.component.k, self._ver)
        if key != self._out_key:
            c = self.component
            c.ensure(c.k)
            K.plant_output(c.t, *c.arrays(), self._raw, self._tru)
            self._meas = tuple(self._raw.tolist())
            self._truth = tuple(self._tru.tolist())
            self._out_key = key

    def measure(self) -> Tuple[float, ...]:
        """Noisy duplicated sensors, ``SENSOR_CHANNELS`` order.

        The noise of sample ``k`` is row ``k`` of the seeded stream (the same
        tuple is returned until the next step).
        """
        self._outputs()
        return self._meas

    def truth(self) -> Tuple[float, ...]:
        """Ground truth, ``TRUTH_CHANNELS`` order."""
        self._outputs()
        return self._truth

    @property
    def power(self) -> float:
        """Electrical power P_g (W)."""
        s = self.component.state
        return self.params.eta_g * float(s[K.S_TAU_G] + s[K.S_TAU_OFFSET]) * float(s[K.S_OMEGA_G])

    # ------------------------------------------------------------ views
    @property
    def pitch(self) -> Tuple[PitchActuator, PitchActuator, PitchActuator]:
        """The three actuators, synced from the state (read-only views: use set_state)."""
        s = self.component.state
        for i, a in enumerate(self._pitch):
            a.set_dynamics(float(s[K.S_OMEGA_N + i]), float(s[K.S_ZETA + i]))
            a.beta, a.beta_dot = float(s[K.S_BETA + i]), float(s[K.S_BETA_DOT + i])
        return self._pitch

    @property
    def converter(self) -> GeneratorConverter:
        """The converter, synced from the state (read-only view)."""
        self._converter.tau_g = float(self.component.state[K.S_TAU_G])
        return self._converter

    @property
    def drivetrain(self) -> TwoMassDrivetrain:
        """The drivetrain, synced from the state (read-only view)."""
        s = self.component.state
        d = self._drivetrain
        d.set_friction_factor(float(s[K.S_FRICTION]))
        d.omega_r, d.omega_g, d.theta = (float(s[K.S_OMEGA_R]), float(s[K.S_OMEGA_G]),
                                         float(s[K.S_THETA]))
        return d
