"""F3: DFIG rotor-current sensor faults on scheduled windows (thesis sec. 6.4/6.5).

Compiled core (``@njit(cache=True)``, no fastmath) of the chapter-6 fault
injector.  It sits between the DFIG plant (:mod:`windftc_plant.dfig`) and
the observers/controllers: the raw ``dfig_raw`` vector passes through with
``i_dr`` / ``i_qr`` corrupted inside the windows, and the ground-truth
activation per channel is published as ``dfig_fault_state = [f_i_dr, f_i_qr]``.

Window table (``capacity x N_COLS`` float64), one row per window:
``[start, end, channel (0 i_dr, 1 i_qr), kind, value]`` with kinds

* ``BIAS``  : ``y = i + value``  [A]
* ``GAIN``  : ``y = value * i``  (loss of effectiveness / over-reading)
* ``STUCK`` : ``y = value``      (sensor stuck at a constant) [A]
* ``LOSS``  : ``y = 0``          (signal lost)

The seed gives only the windows; the kind and size of each is chosen here
(:data:`SEC64`, :data:`SEC65`, recorded in docs/ch6.md).  The lumped model
uncertainty of eq. 6-14 (``d = 50 % f + 50 % h u``) is a property of the
plant, not of a sensor: it is applied by the DFIG kernel through its
``d_f, d_h`` parameters (:data:`THESIS_UNCERTAINTY`, and
:func:`windftc_plant.dfig.lumped_uncertainty` re-exported here).
"""
from __future__ import annotations

from typing import Dict, Iterable, List, Sequence, Tuple

import numpy as np
from numba import njit

from windftc_interfaces.component import Component
from windftc_interfaces.schema import ParamSchema
from windftc_interfaces.contract import layout

#: the two rotor-current channels of ``dfig_raw`` it corrupts (positions from the contract)
O_IDR, O_IQR = layout("dfig_raw").index("i_dr"), layout("dfig_raw").index("i_qr")

BIAS, GAIN, STUCK, LOSS = 0, 1, 2, 3
KIND_CODES = {"bias": BIAS, "gain": GAIN, "stuck": STUCK, "loss": LOSS}
CHANNEL_CODES = {"i_dr": 0, "i_qr": 1}
C_START, C_END, C_CHAN, C_KIND, C_VAL = range(5)
N_COLS = 5

CHANNELS: Dict[str, Tuple[str, ...]] = {
    "dfig_raw": layout("dfig_raw"),
    "dfig_sensors": layout("dfig_sensors"),
    "dfig_fault_state": layout("dfig_fault_state"),
}

#: (start, end, channel, kind, value) of the seed's windows; kinds/sizes chosen here.
#: Sec. 6.4 (ASE study, 50 s): i_dr 25-35 s; i_qr 15-20 s and 35-45 s.
SEC64: Tuple[Tuple[float, float, str, str, float], ...] = (
    (15.0, 20.0, "i_qr", "gain", 0.5),      # 50 % loss of effectiveness
    (25.0, 35.0, "i_dr", "bias", 300.0),    # +300 A offset (~0.1 pu of 2899 A)
    (35.0, 45.0, "i_qr", "stuck", -1000.0),  # stuck at -1000 A (outside the operating range)
)
#: Sec. 6.5 (SMO study, 200 s): i_dr 35-50, 120-140 s; i_qr 15-35, 65-75, 150-170 s.
SEC65: Tuple[Tuple[float, float, str, str, float], ...] = (
    (15.0, 35.0, "i_qr", "bias", -250.0),
    (35.0, 50.0, "i_dr", "gain", 0.7),
    (65.0, 75.0, "i_qr", "stuck", -1000.0),
    (120.0, 140.0, "i_dr", "loss", 0.0),
    (150.0, 170.0, "i_qr", "gain", 1.5),
)
#: eq. 6-14: d = 50 % f + 50 % h u -> DFIG parameters d_f, d_h
THESIS_UNCERTAINTY = {"d_f": 0.5, "d_h": 0.5}


def window_table(windows: Iterable[Sequence]) -> np.ndarray:
    """The float64 table of ``(start, end, channel, kind, value)`` windows (sorted by start)."""
    rows = sorted(windows, key=lambda w: float(w[0]))
    tb = np.zeros((max(len(rows), 1), N_COLS))
    for r, (start, end, chan, kind, val) in enumerate(rows):
        if not float(end) > float(start):
            raise ValueError(f"window {start}-{end}: end must follow start")
        tb[r] = (float(start), float(end), CHANNEL_CODES[chan], KIND_CODES[kind], float(val))
    return tb


@njit(cache=True)
def apply_current_faults(t, table, n, i_dr, i_qr, out2, active2):
    """Faulty ``(i_dr, i_qr)`` of sample ``t`` into ``out2``; activations into ``active2``."""
    y0 = i_dr
    y1 = i_qr
    active2[0] = 0.0
    active2[1] = 0.0
    for r in range(n):
        if table[r, C_START] > t:
            break
        if t >= table[r, C_END]:
            continue
        ch = int(table[r, C_CHAN])
        kind = int(table[r, C_KIND])
        v = table[r, C_VAL]
        y = y0 if ch == 0 else y1
        if kind == BIAS:
            y = y + v
        elif kind == GAIN:
            y = v * y
        elif kind == STUCK:
            y = v
        else:
            y = 0.0
        if ch == 0:
            y0 = y
        else:
            y1 = y
        active2[ch] = 1.0
    out2[0] = y0
    out2[1] = y1


@njit(cache=True)
def current_fault_output(t, state, params, table, raw, sensors, fault_state):
    """Protocol kernel: ``raw`` (``dfig_raw``) -> ``sensors`` (``dfig_sensors``) + activations."""
    for i in range(raw.shape[0]):
        sensors[i] = raw[i]
    out2 = np.empty(2)
    apply_current_faults(t, table, int(state[0]), raw[O_IDR], raw[O_IQR], out2, fault_state)
    sensors[O_IDR] = out2[0]
    sensors[O_IQR] = out2[1]


class CurrentFaultInjector(Component):
    """The F3 block: ``arrays() = (state=[n_windows], params=[], table)``."""

    NAME = "dfig_fault_injector"
    INPUTS = ("dfig_raw",)
    OUTPUTS = ("dfig_sensors", "dfig_fault_state")
    SCHEMA = ParamSchema([], name="dfig_fault_injector")
    output_kernel = staticmethod(current_fault_output)

    def __init__(self, windows: Iterable[Sequence] = SEC64):
        self.windows: List[tuple] = [tuple(w) for w in windows]
        self._table = window_table(self.windows)
        self._state = np.array([float(len(self.windows))])
        self._params = np.zeros(0)

    def arrays(self):
        return (self._state, self._params, self._table)

    def reset(self) -> None:
        self._table[:] = window_table(self.windows)
        self._state[0] = float(len(self.windows))

    def active(self, t: float) -> Tuple[int, int]:
        """Ground truth ``(i_dr faulty, i_qr faulty)`` at ``t``."""
        a = [0, 0]
        for s, e, ch, _k, _v in self.windows:
            if s <= t < e:
                a[CHANNEL_CODES[ch]] = 1
        return a[0], a[1]


def current_fault_component(scenario, windows=None) -> CurrentFaultInjector:
    """The ``dfig_fault_injector`` block: the scenario's ``current_faults`` windows (``windows``:
    replace them, ``(start, end, channel, kind, value)``)."""
    return CurrentFaultInjector(tuple(scenario.current_faults if windows is None else windows))


__all__ = ["current_fault_component", "CurrentFaultInjector", "SEC64", "SEC65", "THESIS_UNCERTAINTY", "window_table",
           "apply_current_faults", "current_fault_output", "KIND_CODES",
           "BIAS", "GAIN", "STUCK", "LOSS", "CHANNELS"]
