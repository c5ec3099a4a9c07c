"""Issue 20 items 6 and 7: report, replay and recover on runs that never reach region III
and on damaged bags (a truncated MCAP, garbage inside, an empty MCAP, a missing folder,
a garbage metadata.yaml): one line naming what is damaged, what is intact is used, no
traceback, exit status 2 only if nothing is readable."""
from __future__ import annotations

import random
import shutil

import numpy as np
import pytest

from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS

from windftc import bag  # noqa: E402
N = 3000  # 30 s at 100 Hz: several 64 KiB chunks


def write_bag(run, bagdir, chunk_size=64 * 1024):
    with bag.BagWriter(bagdir, [TOPICS[k] for k in ("clock", "truth", "cmd_pitch")],
                       snapshots={"scenario.yaml": run.scenario, "params.yaml": run.params,
                                  "run.yaml": run.meta}, chunk_size=chunk_size) as w:
        codecs = {k: cdr.codec(run.signals[k].names) for k in ("truth", "cmd_pitch")}
        for i in range(len(run.signals["truth"].t)):
            t = float(run.signals["truth"].t[i])
            ns = cdr.time_ns(*cdr.split_time(t))
            w.write(TOPICS["clock"].name, ns, cdr.encode_clock(t))
            for k, c in codecs.items():
                w.write(TOPICS[k].name, ns, c.encode(t, run.signals[k].values[i]))
    return bagdir


@pytest.fixture()
def bagdir(run_factory, tmp_path):
    return write_bag(run_factory(n=N, run_id="r"), tmp_path / "r")


def _cli(capsys, *argv):
    from windftc.cli import main

    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_report_of_a_run_that_never_reaches_region_three(run_factory, tmp_path, capsys):
    """Item 6: at 6 m/s the turbine stays in region II: the region-III speed error is
    undefined (None) and the report says so instead of raising TypeError."""
    run = run_factory(n=N, truth={"v_w": 6.0, "v_hub": 6.0, "p_g": 1.0e6})
    b = write_bag(run, tmp_path / "low")
    rc, out, err = _cli(capsys, "report", str(b), "--out", str(tmp_path / "rep"))
    assert rc == 0, err
    assert "RMS omega_g error (region III) = n/a (never in region III)" in out
    assert (tmp_path / "rep" / "metrics.json").is_file()


def _truncate(p):
    m = bag.find_mcap(p)
    m.write_bytes(m.read_bytes()[: m.stat().st_size // 2])


def _garbage(p):
    """4 KiB of (seeded) random bytes over the middle chunk's compressed data."""
    m = bag.find_mcap(p)
    summary, _ = bag.read_summary(m)
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    ci = chunks[len(chunks) // 2]
    start = ci.chunk_start_offset + ci.chunk_length - ci.compressed_size
    data = bytearray(m.read_bytes())
    rng = random.Random(20)
    data[start:start + 4096] = bytes(rng.getrandbits(8) for _ in range(4096))
    m.write_bytes(bytes(data))


def _garbage_metadata(p):
    (p / "metadata.yaml").write_bytes(b"\x00\xff: [unclosed\n\t- {")


@pytest.mark.parametrize("damage,expect", [
    (_truncate, "no readable summary"),
    (_garbage, "chunks damaged and skipped"),
    (_garbage_metadata, "metadata.yaml: unreadable"),
])
def test_report_uses_what_is_intact(bagdir, tmp_path, capsys, damage, expect):
    damage(bagdir)
    rc, out, err = _cli(capsys, "report", str(bagdir), "--out", str(tmp_path / "rep"))
    assert rc == 0, err
    lines = [ln for ln in err.splitlines() if ln.startswith("warning:")]
    assert len(lines) == 1 and expect in lines[0], err
    assert "Traceback" not in err
    run = bag.read_run(bagdir, ["truth"])
    n = len(run.signals["truth"])
    if damage is _garbage_metadata:
        assert n == N
    else:  # the intact part only: some, not all, and in time order
        assert 0 < n < N and np.all(np.diff(run.signals["truth"].t) > 0)


@pytest.mark.parametrize("damage,expect", [
    (lambda p: bag.find_mcap(p).write_bytes(b""), "empty file (0 bytes)"),
    (shutil.rmtree, "no such run directory"),
])
def test_nothing_readable_is_one_line_and_status_2(bagdir, tmp_path, capsys, damage, expect):
    damage(bagdir)
    for argv in (("report", str(bagdir), "--out", str(tmp_path / "rep")),
                 ("replay", str(bagdir), "--rate", "0", "--wait", "0"),
                 ("recover", str(bagdir))):
        rc, out, err = _cli(capsys, *argv)
        assert rc == 2, (argv, out, err)
        assert err.count("\n") == 1 and expect in err and err.startswith("error: "), (argv, err)


@pytest.mark.parametrize("damage", [_truncate, _garbage])
def test_iter_raw_yields_the_intact_messages_in_order(bagdir, damage):
    """Replay's reader: what is intact, in log-time order, and the damage in one line."""
    damage(bagdir)
    found = []
    times = [t for _topic, _type, t, _d in bag.iter_raw(bagdir, found)]
    assert 0 < len(times) < 3 * N and times == sorted(times)
    assert len(found) == 1, found


@pytest.mark.parametrize("damage", [_truncate, _garbage])
def test_recover_validates_chunks_and_summary(bagdir, capsys, damage):
    """Item 7: metadata.yaml is present, yet recover finds the damage, rewrites the intact
    part, and the result is intact (on main: 'complete (metadata.yaml present)')."""
    from windftc.recover import bag_problems

    assert bag_problems(bagdir) == []
    damage(bagdir)
    assert bag_problems(bagdir)
    rc, out, err = _cli(capsys, "recover", str(bagdir))
    assert rc == 0 and "recovered" in out, (out, err)
    assert bag_problems(bagdir) == []
    rc, out, _ = _cli(capsys, "recover", str(bagdir))
    assert rc == 0 and "intact" in out
    run = bag.read_run(bagdir, ["truth"])
    assert not run.damage and 0 < len(run.signals["truth"]) < N
