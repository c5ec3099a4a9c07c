"""O1 (ASE, eq. 6-45) and O2 (SMO, eq. SMO2) estimation, with and without d; eq. 6-49."""
import numpy as np
import pytest

from windftc_control.current_observer import (E_D, E_Q, AlgebraicEstimator, SlidingModeObserver)
from windftc_interfaces.contract import TOPICS
from windftc_plant.dfig import DFIG, O_IDR, O_IQR, load_dfig

EST = TOPICS["dfig_current_est"].index()  # the observer's output, by channel name

DT = 2e-4
T_CONV = 0.010   # stated: estimate within 5 A of the true current 10 ms after start / a 300 A offset
TOL = 5.0


def open_loop(obs, d, model=0, T=0.08, offset=None, amp=3.0):
    """Plant driven by a rich rotor voltage (no controller); observer fed with true currents.

    Open loop with an injected state offset: not a configuration of the ch6 diagram (whose
    observer always runs inside the current loop), so the two components are stepped here.
    """
    p = DFIG(load_dfig(), model=model, d_f=d, d_h=d, i_qr0=650.0, omega0=60.0)
    v0 = np.array([p.v_dr0, p.v_qr0])
    load = np.array([0.0])
    vr = np.array([v0[0], v0[1], 0.0, 0.0])
    n = int(round(T / DT))
    err = np.zeros((n, 2))
    for k in range(n):
        t = k * DT
        raw, = p.step(t, vr, load)
        est, = obs.step(t, raw, vr)
        if k == 0 and offset is not None:
            obs.arrays()[0][E_D] += offset
            obs.arrays()[0][E_Q] -= offset
        err[k] = (est[EST["i_dr_hat"]] - raw[O_IDR], est[EST["i_qr_hat"]] - raw[O_IQR])
        vr[0] = v0[0] + amp * np.sin(2 * np.pi * 40 * t)
        vr[1] = v0[1] + 1.3 * amp * np.sin(2 * np.pi * 25 * t + 1.0)
        p.update(t, vr, load)
    return err


# Stated bounds (open loop, +-3 V / +-3.9 V rotor-voltage excitation at 40/25 Hz, i.e.
# rotor currents swinging ~+-70 A): max |error| after T_CONV.  With d = 50 % f + 50 % hu
# the lumped disturbance varies as fast as the currents, so neither observer is exact.
BOUNDS = {("ase", 0.0): 6.0, ("smo", 0.0): 1.0, ("ase", 0.5): 15.0, ("smo", 0.5): 10.0}


@pytest.mark.parametrize("d", [0.0, 0.5])
def test_ase_converges(d):
    p = DFIG(load_dfig())
    err = open_loop(AlgebraicEstimator(p.params, threshold=1e9, rs_scale=0.0), d)
    k = int(round(T_CONV / DT))
    assert np.abs(err[k:]).max() < BOUNDS[("ase", d)]


@pytest.mark.parametrize("d", [0.0, 0.5])
def test_smo_converges_from_offset(d):
    p = DFIG(load_dfig())
    err = open_loop(SlidingModeObserver(p.params, threshold=1e9, rs_scale=0.0), d, offset=300.0)
    assert np.abs(err[1]).max() > 100.0            # the offset was applied
    k = int(round(T_CONV / DT))
    assert np.abs(err[k:]).max() < BOUNDS[("smo", d)]
    if d == 0.0:   # from 300 A off to within 5 A in less than T_CONV
        assert np.abs(err[k - 10:]).max() < TOL


def test_smo_beats_ase_nominal():
    """Seed claim (sec. 6.5): SMO estimation error below the ASE's (nominal plant)."""
    p = DFIG(load_dfig())
    ea = open_loop(AlgebraicEstimator(p.params, threshold=1e9, rs_scale=0.0), 0.0)[50:]
    es = open_loop(SlidingModeObserver(p.params, threshold=1e9, rs_scale=0.0), 0.0)[50:]
    assert np.sqrt((es ** 2).mean()) < np.sqrt((ea ** 2).mean())


@pytest.mark.parametrize("model,tol", [(0, 1.0), (1, 15.0)])
def test_stator_side_reconstruction(model, tol):
    """Eq. 6-49 rotor currents from stator voltage/current match the true ones (steady state)."""
    p = DFIG(load_dfig(), model=model, i_qr0=650.0, omega0=60.0)
    obs = SlidingModeObserver(p.params, threshold=1e9, rs_scale=float(model))
    vr = np.array([p.v_dr0, p.v_qr0, 0, 0])
    load = np.array([p.t_load0])
    worst = 0.0
    for k in range(2500):  # 0.5 s: the compensated leaky integrator has settled
        t = k * DT
        raw, = p.step(t, vr, load)
        est, = obs.step(t, raw, vr)
        if t > 0.3:
            worst = max(worst, abs(est[EST["i_dr_rec"]] - raw[O_IDR]), abs(est[EST["i_qr_rec"]] - raw[O_IQR]))
        p.update(t, vr, load)
    assert worst < tol
