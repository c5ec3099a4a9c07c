"""Issue 20 item 4: the recorder does not write a bogus-stamped message (its stamp would be
its log time): after a message stamped +1e5 s the bag still spans the real samples only,
and replay has no far-future message to wait for."""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.ros

from windftc_interfaces import cdr  # noqa: E402
from windftc_interfaces.contract import TOPICS, layout  # noqa: E402


def test_out_of_sequence_stamp_is_not_written(ros, tmp_path, capsys):
    from rosprobe import good

    from windftc.bag import iter_raw, read_run
    from windftc.record import Recorder

    rec = Recorder(tmp_path / "bag", ("clock", "sensors"))
    on_sensors = rec.subs["sensors"].callback
    on_clock = rec.subs["clock"].callback
    enc = cdr.codec(layout("sensors")).encode
    for k in range(100):
        on_clock(cdr.encode_clock(k * 0.01))
        on_sensors(enc(k * 0.01, good("sensors")))
        if k == 30:  # a copy of sample 0.30 s stamped 1e5 s, and one with bit 29 of nanosec set
            on_sensors(enc(1e5, good("sensors")))
            on_sensors(enc(0.30 + 0.536870912, good("sensors")))
    on_sensors(b"\x00\x01")  # shorter than a header
    rec.close()
    rec.destroy_node()
    assert "3 out-of-sequence stamps not written: /windftc/sensors 3" in capsys.readouterr().out
    times = [t for _topic, _type, t, _data in iter_raw(tmp_path / "bag")]
    assert max(times) == 990_000_000 and len(times) == 200
    run = read_run(tmp_path / "bag", ["sensors"])
    assert len(run.signals["sensors"]) == 100
    assert run.signals["sensors"].t[-1] == pytest.approx(0.99)
    assert TOPICS["sensors"].name in run.counts
