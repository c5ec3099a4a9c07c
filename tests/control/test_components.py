"""Compiled control components: one schema per parameter, kernels == wrapper classes."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from windftc.studies.ch4.tune import bounds_for
from windftc_control.factory import controllers_config, observer_component, pitch_component, \
    torque_component
from windftc_control.fopid import make_em_fopid, make_fopid
from windftc_control.observer import PassThroughObserverComponent, SensorObserver, SensorObserverComponent
from windftc_control.pitch import P_KP, PILaw, PitchComponent, PitchController, default_config_path, \
    load_pitch_params
from windftc_control.schemas import LAW_GAINS, LAW_PARAMS, OBSERVER_PARAMS, TORQUE_PARAMS
from windftc_control.torque import TorqueController
from windftc_interfaces.scenario import load_scenario
from windftc_interfaces.config import ConfigError
from windftc_interfaces.contract import DEG
from windftc_interfaces.diagram import CH4, build_component

DT = 0.01


def _sc(algorithm="pi", gains=None, **ctl):
    c = {"pitch": {"algorithm": algorithm, **({"gains": gains} if gains else {})}, **ctl}
    return load_scenario("fault_free").with_overrides(controllers=c)


def _estimates(n, seed, w0=162.0, beta0=0.1):
    rng = np.random.default_rng(seed)
    w = w0 + np.cumsum(rng.normal(0, 0.5, n))
    b = np.clip(beta0 + np.cumsum(rng.normal(0, 2e-3, n)), 0.0, 1.5)
    tau = 3e4 + np.cumsum(rng.normal(0, 50, n))
    return np.column_stack([b, b * 1.001, b * 0.999, w / 95, w, tau, 4.8e6 + 0 * w, 15 + 0 * w])


# ------------------------------------------------------------- one schema
@pytest.mark.parametrize("law", list(LAW_PARAMS))
def test_gain_range_is_one_param_for_yaml_scenario_ros_and_tune(law, tmp_path):
    """A gain of 600 deg/(rad/s) is refused by the file validation, the scenario override,
    the ROS descriptor and the tune bounds alike; 400 is accepted by all four."""
    kp = LAW_PARAMS[law]["kp"]
    assert (kp.low, kp.high, kp.file_unit, kp.scale) == (-500.0, 500.0, "deg/(rad/s)", DEG)
    # 1. pitch_controller.yaml presets
    text = default_config_path().read_text()
    preset = {k: LAW_PARAMS[law][k].default for k in LAW_GAINS[law]}
    for value, ok in ((600.0, False), (400.0, True)):
        f = tmp_path / f"pitch_{value:g}.yaml"
        body = ", ".join(f"{k}: {value if k == 'kp' else v}" for k, v in preset.items())
        f.write_text(text.replace("presets: {}", f"presets: {{{law}: {{{body}}}}}", 1))
        if ok:
            assert load_pitch_params(f, law)["gains"]["kp"] == pytest.approx(value * DEG)
        else:
            with pytest.raises(ConfigError) as ei:
                load_pitch_params(f, law)
            assert ei.value.key == f"presets.{law}.kp" and "500" in ei.value.problem
    # 2. scenario controllers.pitch.gains
    with pytest.raises(ConfigError) as ei:
        controllers_config({"pitch": {"algorithm": law, "gains": {"kp": 600.0}}})
    assert ei.value.key == "controllers.pitch.gains.kp"
    assert pitch_component(_sc(law, {"kp": 400.0})).params[P_KP] == pytest.approx(400.0 * DEG)
    with pytest.raises(ConfigError):
        pitch_component(_sc(law), gains={"kp": 600.0})
    # 3. the ROS descriptor (ROS-free content, and the rclpy object when available)
    d = kp.descriptor()
    lo, hi = d["floating_point_range"]
    assert not lo <= 600.0 <= hi and lo <= 400.0 <= hi and "deg/(rad/s)" in d["description"]
    # 4. windftc tune's search bounds
    (blo, bhi), = [b for k, b in zip(("kp",), bounds_for(law, "seed"))]
    assert not blo <= 600.0 <= bhi and blo <= 400.0 <= bhi and bhi == kp.high


def test_ros_descriptors_and_declare_come_from_the_schema():
    import rclpy
    from rclpy.parameter import Parameter

    from windftc_interfaces.rosio import declare_schema, descriptor

    d = descriptor(LAW_PARAMS["fopid"]["kp"])
    r = d.floating_point_range[0]
    assert (r.from_value, r.to_value) == (-500.0, 500.0)
    assert descriptor(LAW_PARAMS["em_fopid"]["upsilon"]).integer_range[0].to_value == 1000
    assert descriptor(LAW_PARAMS["em_fopid"]["delta"]).read_only
    os.environ.setdefault("ROS_DOMAIN_ID", "42")
    rclpy.init(args=[])
    try:
        for value, ok in ((600.0, False), (400.0, True)):
            node = rclpy.create_node(f"t_desc_{int(value)}", parameter_overrides=[
                Parameter("kp", value=value)])
            try:
                for schema, names in ((LAW_PARAMS["pi"], ["kp", "ki"]),):
                    if ok:
                        got = declare_schema(node, schema, names=names)
                        assert got[names[0]] == 400.0
                    else:
                        with pytest.raises(ConfigError, match="500"):
                            declare_schema(node, schema, names=names)
            finally:
                node.destroy_node()
    finally:
        rclpy.shutdown()


def test_every_law_has_one_schema_and_tune_bounds_are_schema_bounds():
    for law, schema in LAW_PARAMS.items():
        b = schema.bounds(LAW_GAINS[law])
        for k in LAW_GAINS[law]:
            p = schema[k]
            assert p.doc and p.low <= b[k][0] < b[k][1] <= p.high
        tb = bounds_for(law, "seed")
        keys = [k for k in LAW_GAINS[law] if k != "upsilon"]
        assert tb.tolist() == [list(b[k]) for k in keys]
    assert LAW_PARAMS["pi"]["kp"].with_(default=0) == LAW_PARAMS["fopid"]["kp"].with_(default=0)
    for schema in (TORQUE_PARAMS, OBSERVER_PARAMS):
        assert all(p.doc for p in schema.values())


def test_scenario_gains_must_belong_to_the_law():
    with pytest.raises(ConfigError) as ei:
        controllers_config({"pitch": {"algorithm": "pi", "gains": {"gamma": 0.5}}})
    assert ei.value.key == "controllers.pitch.gains.gamma"


def test_degrees_to_radians_once_and_effective_params_round_trip():
    c = pitch_component(_sc("em_fopid", {"kp": 7.0}))
    assert c.params[P_KP] == 7.0 * DEG
    eff = c.effective_params()
    assert eff["algorithm"] == "em_fopid" and eff["gains"]["kp"] == pytest.approx(7.0)
    assert eff["gains"]["upsilon"] == 4 and eff["beta_max_deg"] == pytest.approx(90.0)
    again = pitch_component(_sc("em_fopid"), gains={k: eff["gains"][k] for k in LAW_GAINS["em_fopid"]})
    np.testing.assert_allclose(again.params, c.params, rtol=1e-15)
    t = torque_component(_sc())
    assert t.effective_params()["beta_active_deg"] == pytest.approx(0.5)
    o = observer_component(_sc())
    assert o.effective_params()["sigma_beta_deg"] == pytest.approx(0.2) and o.effective_params()["enabled"]
    assert observer_component(_sc(observer={"enabled": False})).effective_params() == {"enabled": False}


# ------------------------------------------------------------- kernels == wrappers
def _envelope(u, prev, c: PitchController):
    u = min(max(u, c.beta_min), c.beta_max)
    if prev is not None:
        d = c.rate_max * c.dt
        u = min(max(u, prev - d), prev + d)
    return u


@pytest.mark.parametrize("law", list(LAW_PARAMS))
def test_pitch_component_equals_law_class_plus_envelope(law):
    """The diagram's component (bumpless start from the first sample) against the
    stand-alone law object and the envelope written out in Python: bit-identical."""
    comp = build_component(CH4.block("pitch_controller"), _sc(law))
    assert isinstance(comp, PitchComponent) and comp.NAME == "pitch_controller"
    ref = PitchController(law, load_pitch_params(preset=law)["gains"])
    g = dict(ref.gains)
    X = _estimates(3000, seed=1)
    beta0 = (X[0, 0] + X[0, 1] + X[0, 2]) / 3.0
    if law == "pi":
        lw = PILaw(g["kp"], g["ki"], DT, ref.beta_fine, ref.beta_max)
        lw.set_output(beta0)
    else:
        lw = (make_fopid if law == "fopid" else make_em_fopid)(g, DT, ref.beta_fine, ref.beta_max)
    prev = min(max(beta0, ref.beta_min), ref.beta_max)
    ref.reset(beta0=beta0)
    run = []
    for row in X:
        (out,) = comp.step(0.0, row)
        u = _envelope(lw.step(row[4] - 162.0), prev, ref)
        prev = u
        assert out.tolist() == [u, u, u]
        assert ref.step(tuple(row)) == (u, u, u)
        run.append(u)
    assert max(run) - min(run) > 1 * DEG  # the law really moved
    # reset() rewrites the arrays in place: same arrays, same run again
    arrays = comp.arrays()
    comp.reset()
    assert all(a is b for a, b in zip(arrays, comp.arrays()))
    assert [comp.step(0.0, row)[0][0] for row in X[:500]] == run[:500]


def test_torque_component_equals_wrapper_with_bumpless_start():
    comp = torque_component(_sc())
    ref = TorqueController.from_config()
    X = _estimates(5000, seed=2, w0=158.0, beta0=0.0)
    ref.reset(tau0=X[0, 5])
    for row in X:
        (out,) = comp.step(0.0, row)
        assert out[0] == ref.step(tuple(row))[0]


def test_observer_components_equal_wrapper_and_pass_through():
    from sensor_synth import make_record

    rec = make_record(30.0, 4, region="III").inject("beta1_m1", "fixed", 5 * DEG, 10.0, 20.0)
    comp = observer_component(_sc())
    assert isinstance(comp, SensorObserverComponent)
    ref = SensorObserver()
    flagged = 0
    for row in rec.rows():
        est, flg = comp.step(0.0, np.asarray(row))
        e2, f2 = ref.step(row)
        assert tuple(est.tolist()) == e2 and tuple(flg.tolist()) == f2
        flagged += int(flg.sum())
    assert flagged > 0
    pt = observer_component(_sc(observer={"enabled": False}))
    assert isinstance(pt, PassThroughObserverComponent)
    row = np.asarray(rec.rows()[0])
    est, flg = pt.step(0.0, row)
    assert est.tolist() == [row[i] for i in (0, 1, 2, 6, 8, 10, 11, 12)] and not flg.any()


def test_live_gain_and_read_only_order():
    c = pitch_component(_sc("fopid"))
    c.set_param("kp", 10 * DEG)
    assert c.effective_params()["gains"]["kp"] == pytest.approx(10.0)
    with pytest.raises(ValueError, match="read-only"):
        c.set_param("delta", 0.5)
    assert math.isclose(c.gains["kp"], 10 * DEG)


def test_shipped_pitch_file_gives_table_4_5_from_the_schema():
    """The shipped file restates no gain: every law loads the schema defaults (Table 4-5)."""
    import yaml

    assert yaml.safe_load(default_config_path().read_text())["presets"] == {}
    for law in LAW_PARAMS:
        got = load_pitch_params(None, law)["gains"]
        want = LAW_PARAMS[law].to_si({k: LAW_PARAMS[law][k].default for k in LAW_GAINS[law]})
        assert got == want
    # Table 4-5 (seed l.2256) as printed, in deg of pitch per rad/s
    assert load_pitch_params(None, "pi")["gains"]["kp"] == pytest.approx(math.radians(4.0))
    assert load_pitch_params(None, "em_fopid")["gains"]["upsilon"] == 4
