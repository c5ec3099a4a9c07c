"""Plant-side supervisor: the safe state on a lost controller or overspeed (issue 11, item 5).

Pure NumPy, no ROS: the plant node calls :meth:`Supervisor.step` once per
period with what it knows (age of the newest pitch and torque commands in
periods, the generator speed, the commands) and applies what it returns.

* **Armed**: the commands pass through unchanged.  A late or lost command
  is *held* by the plant (the newest accepted command stays in force) and
  counted as a missed period; the supervisor only watches its age.
* **Trip** when a command is ``timeout_periods`` periods old, when
  ``omega_g`` exceeds ``overspeed_factor`` x nominal (default 1.1), or on an
  explicit ``trip``.
* **Safe state** (after NREL ROSCO's shutdown mode): every blade commanded
  to feather (``beta_max``; the actuator then moves at its rate limit, the
  maximum rate) and the torque reference ramped from its last applied value
  to zero at ``torque_ramp`` N*m/s.
* **Re-arm.**  The start-up state is "no commands yet" (cause 4), which arms
  by itself on the first fresh commands.  After a *command timeout* it
  re-arms by itself once both commands have stayed younger than
  ``timeout_periods`` for ``rearm_periods`` consecutive periods, this
  period's are fresh (age 0) and the speed is below the overspeed limit
  (``rearm_periods`` 0: never by itself).  After an *overspeed* or an
  explicit ``trip`` it re-arms only on ``reset`` (the request stays pending
  until the commands are fresh and the speed is below the limit); a
  ``reset`` also re-arms a timeout trip at once.

The policy (issue 20, item 11).  A timeout trips on the *absence* of
commands, and that cause is observable: once commands flow again for
``rearm_periods`` the cause is gone, so the supervisor may lift the safe
state itself (a restarted controller, a link that came back).  An overspeed
trip happens while fresh commands were being applied, so fresh commands are
no evidence that its cause is gone; an explicit ``trip`` is an operator's
decision.  Both need an operator's ``reset``.

The default timeout is 10 periods (0.1 s at 100 Hz).  With independent
losses of probability ``p`` per period a run of ``n`` losses in a row
occurs about ``p**n`` per period: at 10 % loss, ``n`` = 3 trips about once
per 1000 periods (10 s at 100 Hz; ros2_control's 3-period default was meant
for a loss-free bus), ``n`` = 10 once per 1e10 periods (3 years).  A 4-6
period scheduler stall of a loaded host is ridden through too.  The cost
is bounded: a lost controller holds its last command for 0.1 s before the
blades start to feather, during which the rotor (inertia time constant of
seconds) barely moves; the overspeed trip is independent of the timeout.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from windftc_interfaces.schema import Param, ParamSchema

#: Safe-state causes (the ``cause`` channel of ``/windftc/plant/applied``).
NONE, PITCH_TIMEOUT, TORQUE_TIMEOUT, OVERSPEED, NO_COMMANDS, FORCED = 0, 1, 2, 3, 4, 5
CAUSES = {NONE: "armed", PITCH_TIMEOUT: "pitch command timeout",
          TORQUE_TIMEOUT: "torque command timeout", OVERSPEED: "generator overspeed",
          NO_COMMANDS: "no commands yet", FORCED: "trip command"}

SCHEMA = ParamSchema([
    Param("timeout_periods", 10, "1", "command timeout: periods without a fresh pitch or torque "
          "command before the safe state (the last command is held meanwhile); 10 rides through "
          "isolated losses and scheduler stalls", low=1, high=1000, kind="int"),
    Param("rearm_periods", 100, "1", "automatic re-arm after a command timeout: consecutive "
          "periods with both commands younger than timeout_periods (and the last one fresh) "
          "before the safe state is lifted; 0 = only on 'reset'.  Overspeed and 'trip' always "
          "need 'reset'", low=0, high=1000000, kind="int"),
    Param("overspeed_factor", 1.1, "1", "overspeed trip: omega_g above this x nominal",
          low=1.0, high=2.0),
    Param("torque_ramp", 3000.0, "N*m/s", "safe state: generator torque ramp-down rate",
          low=1.0, high=1.0e6),
], "supervisor")


class Supervisor:
    """The supervisor of one plant; ``dt`` (s), ``beta_max`` (rad), ``omega_nom`` (rad/s)."""

    def __init__(self, dt: float, beta_max: float, omega_nom: float,
                 timeout_periods: int = 10, overspeed_factor: float = 1.1,
                 torque_ramp: float = 3000.0, rearm_periods: int = 100):
        self.dt = float(dt)
        self.beta_max = float(beta_max)
        self.omega_nom = float(omega_nom)
        self.timeout_periods = int(timeout_periods)
        self.overspeed_factor = float(overspeed_factor)
        self.torque_ramp = float(torque_ramp)
        self.rearm_periods = int(rearm_periods)
        self.out_pitch = np.zeros(3)
        self.out_torque = np.zeros(1)
        self.reset()

    def reset(self) -> None:
        self.safe = True
        self.cause = NO_COMMANDS
        self.reset_pending = False
        self.trips = 0
        self.rearms = 0  # automatic re-arms after a command timeout
        self.flowing = 0  # consecutive periods with both commands within the timeout
        self.tripped_at: Optional[float] = None
        self.tau_applied: Optional[float] = None

    @property
    def limit(self) -> float:
        return self.overspeed_factor * self.omega_nom

    def request_reset(self) -> None:
        self.reset_pending = True

    def force_trip(self) -> None:
        self._trip(FORCED, None)

    def _trip(self, cause: int, t: Optional[float]) -> None:
        if not self.safe:
            self.trips += 1
            self.tripped_at = t
        self.safe, self.cause = True, cause
        self.reset_pending = False

    def step(self, t: float, pitch_age: int, torque_age: int, omega_g: float,
             beta_cmd: Optional[Sequence[float]], tau_cmd: Optional[float],
             tau_now: float) -> Tuple[np.ndarray, np.ndarray]:
        """Applied ``(beta_ref[3], tau_g_ref[1])`` for the step from ``t``.

        ``pitch_age`` / ``torque_age``: periods since the newest command
        (0 = the command of this sample; a large number if none ever came);
        ``beta_cmd`` / ``tau_cmd``: the newest commands (None if none yet);
        ``tau_now``: the torque in force (start of the ramp).
        """
        have = beta_cmd is not None and tau_cmd is not None
        fresh = pitch_age == 0 and torque_age == 0 and have
        within = have and max(pitch_age, torque_age) < self.timeout_periods
        self.flowing = self.flowing + 1 if within else 0
        over = not (omega_g <= self.limit)  # NaN counts as overspeed
        if over:
            self._trip(OVERSPEED, t)
        elif not self.safe:
            if pitch_age >= self.timeout_periods:
                self._trip(PITCH_TIMEOUT, t)
            elif torque_age >= self.timeout_periods:
                self._trip(TORQUE_TIMEOUT, t)
        elif fresh and (self.cause == NO_COMMANDS or self.reset_pending):
            self.safe, self.cause, self.reset_pending = False, NONE, False
        elif (fresh and self.cause in (PITCH_TIMEOUT, TORQUE_TIMEOUT) and self.rearm_periods > 0
              and self.flowing >= self.rearm_periods):
            self.safe, self.cause = False, NONE
            self.rearms += 1
        if self.safe:
            start = self.tau_applied if self.tau_applied is not None else tau_now
            self.out_pitch[:] = self.beta_max
            self.out_torque[0] = max(0.0, start - self.torque_ramp * self.dt)
        else:
            self.out_pitch[:] = beta_cmd
            self.out_torque[0] = tau_cmd
        self.tau_applied = float(self.out_torque[0])
        return self.out_pitch, self.out_torque

    def status(self) -> str:
        return "safe: " + CAUSES[self.cause] if self.safe else "armed"


def age_in_periods(t_now: float, t_cmd: Optional[float], dt: float) -> int:
    """Whole periods between the sample ``t_now`` and a command stamped ``t_cmd``."""
    if t_cmd is None:
        return 1 << 30
    return max(0, int(math.floor((t_now - t_cmd) / dt + 0.5)))
