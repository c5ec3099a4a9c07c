"""Fast G-L memory (issue 19 item 3): the vectorised sum equals the direct one to rounding.

``conv_history`` (one BLAS dot) replaces the term-by-term loop
``conv_history_direct`` in every short-memory convolution (G-L, eq.
``GrindEQ__4-20_``; R-L / Caputo).  Both are compared with the exactly
rounded sum (``math.fsum`` of the products) of the window, sample by sample.
"""
import math

import numpy as np
import pytest

from windftc_control import fractional as fr


def _walk(tab, st, signal):
    """Per sample: (fast, direct, exact sum, sum of |terms|), then commit the sample."""
    L = int(tab[fr.T_L])
    out = np.empty((len(signal), 4))
    for i, x in enumerate(signal):
        p = fr.S_HEAD + int(st[fr.S_POS])
        terms = tab[fr.T_HEAD:fr.T_HEAD + L] * st[p:p + L]
        out[i] = (fr.conv_history(tab, st), fr.conv_history_direct(tab, st), math.fsum(terms),
                  np.abs(terms).sum())
        fr.op_commit(tab, st, float(x))
    return out


def _check(res, tol=1e-12, conditioned=1e-2):
    """Fast vs direct within ``tol`` relative to the exact sum wherever the sum is not
    cancelled below ``conditioned`` of its terms' magnitudes, and within ``tol`` of
    that magnitude everywhere; both within the recursive-summation bound."""
    fast, direct, exact, l1 = res.T
    diff = np.abs(fast - direct)
    assert np.all(diff <= tol * l1)
    ok = np.abs(exact) >= conditioned * l1
    assert ok.sum() > 0.5 * len(res)
    rel = diff[ok] / np.abs(exact[ok])
    assert rel.max() <= tol, rel.max()
    bound = 3000 * np.finfo(float).eps * l1
    assert np.all(np.abs(fast - exact) <= bound) and np.all(np.abs(direct - exact) <= bound)
    return ok


def test_em_fopid_memory_on_thesis_ch4():
    """The EM-FOPID derivative memory (30 s = 3000 taps) on the shipped scenario's speed error."""
    from windftc.sim import simulate
    from windftc_faults.scenario import load_scenario

    sc = load_scenario("thesis_ch4").with_overrides(duration=90.0)
    ctl = dict(sc.controllers)
    ctl["pitch"] = {**dict(ctl.get("pitch") or {}), "algorithm": "em_fopid"}
    sc = sc.with_overrides(controllers=ctl)
    r = simulate(sc, keep=("estimates",))
    e = r.signals["estimates"].values[:, 4] - r.components["pitch_controller"].arrays()[1][1]
    tab, st = (a.copy() for a in r.components["pitch_controller"].arrays()[4:6])
    assert int(tab[fr.T_KIND]) == fr.OP_GL and int(tab[fr.T_L]) == 3000
    st[:] = 0.0
    assert _check(_walk(tab, st, e)[3000:]).all()  # window full from 30 s on; no cancellation


@pytest.mark.parametrize("method,alpha", [("gl", 0.45), ("gl", -0.8), ("caputo", 0.5), ("rl", 0.3)])
def test_sign_changing_signal(method, alpha):
    """A seeded noisy sinusoid (terms of both signs) through each convolution operator."""
    rng = np.random.default_rng(19)
    n = 4000
    t = 0.01 * np.arange(n)
    x = np.sin(0.7 * t) + 0.3 + 0.05 * rng.standard_normal(n)
    op = fr.make_operator(method, alpha, 0.01, 20.0)
    tab, st = op.tab.copy(), op.st.copy()
    _check(_walk(tab, st, x)[2000:])


def test_operator_output_unchanged_to_rounding():
    """A whole streaming G-L derivative run: fast sum vs direct sum in the same recursion."""
    rng = np.random.default_rng(7)
    x = np.cumsum(rng.standard_normal(5000)) * 0.01
    op = fr.make_operator("gl", 0.45, 0.01, 30.0)
    y = op.run(x)
    tab, st = op.tab.copy(), np.zeros_like(op.st)
    ref = np.empty_like(y)
    for i, xi in enumerate(x):
        ref[i] = tab[fr.T_SCALE] * (tab[fr.T_C0] * xi + fr.conv_history_direct(tab, st))
        fr.op_commit(tab, st, float(xi))
    scale = np.abs(ref).max()
    assert np.max(np.abs(y - ref)) <= 1e-12 * scale
