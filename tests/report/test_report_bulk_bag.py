"""The report of a bulk-written bag, read through the indexed fast reader, equals the
report computed from the message-by-message reading path."""
import json

import numpy as np

from windftc import bag
from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH4

RECORDED = CH4.recorded_topics()


def _bag(tmp_path, src, bulk: bool):
    keys = [k for k in src.signals]
    bagdir = tmp_path / ("bulk" if bulk else "single") / "run"
    t = src.signals["truth"].t
    with bag.BagWriter(bagdir, [TOPICS[k] for k in RECORDED],
                       snapshots={"scenario.yaml": src.scenario, "params.yaml": src.params,
                                  "run.yaml": src.meta}) as w:
        if bulk:
            for a in range(0, t.size, 1500):
                w.write_arrays(t[a:a + 1500], {k: src.signals[k].values[a:a + 1500] for k in keys})
        else:
            enc = {k: cdr.codec(src.signals[k].names).encode for k in keys}
            for i, ti in enumerate(t):
                ns = cdr.time_ns(*cdr.split_time(ti))
                w.write("/clock", ns, cdr.encode_clock(ti))
                for k in keys:
                    w.write(TOPICS[k].name, ns, enc[k](ti, src.signals[k].values[i]))
    return bagdir


def test_metrics_unchanged_vs_message_by_message_reading(run_factory, signal_factory, tmp_path):
    from windftc.studies.ch4.metrics import compute_metrics
    from windftc.studies.ch4 import REPORT_TOPICS
    from windftc.summary import report_bag

    n = 4000
    t = np.arange(n) * 0.01
    rng = np.random.default_rng(3)
    faults = [{"id": "F1", "kind": "sensor_fixed", "target": "beta1_m1", "value": 5.0,
               "start": 5.0, "end": 15.0},
              {"id": "F4", "kind": "pitch_actuator", "target": "pitch2", "start": 20.0, "end": 30.0}]
    fstate = signal_factory("fault_state", t, {})
    fstate.values[(t >= 5) & (t < 15), 0] = 1.0
    src = run_factory(n=n, truth={"p_g": 4.8e6 - 2e5 * rng.random(n),
                                  "omega_g": 162 + rng.normal(size=n),
                                  "v_w": 12 + 4 * np.sin(t / 7),
                                  "beta1": 0.1 + 0.05 * np.sin(t)},
                      flags={"beta1_m1": ((t >= 5.3) & (t < 15.0)).astype(float),
                             "omega_g_m1": (rng.random(n) > 0.999).astype(float)},
                      faults=faults, extra={"fault_state": fstate})
    src.signals["cmd_pitch"].values[:] = rng.random((n, 3))
    for bulk in (False, True):
        bagdir = _bag(tmp_path, src, bulk)
        res = report_bag(bagdir, tmp_path / f"out{bulk}", plots=bulk)
        fast = json.loads(json.dumps(res["metrics"]))
        signals, counts = bag._read_signals_linear(bagdir, REPORT_TOPICS)  # the old path
        old_run = bag.read_run(bagdir)
        old_run.signals = signals
        slow = json.loads(json.dumps(compute_metrics(old_run)))
        assert fast == slow
        assert fast["pg_err_l2"] > 0 and fast["detection"]["faults"]
        assert counts == old_run.counts
    assert (tmp_path / "outTrue" / "power.png").is_file()
