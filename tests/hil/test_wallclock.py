"""Issue 11 wall-clock mode, supervisor and drills, each bounded in time, waits on events.

* ``windftc run --clock wall`` (through the latency bench with a short window): same bag
  layout, the applied commands recorded, report works, every node stops at the duration.
* The plant alone in wall-clock mode: safe state held while it logs what it waits for; the
  supervisor through the node (arm, command timeout, re-arm on commands + ``reset``).
* Drill: SIGKILL the pitch controller mid-run at 16 m/s: safe within the command timeout,
  no overspeed above 1.1 x nominal, automatic re-arm after a restart.
* Drill: 10 % of the estimates lost between observer and pitch controller in lockstep.
"""
from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rosprobe import GRAPH_60S, Diags, joint_state, spin_until, stamp, start, stop

pytestmark = pytest.mark.ros
import rclpy  # noqa: E402,F401  (required: an import error fails, it does not skip)
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from windftc_interfaces.contract import TOPICS, layout  # noqa: E402
from windftc_interfaces.rosio import qos_profile  # noqa: E402

WINDFTC = [sys.executable, "-m", "windftc.cli"]
HERE = Path(__file__).resolve().parent
APPLIED = {n: i for i, n in enumerate(layout("applied"))}


def test_wallclock_run_latency_bench_and_report(tmp_path, capsys):
    """`windftc run --clock wall`: recorded like lockstep plus /windftc/plant/applied; the
    latency bench reads p50/p99/max and missed periods from it; the report works.

    Missed periods depend on the machine: the allowance is 5 % of the periods, or three times
    what this machine's scheduling alone would make a 4-hop loop miss, from a probe beside
    the run while the plant steps (at most half the periods: a graph that misses every period
    always fails).  When a probe first says the machine cannot keep 100 Hz, the run is slower
    than real time (``realtime_factor`` 0.5 or 0.25), and again at half the rate (down to
    1/8) while the misses exceed the allowance; the floor and the factor are printed."""
    from windftc.bag import read_run
    from windftc.bench import wallclock_latency_bench
    from windftc.jitter import measure
    from windftc_interfaces.scenario import load_scenario

    sc = load_scenario(GRAPH_60S)
    before = measure(2.0, sc.dt)
    rf = before.realtime_factor(sc.dt)
    print(f"before the run: {before}; realtime_factor {rf:g}")
    while True:
        res = wallclock_latency_bench(sc, 8.0, tmp_path, realtime_factor=rf)
        allowed = int(800 * min(0.5, max(0.05, 3 * res["miss_fraction"])))
        print(f"beside the run at realtime_factor {rf:g}: {res['floor']}, scheduling alone misses "
              f"{100 * res['miss_fraction']:.2f} %; missed {res['missed']} of {res['periods']} "
              f"(allowed {allowed})")
        # The probe sees wake-up lateness, not a starved CPU share: on an oversubscribed
        # machine the run is repeated at half the rate (down to 1/8), never with a wider
        # allowance, so a graph that cannot answer at any rate still fails.
        if res["missed"] <= allowed or rf <= 0.125:
            break
        rf /= 2
    assert not res["interrupted"]
    assert res["periods"] == 800
    assert res["missed"] <= allowed
    assert res["p50_ms"] < 1e3 * sc.dt / rf  # half the samples answered within their period
    bag = tmp_path / "bench-wallclock"
    run = read_run(bag)
    assert run.meta["mode"] == "graph-wallclock"
    assert len(run.signals["truth"]) == 801 and len(run.signals["applied"]) == 800
    rep = subprocess.run([*WINDFTC, "report", str(bag), "--out", str(tmp_path / "rep")],
                         capture_output=True, text=True, timeout=300)
    assert rep.returncode == 0, rep.stderr
    assert (tmp_path / "rep" / "summary.md").is_file()


def _responder(node, keys=("cmd_pitch", "cmd_torque")):
    """Answer every plant sample with commands stamped like it, while ``on[0]``."""
    pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
            for k in keys}
    on = [True]
    beta = [0.1, 0.1, 0.1]

    def cb(m):
        if on[0]:
            t = stamp(m)
            pubs["cmd_pitch"].publish(joint_state(t, beta, layout("cmd_pitch")))
            pubs["cmd_torque"].publish(joint_state(t, [30000.0], layout("cmd_torque")))
    sub = node.create_subscription(JointState, TOPICS["sensors_raw"].name, cb,
                                   qos_profile(TOPICS["sensors_raw"].qos))
    return pubs, on, sub


def test_plant_alone_wallclock_and_supervisor_through_the_node(ros):
    node, ex = ros
    proc = start("windftc_plant.plant_node", f"scenario:={GRAPH_60S}", "lockstep:=false",
                 "duration:=30.0", "diagnostics_period:=0.2", "first_commands_timeout:=0.5")
    try:
        applied = []
        node.create_subscription(JointState, TOPICS["applied"].name, applied.append,
                                 qos_profile(TOPICS["applied"].qos))
        diags = Diags(node)
        # Alone: it runs (no controller, no injector), holding the safe state, and says why.
        assert spin_until(ex, lambda: len(applied) >= 20, 60), "plant publishes nothing alone"
        a = applied[-1].position
        assert a[APPLIED["safe"]] == 1.0 and a[APPLIED["cause"]] == 4.0
        assert a[APPLIED["beta_ref1"]] == pytest.approx(math.pi / 2)
        assert spin_until(ex, lambda: "no commands yet" in diags.messages.get("plant", ""))
        # Commands arrive: it arms by itself (start-up) and applies them.
        pubs, on, resp = _responder(node)
        assert spin_until(ex, lambda: applied[-1].position[APPLIED["safe"]] == 0.0, 20)
        assert applied[-1].position[APPLIED["beta_ref1"]] == pytest.approx(0.1)
        # Commands stop: safe after timeout_periods (default 10) without a command, the last
        # one held until then.
        n0 = len(applied)
        on[0] = False
        assert spin_until(ex, lambda: any(m.position[APPLIED["safe"]] == 1.0 for m in applied[n0:]), 10)
        trip = next(m for m in applied[n0:] if m.position[APPLIED["safe"]] == 1.0)
        assert trip.position[APPLIED["cause"]] == 1.0  # pitch command timeout
        assert trip.position[APPLIED["cmd_age"]] == 10.0
        held = [m for m in applied[n0:] if 0 < m.position[APPLIED["cmd_age"]] < 10]
        assert held and all(m.position[APPLIED["beta_ref1"]] == pytest.approx(0.1) for m in held)
        # Commands resume: it re-arms by itself after rearm_periods (default 100) of commands.
        on[0] = True
        n1 = len(applied)
        assert spin_until(ex, lambda: len(applied) > n1
                          and applied[-1].position[APPLIED["safe"]] == 0.0, 20), "no automatic re-arm"
        seq = applied[n1:]
        i_arm = next(i for i, m in enumerate(seq) if m.position[APPLIED["safe"]] == 0.0)
        flowing = 0
        for m in reversed(seq[:i_arm + 1]):
            if m.position[APPLIED["cmd_age"]] >= 10:
                break
            flowing += 1
        assert flowing >= 100, flowing  # not before 100 periods of commands within the timeout
        assert all(m.position[APPLIED["safe"]] == 1.0 for m in seq[:i_arm])
        assert spin_until(ex, lambda: diags.get("plant", "supervisor automatic re-arms") == "1")
        # An explicit trip: commands keep flowing, yet it stays safe until 'reset'.
        cmd = node.create_publisher(String, TOPICS["supervisor_command"].name,
                                    qos_profile(TOPICS["supervisor_command"].qos))
        assert spin_until(ex, lambda: cmd.get_subscription_count() > 0)
        cmd.publish(String(data="trip"))
        assert spin_until(ex, lambda: applied[-1].position[APPLIED["cause"]] == 5.0, 10)
        n2 = len(applied)
        assert spin_until(ex, lambda: len(applied) > n2 + 150, 20)
        assert all(m.position[APPLIED["safe"]] == 1.0 for m in applied[n2:])
        cmd.publish(String(data="reset"))
        assert spin_until(ex, lambda: applied[-1].position[APPLIED["safe"]] == 0.0, 10)
        assert spin_until(ex, lambda: diags.get("plant", "supervisor trips") == "2")
    finally:
        out = stop(proc)
        if "resp" in locals():  # the next test must not hear this stand-in controller
            on[0] = False
            node.destroy_subscription(resp)
            for p in pubs.values():
                node.destroy_publisher(p)
    assert "waiting for commands on /windftc/cmd/pitch" in out
    assert "within 0.5 s (first_commands_timeout): starting the clock anyway" in out
    assert "Traceback" not in out


def test_wallclock_clock_starts_once_sample_0_is_answered(ros):
    """A controller that misses the first two copies of sample 0 (a start under load: a hop
    not matched yet, a block not ready): the plant re-sends sample 0 and starts its clock on
    the answer, so the run is armed from its first period; no period runs in the safe state
    (which feathers the blades and changed every figure of a loaded run).  Read-only node
    parameters refuse ``ros2 param set``."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    node, ex = ros
    proc = start("windftc_plant.plant_node", f"scenario:={GRAPH_60S}", "lockstep:=false",
                 "duration:=3.0", "diagnostics_period:=0.2")
    pubs = {k: node.create_publisher(JointState, TOPICS[k].name, qos_profile(TOPICS[k].qos))
            for k in ("cmd_pitch", "cmd_torque")}
    seen = []

    def cb(m):
        seen.append(stamp(m))
        if len(seen) > 2:
            pubs["cmd_pitch"].publish(joint_state(stamp(m), [0.0] * 3, layout("cmd_pitch")))
            pubs["cmd_torque"].publish(joint_state(stamp(m), [30000.0], layout("cmd_torque")))
    sub = node.create_subscription(JointState, TOPICS["sensors_raw"].name, cb,
                                   qos_profile(TOPICS["sensors_raw"].qos))
    try:
        applied, diags = [], Diags(node)
        node.create_subscription(JointState, TOPICS["applied"].name, applied.append,
                                 qos_profile(TOPICS["applied"].qos))
        client = node.create_client(SetParameters, "/plant/set_parameters")
        assert spin_until(ex, lambda: client.service_is_ready(), 60)
        fut = client.call_async(SetParameters.Request(parameters=[
            Parameter("realtime_factor", value=2.0).to_parameter_msg()]))
        assert spin_until(ex, fut.done, 30)
        res = fut.result().results[0]
        assert not res.successful and "read-only" in res.reason, res
        assert spin_until(ex, lambda: proc.poll() is not None, 90), "the plant did not finish"
        assert spin_until(ex, lambda: len(applied) >= 300, 10), len(applied)
    finally:
        out = stop(proc)
        node.destroy_subscription(sub)
        for p in pubs.values():
            node.destroy_publisher(p)
    assert seen[:3] == [0.0, 0.0, 0.0], seen[:5]  # sample 0 re-sent until answered
    assert stamp(applied[0]) == 0.0
    causes = [m.position[APPLIED["cause"]] for m in applied]
    # armed from the first period, never 'no commands yet' (a later command timeout is this
    # test process's stand-in falling behind on a loaded machine, not the start)
    assert applied[0].position[APPLIED["safe"]] == 0.0 and 4.0 not in causes, causes[:5]
    assert "the first commands after" in out and "starting the clock" in out, out
    assert "Traceback" not in out


def start_controllers(sc: str) -> dict:
    """The chain behind the plant (injector, observer, torque and pitch controllers), by name."""
    return {name: start(mod, sc) for name, mod in (
        ("fault_injector", "windftc_faults.injector_node"),
        ("sensor_observer", "windftc_control.observer_node"),
        ("torque_controller", "windftc_control.torque_node"),
        ("pitch_controller", "windftc_control.pitch_node"))}


def test_drill_sigkill_pitch_controller_wallclock(ros, tmp_path):
    """At 16 m/s (tune_region3) kill -9 the pitch controller: the plant goes safe within the
    command timeout (timeout_periods, 10), omega_g stays below 1.1 x nominal, and a restarted
    controller re-arms it by itself (a timeout trip: rearm_periods of commands, no reset)."""
    node, ex = ros
    sc = "scenario:=tune_region3"
    procs = {"plant": start("windftc_plant.plant_node", sc, "lockstep:=false", "duration:=60.0")}
    procs.update(start_controllers(sc))
    try:
        applied, truth, cmds = [], [], []
        node.create_subscription(JointState, TOPICS["applied"].name, applied.append,
                                 qos_profile(TOPICS["applied"].qos))
        node.create_subscription(JointState, TOPICS["truth"].name, truth.append,
                                 qos_profile(TOPICS["truth"].qos))
        node.create_subscription(JointState, TOPICS["cmd_pitch"].name, cmds.append,
                                 qos_profile(TOPICS["cmd_pitch"].qos))
        armed = lambda: applied and applied[-1].position[APPLIED["safe"]] == 0.0  # noqa: E731
        assert spin_until(ex, armed, 90), "graph never armed"
        t_armed = stamp(applied[-1])
        assert spin_until(ex, lambda: stamp(applied[-1]) >= t_armed + 2.0, 30)
        assert armed(), f"tripped before the kill (cause {applied[-1].position[APPLIED['cause']]:g}: " \
                        "a 3-period stall of the loaded machine)"
        procs["pitch_controller"].kill()  # SIGKILL
        procs["pitch_controller"].wait()
        assert spin_until(ex, lambda: applied[-1].position[APPLIED["safe"]] == 1.0, 10), "no safe action"
        t_last_cmd = stamp(cmds[-1])
        trip = next(m for m in applied if stamp(m) > t_last_cmd and m.position[APPLIED["safe"]] == 1.0)
        periods = round((stamp(trip) - t_last_cmd) / 0.01)
        assert trip.position[APPLIED["cause"]] == 1.0
        assert periods <= 10, periods
        # 5 s of the safe state: feathering at the rate limit, torque ramping, no overspeed
        t_trip = stamp(trip)
        assert spin_until(ex, lambda: truth and stamp(truth[-1]) >= t_trip + 5.0, 30)
        w = np.array([m.position[layout("truth").index("omega_g")] for m in truth if stamp(m) >= t_trip - 1])
        assert w.max() < 1.1 * 162.0, w.max()
        # restart: armed again by itself once its commands have flowed for 100 periods
        procs["pitch_controller"] = start("windftc_control.pitch_node", sc)
        n0 = len(applied)
        assert spin_until(ex, lambda: len(applied) > n0 and armed(), 60), "no re-arm after the restart"
        seq = applied[n0:]
        i_arm = next(i for i, m in enumerate(seq) if m.position[APPLIED["safe"]] == 0.0)
        flowing = 0  # periods of commands within the timeout, as the plant saw them
        for m in reversed(seq[:i_arm + 1]):
            if m.position[APPLIED["cmd_age"]] >= 10:
                break
            flowing += 1
        assert flowing >= 100, flowing
        print(f"drill: safe {periods} periods after the last pitch command; "
              f"max omega_g {w.max():.2f} rad/s in 5 s of safe state; re-armed by itself "
              f"after {flowing} periods of the restarted controller's commands")
    finally:
        for p in procs.values():
            stop(p)


def test_drill_lossy_relay_lockstep(tmp_path):
    """10 % of the estimates dropped between observer and pitch controller (a lossy relay):
    lockstep re-sends within a few periods, so the run is bit-identical to the clean one and
    the metrics differ by 0 %; the time it costs is printed."""
    from windftc.bag import read_run
    from windftc.study import params_snapshot as _params
    from windftc.graph import run_graph
    from windftc_interfaces.scenario import load_scenario

    sc = load_scenario(GRAPH_60S).with_overrides(duration=5.0)
    clean = run_graph(sc, tmp_path / "clean", _params(sc), timeout=300)
    relay = subprocess.Popen([sys.executable, str(HERE / "lossy_relay.py"), TOPICS["estimates"].name,
                              "/lossy/estimates", "0.1"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    try:
        lossy = run_graph(sc, tmp_path / "lossy", _params(sc), timeout=300, node_args={
            "pitch_controller": ["-r", f"{TOPICS['estimates'].name}:=/lossy/estimates",
                                 "-p", "max_stamp_jump:=1.0"]})
    finally:
        relay.send_signal(signal.SIGINT)
        out, _ = relay.communicate(timeout=20)
    dropped = int(out.split("dropped ")[1].split()[0])
    assert dropped > 20, out
    assert clean.ok and lossy.ok, (clean.incomplete, lossy.incomplete)
    a, b = read_run(clean.bag), read_run(lossy.bag)
    for key in ("truth", "cmd_pitch", "cmd_torque"):
        assert np.array_equal(a.signals[key].values, b.signals[key].values), key
    log = (lossy.bag / "logs" / "plant.log").read_text()
    print(f"loss drill: {dropped} estimates dropped; wall {clean.wall_time:.1f} s clean, "
          f"{lossy.wall_time:.1f} s lossy; metrics identical (0 %)")
    assert "retransmits" in log
    assert lossy.wall_time < clean.wall_time + 60


def test_duration_stops_every_node_and_run_status(ros):
    """``duration:=S`` (as ``demo.launch.py duration:=30``): the plant stops after S s, says
    ``done`` on /windftc/run/status (``running`` while it runs), and every node exits, status 0."""
    node, ex = ros
    status = []
    node.create_subscription(String, TOPICS["run_status"].name, lambda m: status.append(m.data),
                             qos_profile(TOPICS["run_status"].qos))
    sc = f"scenario:={GRAPH_60S}"
    procs = start_controllers(sc)
    try:
        # A wall-clock plant runs whether or not its controllers are up (it holds the safe
        # state meanwhile); under load a 2 s run could end before a slow-starting node took
        # part, and such a node rightly ignores another run's 'done'.  So the plant starts
        # once the chain is subscribed and the controllers publish.
        chain = ((TOPICS["sensors"].name, 1), (TOPICS["estimates"].name, 2))
        assert spin_until(ex, lambda: all(node.count_subscribers(t) >= n for t, n in chain)
                          and all(node.count_publishers(TOPICS[k].name) >= 1
                                  for k in ("sensors", "estimates", "cmd_pitch", "cmd_torque")), 90), \
            {t: node.count_subscribers(t) for t, _ in chain}
        # The plant also waits for this probe on sensors_raw, subscribed only once the probe has
        # the plant's 'waiting': the latched status keeps one message, so a probe matched late
        # would see 'done' alone.
        procs["plant"] = start("windftc_plant.plant_node", sc, "lockstep:=false", "duration:=2.0",
                               "expect_subscribers:=2")
        assert spin_until(ex, lambda: "waiting" in status, 90), status
        node.create_subscription(JointState, TOPICS["sensors_raw"].name, lambda m: None,
                                 qos_profile(TOPICS["sensors_raw"].qos))
        assert spin_until(ex, lambda: "running" in status, 90), status
        if not spin_until(ex, lambda: all(p.poll() is not None for p in procs.values()), 90):
            pytest.fail(f"nodes still running after 'done': "
                        f"{ {n: stop(p)[-3000:] for n, p in procs.items() if p.poll() is None} }")
        assert any(s.startswith("done 200") for s in status), status
        outs = {n: p.communicate()[0] for n, p in procs.items()}
        assert {n: p.returncode for n, p in procs.items()} == {n: 0 for n in procs}, outs
        assert not any("Traceback" in o for o in outs.values()), outs
    finally:
        for p in procs.values():
            if p.poll() is None:
                stop(p)


def test_drill_lossy_relay_wallclock_metrics_within_5_percent(tmp_path, capsys):
    """10 % of the estimates dropped on the way to the pitch controller in wall-clock mode,
    near rated wind where the pitch works: the plant holds the last command for each lost
    period (counted as missed), the loop stays stable (never tripped once armed, omega_g
    below 1.1 x nominal) and ||P_g - P_g,opt||_2, mean power and RMS speed error stay within
    5 % of the clean wall-clock run, with the supervisor's defaults (timeout_periods 10 rides
    through every isolated loss: no safe period once armed in either run).

    Both runs are the loss drill's (``windftc drill loss --clock wall``): made one after the
    other, with a scheduling probe beside each; where this machine did not keep the period
    (the clean run missed more than 2 % of its periods: 350 of 1000 were seen beside a second
    suite, which moved the RMS speed error by 6 % with no loss at all), both are made again
    at half the rate, twice at most."""
    from windftc.bag import read_run
    from windftc.drill import run_loss

    rc = run_loss(str(GRAPH_60S), 10.0, "wall", loss=0.1, seed=11, bags=tmp_path, timeout=600)
    out = capsys.readouterr().out
    print(out)
    assert rc == 0 and "verdict: PASS" in out, out
    assert "safe periods once armed                   0              0" in out  # rode through
    assert int(out.split("(seed 11): ")[1].split()[0]) > 50  # ~100 of 1000 dropped
    lossy = Path(out.split("bags: ")[1].split(", ")[1].split(" (")[0])
    assert read_run(lossy).signals["truth"]["omega_g"].max() < 1.1 * 162.0
