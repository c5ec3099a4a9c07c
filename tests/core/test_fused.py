"""The fused compiled loop equals the step-by-step loop (what the graph's nodes do), bit for bit."""
import numpy as np
import pytest

from windftc_interfaces.fused import FusedLoop, generate_source, step_by_step
from windftc.sim import build_components, sample_times, simulate
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.diagram import CH4

TOPICS = CH4.vector_topics


def _scenario(algo, duration=20.0):
    sc = load_scenario("thesis_ch4").with_overrides(duration=duration)
    ctl = dict(sc.controllers)
    ctl["pitch"] = {**dict(ctl.get("pitch") or {}), "algorithm": algo}
    return sc.with_overrides(controllers=ctl)


def _with_live_faults(comps):
    # actuator, system and sensor faults inside the window, so every branch runs
    inj = comps["fault_injector"]
    inj.start("F5", 2.0, severity=1.0, blade=2, duration=10.0)
    inj.start("F7", 3.0, severity=1.0, duration=10.0)
    inj.start("F1", 4.0, duration=5.0)
    return comps


@pytest.mark.parametrize("algo", ["pi", "fopid", "em_fopid"])
def test_fused_equals_step_by_step(algo):
    sc = _scenario(algo)
    times = sample_times(sc)
    a = _with_live_faults(build_components(sc))
    b = _with_live_faults(build_components(sc))
    loop = FusedLoop(CH4, a, times, TOPICS)
    chunks = [loop.run_chunk(700) for _ in range(4)]  # uneven chunks: state carries over
    chunks.append(loop.run_chunk(len(times)))
    fused = {k: np.concatenate([c[k] for c in chunks]) for k in TOPICS}
    ref = step_by_step(CH4, b, times, TOPICS)
    for k in TOPICS:
        assert fused[k].shape == (len(times), len(ref[k][0]))
        assert np.array_equal(fused[k], ref[k]), k  # bit for bit, NaN-free
    # the faults did act: blade-2 dynamics and friction changed, F1 sensor held
    params = fused["plant_params"]
    assert params[:, 1].min() < params[0, 1] and params[:, 6].max() > 1.0


def test_simulate_is_the_fused_loop_and_repeatable():
    sc = _scenario("em_fopid", 10.0)
    r1 = simulate(sc)
    r2 = simulate(sc)
    for k in TOPICS:
        assert np.array_equal(r1.signals[k].values, r2.signals[k].values)
    assert r1.steps == sc.n_steps and len(r1.signals["truth"].t) == sc.n_steps + 1
    assert np.all(np.isfinite(r1.signals["truth"].values))


def test_generated_loop_follows_the_diagram_order():
    sc = _scenario("pi", 1.0)
    src = generate_source(CH4, build_components(sc), ("truth",))
    body = src[src.index("def run"):]
    calls = [body.index(f"out{i}(") for i in range(len(CH4.blocks))]
    assert calls == sorted(calls)
    assert body.index("upd0(") > body.index("if k == last")
    assert "nogil=True" in src and "fastmath" not in src


def test_ports_must_match_the_block():
    sc = _scenario("pi", 1.0)
    comps = build_components(sc)
    comps["pitch_controller"], comps["torque_controller"] = comps["torque_controller"], comps["pitch_controller"]
    with pytest.raises(ValueError, match="do not match"):
        FusedLoop(CH4, comps, sample_times(sc))
