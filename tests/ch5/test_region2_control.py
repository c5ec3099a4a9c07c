"""Region-II speed tracking (eq. ENERGIES__8_): SMC, SOFTSMC, FNTSMC on the CART plant.

The controllers' speed input is the low-speed-equivalent generator speed
w_g/N_GB (collocated with the torque, docs/ch5.md); ``e`` below is the
controller's error, ``e_rotor = w_ref - w_r`` the true rotor-speed error.
"""
import numpy as np
import pytest

from ch5_loop import OMEGA_R0, efficiencies, run, scenario
from windftc_control.smc import FNTSMC, FNTSMC_SCHEMA, SMC, SOFTSMC, fntsmc_output, smc_output, \
    softsmc_output
from windftc_plant.cart import CartTurbine

LAWS = ("smc", "softsmc", "fntsmc")
STEP = dict(duration=120.0, wind={"constant": 5.2}, fault=False, omega_r0=1.6)


@pytest.fixture(scope="module")
def step_runs():
    """Constant 5.2 m/s, rotor started 0.35 rad/s below w_ref, 120 s, no fault."""
    return {law: run(scenario(law, **STEP)) for law in LAWS}


@pytest.fixture(scope="module")
def turbulent_runs():
    """thesis_ch5 (shipped seeded wind, 1000 s) with and without F2, every law."""
    return {(law, fault): run(scenario(law, fault=fault, omega_r0=OMEGA_R0))
            for law in LAWS for fault in (False, True)}


@pytest.mark.parametrize("law", LAWS)
def test_tracking_error_converges_true_wind(step_runs, law):
    r = step_runs[law]
    t, e = r.t, r["torque_law.e"]
    er = r["torque_law.omega_r_ref"] - r["cart_truth.omega_r"]
    assert abs(e[0]) > 0.3
    assert np.abs(e[t >= 10.0]).max() <= 1e-2       # within 1e-2 rad/s after 10 s
    assert np.abs(e[t >= 30.0]).max() <= 1e-3       # within 1e-3 rad/s after 30 s
    # the true rotor speed converges with the lightly damped drivetrain mode
    # (2.2 rad/s, damping ratio ~0.04: e-folding ~11 s), excited by the start
    assert np.abs(er[t >= 60.0]).max() <= 3e-3
    assert np.abs(er[t >= 100.0]).max() <= 5e-4


def test_fntsmc_reaches_surface_in_finite_time(step_runs):
    r = step_runs["fntsmc"]
    t, s = r.t, r["torque_law.s"]
    phi_bl = FNTSMC_SCHEMA["Phi"].default
    assert abs(s[0]) > 1.0
    out = np.nonzero(np.abs(s) > phi_bl)[0]
    t_reach = t[out[-1] + 1]
    assert t_reach <= 5.0                           # reached, and never left, within 5 s
    assert np.abs(s[t >= 60.0]).max() <= 1e-3       # then S -> 0 inside the layer


@pytest.mark.parametrize("law", LAWS)
def test_tracking_under_torque_loss(turbulent_runs, law):
    r = turbulent_runs[law, True]
    r0 = turbulent_runs[law, False]
    t, e = r.t, r["torque_law.e"]
    late = t >= 600.0
    assert r.zeta[late].min() < 0.71               # the fault is really there
    assert r0.zeta.min() == 1.0                    # and absent without F2
    assert np.abs(e[late]).max() <= 0.015
    assert np.sqrt(np.mean(e[late] ** 2)) <= 3e-3
    # fault-tolerant: the efficiency hardly changes (eq. ENERGIES__S1_)
    ea, ee = efficiencies(r)
    ea0, ee0 = efficiencies(r0)
    assert ea >= 99.0 and ee >= 90.0
    assert abs(ea - ea0) <= 0.2


@pytest.mark.parametrize("law", LAWS)
def test_torque_limits(turbulent_runs, law):
    r = turbulent_runs[law, True]
    lo, hi = r.plant.values["T_g_min"], r.plant.values["T_g_max"]
    ref, tg = r["cmd_torque.tau_g_ref"], r["cart_truth.tau_g"]
    assert ref.min() >= lo and ref.max() <= hi
    assert tg.min() >= lo - 1e-9 and tg.max() <= hi + 1e-9


def test_components_and_validation():
    tb = CartTurbine()
    for cls, kern in ((SMC, smc_output), (SOFTSMC, softsmc_output), (FNTSMC, fntsmc_output)):
        c = cls(tb)
        assert type(c).output_kernel is not None and not kern.targetoptions.get("fastmath", False)
        st = c.arrays()[0]
        (o,) = c.step(0.0, np.array([1.9, 700.0, 5.2, 0.0]))
        assert st[0] != 0.0 and 0.0 <= o[0] <= 3500.0
        c.reset()
        assert c.arrays()[0] is st and not st.any()
        assert c.params[c.SCHEMA.index("lambda_opt")] == pytest.approx(tb.lambda_opt)
    f = FNTSMC(tb)
    assert f.w1.shape == f.w2.shape == (201,) and f.w1[0] == 1.0
    with pytest.raises(ValueError):
        FNTSMC(tb, l=8.0)
    with pytest.raises(ValueError):
        FNTSMC(tb, p=7.0, q=5.0)  # p/q = 1.4 = l/h


def test_fntsmc_fractional_terms_match_project_operator():
    """D^(gamma-1) e and D^gamma e of the kernel = windftc_control.fractional.gl (short memory)."""
    from windftc_control.fractional import gl
    from windftc_control.smc import H_LEN, _gl_push_eval

    c = FNTSMC(CartTurbine(), memory=0.5)
    gam, dt = c.values["gamma"], c.values["dt"]
    x = np.sin(np.arange(300) * 0.05) + 0.3
    st = np.zeros(H_LEN + c.w1.shape[0])
    got1, got2 = np.empty(300), np.empty(300)
    for i, xi in enumerate(x):
        a1, a2 = _gl_push_eval(st, c.w1, c.w2, xi)
        got1[i], got2[i] = dt ** (1.0 - gam) * a1, dt ** (-gam) * a2
    assert np.allclose(got1, gl(x, gam - 1.0, dt, memory=0.5), rtol=1e-12, atol=1e-12)
    assert np.allclose(got2, gl(x, gam, dt, memory=0.5), rtol=1e-12, atol=1e-9)


def test_fntsmc_bumpless_start_option():
    """prehistory=1 (first error held over the memory) removes the R-L start kick."""
    step = dict(STEP, duration=60.0)
    r0 = run(scenario("fntsmc", **step))
    r1 = run(scenario("fntsmc", gains={"prehistory": 1.0}, **step))
    hi = CartTurbine().values["T_g_max"]
    assert r0["cmd_torque.tau_g_ref"][:10].max() == pytest.approx(hi)   # zero pre-history: saturates
    assert r1["cmd_torque.tau_g_ref"][:10].max() < 0.5 * hi
    t, s = r1.t, r1["torque_law.s"]
    out = np.nonzero(np.abs(s) > FNTSMC_SCHEMA["Phi"].default)[0]
    assert t[out[-1] + 1] <= 5.0
