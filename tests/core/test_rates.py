"""Rates in the diagram: declared periods, the derived schedule, ZOH between rates (ROS-free)."""
from __future__ import annotations

import numpy as np
import pytest

from windftc.bag import BagWriter, Signal, read_run
from windftc_interfaces.fused import FusedLoop, step_by_step
from windftc.sim import build_components, sample_times, simulate
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH4, CH6, Block, Diagram
from windftc_interfaces.lockstep import InputSets
from windftc_interfaces.scenario import apply_text_overrides, load_scenario


def _ch6(duration: float, *items: str):
    return apply_text_overrides(load_scenario("thesis_ch6_ase"), [f"duration={duration}", *items])


def test_ch6_schedule_from_the_blocks_own_quantities():
    sc = _ch6(0.1)
    comps = build_components(sc)
    sched = CH6.schedule(sc.dt, comps)
    # the speed loop's dt parameter (eqs. 6-35..6-37) and the wind file's step, over the 5 kHz base
    speed_dt = comps["dfig_speed_controller"].effective_params()["dt"]
    assert sched.ratio("dfig_speed_controller") == round(speed_dt / sc.dt) == 50
    assert sched.ratio("dfig_aero") == round(comps["dfig_aero"].wind_dt / sc.dt) == 50
    assert {b.name for b in CH6.blocks if sched.ratio(b.name) == 1} == \
        {"plant", "dfig_fault_injector", "dfig_current_observer", "dfig_current_controller"}
    assert sched.held_topics() == ("dfig_load", "dfig_speed_ref", "dfig_current_ref")
    # the current controller waits for the speed loop's reference on its samples only
    assert "dfig_current_ref" in sched.required("dfig_current_controller", 100)
    assert sched.required("dfig_current_controller", 101) == ("dfig_current_est", "dfig_sensors")
    assert sched.required("plant", 49) == ("dfig_rotor_voltage",)
    assert sched.samples("dfig_current_ref", 500) == 11 and sched.samples("dfig_raw", 500) == 501
    # the same schedule without prebuilt components (what a node or the launcher does)
    assert dict(CH6.schedule(sc.dt, scenario=sc).ratios) == dict(sched.ratios)
    # one rate everywhere in chapter 4
    assert not CH4.schedule(0.01).multirate


def test_a_period_that_is_not_a_whole_multiple_is_refused():
    sc = _ch6(0.1, "controllers.speed.dt=0.0101")
    with pytest.raises(ValueError, match=r"dfig_speed_controller.*not a whole multiple"):
        CH6.schedule(sc.dt, scenario=sc)


def test_connected_periods_must_divide_one_another():
    src = Block("src", "p", "src", "m", "m:f", outputs=("sensors_raw",), update_inputs=("cmd_pitch",))
    a = Block("a", "p", "a", "m", "m:f", inputs=("sensors_raw",), outputs=("estimates",), period=2)
    b = Block("b", "p", "b", "m", "m:f", inputs=("estimates",), outputs=("cmd_pitch",), period=3)
    with pytest.raises(ValueError, match="whole multiple of the other"):
        Diagram("bad", (src, a, b))
    ok = Diagram("ok", (src, a, Block("b", "p", "b", "m", "m:f", inputs=("estimates",),
                                      outputs=("cmd_pitch",), period=4)))
    assert ok.schedule(0.01).ratio("b") == 4
    with pytest.raises(ValueError, match="plant steps on every sample"):
        Diagram("slowplant", (Block("src", "p", "src", "m", "m:f", outputs=("sensors_raw",),
                                    update_inputs=("cmd_pitch",), period=2),
                              Block("c", "p", "c", "m", "m:f", inputs=("sensors_raw",),
                                    outputs=("cmd_pitch",))))
    with pytest.raises(ValueError, match="whole number >= 1"):
        Diagram("zero", (
            src, Block("x", "p", "x", "m", "m:f", inputs=("sensors_raw",), outputs=("cmd_pitch",),
                       period=0)))


def test_slow_outputs_change_only_on_their_own_samples_and_follow_the_period():
    # speed dt 0.02 s: the schedule follows the block's parameter (100 samples of 2e-4 s)
    sc = _ch6(0.1, "controllers.speed.dt=0.02")
    r = simulate(sc, keep=("dfig_current_ref", "dfig_speed_ref"))
    for key, n in (("dfig_current_ref", 100), ("dfig_speed_ref", 50)):
        v = r.signals[key].values
        changes = np.nonzero(np.any(np.diff(v, axis=0) != 0.0, axis=1))[0] + 1
        assert len(changes) > 0 and np.all(changes % n == 0), key


def test_fused_equals_step_by_step_with_rates():
    """The generated loop's schedule and the per-call Python loop agree bit for bit."""
    sc = _ch6(0.03)
    times = sample_times(sc)
    keys = CH6.vector_topics
    a, b = build_components(sc), build_components(sc)
    for c in (*a.values(), *b.values()):
        c.reset()
    got = FusedLoop(CH6, a, times, keys).run_chunk(len(times))
    ref = step_by_step(CH6, b, times, keys)
    for k in keys:
        assert np.array_equal(got[k], ref[k]), k


def test_bag_holds_one_message_per_own_period_and_zoh_rebuilds_the_ports(tmp_path):
    sc = _ch6(0.05)
    keys = CH6.vector_topics
    with BagWriter(tmp_path / "r", [TOPICS[k] for k in ("clock", *keys)]) as w:
        res = simulate(sc, writer=w, keep=keys)
    run = read_run(tmp_path / "r")
    n = sc.n_steps
    for k in keys:
        ratio = 50 if k in ("dfig_load", "dfig_speed_ref", "dfig_current_ref") else 1
        g, s = run.signals[k], res.signals[k]
        assert len(g) == n // ratio + 1, k
        assert np.array_equal(g.t, s.t[::ratio]) and np.array_equal(g.values, s.values[::ratio]), k
        assert np.array_equal(g.held(s.t).values, s.values), k


def test_held_is_a_zero_order_hold():
    sig = Signal(np.array([0.0, 1.0, 2.0]), np.array([[1.0], [2.0], [3.0]]), ("x",))
    h = sig.held(np.array([-0.5, 0.0, 0.5, 0.999, 1.0, 2.5]))
    assert list(h["x"]) == [1.0, 1.0, 1.0, 1.0, 2.0, 3.0]


def test_input_sets_wait_for_a_slow_input_on_its_samples_only():
    base = 200_000  # 2e-4 s
    sets = InputSets(("ref", "est"), base, 1, {"ref": 50, "est": 1})
    assert sets.required(50 * base) == ("ref", "est") and sets.required(51 * base) == ("est",)
    sets.offer("est", 0, "e0")
    assert sets.pop() is None  # sample 0: the reference is waited for
    sets.offer("ref", 0, "r0")
    assert sets.pop() == (0, ["r0", "e0"])
    sets.offer("est", base, "e1")
    assert sets.pop() == (base, ["r0", "e1"])  # held between the slow block's samples
    sets.offer("est", 50 * base, "e50")
    assert sets.pop() is None
    sets.offer("ref", 50 * base, "r50")
    assert sets.pop() == (50 * base, ["r50", "e50"])
    # a slow block drops the samples that are not its own
    slow = InputSets(("raw",), base, 50, {"raw": 1})
    assert not slow.offer("raw", 7 * base, "x") and slow.not_own == 1 and slow.pop() is None
    assert slow.offer("raw", 100 * base, "y") and slow.pop() == (100 * base, ["y"])


def test_container_engine_equals_the_fused_loop():
    """The container's compiled loop (its blocks in fused order, phase A / wait / phase B at the
    samples an outside input is due) gives the fused loop's ports, fed the outside 100 Hz inputs."""
    from windftc_interfaces.container import Engine, Plan

    sc = _ch6(0.05)
    times = sample_times(sc)
    keys = CH6.vector_topics
    ref_c = build_components(sc)
    ref = FusedLoop(CH6, ref_c, times, keys).run_chunk(len(times))
    comps = build_components(sc)
    for c in comps.values():
        c.reset()
    group = ("plant", "dfig_fault_injector", "dfig_current_observer", "dfig_current_controller")
    plan = Plan(CH6, CH6.schedule(sc.dt, comps), group)
    assert set(plan.external) == {"dfig_current_ref", "dfig_load"}
    assert plan.phase_a == ("plant", "dfig_fault_injector", "dfig_current_observer")
    assert set(plan.framed) == {"dfig_raw", "dfig_sensors", "dfig_fault_state", "dfig_current_est",
                                "dfig_rotor_voltage"}
    eng = Engine(plan, comps, times)
    got = {k: [] for k in plan.outputs}
    k = eng.start()
    while k is not None:
        # phase A of sample k is out: the outside blocks' inputs at k (their samples only)
        assert np.array_equal(eng.ports["dfig_raw"], ref["dfig_raw"][k])
        if k % 50 == 0:
            for key in plan.external:
                eng.set_input(key, ref[key][k])
        k0, rows, k = eng.advance()
        for key, v in rows.items():
            got[key].append(v.copy())
    for key in plan.outputs:
        assert np.array_equal(np.vstack(got[key]), ref[key]), key
