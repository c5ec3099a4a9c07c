"""The two pitch realisations (issue 18): physical state vs the benchmark's shared tf2ss state.

Benchmark realisation (``windftc_plant.pitch``): the Odgaard et al. model's tf2ss
controller-canonical form ``x1' = -2 zeta w x1 - w^2 x2 + u, x2' = x1, beta = w^2 x2``
with A, B, C switched at the fault onset and x shared, i.e. (beta, beta_dot) scale by
w_new^2 / w_old^2 at every change of omega_n and follow eq. GrindEQ__4-6_ in between.
"""
import dataclasses
import math

import numpy as np
import pytest

from windftc_faults.models import pitch_dynamics
from windftc_interfaces.component import as_array
from windftc_plant import kernel as K
from windftc_plant.pitch import PitchActuator
from windftc_plant.turbine import BenchmarkTurbine, TurbineComponent
from windftc_plant.wind import WindField

DEG = math.pi / 180
LO, HI, RATE = -3 * DEG, 90 * DEG, 8 * DEG
W0, Z0 = 11.11, 0.6
W6, Z6 = 5.73, 0.45   # benchmark fault 6 (FDIBenchMarkData.m l.49-50)
W7, Z7 = 3.42, 0.9    # benchmark fault 7 (l.52-53)


def _second_order(b0, target, wn, zeta, t):
    """Closed-form response of eq. GrindEQ__4-6_ from rest at b0 to a held reference ``target``."""
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    s = zeta * wn
    return target + (b0 - target) * math.exp(-s * t) * (math.cos(wd * t) + s / wd * math.sin(wd * t))


@pytest.mark.parametrize("wf, zf", [(W6, Z6), (W7, Z7)])
def test_onset_jump_is_the_ratio_of_the_squared_natural_frequencies(wf, zf):
    for realisation, expected in (("benchmark", (wf / W0) ** 2), ("physical", 1.0)):
        a = PitchActuator(W0, Z0, LO, HI, RATE, realisation)
        a.reset(4.0 * DEG)
        a.set_dynamics(wf, zf)
        assert a.beta / (4.0 * DEG) == pytest.approx(expected, rel=1e-15)
        assert a.beta_dot == 0.0
    assert (W6 / W0) ** 2 == pytest.approx(0.266, abs=5e-4)  # the 0.27, back by 3.76x
    assert (W0 / W6) ** 2 == pytest.approx(3.76, abs=5e-3)


@pytest.mark.parametrize("wf, zf", [(W6, Z6), (W7, Z7)])
def test_post_onset_step_response_is_the_closed_form(wf, zf):
    """At rest on 1 deg, fault onset and a step of the reference to 2 deg at the same instant."""
    h, b0, target = 1e-3, 1.0 * DEG, 2.0 * DEG
    a = PitchActuator(W0, Z0, LO, HI, RATE, "benchmark")
    a.reset(b0)
    a.set_dynamics(wf, zf)
    jump = b0 * (wf / W0) ** 2
    worst = 0.0
    for k in range(1, 4001):
        a.step(target, h)
        worst = max(worst, abs(a.beta - _second_order(jump, target, wf, zf, k * h)))
        assert abs(a.beta_dot) < RATE  # the closed form holds below the rate limit
    assert worst < 1e-9  # RK4 at w h <= 0.006
    # the end of the fault jumps back by w0^2 / wf^2 from wherever the angle is
    before = a.beta
    a.set_dynamics(W0, Z0)
    assert a.beta == pytest.approx(before * (W0 / wf) ** 2, rel=1e-15)


def test_jump_respects_the_angle_and_rate_limits():
    a = PitchActuator(W6, Z6, LO, HI, RATE, "benchmark")
    a.reset(30.0 * DEG, 6.0 * DEG)
    a.set_dynamics(W0, Z0)  # x3.76: 113 deg and 22.6 deg/s
    assert (a.beta, a.beta_dot) == (HI, 0.0)
    a.reset(10.0 * DEG, -5.0 * DEG)
    a.set_dynamics(W0, Z0)
    assert a.beta == pytest.approx(37.6 * DEG, rel=1e-3) and a.beta_dot == -RATE


def test_ramped_fault_blends_c_with_a_and_b():
    """Fault 7's ramp: the angle scales by w2(a_k)/w2(a_k-1) at every sample, so at rest the
    product telescopes to w2(a)/w0^2 with w2 of eq. GrindEQ__4-FF1_ (affine in a, as the
    benchmark's convex blend of A, B and C)."""
    a = PitchActuator(W0, Z0, LO, HI, RATE, "benchmark")
    a.reset(5.0 * DEG)
    for j in range(1, 1501):
        a.set_dynamics(*pitch_dynamics(j / 3000, W0, Z0, W7, Z7))
    w2 = W0 ** 2 + 0.5 * (W7 ** 2 - W0 ** 2)
    assert a.beta / (5.0 * DEG) == pytest.approx(w2 / W0 ** 2, rel=1e-12)


def _component(params, realisation):
    p = dataclasses.replace(params, pitch_realisation=realisation)
    return TurbineComponent(p, WindField.from_spec({"constant": 16.0}, p), seed=3, n_samples=602)


def _drive(comp, n, pitch_fault_at=None):
    out = []
    for k in range(n):
        out.append(np.concatenate([a.copy() for a in comp.step(comp.t)]))
        b = comp.operating_point["beta"] + 0.02 * math.sin(k / 30.0)
        wn2 = W6 if (pitch_fault_at is not None and k >= pitch_fault_at) else W0
        z2 = Z6 if wn2 == W6 else Z0
        pp = (W0, wn2, W0, Z0, z2, Z0, 1.0 + 0.5 * (k > 100), 100.0 * (k > 200), 1.0 - 0.05 * (k > 250))
        comp.update(comp.t, as_array((b, b + 2e-3, b)), as_array((comp.operating_point["tau_g"],)),
                    as_array(pp))
    return np.array(out)


def test_realisations_agree_exactly_without_a_pitch_fault(params):
    """Friction (F7), converter offset (F8) and eta_dt (fault 9) change, the pitch dynamics do
    not: bit-identical."""
    phys, bench = _component(params, "physical"), _component(params, "benchmark")
    assert bench.params[K.P_PITCH_BENCH] == 1.0 and phys.params[K.P_PITCH_BENCH] == 0.0
    assert np.array_equal(_drive(phys, 600), _drive(bench, 600))


def test_kernel_jumps_at_the_onset_and_equals_the_tuple_api(params):
    phys, bench = _component(params, "physical"), _component(params, "benchmark")
    a, b = _drive(phys, 400, pitch_fault_at=300), _drive(bench, 400, pitch_fault_at=300)
    assert np.array_equal(a[:301], b[:301])  # the switch acts in the update from t_300
    truth = slice(13, 13 + 16)
    beta2 = 13 + 1
    # at t_301 the benchmark's blade 2 is the physical one's, less the onset's 1 - w6^2/w0^2
    # of its angle (the step from t_300 is the same ODE from the scaled state)
    assert b[301, beta2] < 0.5 * a[301, beta2] and np.array_equal(a[301, 13], b[301, 13])
    comp = _component(params, "benchmark")
    tb = BenchmarkTurbine(comp.turbine_params, comp.wind, seed=3, component=comp)
    tb.reset(0.0)
    rows = []
    for k in range(400):
        rows.append(tb.truth())
        bb = comp.operating_point["beta"] + 0.02 * math.sin(k / 30.0)
        wn2, z2 = (W6, Z6) if k >= 300 else (W0, Z0)
        tb.apply_params((W0, wn2, W0, Z0, z2, Z0, 1.0 + 0.5 * (k > 100), 100.0 * (k > 200),
                         1.0 - 0.05 * (k > 250)))
        tb.step((bb, bb + 2e-3, bb), comp.operating_point["tau_g"])
    assert np.array_equal(np.array(rows), b[:, truth])


def test_turbine_file_base_and_realisation_errors_name_file_and_key(tmp_path):
    from windftc_interfaces.config import ConfigError
    from windftc_plant.params import TurbineParams

    bad = tmp_path / "bad.yaml"
    bad.write_text("base: benchmark_4p8mw.yaml\npitch: {realisation: hydraulic}\n")
    with pytest.raises(ConfigError) as e:
        TurbineParams.load(bad)
    assert "bad.yaml" in str(e.value) and "pitch.realisation" in str(e.value)
    loop = tmp_path / "loop.yaml"
    loop.write_text("base: loop.yaml\n")
    with pytest.raises(ConfigError, match="base"):
        TurbineParams.load(loop)
    good = tmp_path / "good.yaml"
    good.write_text("base: benchmark_4p8mw.yaml\nsensors: {sigma_tau_g: 9.0}\n")
    p = TurbineParams.load(good)
    assert p.sigma_tau_g == 9.0 and p.sigma_p_g == 1000.0 and p.pitch_realisation == "physical"


def test_eta_dt_factor_is_the_plant_with_that_efficiency(params):
    """Fault 9 (eta_dt 0.97 -> 0.92): the factor in plant_params equals a turbine file with
    eta_dt = 0.92, bit for bit (eq. GrindEQ__4-7_ sees eta_dt only through eta_dt / N)."""
    f = 0.92 / params.eta_dt
    faulty = dataclasses.replace(params, eta_dt=params.eta_dt * f)
    a = TurbineComponent(params, WindField.from_spec({"constant": 16.0}, params), seed=3, n_samples=302)
    b = TurbineComponent(faulty, WindField.from_spec({"constant": 16.0}, faulty), seed=3, n_samples=302)
    c = TurbineComponent(params, WindField.from_spec({"constant": 16.0}, params), seed=3, n_samples=302)
    b.state[:] = a.state  # the same start (the operating point depends on eta_dt)
    b.refresh()
    for comp, factor in ((a, f), (b, 1.0), (c, 1.0)):
        rows = []
        for _ in range(300):
            rows.append(comp.step(comp.t)[1].copy())
            pp = (W0,) * 3 + (Z0,) * 3 + (1.0, 0.0, factor)
            comp.update(comp.t, as_array((a.operating_point["beta"],) * 3),
                        as_array((a.operating_point["tau_g"],)), as_array(pp))
        comp.rows = np.array(rows)
    assert np.array_equal(a.rows, b.rows)
    assert a.rows[-1, 7] != c.rows[-1, 7]  # omega_g: the fault acts
