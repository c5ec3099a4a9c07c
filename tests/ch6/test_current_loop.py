"""C5: FTSMC / FSMC current loop step responses and the FTSMC speed loop."""
import numpy as np
import pytest

from windftc_control.dfig_control import CurrentController, SpeedController, gl_weights
from windftc_interfaces.contract import TOPICS
from windftc_plant.dfig import DFIG, O_IDR, O_IQR, O_OMEGA, load_dfig

EST = TOPICS["dfig_current_est"].index()
REF = TOPICS["dfig_current_ref"].index()

DT = 2e-4
SETTLE = 0.005   # stated: 2 % settling of a 650 A i_qr step within 5 ms (25 samples)


def step_response(kind, model, d, T=0.06, t_step=0.02, size=650.0):
    """A 650 A i_qr reference step on the current controller alone, fed the true currents.

    Not a configuration of the ch6 diagram (there the reference comes from the speed loop and
    the currents from the observer), so plant and controller are stepped here.
    Rows: (t, i_dr - i_dr(0), i_qr - i_qr_ref).
    """
    p = DFIG(load_dfig(), model=model, d_f=d, d_h=d, omega0=60.0)
    c = CurrentController(p.params, kind=kind)
    vr = np.array([p.v_dr0, p.v_qr0, 0.0, 0.0])
    load = np.array([0.0])
    idr0 = p.state[0]
    n = int(round(T / DT))
    out = np.zeros((n, 3))
    est = np.zeros(len(EST))
    for k in range(n):
        t = k * DT
        raw, = p.step(t, vr, load)
        est[EST["i_dr"]], est[EST["i_qr"]] = raw[O_IDR], raw[O_IQR]
        ref = np.zeros(len(REF))
        ref[REF["i_dr_ref"]] = idr0
        ref[REF["i_qr_ref"]] = size if t >= t_step - 1e-12 else 0.0
        v, = c.step(t, ref, est, raw)
        vr[:] = v
        out[k] = (t, raw[O_IDR] - idr0, raw[O_IQR] - ref[REF["i_qr_ref"]])
        p.update(t, vr, load)
    return out


def settling_time(out, t_step=0.02, size=650.0, band=0.02):
    after = out[:, 0] >= t_step
    bad = np.where(after & (np.abs(out[:, 2]) > band * size))[0]
    return out[bad[-1], 0] + DT - t_step if len(bad) else 0.0


@pytest.mark.parametrize("kind", ["ftsmc", "fsmc"])
@pytest.mark.parametrize("model", [0, 1])
@pytest.mark.parametrize("d", [0.0, 0.5])
def test_iqr_step_settles(kind, model, d):
    out = step_response(kind, model, d)
    assert settling_time(out) <= SETTLE
    # steady error: < 1 % (reduced model); < 2 % with the lightly damped stator-flux
    # transient of the full model (60 Hz in dq, tau = L_s/R_s = 0.36 s) excited by the step
    assert np.abs(out[-50:, 2]).max() < (0.01 if model == 0 else 0.02) * 650
    assert np.abs(out[:, 1]).max() < 0.02 * 1000            # i_dr cross-coupling < 2 %


def test_gl_weights():
    w = gl_weights(1.0, 4)
    assert np.allclose(w, [1, -1, 0, 0])
    w = gl_weights(-1.0, 5)          # integral: rectangle rule
    assert np.allclose(w, 1.0)


def test_speed_loop_step():
    """Ideal torque actuator: a 1 rad/s speed-reference step settles (2 %) within 0.5 s."""
    p = DFIG(load_dfig())
    s = SpeedController(p.params)
    J, om, TL, sens = 765.6, 60.0, -2800.0, np.zeros(14)
    hist = []
    for k in range(200):
        sens[O_OMEGA] = om
        out, = s.step(k * 0.01, np.array([61.0 if k >= 10 else 60.0, TL]), sens)
        om += 0.01 * (out[REF["t_em_ref"]] - TL) / J
        hist.append((k * 0.01, om))
    h = np.array(hist)
    late = h[h[:, 0] >= 0.1 + 0.5]
    assert np.abs(late[:, 1] - 61.0).max() < 0.02
