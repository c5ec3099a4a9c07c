"""The machine's own scheduling floor: how late a thread wakes up for a periodic deadline.

A wall-clock graph meets its 100 Hz deadline only if every hop of the loop
(plant timer -> fault injector -> observer -> controllers -> plant) is
scheduled in time; on shared, loaded cores that fails without any fault of
the software.  :class:`SchedulingProbe` measures it from the outside: a thread
that sleeps to absolute deadlines every ``period`` and records how late each
wake-up was.  Tests and the bench use it to tell the machine's floor from a
regression of the graph (issue 20, item 13): they print it, scale the
allowance of missed periods by it, and run the wall-clock part slower
(``realtime_factor`` < 1) when the machine cannot keep the period.

No ROS, no NumPy in the thread (a wake-up costs only ``time.monotonic``).
"""
from __future__ import annotations

import math
import random
import threading
import time
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

#: Sequential wake-ups per period of the wall-clock loop (plant, injector, observer,
#: controllers): a period is missed if any of them is late enough.
LOOP_HOPS = 4


@dataclass(frozen=True)
class Floor:
    """Summary of a probe: wake-ups, their lateness (s, sorted) and the fraction late by more
    than ``budget``."""

    period: float
    budget: float
    wakeups: int
    late_fraction: float
    p50_ms: float
    p99_ms: float
    max_ms: float
    lateness: Tuple[float, ...] = ()

    def late_for(self, budget: float) -> float:
        """Fraction of the wake-ups late by more than ``budget`` s."""
        return sum(1 for v in self.lateness if v > budget) / len(self.lateness) \
            if self.lateness else math.nan

    def miss_fraction(self, period: Optional[float] = None, hops: int = LOOP_HOPS,
                      draws: int = 20000, seed: int = 0) -> float:
        """Fraction of periods a ``hops``-hop loop of ``period`` (default the probe's) would miss
        from scheduling alone: the probability that the lateness of ``hops`` independent
        wake-ups adds up to more than the period, bootstrapped from the probe's samples
        (``draws`` sums, seeded).  The loop's own processing time is not in it."""
        if not self.lateness:
            return math.nan
        period = self.period if period is None else float(period)
        rng = random.Random(seed)
        x, n = self.lateness, len(self.lateness)
        over = sum(1 for _ in range(draws) if sum(x[rng.randrange(n)] for _ in range(hops)) > period)
        return over / draws

    def realtime_factor(self, dt: float, limit: float = 0.02,
                        choices: Sequence[float] = (1.0, 0.5, 0.25)) -> float:
        """The fastest of ``choices`` at which a loop of period ``dt / factor`` would miss at
        most ``limit`` of its periods from scheduling alone (the slowest if none)."""
        for f in choices:
            if self.miss_fraction(dt / f) <= limit:
                return f
        return choices[-1]

    def __str__(self) -> str:
        return (f"scheduling floor: {self.wakeups} wake-ups every {self.period * 1e3:g} ms, "
                f"lateness p50 {self.p50_ms:.2f} / p99 {self.p99_ms:.2f} / max {self.max_ms:.2f} ms, "
                f"{100 * self.late_fraction:.2f} % late by > {self.budget * 1e3:g} ms")


def _percentile(sorted_x: List[float], q: float) -> float:
    if not sorted_x:
        return math.nan
    i = min(len(sorted_x) - 1, max(0, int(math.ceil(q * len(sorted_x))) - 1))
    return sorted_x[i]


class SchedulingProbe:
    """A thread waking every ``period`` s; lateness of each wake-up (s).

    Use as a context manager around the work it should measure beside, or call
    :func:`measure` for a probe of its own.  ``budget`` (default a quarter
    period, the share of one hop of :data:`LOOP_HOPS`) is the lateness counted.
    """

    def __init__(self, period: float = 0.01, budget: float | None = None):
        if not period > 0:
            raise ValueError(f"period must be > 0, got {period!r}")
        self.period = float(period)
        self.budget = float(budget) if budget is not None else self.period / LOOP_HOPS
        self.lateness: List[float] = []
        self.times: List[float] = []  # time.monotonic() of each deadline
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="scheduling-probe")

    def _run(self) -> None:
        due = time.monotonic() + self.period
        while not self._stop.is_set():
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            now = time.monotonic()
            while due <= now:  # every deadline passed meanwhile was met this late
                self.lateness.append(now - due)
                self.times.append(due)
                due += self.period

    def __enter__(self) -> "SchedulingProbe":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(5.0)

    def floor(self, since: float = -math.inf, until: float = math.inf) -> Floor:
        """The floor over the deadlines between ``since`` and ``until`` (``time.monotonic``)."""
        x = sorted(v for t, v in zip(self.times, self.lateness) if since <= t <= until)
        n = len(x)
        late = sum(1 for v in x if v > self.budget)
        return Floor(self.period, self.budget, n, late / n if n else math.nan,
                     _percentile(x, 0.5) * 1e3, _percentile(x, 0.99) * 1e3,
                     (x[-1] if x else math.nan) * 1e3, tuple(x))


def measure(seconds: float = 2.0, period: float = 0.01) -> Floor:
    """Probe for ``seconds`` (blocking) and return the floor."""
    probe = SchedulingProbe(period)
    with probe:
        probe._stop.wait(seconds)
    return probe.floor()
