"""The compiled plant core: kernel == stand-alone classes, component == tuple API, tables."""
import math
import random

import numpy as np
import pytest

from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.component import Component, as_array
from windftc_plant import kernel as K
from windftc_plant.aero import Aerodynamics, cp_blade, rotor_torque, torque_constant
from windftc_plant.converter import GeneratorConverter, converter_decay, converter_step
from windftc_plant.drivetrain import TwoMassDrivetrain, drivetrain_derivatives, drivetrain_rk4
from windftc_plant.factory import build_plant, plant_component
from windftc_plant.params import SCHEMA, TURBINE_SCHEMA, TurbineParams
from windftc_plant.pitch import N_ZOH, PitchActuator, pitch_rk4, pitch_step, zoh_load
from windftc_plant.sensors import BLOCK, SensorSuite, noise_table
from windftc_plant.turbine import BenchmarkTurbine, TurbineComponent
from windftc_plant.wind import (ConstantHubWind, ProfileHubWind, ShearTowerShadow,
                                StochasticHubWind, WindField, factor_lookup, shear_tower_factor,
                                smooth_knots, THESIS_MEAN_KNOTS)

DEG = math.pi / 180
PROFILE = {"profile": "thesis_ch4_4400s.csv"}


# ----------------------------------------------------------------- reference
class ClassTurbine:
    """The turbine step written with the stand-alone classes (the pre-numba algorithm)."""

    def __init__(self, p, wind, dt=0.01, substeps=1):
        self.p, self.dt, self.n = p, dt, substeps
        self.wind = wind.with_geometry(p.radius, p.hub_height, p.tower_radius, p.tower_distance)
        self.aero = Aerodynamics(p.radius, p.air_density, p.cp_coefficients)
        self.pitch = [PitchActuator(p.omega_n, p.zeta, p.beta_min, p.beta_max, p.beta_rate_max)
                      for _ in range(3)]
        self.conv = GeneratorConverter(p.alpha_gc, p.eta_g)
        self.dtr = TwoMassDrivetrain.from_params(p)

    def load(self, st):  # from a BenchmarkTurbine.state() dict
        self.t0, self.k, self.psi = st["t0"], st["k"], st["psi"]
        for i, a in enumerate(self.pitch):
            a.set_dynamics(st["omega_n"][i], st["zeta"][i])
            a.beta, a.beta_dot = st["beta"][i], st["beta_dot"][i]
        self.conv.tau_g = st["tau_g"]
        d = self.dtr
        d.omega_r, d.omega_g, d.theta = st["omega_r"], st["omega_g"], st["theta"]
        d.set_friction_factor(st["friction_factor"])
        self.t = self.t0 + self.k * self.dt
        self.ta = self._aero()

    def _aero(self):
        v_w = self.wind.hub(self.t) * self.wind.factor(self.psi)
        b = self.pitch
        return self.aero.torque(self.dtr.omega_r, v_w, b[0].beta, b[1].beta, b[2].beta)[0]

    def step(self, refs, tau_ref):
        n, h = self.n, self.dt / self.n
        hh, h6 = 0.5 * h, h / 6.0
        dtr, f, hub, tq = self.dtr, self.wind.factor, self.wind.hub, self.aero.torque
        base = self.t0 + self.k * self.dt
        for j in range(n):
            t = base + j * h
            for a, r in zip(self.pitch, refs):
                a.step(r, h)
            s1, s2, s3 = (a.stage_beta for a in self.pitch)
            self.conv.step(tau_ref, h)
            tgs = self.conv.stage_tau
            w0, g0, th0, ps0 = dtr.omega_r, dtr.omega_g, dtr.theta, self.psi
            vm, ve = hub(t + hh), hub(t + h)
            a1 = dtr.derivatives(w0, g0, th0, self.ta, tgs[0])
            w2, ps = w0 + hh * a1[0], ps0 + hh * w0
            a2 = dtr.derivatives(w2, g0 + hh * a1[1], th0 + hh * a1[2],
                                 tq(w2, vm * f(ps), s1[1], s2[1], s3[1])[0], tgs[1])
            w3, ps = w0 + hh * a2[0], ps0 + hh * w2
            a3 = dtr.derivatives(w3, g0 + hh * a2[1], th0 + hh * a2[2],
                                 tq(w3, vm * f(ps), s1[2], s2[2], s3[2])[0], tgs[2])
            w4, ps = w0 + h * a3[0], ps0 + h * w3
            a4 = dtr.derivatives(w4, g0 + h * a3[1], th0 + h * a3[2],
                                 tq(w4, ve * f(ps), s1[3], s2[3], s3[3])[0], tgs[3])
            dtr.omega_r = w0 + h6 * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0])
            dtr.omega_g = g0 + h6 * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1])
            dtr.theta = th0 + h6 * (a1[2] + 2.0 * a2[2] + 2.0 * a3[2] + a4[2])
            ps = ps0 + h6 * (w0 + 2.0 * w2 + 2.0 * w3 + w4)
            if ps >= 2 * math.pi or ps < 0.0:
                ps = math.fmod(ps, 2 * math.pi)
                ps = ps + 2 * math.pi if ps < 0.0 else ps
            self.psi = ps
            self.t = t + h
            self.ta = self._aero()
        self.k += 1
        self.t = self.t0 + self.k * self.dt
        self.ta = self._aero()

    def values(self):
        d, b = self.dtr, self.pitch
        return ([a.beta for a in b] + [a.beta_dot for a in b]
                + [d.omega_r, d.omega_g, d.theta, self.conv.tau_g, self.psi, self.ta])


def _kernel_values(tb):
    tr = tb.truth()
    return list(tr[0:9]) + [tr[9], tb.psi, tr[11]]


@pytest.mark.parametrize("spec, substeps", [(PROFILE, 1), ({"model": {"mean": 13.0, "seed": 4}}, 2),
                                            ({"constant": 11.0}, 3)])
def test_kernel_step_equals_the_classes_on_random_states(params, spec, substeps):
    rng = random.Random(7)
    wind = WindField.from_spec(spec, params)
    tb = BenchmarkTurbine(params, wind, substeps=substeps)
    ref = ClassTurbine(params, wind, substeps=substeps)
    lo, hi, r = params.beta_min, params.beta_max, params.beta_rate_max
    for trial in range(40):
        tb.reset(rng.uniform(0.0, 4000.0))
        st = tb.state()
        st.update(
            k=rng.randrange(0, 500), psi=rng.uniform(0, 2 * math.pi),
            beta=[rng.choice([lo, hi, rng.uniform(lo, hi)]) for _ in range(3)],
            beta_dot=[rng.uniform(-1.5 * r, 1.5 * r) for _ in range(3)],
            omega_n=[rng.uniform(2.0, 15.0) for _ in range(3)],
            zeta=[rng.uniform(0.2, 1.5) for _ in range(3)],
            tau_g=rng.uniform(0.0, 5e4), omega_r=rng.uniform(0.2, 2.5),
            theta=rng.uniform(-1e-3, 2e-3), friction_factor=rng.uniform(0.5, 3.0))
        st["omega_g"] = st["omega_r"] * params.N_gb * rng.uniform(0.98, 1.02)
        if trial % 5 == 0:
            st["beta"] = [st["beta"][0]] * 3
        tb.set_state(st)
        ref.load(tb.state())
        assert _kernel_values(tb) == ref.values()
        for _ in range(5):
            refs = [rng.uniform(lo - 0.1, hi + 0.1) for _ in range(3)]
            if rng.random() < 0.3:
                refs = [refs[0]] * 3
            tau = rng.uniform(0.0, 6e4)
            tb.step(refs, tau)
            ref.step(refs, tau)
            assert _kernel_values(tb) == ref.values()


def test_compiled_equations_equal_their_python_source():
    """numba without fastmath == the interpreted function, bit for bit (libm, pow, order)."""
    rng = np.random.default_rng(3)
    c = np.array([0.5176, 116.0, 0.4, 5.0, 21.0, 0.0068, 0.08, 0.035])
    for _ in range(2000):
        lam, beta = rng.uniform(-1, 20), rng.uniform(-0.1, 1.6)
        assert cp_blade(lam, beta, *c) == cp_blade.py_func(lam, beta, *c)
        w, v = rng.uniform(0, 3), rng.uniform(-1, 30)
        b = rng.uniform(-0.1, 1.6, 3)
        if rng.random() < 0.5:
            b[1] = b[0]
        # py_func of rotor_torque calls the compiled cp: compare against a pure evaluation
        assert rotor_torque(w, v, *b, 57.5, 1e5, c) == rotor_torque.py_func(w, v, *b, 57.5, 1e5, c)
        rho, rad = rng.uniform(0.5, 2), rng.uniform(1, 100)
        assert torque_constant(rho, rad) == 0.5 * rho * math.pi * rad ** 3  # the old formula
        args = (rng.uniform(-0.1, 1.6), rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 1.7),
                rng.uniform(1e-4, 0.05), rng.uniform(1, 400), rng.uniform(0.1, 40),
                0.14, -3 * DEG, 90 * DEG)
        assert pitch_rk4(*args) == pitch_rk4.py_func(*args)
        wz = (math.sqrt(args[4]), args[5] / (2.0 * math.sqrt(args[4])), args[3])
        c1, c2 = np.zeros(N_ZOH), np.zeros(N_ZOH)
        z = zoh_load(*wz, c1, 0)
        assert z == zoh_load.py_func(*wz, c2, 0) and c1.tolist() == c2.tolist()
        assert pitch_step(*args[:4], z, *args[6:]) == pitch_step.py_func(*args[:4], z, *args[6:])
        e = (rng.uniform(1, 100), rng.uniform(1e-4, 0.05))
        assert converter_decay(*e) == converter_decay.py_func(*e)
        ce = (rng.uniform(-1e5, 1e5), rng.uniform(-1e5, 1e5), rng.uniform(0, 1), rng.uniform(0, 1))
        assert converter_step(*ce) == converter_step.py_func(*ce)
        dd = tuple(rng.uniform(-1e5, 1e5, 13))
        assert drivetrain_derivatives(*dd) == drivetrain_derivatives.py_func(*dd)
        assert drivetrain_rk4(*dd[:5], 0.01, *dd[5:]) == drivetrain_rk4.py_func(*dd[:5], 0.01, *dd[5:])
        psi = rng.uniform(-20, 20)
        sc = (0.01, -0.002, 1e-4, 91.8, 4.0, 3306.25, 36.0)
        assert shear_tower_factor(psi, *sc) == shear_tower_factor.py_func(psi, *sc)


def test_class_wrappers_call_the_compiled_homes(params):
    rng = random.Random(5)
    a = PitchActuator(11.11, 0.6, params.beta_min, params.beta_max, params.beta_rate_max)
    d = TwoMassDrivetrain.from_params(params)
    s = ShearTowerShadow(57.5, 90.0, 2.0, 6.0, 0.2)
    w = WindField(ConstantHubWind(10.0), s)
    for _ in range(300):
        b0, v0, ref = rng.uniform(-0.05, 1.5), rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 1.6)
        a.beta, a.beta_dot = b0, v0
        a.step(ref, 0.01)
        z = zoh_load(a.omega_n, a.zeta, 0.01, np.zeros(N_ZOH), 0)
        out = pitch_step(b0, v0, ref, 0.01, z, a.rate_max, a.beta_min, a.beta_max)
        assert (a.beta, a.beta_dot, *a.stage_beta) == out
        x = [rng.uniform(-1e3, 1e3) for _ in range(5)]
        assert d.derivatives(*x) == drivetrain_derivatives(*x, d.K, d.D, d.B_r, d.B_g, d._inv_jr,
                                                           d._inv_jg, d._inv_n, d._eta_n)
        psi = rng.uniform(-10, 10)
        assert s.factor(psi) == shear_tower_factor(psi, *s._coeffs())
        assert w.factor(psi) == factor_lookup(psi, w.shear_table)


# ----------------------------------------------------------------- component
def _drive(n, op, k):
    b = op["beta"] + 0.02 * math.sin(k / 30.0)
    return ((b, b + (3e-3 if k > n // 2 else 0.0), b), op["tau_g"] * (1 + 0.03 * math.cos(k / 50.0)),
            (11.11, 11.11, 5.0 if k > n // 3 else 11.11) + (0.6, 0.6, 0.45) + (1.0 + (k > n // 4),)
            + (0.0, 0.95 if k > n // 5 else 1.0))


def test_component_equals_the_tuple_api(params):
    wind = WindField.from_spec(PROFILE, params)
    comp = TurbineComponent(params, wind, seed=9, n_samples=401, t0=2900.0)
    tb = BenchmarkTurbine(params, wind, seed=9)
    tb.reset(2900.0)
    assert isinstance(comp, Component) and comp.NAME == "plant"
    assert comp.arrays()[1] is comp.params and comp.arrays()[0] is comp.state
    n = 400
    for k in range(n + 1):
        assert comp.t == tb.t
        raw, truth = comp.step(comp.t)
        assert tuple(raw.tolist()) == tb.measure() and tuple(truth.tolist()) == tb.truth()
        if k == n:
            break
        pitch, tau, pp = _drive(n, comp.operating_point, k)
        comp.update(comp.t, as_array(pitch), as_array((tau,)), as_array(pp))
        tb.apply_params(pp)
        tb.step(pitch, tau)
    with pytest.raises(IndexError):  # past the tables: the kernel refuses, extend() fixes it
        comp.update(comp.t, as_array(pitch), as_array((tau,)), as_array(pp))
    comp.extend(comp.n_samples + 10)
    comp.update(comp.t, as_array(pitch), as_array((tau,)), as_array(pp))
    tb.step(pitch, tau)
    assert tuple(comp.step(comp.t)[1].tolist()) == tb.truth()


def test_reset_rewrites_the_arrays_in_place(params):
    comp = TurbineComponent(params, WindField.from_spec(PROFILE, params), n_samples=100)
    arrays = comp.arrays()
    first = [a.copy() for a in arrays]
    for k in range(20):
        comp.update(comp.t, as_array((0.1,) * 3), as_array((3e4,)), comp.plant_params())
    comp.reset()
    assert all(a is b for a, b in zip(arrays, comp.arrays()))
    assert all(np.array_equal(a, b) for a, b in zip(first, comp.arrays()))
    comp.reset(1000.0)
    assert comp.arrays()[3] is arrays[3] and comp.t == 1000.0
    other = TurbineComponent(params, WindField.from_spec(PROFILE, params), n_samples=100, t0=1000.0)
    assert all(np.array_equal(a, b) for a, b in zip(other.arrays(), comp.arrays()))


def test_plant_component_from_a_scenario():
    sc = load_scenario("thesis_ch4").with_overrides(duration=2.0)
    comp = plant_component(sc)
    assert comp.n_samples == sc.n_steps + 1 and comp.dt == sc.dt and comp.seed == sc.seed
    assert comp.SCHEMA.numeric == tuple(TURBINE_SCHEMA.numeric) + ("dt", "substeps", "pitch_benchmark")
    assert len(comp.params) == len(comp.SCHEMA.numeric)  # the str pitch.realisation is the int flag
    assert comp.params[comp.SCHEMA.index("beta_max_deg")] == comp.turbine_params.beta_max
    tb = build_plant(sc.turbine, sc.wind, sc.seed, sc.dt, sc.source)
    assert all(np.array_equal(a, b[:len(a)]) for a, b in zip(comp.arrays(), tb.component.arrays()))
    with pytest.raises(TypeError):
        plant_component(sc, sead=1)
    assert plant_component(sc, substeps=2).arrays()[3].shape == (sc.n_steps + 1, 5)


def test_live_parameter_change_reaches_the_kernel(params):
    comp = TurbineComponent(params, WindField.from_spec({"constant": 16.0}, params), n_samples=10)
    raw0 = comp.step(0.0)[0].copy()
    comp.set_param("sigma_tau_g", 0.0)
    raw1, truth = comp.step(0.0)
    assert raw1[10] == truth[9] and raw0[10] != truth[9] and raw1[11] == raw0[11]


# ----------------------------------------------------------------- tables
def test_noise_table_is_the_sensor_suite_stream(params):
    n = 2 * BLOCK + 300
    s = SensorSuite.from_params(params, seed=11)
    rows = [s._noise() for _ in range(n)]
    z = noise_table(np.random.default_rng(11), n)
    assert np.array_equal(np.array(rows), z * s._sig)
    g = np.random.default_rng(11)
    parts = np.concatenate([noise_table(g, m) for m in (1, 999, 1, n - 1001)])
    assert np.array_equal(parts, z)
    # the plant's sensors: truth + row k times sigma
    tb = BenchmarkTurbine(params, WindField.from_spec({"constant": 10.0}), seed=11)
    for k in range(5):
        m, tr = tb.measure(), tb.truth()
        assert m[6] == tr[6] + z[k, 6] * params.sigma_omega_r
        assert m[12] == tr[13] + z[k, 12] * params.sigma_v_w
        tb.step(tr[0:3], tr[9])


def test_extend_keeps_values(params):
    wind = WindField.from_spec({"model": {"mean": 12.0, "seed": 3}}, params)
    big = TurbineComponent(params, wind, seed=2, n_samples=3000, substeps=2, t0=5.0)
    small = TurbineComponent(params, wind, seed=2, n_samples=10, substeps=2, t0=5.0)
    for n in (11, 500, 1999, 3000):
        small.extend(n)
    assert all(np.array_equal(a, b) for a, b in zip(big.arrays(), small.arrays()))


def _old_profile_call(w, t):  # the pre-vectorisation scalar interpolation
    if t <= w.t0:
        return w.values[0]
    if t >= w.t1:
        return w.values[-1]
    if w._uniform:
        x = (t - w.t0) * w._inv_dt
        i = int(x)
        if i >= w._last:
            i = w._last - 1
        f = x - i
    else:
        import bisect
        i = bisect.bisect_right(w.times, t) - 1
        f = (t - w.times[i]) / (w.times[i + 1] - w.times[i])
    v = w.values
    return v[i] + f * (v[i + 1] - v[i])


def _old_stochastic_call(w, t):
    if t <= 0.0:
        return w._grid[0]
    x = t / w.dt
    i = int(x)
    if i + 2 > len(w._grid):
        w._extend(i + 2 + int(60.0 / w.dt))
    f = x - i
    g = w._grid
    return g[i] + f * (g[i + 1] - g[i])


def test_hub_tables_equal_the_scalar_interpolation(params):
    rng = np.random.default_rng(1)
    prof = WindField.from_spec(PROFILE).hub
    knots = ProfileHubWind([0.0, 1.0, 2.5, 7.0, 7.1], [5.0, 7.0, 6.0, 9.0, 8.5])
    sto = StochasticHubWind(14.0, seed=3)
    for src, old, t in ((prof, _old_profile_call, rng.uniform(-5, 4500, 20000)),
                        (knots, _old_profile_call, rng.uniform(-1, 8, 5000)),
                        (sto, _old_stochastic_call, rng.uniform(-1, 900, 5000))):
        vec = src.at(t)
        assert vec.tolist() == [old(src, x) for x in t.tolist()]
        assert src(float(t[7])) == vec[7]
    # np.interp is not used: on the uniform grid the profile interpolates with the
    # nominal step (t - t0)/dt, np.interp with the stored knots (0.1 i is not
    # exact) and in slope form, which differs by up to a few 1e-13 m/s
    # (hundreds of ulp), not bit for bit.
    x = rng.uniform(0, 4400, 20000)
    ours, theirs = prof.at(x), np.interp(x, prof._t_arr, prof._v_arr)
    assert np.max(np.abs(ours - theirs)) < 1e-11
    # tables: the turbine's stage times, computed like the stepping loop
    smooth = smooth_knots(THESIS_MEAN_KNOTS)
    for hub in (prof, sto, ConstantHubWind(9.0), smooth):
        w = WindField(hub)
        tab = w.hub_table(12.5, 0.01, 2, 3, 40)
        for k in (3, 17, 39):
            base = 12.5 + k * 0.01
            h = 0.01 / 2
            expect = [base, base + 0.5 * h, base + h, base + h + 0.5 * h, base + h + h]
            assert tab[k - 3].tolist() == [hub(x) for x in expect]
        assert np.array_equal(np.concatenate([w.hub_table(12.5, 0.01, 2, 3, 20),
                                              w.hub_table(12.5, 0.01, 2, 20, 40)]), tab)


def test_turbine_schema_is_the_file_schema(params):
    assert set(SCHEMA) == {"rotor", "cp_coefficients", "drivetrain", "generator", "pitch", "sensors"}
    assert SCHEMA["pitch"].schema["beta_max_deg"].high == 180.0
    v = params.packed()
    assert v[TURBINE_SCHEMA.index("rate_max_deg_s")] == params.beta_rate_max
    assert v[TURBINE_SCHEMA.index("C3")] == params.cp_coefficients[2]
    assert TURBINE_SCHEMA["sigma_beta_deg"].file_unit == "deg"
    assert TURBINE_SCHEMA["sigma_beta_deg"].si(0.2) == params.sigma_beta
    assert "`K_ls`" in TURBINE_SCHEMA.markdown()
    assert TurbineParams.from_dict(_defaults_file()).replace(source=params.source) == params


def _defaults_file():
    from windftc_plant.params import SECTIONS
    out = {}
    for name, sec in SECTIONS.items():
        d = sec.defaults()
        out[name] = list(d.values()) if name == "cp_coefficients" else d
    return out
