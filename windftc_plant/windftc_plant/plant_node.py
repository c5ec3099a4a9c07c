"""Plant node: the simulated 4.8 MW benchmark turbine on the windftc contract.

Publishes ``/clock``, the raw duplicated sensors and the ground truth; reads
the pitch and torque commands and the fault parameters from the injector.

Lockstep (default, ``lockstep:=true``): sample ``t_k`` is published, then the
plant waits until the pitch command, the torque command and the plant
parameters stamped ``t_k`` have all arrived before integrating to
``t_{k+1}``.  Deterministic and as fast as the graph allows.  A rejected
command fills no slot (the valid one that follows is used).  If the graph
makes no progress for ``retransmit_timeout`` seconds (default 0.03 s, a
few periods: a lost sample), sample ``t_k`` is sent again, with the wait
doubling on every further re-send of the same step (up to 2 s); downstream
nodes answer repeats from their cache.

Wall clock (``lockstep:=false``): a timer steps the plant every ``dt /
realtime_factor`` seconds (HIL style).  The clock starts once sample 0 has
been answered (the pitch and torque commands, and every other input that has
a publisher; re-sent meanwhile, as in lockstep), so the loop is closed
before wall time counts, or after ``first_commands_timeout`` (10 s; 0: at
once) without an answer; from then on nothing waits for anything.  A
command that is late or missing is held and counted as a missed period;
the :mod:`~windftc_plant.supervisor` goes to the safe state (feather, torque
ramped down) after ``timeout_periods`` (10) missed periods or on overspeed, and
before the first commands arrive (the plant runs alone, logging what it
waits for).  The node-level parameters are read at start
(:data:`~windftc_interfaces.rosio.RUN_PARAMS`); ``ros2 param set`` refuses them.  After a timeout it re-arms by itself once commands flow again
for ``rearm_periods`` (100); after an overspeed or a ``trip``, ``reset`` on
``/windftc/supervisor/command`` re-arms it.  What
was applied, the supervisor state, the command age, the missed periods and
the sample-to-command latency are published on ``/windftc/plant/applied``.
The supervisor is on in wall-clock mode; in lockstep only with
``supervisor:=true`` (off by default: lockstep reproduces the in-process run
bit for bit).

The plant is the plant block of the scenario's diagram (the block with
update inputs; for ``ch4`` the compiled
:class:`~windftc_plant.turbine.TurbineComponent`), built by the block's
factory exactly as in-process: its output kernel gives the published
sample, its update kernel integrates with the received commands.  Any plant
component works here if it has ``t`` (its current time), ``k`` and
``hold_inputs()`` (update inputs that hold its present actuators, used in wall-clock
mode before any controller speaks); ``ensure(k)`` extends its tables if it has any.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.component import as_array
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.blockparams import BlockParameters
from windftc_interfaces.config import ConfigError
from windftc_interfaces.diagram import diagram
from windftc_interfaces.lockstep import InputSets
from windftc_interfaces.rosio import (ClockOutput, VectorInput, VectorOutput, WindftcNode,
                                      RecorderReady, declare_run_params, declare_schema,
                                      qos_profile, spin_node,
                                      string_msg, string_publisher)

from .supervisor import SCHEMA as SUPERVISOR_SCHEMA
from .supervisor import Supervisor, age_in_periods

#: Longest wait between two re-sends of one lockstep sample (s).
MAX_RETRANSMIT_WAIT = 2.0
#: Exit status of a plant that found another graph's /clock in its ROS domain.
EXIT_SECOND_GRAPH = 3


class PlantNode(WindftcNode):
    """The plant block as the node that steps the run (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__("plant", **kwargs)
        scenario = self.declare_fixed("scenario", "thesis_ch4", "scenario name or file")
        run = declare_run_params(self)
        self.lockstep = bool(run["lockstep"])
        self.wait_for_recorder = bool(run["wait_for_recorder"])
        # -1: the mode's default (1 in lockstep: the injector; 0 in wall-clock: run alone)
        n = int(run["expect_subscribers"])
        self.expect_subscribers = n if n >= 0 else (1 if self.lockstep else 0)
        self.retransmit_timeout = float(run["retransmit_timeout"])
        self.realtime_factor = float(run["realtime_factor"])
        self.progress = bool(run["progress"])
        # Back-pressure from the recorder: never run further ahead of what it
        # has written than this (well inside the 10000-sample queues).
        self.max_lead = int(run["max_lead_steps"])
        self.first_commands_timeout = float(self.declare_fixed(
            "first_commands_timeout", 10.0, "wall clock: how long sample 0 waits for its "
            "commands (re-sent meanwhile) before the clock starts anyway, in the safe state (s); "
            "0: start at once"))
        self._recorded_k = None
        duration = float(self.declare_fixed("duration", -1.0, "run length (s); <= 0: the scenario's"))
        sc = load_scenario(scenario)
        if duration > 0:
            sc = sc.with_overrides(duration=duration)
        self.scenario = sc
        self.dt = sc.dt
        dia = diagram(sc.diagram)
        self.block = next(b for b in dia.blocks if b.update_inputs)
        self.parameters = BlockParameters(self, self.block, sc, now=lambda: self.k * self.dt)
        self.plant = self.parameters.component
        if abs(getattr(self.plant, "dt", sc.dt) - sc.dt) > 1e-12 * sc.dt:
            raise ConfigError(f"node {self.get_name()}", "dt", "the plant steps with the "
                              f"scenario's dt ({sc.dt:g} s): set dt in the scenario file")
        self.plant.reset()
        self._warm_up()
        self.n_steps = sc.n_steps
        self.k = 0
        self.exit_code = 0
        self.retransmits = 0
        self.throttled = 0
        self.missed = 0
        self.before_first = 0  # wall clock: periods before the first commands arrived
        self._had_commands = False

        self.clock = ClockOutput(self)
        # first output: the sensors the graph reads; the others (truth) go to the recorder
        self.outputs = [VectorOutput(self, k) for k in self.block.outputs]
        self.out_raw = self.outputs[0]
        self.status = string_publisher(self, "run_status")
        self.in_keys = self.block.update_inputs
        # lockstep at the diagram's rates: a command of a slower block (the ch6 aero load at
        # 100 Hz) is waited for on its own samples only and held in between
        sched = dia.schedule(sc.dt, {self.block.name: self.plant}, scenario=sc)
        self._in_ratio = {key: sched.topic_ratio(key) for key in self.in_keys}
        self._sets = InputSets(self.in_keys, int(round(sc.dt * 1e9)), 1, self._in_ratio)
        self._pending = self._sets.pending
        self._latest = {key: None for key in self.in_keys}
        self._latest_t = {key: None for key in self.in_keys}
        self.inputs = {key: VectorInput(self, key, self._make_cb(key)) for key in self.in_keys}
        for key, vin in self.inputs.items():  # commands advance by their block's period
            vin.guard.widen(self.dt * self._in_ratio[key])

        # ------------------------------------------------------- supervisor
        sup = self.declare_fixed("supervisor", not self.lockstep,
                                 "the supervisor (safe state on a lost controller or overspeed)")
        self._sup_keys = ("cmd_pitch", "cmd_torque")
        self.supervisor = None
        if bool(sup) and all(k in self.in_keys for k in self._sup_keys):
            values = declare_schema(self, SUPERVISOR_SCHEMA)
            tp = getattr(self.plant, "turbine_params", None)
            self.supervisor = Supervisor(
                sc.dt, getattr(tp, "beta_max", math.radians(90.0)),
                getattr(tp, "omega_nom", 162.0), **values)
            self.create_subscription(String, TOPICS["supervisor_command"].name, self._on_sup_cmd,
                                     qos_profile(TOPICS["supervisor_command"].qos))
        self.add_on_set_parameters_callback(self._on_set)
        self._truth_i = None
        if "truth" in self.block.outputs:
            names = TOPICS["truth"].channel_names
            self._truth_i = (self.block.outputs.index("truth"), names.index("omega_g"),
                             names.index("tau_g"))
        self._last_outs = None
        self.applied_out = VectorOutput(self, "applied") if not self.lockstep else None
        self._sample_wall = {}  # k -> monotonic time sample t_k was published (wall-clock mode)
        self._complete_wall = {}  # k -> time the last command for t_k arrived
        self.latency = []  # seconds, sample published -> its commands received
        self._sup_state = None

        self._ready = RecorderReady(self) if self.wait_for_recorder else None
        if self.wait_for_recorder:
            self._recorded_k = -1
            self.create_subscription(Clock, TOPICS["recorder_progress"].name, self._on_recorded,
                                     qos_profile(TOPICS["recorder_progress"].qos), raw=True)
        self.started = False
        self._priming = None  # wall clock: monotonic time sample 0 went out, until its commands came
        self._prime_timer = None
        self.done = False
        self._last_k_seen = -1
        self._stuck_ticks = 0
        self._next_resend = 1
        self._waiting_logged = 0.0
        self._created = time.monotonic()
        self.status.publish(string_msg("waiting"))
        self._start_timer = self.create_timer(0.05, self._try_start)
        self.create_timer(0.5, self._check_other_graphs)
        if self.lockstep:
            self._watchdog = self.create_timer(self.retransmit_timeout, self._watch)
        self.get_logger().info(
            f"scenario '{sc.name}': {self.n_steps} steps of {sc.dt:g} s, "
            f"{'lockstep' if self.lockstep else 'wall clock'}"
            + (f", supervisor on (timeout {self.supervisor.timeout_periods} periods, re-arm after "
               f"{self.supervisor.rearm_periods} periods of commands, overspeed "
               f"> {self.supervisor.limit:.1f} rad/s)" if self.supervisor else ""))

    def _warm_up(self) -> None:
        """Compile the output and update kernels now (not on the first step); restore the state."""
        arrays = getattr(self.plant, "arrays", None)
        if arrays is None:
            return
        saved = [a.copy() for a in arrays()]
        try:
            self.plant.step(self.plant.t)
            hold = getattr(self.plant, "hold_inputs", None)
            if hold is not None:
                self._update(*hold())
        except Exception as exc:  # a warm-up is an optimisation only: never fail start-up on it
            self.get_logger().warning(f"kernel warm-up skipped: {exc}")
        finally:
            for a, v in zip(self.plant.arrays(), saved):
                a[...] = v

    def _on_set(self, params):
        """``ros2 param set``: plant parameters by the block path, supervisor ones to it."""
        from rcl_interfaces.msg import SetParametersResult

        res = self.parameters.on_set([p for p in params if p.name not in SUPERVISOR_SCHEMA])
        if not res.successful:
            return res
        changes = []
        for p in params:
            if p.name in SUPERVISOR_SCHEMA and self.supervisor is not None:
                par, value = SUPERVISOR_SCHEMA[p.name], p.value
                if par.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
                    value = float(value)
                problem = par.check(value)
                if problem:
                    return SetParametersResult(successful=False, reason=problem)
                changes.append((p.name, int(value) if par.kind == "int" else value))
        for name, value in changes:
            setattr(self.supervisor, name, value)
            self.note_parameter_change(f"t={self.k * self.dt:.2f}: supervisor {name}={value}")
        return SetParametersResult(successful=True)

    # ----------------------------------------------------------- start/stop
    def _on_sup_cmd(self, msg: String) -> None:
        word = msg.data.strip().lower()
        if word == "reset":
            self.supervisor.request_reset()
            self.get_logger().info("supervisor: reset requested (re-arms once commands are fresh)")
        elif word == "trip":
            self.supervisor.force_trip()
            self.get_logger().warning("supervisor: safe state by command")
        else:
            self.rejects.reject(TOPICS["supervisor_command"].name, f"unknown command {msg.data!r}")
            return
        self.publish_diagnostics()

    def _on_recorded(self, data: bytes) -> None:
        from windftc_interfaces import cdr

        self._recorded_k = int(round(cdr.decode_clock(data) / self.scenario.dt))
        if self.started and not self.done:
            self._advance()

    def _check_other_graphs(self) -> None:
        """Stop at once if a second /clock publisher (another graph's plant, a replay) is in
        this ROS domain: two graphs would mix their samples silently."""
        if self.done or self.exit_code:
            return
        try:
            infos = self.get_publishers_info_by_topic(self.clock.pub.topic_name)
        except Exception:  # the context is going down
            return
        if len(infos) <= 1:
            return
        import os

        from windftc_interfaces.fastspin import request_stop

        others = sorted({f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos})
        self.get_logger().error(
            f"a second graph in ROS domain {os.environ.get('ROS_DOMAIN_ID', '0')}: "
            f"{len(infos)} publishers on {self.clock.pub.topic_name} (nodes {', '.join(others)}); "
            "run each graph in its own ROS_DOMAIN_ID")
        self.exit_code = EXIT_SECOND_GRAPH
        request_stop()

    def waiting_for(self):
        """What the start check still waits for (empty: ready)."""
        out = []
        ready = self._ready.waiting() if self._ready is not None else ""
        if ready:
            out.append(ready)
        have = self.out_raw.pub.get_subscription_count()
        if have < self.expect_subscribers:
            out.append(f"{self.expect_subscribers} subscribers of {self.out_raw.pub.topic_name} "
                       f"(have {have})")
        if self.wait_for_recorder and (any(o.pub.get_subscription_count() < 1 for o in self.outputs)
                                       or self.clock.pub.get_subscription_count() < 1):
            out.append("the recorder's subscriptions")
        if self.lockstep:
            out += [f"a publisher on {self.inputs[k].name}" for k in self.in_keys
                    if self.inputs[k].sub.get_publisher_count() == 0]
        return out

    def _try_start(self) -> None:
        if self.started:
            return
        waits = self.waiting_for()
        if waits:
            now = time.monotonic()
            if now - self._waiting_logged > 5.0 and now - self._created > 1.0:
                self._waiting_logged = now
                self.get_logger().info("waiting for " + "; ".join(waits))
            return
        self.started = True
        self._start_timer.cancel()
        self.get_logger().info("graph ready, starting")
        self.status.publish(string_msg("running"))
        self._publish_sample()
        if not self.lockstep and not self.done:
            if self.first_commands_timeout > 0:
                self._priming = time.monotonic()
                self._prime_gap = self.retransmit_timeout
                self._prime_next = self._priming + self._prime_gap
                self._prime_timer = self.create_timer(self.retransmit_timeout, self._prime)
            else:
                self._start_clock()

    def _answered(self, key: str) -> bool:
        t = self._latest_t[key]
        return t is not None and abs(t - self.plant.t) < 0.5 * self.dt

    def _prime(self) -> None:
        """Wall clock, before the clock starts: sample 0 waits for its commands, re-sent at
        doubling intervals as in lockstep, so the loop is closed end to end (every hop
        discovered, every block ready) before wall time counts.  Without this a start
        under load ran its first periods in the safe state (blades feathering) and every
        figure of the run changed with how long the graph took to answer."""
        if self._priming is None or self.done:
            return
        now = time.monotonic()
        # every input with a publisher (a graph without an injector runs too), and the
        # supervisor's commands in any case
        must = self._sup_keys if self.supervisor is not None else ()
        missing = [self.inputs[k].name for k in self.in_keys if not self._answered(k)]
        waits = [k for k in self.in_keys if not self._answered(k)
                 and (k in must or self.inputs[k].sub.get_publisher_count() > 0)]
        if not waits and len(missing) < len(self.in_keys):
            self.get_logger().info(f"the first commands after {now - self._priming:.3f} s: "
                                   "starting the clock")
            self._start_clock()
        elif now - self._priming >= self.first_commands_timeout:
            self.get_logger().warning(
                f"no {', '.join(missing)} for t={self.plant.t:.2f} s within "
                f"{self.first_commands_timeout:g} s (first_commands_timeout): starting the clock "
                "anyway" + (", the supervisor holds the safe state" if self.supervisor else ""))
            self._start_clock()
        elif now >= self._prime_next:
            self.retransmits += 1
            self._publish_outputs()  # same state -> the same sample again
            self._prime_gap = min(2.0 * self._prime_gap, MAX_RETRANSMIT_WAIT)
            self._prime_next = now + self._prime_gap

    def _start_clock(self) -> None:
        if self._prime_timer is not None:
            self._prime_timer.cancel()
        self._priming = None
        # the wait for sample 0's commands is start-up, not a loop latency
        self._sample_wall.pop(self.k, None)
        self._complete_wall.pop(self.k, None)
        period = self.scenario.dt / max(self.realtime_factor, 1e-6)
        self.create_timer(period, self._wallclock_step)

    def _finish(self) -> None:
        self.done = True
        self.publish_diagnostics()  # the final counters reach the recorder before 'done'
        self.status.publish(string_msg(f"done {self.n_steps}"))
        lat = self.latency_summary()
        self.get_logger().info(f"done: {self.n_steps} steps, {self.retransmits} retransmits, "
                               f"{self.throttled} waits for the recorder, {self.missed} missed periods"
                               + (f", latency {lat}" if lat else ""))
        if self.progress:
            print(f"progress {self.n_steps} {self.n_steps}", flush=True)
        # Let the last samples leave before the process ends: with the recorder's
        # back-pressure, until it has written the last sample (a reliable writer that
        # goes away loses what its readers have not acknowledged yet), at most 60 s.
        self._done_wall = time.monotonic()
        self.create_timer(0.1, self._shutdown)

    def _shutdown(self) -> None:
        from windftc_interfaces.fastspin import request_stop

        waited = time.monotonic() - self._done_wall
        behind = self._recorded_k is not None and self._recorded_k < self.n_steps
        if waited < 0.5 or (behind and waited < 60.0):
            return
        request_stop()  # spin_node shuts the context down outside any callback

    # -------------------------------------------------------------- stepping
    def _publish_outputs(self) -> None:
        t = self.plant.t
        outs = self.plant.step(t)  # output kernel: the sample of the current state
        self._last_outs = outs
        self.clock.publish(t)
        for o, v in zip(self.outputs, outs):
            o.publish(t, v)
        self.last_output_wall = time.monotonic()

    def _update(self, *inputs) -> None:
        """Update kernel: integrate t_k -> t_k+1 with the commands of t_k."""
        ensure = getattr(self.plant, "ensure", None)
        if ensure is not None:
            ensure(self.plant.k)
        self.plant.update(self.plant.t, *(as_array(v) for v in inputs))

    def _publish_sample(self) -> None:
        self._publish_outputs()
        if not self.lockstep:
            self._sample_wall[self.k] = time.monotonic()
        if self.progress and self.k % 1000 == 0:
            print(f"progress {self.k} {self.n_steps}", flush=True)
        if self.k >= self.n_steps:
            self._finish()

    def _ns(self) -> int:
        from windftc_interfaces import cdr

        return cdr.time_ns(*cdr.split_time(self.plant.t))

    def stamp_horizon_ns(self) -> int:
        """Latest plausible command stamp: the sample published last, plus half a period.

        A command stamped later answers a sample that does not exist yet: it is rejected
        (:class:`~windftc_interfaces.rosio.VectorInput`), so in wall-clock mode it is never
        applied as fresh, and in lockstep it never fills a slot.
        """
        return self._ns() + int(0.5 * self.dt * 1e9)

    def vector_inputs(self):
        return list(self.inputs.values())

    def _make_cb(self, key):
        def cb(t, values, ok):
            if not ok or values is None:
                return  # rejected (counted by VectorInput): fills no slot, changes nothing
            ns = int(round(t * 1e9))
            if self._latest_t[key] is None or t >= self._latest_t[key]:
                self._latest[key], self._latest_t[key] = values, t
            if self.done or not self.started:
                return
            if self.lockstep:
                self._sets.offer(key, ns, values)
                self._advance()
            elif self._priming is not None:
                self._prime()
            elif self.k in self._sample_wall and abs(t - self.plant.t) < 0.5 * self.dt:
                if all(self._answered(k) for k in self.in_keys):
                    self._complete_wall.setdefault(self.k, time.monotonic())
        return cb

    def _advance(self) -> None:
        now = self._ns()
        while not self.done:
            if not self._sets.complete(now):
                return
            if self._recorded_k is not None and self.k - self._recorded_k > self.max_lead:
                self.throttled += 1
                return  # resumed by _on_recorded
            vals = self._sets.take(now)  # held commands of slower blocks included
            if self.supervisor is not None:
                vals = self._supervise(vals, {k: 0 for k in self.in_keys})
            self._update(*vals)
            self.k += 1
            self._publish_sample()
            now = self._ns()

    def _watch(self) -> None:
        """Lockstep: re-send the sample when the graph made no progress (a lost message)."""
        if not self.started or self.done:
            return
        throttled = self._recorded_k is not None and self.k - self._recorded_k > self.max_lead
        if self.k != self._last_k_seen or throttled:
            self._last_k_seen = self.k
            self._stuck_ticks, self._next_resend = 0, 1
            return
        self._stuck_ticks += 1
        if self._stuck_ticks >= self._next_resend:
            self.retransmits += 1
            missing = [self.inputs[k].name for k in self._sets.required(self._ns())
                       if self._ns() not in self._pending[k]]
            self.get_logger().warning(
                f"no {', '.join(missing)} for t={self.plant.t:.2f} s in "
                f"{self._stuck_ticks * self.retransmit_timeout:.2f} s: re-sending the sample",
                throttle_duration_sec=2.0)
            self._publish_outputs()  # same state -> the same sample again
            self._next_resend = min(2 * self._next_resend,
                                    max(1, int(MAX_RETRANSMIT_WAIT / self.retransmit_timeout)))
            self._stuck_ticks = 0

    # ------------------------------------------------------------ supervisor
    def _supervise(self, vals, ages):
        ip, it = (self.in_keys.index(k) for k in self._sup_keys)
        if self._truth_i is not None and self._last_outs is not None:
            o, iw, itau = self._truth_i
            omega_g, tau_now = float(self._last_outs[o][iw]), float(self._last_outs[o][itau])
        else:
            omega_g, tau_now = 0.0, 0.0
        held = self.plant.hold_inputs()
        beta, tau = self.supervisor.step(
            self.plant.t, ages["cmd_pitch"], ages["cmd_torque"], omega_g,
            vals[ip], None if vals[it] is None else float(vals[it][0]), tau_now)
        vals = list(vals)
        vals[ip], vals[it] = beta.copy(), tau.copy()
        for i, v in enumerate(vals):
            if v is None:
                vals[i] = held[i]
        state = self.supervisor.status()
        if state != self._sup_state:
            if self.supervisor.safe:  # (rclpy: one severity per call site)
                self.get_logger().warning(f"supervisor at t={self.plant.t:.2f} s: {state}")
            else:
                self.get_logger().info(f"supervisor at t={self.plant.t:.2f} s: {state}")
            self._sup_state = state
            self.publish_diagnostics()
        return vals

    def _wallclock_step(self) -> None:
        if self.done or not self.started:
            return
        t = self.plant.t
        ages = {k: age_in_periods(t, self._latest_t[k], self.dt) for k in self.in_keys}
        age = max(ages[k] for k in self.in_keys if k in self._sup_keys) if self.supervisor else \
            max(ages.values())
        if age > 0:
            if self._had_commands:
                self.missed += 1  # late or missing: the last command is held
            else:
                self.before_first += 1  # nothing to hold yet: waiting (counted apart)
        else:
            self._had_commands = True
        vals = [self._latest[k] for k in self.in_keys]
        if self.supervisor is not None:
            vals = self._supervise(vals, ages)
            if self.supervisor.cause == 4 and time.monotonic() - self._waiting_logged > 5.0:
                self._waiting_logged = time.monotonic()
                self.get_logger().info(
                    "safe state held: waiting for commands on "
                    + ", ".join(self.inputs[k].name for k in self._sup_keys if self._latest[k] is None))
        elif any(v is None for v in vals):  # no controller yet: hold the present actuators
            held = self.plant.hold_inputs()
            vals = [v if v is not None else h for v, h in zip(vals, held)]
        w = self._sample_wall.pop(self.k, None)
        c = self._complete_wall.pop(self.k, None)
        lat = (c - w) if (w is not None and c is not None) else -1.0
        if lat >= 0:
            self.latency.append(lat)
        if self.applied_out is not None:
            sup = self.supervisor
            ip = self.in_keys.index("cmd_pitch") if "cmd_pitch" in self.in_keys else None
            it = self.in_keys.index("cmd_torque") if "cmd_torque" in self.in_keys else None
            beta = list(vals[ip]) if ip is not None else [0.0] * 3
            tau = float(vals[it][0]) if it is not None else 0.0
            self.applied_out.publish(t, (*beta, tau, float(sup.safe) if sup else 0.0,
                                         float(sup.cause) if sup else 0.0, float(min(age, 1 << 20)),
                                         float(self.missed), lat))
        self._update(*vals)
        self.k += 1
        self._publish_sample()

    def latency_summary(self) -> str:
        if not self.latency:
            return ""
        x = np.asarray(self.latency) * 1e3
        return (f"p50 {np.percentile(x, 50):.3f} ms, p99 {np.percentile(x, 99):.3f} ms, "
                f"max {x.max():.3f} ms over {len(x)} samples")

    def health_warning(self) -> str:
        s = self.supervisor
        return f"supervisor {s.status()}" if s is not None and s.safe else ""

    def diagnostic_values(self):
        out = {"step": str(self.k), "steps": str(self.n_steps),
               "mode": "lockstep" if self.lockstep else "wall clock",
               "retransmits": str(self.retransmits), "throttled by recorder": str(self.throttled),
               "missed periods": str(self.missed),
               "periods before the first commands": str(self.before_first),
               **{f"input {k}": self.inputs[k].name for k in self.in_keys}}
        if not self.started:
            out["waiting for"] = "; ".join(self.waiting_for())
        if self.supervisor is not None:
            s = self.supervisor
            out.update({"supervisor": s.status(), "supervisor trips": str(s.trips),
                        "supervisor automatic re-arms": str(s.rearms),
                        "supervisor reset pending": str(s.reset_pending)})
        lat = self.latency_summary()
        if lat:
            out["command latency"] = lat
        return out


def main(args=None) -> int:
    return spin_node(PlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
