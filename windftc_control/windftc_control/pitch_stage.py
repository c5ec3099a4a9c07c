"""The pitch controller's output stage shared by every law: state/parameter layout, envelope.

The packed parameter vector is ``PITCH_ENVELOPE`` then the law's schema
(:mod:`windftc_control.schemas`); its positions are generated from the
schemas here, once.  :func:`pitch_envelope` applies the angle and rate limits
of Remark 4-2; :func:`pitch_seed` / :func:`start_stage` the bumpless start.
Used by the PI law (:mod:`.pitch`) and the fractional laws (:mod:`.fopid`).
"""
from __future__ import annotations

from numba import njit

from .schemas import LAW_PARAMS, PITCH_ENVELOPE

#: state vector of :class:`~windftc_control.pitch.PitchComponent`
ST_STARTED, ST_HAS_PREV, ST_PREV, ST_LAW, ST_SAT = range(5)
N_STATE = 5


def _pidx(law: str, name: str) -> int:
    """Position of ``name`` in the packed vector of ``law`` (envelope first, then the law)."""
    return (PITCH_ENVELOPE + LAW_PARAMS[law]).index(name)


# packed parameter vector: generated from the schemas (numba reads them as constants)
P_DT, P_OMEGA_NOM, P_BETA_MIN, P_BETA_MAX, P_BETA_FINE, P_RATE = (
    PITCH_ENVELOPE.index(n) for n in ("dt", "omega_nom", "beta_min_deg", "beta_max_deg",
                                      "beta_fine_deg", "rate_max_deg_s"))
P_KP, P_KI, P_T_TRACK = (_pidx("pi", n) for n in ("kp", "ki", "t_track"))
P_DELTA, P_KD, P_MU = (_pidx("fopid", n) for n in ("delta", "kd", "mu"))
P_GAMMA = _pidx("em_fopid", "gamma")
# every law shares the positions its kernels read
assert all(_pidx(law, n) == _pidx("fopid", n) for law in ("fopid", "em_fopid")
           for n in ("kp", "ki", "delta", "kd", "mu")) and _pidx("fopid", "kp") == P_KP
P_TU_FOPID = _pidx("fopid", "time_unit")
P_TU_EM = _pidx("em_fopid", "time_unit")


@njit(cache=True)
def pitch_seed(state, params, beta0, is_pi):
    """Bumpless start at pitch ``beta0``: rate limiter (and PI integrator) there."""
    b = min(max(beta0, params[P_BETA_MIN]), params[P_BETA_MAX])
    if is_pi:
        state[ST_LAW] = min(max(b, params[P_BETA_FINE]), params[P_BETA_MAX])
    state[ST_PREV] = b
    state[ST_HAS_PREV] = 1.0
    state[ST_STARTED] = 1.0


@njit(cache=True)
def pitch_envelope(u, state, params):
    """Angle limits, then the rate limit against the last published reference (Remark 4-2)."""
    if u > params[P_BETA_MAX]:
        u = params[P_BETA_MAX]
    elif u < params[P_BETA_MIN]:
        u = params[P_BETA_MIN]
    if state[ST_HAS_PREV] != 0.0:
        d = params[P_RATE] * params[P_DT]
        prev = state[ST_PREV]
        if u > prev + d:
            u = prev + d
        elif u < prev - d:
            u = prev - d
    state[ST_PREV] = u
    state[ST_HAS_PREV] = 1.0
    return u


@njit(cache=True)
def start_stage(state, params, est, is_pi):
    """Seed the stage on the first sample after a reset."""
    if state[ST_STARTED] == 0.0:  # first sample: integrator at the measured mean pitch
        pitch_seed(state, params, (est[0] + est[1] + est[2]) / 3.0, is_pi)
