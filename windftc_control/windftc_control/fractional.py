"""Fractional-order operators: Grunwald-Letnikov, Riemann-Liouville, Caputo, Oustaloup.

Seed sections 2.3 (eqs. ``GrindEQ__F1_``..``GrindEQ__F4_``) and 4.4
(eq. ``GrindEQ__4-20_``).  Every operator exists twice:

* a *streaming* class advanced one sample at a time (controllers, sliding
  surfaces), with explicit state, ``reset()`` and ``step(x) -> y``;
* a *batch* function for whole signals (analysis, tests), which gives the same
  numbers as the streaming class to round-off.

Sign convention (that of eq. ``GrindEQ__4-20_`` and ``GrindEQ__4-21_``, not the
reversed one of the prose in section 2.3): ``alpha > 0`` is a derivative,
``alpha < 0`` an integral of order ``-alpha``.  Time is in seconds; ``dt`` is
the sample time ``T`` of eq. ``GrindEQ__4-20_``.  Signals are taken as zero
before the first sample (G-L) or as starting at the first sample ``t0``
(R-L, Caputo).

``memory`` is the short-memory window in seconds (Podlubny's short-memory
principle): only the last ``L = round(memory / dt)`` past samples enter the
convolution, so a step costs O(L).  ``memory=None`` keeps the full history
(the reference mode; O(n) per step, for tests and offline analysis).

The streaming arithmetic is compiled (numba ``@njit(cache=True)``, no
``fastmath``): an operator is a constant table and a state vector
(:func:`op_step`, :func:`op_free`, :func:`op_commit`); the classes here and the
pitch laws of :mod:`windftc_control.fopid` run the same kernels.

Every streaming operator is linear in its current input: ``y = gain0 * x +
free()``, where ``free()`` is the response to a zero current input.  The
controllers use that split for conditional-integration anti-windup.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np
from numba import njit

__all__ = [
    "gl_weights", "gl", "caputo", "riemann_liouville", "oustaloup_zpk",
    "oustaloup_response", "GLDerivative", "GLIntegral", "CaputoL1",
    "RiemannLiouville", "OustaloupFilter", "make_operator", "METHODS",
]

#: Methods accepted by :func:`make_operator`.
METHODS = ("gl", "caputo", "rl", "oustaloup")


# ---------------------------------------------------------------------------
# weights
# ---------------------------------------------------------------------------
def gl_weights(alpha: float, n: int) -> np.ndarray:
    """G-L weights ``w_k = (-1)^k binom(alpha, k)``, ``k = 0..n-1`` (eq. ``GrindEQ__4-20_``).

    Uses the recursion ``w_k = w_{k-1} (1 - (alpha + 1) / k)``, which equals
    the Gamma-function form of eq. ``GrindEQ__4-20_`` without overflowing.
    """
    if n <= 0:
        return np.zeros(0)
    k = np.arange(1, n, dtype=float)
    return np.concatenate(([1.0], np.cumprod(1.0 - (alpha + 1.0) / k)))


def _pow0(k: np.ndarray, p: float) -> np.ndarray:
    """``k**p`` with ``0**p`` taken as its limit 0 also for ``p == 0``."""
    out = np.power(k, p)
    out[k == 0] = 0.0
    return out


def _l_weights(alpha: float, n: int) -> np.ndarray:
    """Convolution weights of the L1/L2 Caputo schemes and the product-trapezoid integral.

    Applied to a signal ``g`` with ``g = 0`` at and before ``t0`` they give
    ``sum_j c_j g_{n-j}`` (to be multiplied by :func:`_l_scale`):

    * ``-1 < alpha < 0``: product trapezoidal rule for the integral of order
      ``nu = -alpha`` (Diethelm), ``c_0 = 1``, ``c_m = (m+1)^q - 2 m^q + (m-1)^q``,
      ``q = nu + 1``; order 2.
    * ``0 < alpha <= 1``: L1 scheme, ``b_k = (k+1)^(1-alpha) - k^(1-alpha)``,
      ``c_j = b_j - b_{j-1}``; order ``2 - alpha``.
    * ``1 < alpha <= 2``: L2 scheme on centred second differences
      ``d2 g_{n-k+1}`` weighted by ``b_k = (k+1)^(2-alpha) - k^(2-alpha)``
      (the newest interval uses ``d2 g_n``); order 1 (set by that newest
      interval), with a much smaller constant than the backward form.
    """
    if n <= 0:
        return np.zeros(0)
    m = np.arange(n + 2, dtype=float)
    if alpha < 0.0:
        q = 1.0 - alpha
        c = np.empty(n)
        c[0] = 1.0
        if n > 1:
            mm = m[1:n]
            c[1:] = (mm + 1.0) ** q - 2.0 * mm ** q + (mm - 1.0) ** q
        return c
    if alpha <= 1.0:
        b = _pow0(m[1:n + 1], 1.0 - alpha) - _pow0(m[:n], 1.0 - alpha)
        return b - np.concatenate(([0.0], b[:-1]))
    b = _pow0(m[1:n + 2], 2.0 - alpha) - _pow0(m[:n + 1], 2.0 - alpha)
    # centred second differences: interval k uses d2 g_{n-k+1} (centre t_{n-k}),
    # except the newest interval, which has no future sample and uses d2 g_n
    b = np.concatenate(([b[0] + b[1]], b[2:]))[:n]
    b1 = np.concatenate(([0.0], b[:-1]))
    b2 = np.concatenate(([0.0, 0.0], b[:-2]))[:n]
    return b - 2.0 * b1 + b2


def _l_scale(alpha: float, dt: float) -> float:
    if alpha < 0.0:
        return dt ** (-alpha) / math.gamma(2.0 - alpha)
    if alpha <= 1.0:
        return dt ** (-alpha) / math.gamma(2.0 - alpha)
    return dt ** (-alpha) / math.gamma(3.0 - alpha)


def _window(memory: Optional[float], dt: float) -> Optional[int]:
    if memory is None:
        return None
    if not memory > 0.0:
        raise ValueError(f"memory must be > 0 s or None, got {memory!r}")
    return max(1, int(round(memory / dt)))


def _check_dt(dt: float) -> float:
    dt = float(dt)
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive finite time in s, got {dt!r}")
    return dt


# ---------------------------------------------------------------------------
# compiled streaming core (one home of every streaming operator's arithmetic)
# ---------------------------------------------------------------------------
# An operator is two float64 arrays: a constant table ``tab`` and a state
# vector ``st``.  The laws of :mod:`windftc_control.fopid` and the classes
# below run the same ``op_*`` kernels on them.
#
# tab: [kind, scale, c0, L, k0, k1, alpha, dt, second, riemann, gain, nsec, <data>]
#   OP_NONE       gain = constant gain0 (1: plain gain, 0: absent term)
#   OP_GL, OP_IV  data = past weights c_1..c_L of the short-memory convolution
#   OP_OUST       data = b0[nsec], b1[nsec], a1[nsec], cum[nsec] (Tustin sections)
# st:  [n, pos, x0, s, <data>]
#   OP_GL, OP_IV  data = doubled ring buffer (2L) of the last L inputs, newest
#                 at ``pos`` (the window is always the contiguous st[4+pos:4+pos+L])
#   OP_OUST       data = xin[nsec], yout[nsec], free-response scratch[nsec];
#                 st[2] = 1 while the scratch holds this sample's free response
OP_NONE, OP_GL, OP_IV, OP_OUST = 0, 1, 2, 3
T_KIND, T_SCALE, T_C0, T_L, T_K0, T_K1, T_ALPHA, T_DT, T_SECOND, T_RIEMANN, T_GAIN, T_NSEC = range(12)
T_HEAD = 12
S_N, S_POS, S_X0, S_S = range(4)
S_HEAD = 4


@njit(cache=True)
def conv_history(tab, st):
    """``sum_{k=1..L} c_k x[n-k]`` over the ring buffer (G-L, eq. ``GrindEQ__4-20_``).

    One BLAS ``ddot`` of the weights and the contiguous window: the same sum
    as :func:`conv_history_direct` in another (fixed, vectorised) order, equal
    to it to rounding (``tests/fractional/test_fast_memory.py``) and 4-5x
    faster at the 3000 taps of the pitch laws' 30 s window (docs/fractional.md).
    """
    L = int(tab[T_L])
    p = S_HEAD + int(st[S_POS])
    return np.dot(tab[T_HEAD:T_HEAD + L], st[p:p + L])


@njit(cache=True)
def conv_history_direct(tab, st):
    """The reference of :func:`conv_history`: the sum one term at a time, newest first."""
    L = int(tab[T_L])
    p = S_HEAD + int(st[S_POS])
    acc = 0.0
    for k in range(L):
        acc += tab[T_HEAD + k] * st[p + k]
    return acc


@njit(cache=True)
def conv_push(tab, st, x):
    """Store the newest input (oldest one drops out of the window)."""
    L = int(tab[T_L])
    p = int(st[S_POS]) - 1
    if p < 0:
        p += L
    st[S_HEAD + p] = x
    st[S_HEAD + p + L] = x
    st[S_POS] = p
    st[S_N] += 1.0


@njit(cache=True)
def op_gain0(tab, st):
    """Gain from the current input to the output (``y = gain0 x + free``)."""
    kind = int(tab[T_KIND])
    if kind == OP_GL:
        return tab[T_SCALE] * tab[T_C0]
    if kind == OP_IV:
        n = st[S_N]
        if n == 0.0:
            if tab[T_RIEMANN] != 0.0 and tab[T_ALPHA] > 0.0:
                return tab[T_DT] ** (-tab[T_ALPHA])
            return 0.0
        if n == 1.0 and tab[T_SECOND] != 0.0:
            return tab[T_K1] * tab[T_DT] ** (-tab[T_ALPHA])
        return tab[T_SCALE] * tab[T_C0]
    if kind == OP_OUST:
        ns = int(tab[T_NSEC])
        return tab[T_GAIN] * (tab[T_HEAD + 4 * ns - 1] if ns > 0 else 1.0)
    return tab[T_GAIN]


@njit(cache=True)
def op_free(tab, st):
    """Response to a zero current input (the operator's memory)."""
    kind = int(tab[T_KIND])
    if kind == OP_GL:
        return tab[T_SCALE] * conv_history(tab, st)
    if kind == OP_IV:
        n = st[S_N]
        alpha, dt = tab[T_ALPHA], tab[T_DT]
        if n == 0.0:
            return 0.0
        x0, s = st[S_X0], st[S_S]
        k0, k1 = tab[T_K0], tab[T_K1]
        if n == 1.0 and tab[T_SECOND] != 0.0:
            return (k0 - k1) * x0 * dt ** (-alpha)
        t = n * dt
        shift = x0 + s * t
        poly = 0.0
        if k0 != 0.0:
            poly += k0 * x0 * t ** (-alpha)
        if k1 != 0.0:
            poly += k1 * s * t ** (1.0 - alpha)
        return tab[T_SCALE] * (conv_history(tab, st) - tab[T_C0] * shift) + poly
    if kind == OP_OUST:
        ns = int(tab[T_NSEC])
        u = 0.0
        for i in range(ns):
            u = (tab[T_HEAD + i] * u + tab[T_HEAD + ns + i] * st[S_HEAD + i]
                 - tab[T_HEAD + 2 * ns + i] * st[S_HEAD + ns + i])
            st[S_HEAD + 2 * ns + i] = u
        st[S_X0] = 1.0
        return tab[T_GAIN] * u
    return 0.0


@njit(cache=True)
def _oust_step(tab, st, x):
    ns = int(tab[T_NSEC])
    u = x
    for i in range(ns):
        y = (tab[T_HEAD + i] * u + tab[T_HEAD + ns + i] * st[S_HEAD + i]
             - tab[T_HEAD + 2 * ns + i] * st[S_HEAD + ns + i])
        st[S_HEAD + i] = u
        st[S_HEAD + ns + i] = y
        u = y
    st[S_X0] = 0.0
    return tab[T_GAIN] * u


@njit(cache=True)
def op_commit(tab, st, x):
    """Advance the memory with input ``x`` (after :func:`op_free` of the same sample)."""
    kind = int(tab[T_KIND])
    if kind == OP_GL:
        conv_push(tab, st, x)
    elif kind == OP_IV:
        n = st[S_N]
        if n == 0.0:
            st[S_X0] = x
            conv_push(tab, st, 0.0)
        elif n == 1.0 and tab[T_SECOND] != 0.0:
            st[S_S] = (x - st[S_X0]) / tab[T_DT]
            conv_push(tab, st, 0.0)
        else:
            conv_push(tab, st, x - st[S_X0] - st[S_S] * n * tab[T_DT])
    elif kind == OP_OUST:
        if st[S_X0] == 0.0:  # free() not called for this sample
            _oust_step(tab, st, x)
            return
        ns = int(tab[T_NSEC])
        prev = x
        for i in range(ns):
            y = tab[T_HEAD + 3 * ns + i] * x + st[S_HEAD + 2 * ns + i]
            st[S_HEAD + i] = prev
            st[S_HEAD + ns + i] = y
            prev = y
        st[S_X0] = 0.0


@njit(cache=True)
def op_step(tab, st, x):
    """One sample of the operator: ``y = gain0 x + free()``, then commit ``x``."""
    if int(tab[T_KIND]) == OP_OUST:
        return _oust_step(tab, st, x)
    y = op_gain0(tab, st) * x + op_free(tab, st)
    op_commit(tab, st, x)
    return y


@njit(cache=True)
def op_run(tab, st, x, y):
    """Feed the signal ``x`` through the operator into ``y`` (state carried on)."""
    for i in range(x.shape[0]):
        y[i] = op_step(tab, st, x[i])


def _head(kind, **kw) -> np.ndarray:
    h = np.zeros(T_HEAD)
    h[T_KIND] = kind
    for k, v in kw.items():
        h[globals()["T_" + k.upper()]] = v
    return h


def none_tables(gain0: float) -> Tuple[np.ndarray, np.ndarray]:
    """Tables of an absent operator: ``y = gain0 * x`` (1: plain gain, 0: no term)."""
    return _head(OP_NONE, gain=gain0), np.zeros(S_HEAD)


def conv_tables(kind: int, past: np.ndarray, **head) -> Tuple[np.ndarray, np.ndarray]:
    """Tables of a convolution operator with past weights ``c_1..c_L``."""
    L = len(past)
    tab = np.concatenate((_head(kind, l=L, **head), np.asarray(past, dtype=float)))
    return tab, np.zeros(S_HEAD + 2 * L)


def grow_tables(tab: np.ndarray, st: np.ndarray, past: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Full memory: the same operator with a longer window ``len(past)``, history kept."""
    L, L2 = int(tab[T_L]), len(past)
    ntab = np.concatenate((tab[:T_HEAD], np.asarray(past, dtype=float)))
    ntab[T_L] = L2
    nst = np.zeros(S_HEAD + 2 * L2)
    nst[:S_HEAD] = st[:S_HEAD]
    p = S_HEAD + int(st[S_POS])
    hist = st[p:p + L]
    nst[S_HEAD:S_HEAD + L] = hist
    nst[S_HEAD + L2:S_HEAD + L2 + L] = hist
    nst[S_POS] = 0.0
    return ntab, nst


def reset_state(tab: np.ndarray, st: np.ndarray) -> None:
    """Zero an operator's state in place (no past, first sample next)."""
    st[:] = 0.0


_FULL_CAP = 1024


class _Operator:
    """Common interface: ``gain0``, ``free()``, ``commit(x)``, ``step(x)``, ``reset()``.

    A thin wrapper over the compiled tables (``self.tab``, ``self.st``) and the
    ``op_*`` kernels.  Full memory (``memory=None``) is a window that grows
    (doubling, history kept) before it would forget a sample.
    """

    alpha: float
    dt: float
    tab: np.ndarray
    st: np.ndarray
    window: Optional[int] = None
    _weights_fn = None

    def _ensure(self) -> None:
        if self.window is None and self._weights_fn is not None and self.st[S_N] >= self.tab[T_L]:
            L2 = 2 * int(self.tab[T_L])
            self.tab, self.st = grow_tables(self.tab, self.st, self._weights_fn(L2 + 1)[1:])

    def reset(self) -> None:
        if self.window is None and self._weights_fn is not None and self.tab[T_L] > _FULL_CAP:
            self.tab, self.st = conv_tables(int(self.tab[T_KIND]), self._weights_fn(_FULL_CAP + 1)[1:],
                                            **self._head_kw)
        self.st[:] = 0.0

    @property
    def gain0(self) -> float:
        return op_gain0(self.tab, self.st)

    def free(self) -> float:
        self._ensure()
        return op_free(self.tab, self.st)

    def commit(self, x: float) -> None:
        self._ensure()
        op_commit(self.tab, self.st, float(x))

    def step(self, x: float) -> float:
        """Advance one sample with input ``x``; return the operator output."""
        self._ensure()
        return op_step(self.tab, self.st, float(x))

    def run(self, x: Sequence[float]) -> np.ndarray:
        """Feed a whole signal through a fresh copy of this operator's state."""
        self.reset()
        x = np.ascontiguousarray(x, dtype=float)
        y = np.empty_like(x)
        if self.window is None and self._weights_fn is not None:
            for i in range(len(x)):
                y[i] = self.step(x[i])
            return y
        op_run(self.tab, self.st, x, y)
        return y

    def _build_conv(self, kind: int, weights_fn, window: Optional[int], **head) -> None:
        self.window = window
        self._weights_fn = weights_fn
        c = weights_fn((_FULL_CAP if window is None else window) + 1)
        self._head_kw = dict(head, c0=float(c[0]))
        self.tab, self.st = conv_tables(kind, c[1:], **self._head_kw)


class GLDerivative(_Operator):
    """Grunwald-Letnikov derivative (``alpha > 0``) or integral (``alpha < 0``), eq. ``GrindEQ__4-20_``.

    ``y[n] = T^-alpha * sum_{k=0}^{L} w_k x[n-k]`` with ``x = 0`` before the
    first sample; first-order accurate; converges to the Riemann-Liouville
    operator with lower terminal at the first sample.

    Parameters
    ----------
    alpha : float
        Order, any real number.
    dt : float
        Sample time ``T`` [s].
    memory : float or None
        Short-memory window [s] (``L = round(memory/dt)`` past samples), or
        ``None`` for full memory.
    """

    def __init__(self, alpha: float, dt: float, memory: Optional[float] = None):
        self.alpha = float(alpha)
        self.dt = _check_dt(dt)
        self._scale = self.dt ** (-self.alpha)
        a = self.alpha
        self._build_conv(OP_GL, lambda n: gl_weights(a, n), _window(memory, self.dt),
                         scale=self._scale, alpha=a, dt=self.dt)


def GLIntegral(order: float, dt: float, memory: Optional[float] = None) -> GLDerivative:
    """G-L fractional integral of ``order > 0`` (``D^-order``), eq. ``GrindEQ__4-20_``."""
    return GLDerivative(-float(order), dt, memory)


class _InitialValueOperator(_Operator):
    """Caputo/R-L on the shifted signal ``g = x - x0 - s (t - t0)`` plus closed forms.

    The polynomial part removed from the input is differentiated/integrated
    exactly (``D^a t^k = Gamma(k+1)/Gamma(k+1-a) t^(k-a)``); the rest goes
    through the L1/L2/product-trapezoid convolution with zero pre-history.
    ``s`` (only for ``1 < alpha <= 2``) is the slope of the first interval;
    the Caputo derivative of that linear part is zero, so its error does not
    matter for Caputo.
    """

    _riemann = False

    def __init__(self, alpha: float, dt: float, memory: Optional[float] = None):
        alpha = float(alpha)
        if not (-1.0 < alpha <= 2.0) or alpha == 0.0:
            raise ValueError(f"order must be in (-1, 0) or (0, 2], got {alpha!r}")
        self.alpha = alpha
        self.dt = _check_dt(dt)
        self._scale = _l_scale(alpha, self.dt)
        self._second = alpha > 1.0
        # coefficients of the closed-form terms in x0 and s (zero where 1/Gamma has a pole)
        integer = alpha in (1.0, 2.0)
        self._k0 = 1.0 / math.gamma(1.0 - alpha) if (alpha < 0.0 or self._riemann) and not integer else 0.0
        self._k1 = 1.0 / math.gamma(2.0 - alpha) if self._riemann and self._second and not integer else 0.0
        self._build_conv(OP_IV, lambda n: _l_weights(alpha, n), _window(memory, self.dt),
                         scale=self._scale, k0=self._k0, k1=self._k1, alpha=alpha, dt=self.dt,
                         second=float(self._second), riemann=float(self._riemann))


class CaputoL1(_InitialValueOperator):
    """Caputo derivative by the L1 (``0 < alpha <= 1``) / L2 (``1 < alpha <= 2``) scheme.

    ``-1 < alpha < 0`` gives the fractional integral (product trapezoidal
    rule), which is the same for Caputo and R-L.  Orders of accuracy for
    smooth signals: ``2 - alpha`` (L1), 1 (L2), 2 (integral).
    The Caputo derivative of a constant is zero (unlike R-L, eq. ``GrindEQ__F1_``).

    Parameters
    ----------
    alpha : float
        Order in ``(-1, 0) U (0, 2]``.
    dt : float
        Sample time [s].
    memory : float or None
        Short-memory window [s] for the convolution tail; ``None`` = full.
    """


class RiemannLiouville(_InitialValueOperator):
    """Riemann-Liouville derivative/integral (eq. ``GrindEQ__F1_``) with lower terminal at the first sample.

    Computed as Caputo + the initial-value terms
    ``x0 t^-alpha / Gamma(1-alpha) + x'(0) t^(1-alpha) / Gamma(2-alpha)``,
    so that ``D^alpha c = c t^-alpha / Gamma(1 - alpha)`` exactly.  At ``t = 0``
    (where the R-L derivative of a non-zero value is singular) the G-L value
    ``T^-alpha x0`` is returned.  Orders ``(-1, 0) U (0, 2]``.
    """

    _riemann = True


# ---------------------------------------------------------------------------
# batch functions
# ---------------------------------------------------------------------------
def _conv_batch(x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Causal linear convolution ``y_n = sum_k c_k x_{n-k}`` (no wrap-around)."""
    n = len(x)
    if n == 0:
        return np.zeros(0)
    if len(c) * n <= 4_000_000:
        return np.convolve(x, c)[:n]
    from scipy.signal import fftconvolve  # zero-padded: linear, not circular

    return fftconvolve(x, c)[:n]


def gl(x: Sequence[float], alpha: float, dt: float, memory: Optional[float] = None) -> np.ndarray:
    """Batch G-L derivative/integral of a whole signal (same numbers as :class:`GLDerivative`)."""
    x = np.asarray(x, dtype=float)
    dt = _check_dt(dt)
    L = _window(memory, dt)
    c = gl_weights(alpha, len(x) if L is None else min(L + 1, len(x)))
    return dt ** (-alpha) * _conv_batch(x, c)


def _iv_batch(x, alpha, dt, memory, riemann):
    x = np.asarray(x, dtype=float)
    dt = _check_dt(dt)
    op = (RiemannLiouville if riemann else CaputoL1)(alpha, dt, memory)  # validates alpha
    n = len(x)
    if n == 0:
        return np.zeros(0)
    L = op.window
    t = dt * np.arange(n)
    x0 = x[0]
    s = (x[1] - x0) / dt if (alpha > 1.0 and n > 1) else 0.0
    g = x - x0 - s * t
    c = _l_weights(alpha, n if L is None else min(L + 1, n))
    y = op._scale * _conv_batch(g, c)
    tt = t[1:]
    if op._k0:
        y[1:] += op._k0 * x0 * tt ** (-alpha)
    if op._k1:
        y[1:] += op._k1 * s * tt ** (1.0 - alpha)
    y[0] = dt ** (-alpha) * x0 if (riemann and alpha > 0.0) else 0.0
    return y


def caputo(x: Sequence[float], alpha: float, dt: float, memory: Optional[float] = None) -> np.ndarray:
    """Batch Caputo derivative/integral (same numbers as :class:`CaputoL1`)."""
    return _iv_batch(x, alpha, dt, memory, False)


def riemann_liouville(x: Sequence[float], alpha: float, dt: float,
                      memory: Optional[float] = None) -> np.ndarray:
    """Batch Riemann-Liouville derivative/integral (same numbers as :class:`RiemannLiouville`)."""
    return _iv_batch(x, alpha, dt, memory, True)


# ---------------------------------------------------------------------------
# Oustaloup
# ---------------------------------------------------------------------------
def oustaloup_zpk(gamma: float, wb: float, wh: float, N: int = 5) -> Tuple[np.ndarray, np.ndarray, float]:
    """Oustaloup recursive approximation of ``s^gamma`` on ``[wb, wh]`` rad/s (eqs. ``GrindEQ__F3_``/``F4_``).

    ``s^gamma ~= K prod_{n=-N}^{N} (s + w_z,n) / (s + w_p,n)`` with
    ``w_z,n = wb (wh/wb)^((n + N + (1-gamma)/2) / (2N+1))``,
    ``w_p,n = wb (wh/wb)^((n + N + (1+gamma)/2) / (2N+1))`` and ``K = wh^gamma``.
    The seed's printed exponents are garbled (the ``/(2N+1)`` binds to the
    last term only), and with its normalised factors ``1 + s/w`` the gain
    would have to be ``wb^gamma``; this is the standard form (Oustaloup et
    al., IEEE TCS-I 47(1), 2000).  Valid for ``-1 < gamma < 1``.

    Returns
    -------
    zeros, poles : ndarray
        Continuous-time zeros and poles [rad/s] (negative reals).
    gain : float
        ``K`` of the zpk form ``K prod (s - z)/(s - p)``.
    """
    if not (-1.0 < gamma < 1.0):
        raise ValueError(f"Oustaloup needs -1 < gamma < 1, got {gamma!r}")
    if not (0.0 < wb < wh):
        raise ValueError(f"need 0 < wb < wh, got wb={wb!r}, wh={wh!r}")
    if int(N) != N or N < 1:
        raise ValueError(f"N must be a positive integer, got {N!r}")
    N = int(N)
    n = np.arange(-N, N + 1, dtype=float)
    r = wh / wb
    wz = wb * r ** ((n + N + 0.5 * (1.0 - gamma)) / (2 * N + 1))
    wp = wb * r ** ((n + N + 0.5 * (1.0 + gamma)) / (2 * N + 1))
    return -wz, -wp, wh ** gamma


def oustaloup_response(w: Sequence[float], gamma: float, wb: float, wh: float, N: int = 5) -> np.ndarray:
    """Complex frequency response of the continuous Oustaloup model at ``w`` [rad/s]."""
    z, p, k = oustaloup_zpk(gamma, wb, wh, N)
    s = 1j * np.asarray(w, dtype=float)
    h = np.full(s.shape, k, dtype=complex)
    for zi, pi in zip(z, p):
        h *= (s - zi) / (s - pi)
    return h


class OustaloupFilter(_Operator):
    """Discrete Oustaloup operator ``s^gamma``: a cascade of first-order IIR sections.

    ``gamma = m + f`` is split into an integer part ``m`` (``m`` backward
    differences, or ``-m`` trapezoidal integrators) and a fractional part
    ``f`` in ``[-1/2, 1/2]`` approximated by :func:`oustaloup_zpk` and
    discretized section by section with Tustin's rule.  Cost O(2N+1) per
    step, no memory growth.  Outside ``[wb, wh]`` the operator is an integer
    order one (``s^m``): in particular an Oustaloup integral (``gamma < 0``)
    has a finite DC gain, i.e. no integral action below ``wb``.

    Parameters
    ----------
    gamma : float
        Order (any real).
    wb, wh : float
        Band [rad/s]; ``wh`` must be below the Nyquist frequency ``pi/dt``.
    N : int
        ``2N + 1`` zero/pole pairs.
    dt : float
        Sample time [s].
    """

    def __init__(self, gamma: float, wb: float, wh: float, N: int, dt: float):
        self.alpha = self.gamma = float(gamma)
        self.dt = _check_dt(dt)
        if wh >= math.pi / self.dt:
            raise ValueError(f"wh = {wh} rad/s is not below the Nyquist frequency {math.pi / self.dt:.4g} rad/s")
        m = int(round(self.gamma))
        f = self.gamma - m
        self.integer_order = m
        self.fractional_order = f
        sections = []  # (b0, b1, a1): y = b0 x + b1 x1 - a1 y1
        c = 2.0 / self.dt
        gain = 1.0
        if abs(f) > 1e-12:
            z, p, k = oustaloup_zpk(f, wb, wh, N)
            self.zpk = (z, p, k)
            gain = k
            for zi, pi in zip(z, p):
                # (s - zi)/(s - pi) with s = c (1 - q)/(1 + q), q = z^-1
                den = c - pi
                sections.append(((c - zi) / den, (-c - zi) / den, (-c - pi) / den))
        else:
            self.zpk = (np.zeros(0), np.zeros(0), 1.0)
        for _ in range(max(m, 0)):  # backward difference s ~ (1 - q)/T
            sections.append((1.0 / self.dt, -1.0 / self.dt, 0.0))
        for _ in range(max(-m, 0)):  # trapezoid 1/s ~ T/2 (1 + q)/(1 - q)
            sections.append((0.5 * self.dt, 0.5 * self.dt, -1.0))
        self._gain = gain
        self._sec = sections
        b0 = [sec[0] for sec in sections]
        # gain from the current input to each section's output (outputs are
        # linear in x: y_i = G_i x + f_i), so commit() after free() is O(n) cheap
        cum, g = [], 1.0
        for v in b0:
            g *= v
            cum.append(g)
        ns = len(sections)
        data = np.array(b0 + [s[1] for s in sections] + [s[2] for s in sections] + cum, dtype=float)
        self.tab = np.concatenate((_head(OP_OUST, gain=gain, nsec=ns, alpha=self.gamma, dt=self.dt), data))
        self.st = np.zeros(S_HEAD + 3 * ns)
        self.reset()

    def reset(self) -> None:
        self.st[:] = 0.0

    def frequency_response(self, w: Sequence[float]) -> np.ndarray:
        """Frequency response of the discrete filter at ``w`` [rad/s] (``z = exp(j w dt)``)."""
        q = np.exp(-1j * np.asarray(w, dtype=float) * self.dt)
        h = np.full(q.shape, self._gain, dtype=complex)
        for b0, b1, a1 in self._sec:
            h *= (b0 + b1 * q) / (1.0 + a1 * q)
        return h


# ---------------------------------------------------------------------------
# factory
# ---------------------------------------------------------------------------
def make_operator(method: str, alpha: float, dt: float, memory: Optional[float] = None,
                  wb: float = 0.01, wh: Optional[float] = None, N: int = 5) -> _Operator:
    """Build a streaming operator of order ``alpha`` by method name.

    ``method``: ``"gl"`` (Grunwald-Letnikov), ``"caputo"`` (L1/L2),
    ``"rl"`` (Riemann-Liouville) or ``"oustaloup"`` (band ``[wb, wh]``,
    ``wh`` defaulting to a fifth of the Nyquist frequency).
    """
    if method == "gl":
        return GLDerivative(alpha, dt, memory)
    if method == "caputo":
        return CaputoL1(alpha, dt, memory)
    if method == "rl":
        return RiemannLiouville(alpha, dt, memory)
    if method == "oustaloup":
        return OustaloupFilter(alpha, wb, wh if wh is not None else 0.2 * math.pi / dt, N, dt)
    raise ValueError(f"unknown fractional method {method!r} (choose from {', '.join(METHODS)})")
