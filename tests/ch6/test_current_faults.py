"""F3 windows, isolation by O1/O2 in the closed loop, FTSMC vs FSMC (sec. 6.4/6.5)."""
import sys
from pathlib import Path

import numpy as np
import pytest

from windftc_faults.current_faults import (BIAS, GAIN, LOSS, SEC64, SEC65, STUCK,
                                           CurrentFaultInjector, apply_current_faults, window_table)

sys.path.insert(0, str(Path(__file__).parent))
from sim import run, scenario  # noqa: E402

DELAY = 0.001      # stated: every window isolated (right axis flagged) within 1 ms of its start
T_HOLD = 0.02      # release hold of the observers (default t_hold)
#: the shipped scenarios of the two sections (their F3 windows are SEC64 / SEC65, checked below)
SEC = {"6.4": "thesis_ch6_ase", "6.5": "thesis_ch6_smo"}


def test_kernel_kinds():
    tb = window_table([(1, 2, "i_dr", "bias", 10.0), (1, 2, "i_qr", "gain", 0.5),
                       (3, 4, "i_dr", "stuck", -7.0), (3, 4, "i_qr", "loss", 0.0)])
    out, act = np.zeros(2), np.zeros(2)
    apply_current_faults(0.5, tb, 4, 100.0, 200.0, out, act)
    assert out.tolist() == [100.0, 200.0] and act.tolist() == [0, 0]
    apply_current_faults(1.5, tb, 4, 100.0, 200.0, out, act)
    assert out.tolist() == [110.0, 100.0] and act.tolist() == [1, 1]
    apply_current_faults(3.0, tb, 4, 100.0, 200.0, out, act)
    assert out.tolist() == [-7.0, 0.0]
    apply_current_faults(4.0, tb, 4, 100.0, 200.0, out, act)   # end is exclusive
    assert out.tolist() == [100.0, 200.0] and act.tolist() == [0, 0]
    assert {BIAS, GAIN, STUCK, LOSS} == {0, 1, 2, 3}


def test_seed_windows():
    assert sorted((s, e, c) for s, e, c, _k, _v in SEC64) == [
        (15.0, 20.0, "i_qr"), (25.0, 35.0, "i_dr"), (35.0, 45.0, "i_qr")]
    assert sorted((s, e, c) for s, e, c, _k, _v in SEC65) == [
        (15.0, 35.0, "i_qr"), (35.0, 50.0, "i_dr"), (65.0, 75.0, "i_qr"), (120.0, 140.0, "i_dr"),
        (150.0, 170.0, "i_qr")]
    fi = CurrentFaultInjector(SEC65)
    assert fi.active(36.0) == (1, 0) and fi.active(16.0) == (0, 1) and fi.active(100.0) == (0, 0)
    assert sorted(scenario(SEC["6.4"]).current_faults) == sorted(SEC64)
    assert sorted(scenario(SEC["6.5"]).current_faults) == sorted(SEC65)


_CACHE = {}


def sim(section, T, observer, controller, windows=None, decim=10, **kw):
    """The section's scenario for ``T`` s with the observer, controller (and windows) given."""
    key = (section, T, observer, controller, None if windows is None else tuple(windows), decim,
           tuple(sorted(kw.items())))
    if key not in _CACHE:
        sc = scenario(SEC[section], duration=T, observer=observer, controller=controller,
                      windows=windows, **kw)
        _CACHE[key] = run(sc, decim=decim)
    return _CACHE[key]


def edges(x, t):
    dx = np.diff(np.r_[0.0, x])
    return t[dx > 0], t[dx < 0]


def check_isolation(L, windows):
    t = L.t
    for ch in ("dr", "qr"):
        flag = L["dfig_current_est.fault_" + ch]
        mine = [(s, e) for s, e, c, _k, _v in windows if c == "i_" + ch]
        allowed = np.zeros_like(t, dtype=bool)
        for s, e in mine:
            seg = (t >= s + DELAY) & (t < e)
            assert seg.any() and flag[seg].min() == 1.0, f"i_{ch} window {s}-{e} not isolated in {DELAY} s"
            after = (t >= e + T_HOLD + DELAY) & (t < e + 0.05)
            assert flag[after].max() == 0.0, f"i_{ch} flag not released after {e}"
            allowed |= (t >= s) & (t < e + T_HOLD + DELAY)
        assert flag[~allowed].max() == 0.0, f"false alarm on i_{ch} at {t[(flag > 0) & ~allowed][:3]}"
    # the controller ran on the reconstruction during the faults: used current stays near truth
    m = t > 0.5
    for ch in ("dr", "qr"):
        assert np.abs(L[f"dfig_current_est.i_{ch}"] - L[f"dfig_raw.i_{ch}"])[m].max() < 40.0


@pytest.mark.parametrize("observer", ["ase", "smo"])
def test_no_false_alarm_fault_free(observer):
    L = sim("6.4", 50.0, observer, "ftsmc", ())
    assert L["dfig_fault_state.f_i_dr"].max() == 0.0 and L["dfig_fault_state.f_i_qr"].max() == 0.0
    assert L["dfig_current_est.fault_dr"].max() == 0.0 and L["dfig_current_est.fault_qr"].max() == 0.0
    m = L.t > 0.5
    # margin: the fault-free residual stays below 60 % of T = 100 A
    assert max(L["dfig_current_est.r_dr"][m].max(), L["dfig_current_est.r_qr"][m].max()) < 60.0


@pytest.mark.parametrize("observer", ["ase", "smo"])
def test_isolation_sec64(observer):
    check_isolation(sim("6.4", 50.0, observer, "ftsmc"), SEC64)


@pytest.mark.parametrize("observer", ["ase", "smo"])
def test_isolation_sec65(observer):
    L = sim("6.5", 200.0, observer, "ftsmc")
    check_isolation(L, SEC65)


def test_ftsmc_beats_fsmc_reactive_power():
    """Seed claim (sec. 6.4): FTSMC tracks Q_s,ref = 0 better than FSMC (same observer, faults, d)."""
    a = sim("6.4", 50.0, "smo", "ftsmc")
    b = sim("6.4", 50.0, "smo", "fsmc")
    m = a.t > 0.5
    qa, qb = (np.sqrt(np.mean(L["dfig_raw.q_s"][m] ** 2)) for L in (a, b))
    assert qa < qb
    # both track the MPPT speed reference
    for L in (a, b):
        assert np.sqrt(np.mean((L["dfig_raw.omega_r"] - L["dfig_speed_ref.omega_ref"])[m] ** 2)) < 0.05


SHORT = ((0.3, 0.4, "i_dr", "bias", 300.0), (0.5, 0.6, "i_qr", "gain", 0.5),
         (0.7, 0.8, "i_qr", "stuck", -1000.0), (0.9, 1.0, "i_dr", "loss", 0.0))


@pytest.mark.parametrize("observer", ["ase", "smo"])
@pytest.mark.parametrize("model", [0, 1])
def test_isolation_delay_full_rate(observer, model):
    """Every kind (bias, gain, stuck, loss), logged at 5 kHz: flagged within DELAY, right axis."""
    L = sim("6.4", 1.3, observer, "ftsmc", SHORT, decim=1, model=model)
    t = L.t
    for s, e, c, _k, _v in SHORT:
        fl = L["dfig_current_est.fault_" + c[2:]]
        on = t[(t >= s - 1e-9) & (fl > 0)]
        assert len(on) and on[0] - s <= DELAY
    check_isolation(L, SHORT)
