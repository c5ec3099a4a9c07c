"""End to end: a bag written with the recorder's writer, read back, reported."""
import math

import numpy as np
import pytest

from windftc import bag
from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS


def test_report_bag_reads_only_the_bag(run_factory, tmp_path):
    from windftc.summary import report_bag

    n = 500
    t = np.arange(n) * 0.01
    faults = [{"id": "F1", "kind": "sensor_fixed", "target": "beta1_m1", "value": 5.0,
               "start": 1.0, "end": 3.0}]
    src = run_factory(n=n, truth={"p_g": 4.8e6 - 2e5},
                      flags={"beta1_m1": ((t >= 1.12) & (t < 3.0)).astype(float)}, faults=faults)
    bagdir = tmp_path / "bags" / "synthetic-run"
    with bag.BagWriter(bagdir, [TOPICS[k] for k in ("truth", "fdi_flags")],
                       snapshots={"scenario.yaml": src.scenario, "params.yaml": src.params,
                                  "run.yaml": src.meta}) as w:
        for key in ("truth", "fdi_flags"):
            sig = src.signals[key]
            codec = cdr.codec(sig.names)
            for k in range(n):
                w.write(TOPICS[key].name, int(round(sig.t[k] * 1e9)), codec.encode(sig.t[k], sig.values[k]))
    res = report_bag(bagdir, tmp_path / "out", plots=False)  # plots are tested elsewhere
    m = res["metrics"]
    assert m["run_id"] == "synthetic-run"
    assert m["pg_err_l2"] == pytest.approx(2e5 * math.sqrt(n), rel=1e-9)
    (f1,) = m["detection"]["faults"]
    assert f1["delay_s"] == pytest.approx(0.12, abs=1e-6)
    assert "synthetic-run" in (tmp_path / "out" / "summary.html").read_text()
    assert "| F1 | sensor_fixed | beta1_m1 | 1 | 3 | detected" in res["md"].read_text()
