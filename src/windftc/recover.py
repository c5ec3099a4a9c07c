"""Recover a damaged bag: a killed writer (no MCAP footer, no metadata.yaml), a file cut
short or overwritten in the middle.

:func:`bag_problems` checks ``metadata.yaml``, the MCAP summary and every chunk.
An MCAP file is a stream of records; a killed writer leaves every chunk it
finished, the one it was filling is lost.  :func:`recover_bag` keeps every
intact chunk when the summary is readable, else reads the stream up to the
first damaged record (:func:`windftc.bag.iter_records`), keeps the original as
``<run>.mcap.partial`` (nothing is deleted), and writes a complete MCAP with
summary and index plus the rosbag2 ``metadata.yaml``, so that rosbags, ``ros2
bag`` and ``windftc report`` open the directory again.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Tuple

import yaml

from windftc_interfaces.contract import QosSpec

from .bag import BagWriter


def needs_recovery(bagdir: str | Path) -> bool:
    """A run directory with an MCAP but no metadata.yaml (its writer never closed it)."""
    d = Path(bagdir)
    return d.is_dir() and not (d / "metadata.yaml").is_file() and any(d.glob("*.mcap"))


def bag_problems(bagdir: str | Path) -> List[str]:
    """Everything damaged in a run directory (empty list: intact).

    Checks ``metadata.yaml`` (present, a rosbag2 mapping), the MCAP summary, and
    every chunk (its record, decompression, size, CRC and records), so a bag cut
    short or overwritten in the middle is found even when ``metadata.yaml`` exists.
    """
    from .bag import BagError, iter_records, read_run, read_snapshot

    d = Path(bagdir)
    out: List[str] = []
    meta_path = d / "metadata.yaml"
    if not meta_path.is_file():
        out.append("no metadata.yaml")
    else:
        meta = read_snapshot(meta_path, out)
        if meta and not isinstance(meta.get("rosbag2_bagfile_information"), dict):
            out.append(f"{meta_path}: no rosbag2_bagfile_information")
    try:
        _channels, _schemas, msgs = iter_records(d, out)
        for _ in msgs:  # reading every chunk names the damaged ones in `out`
            pass
        if not out:  # the message indexes too (report reads through them)
            out += read_run(d).damage
    except BagError as exc:
        out.append(str(exc))
    return out


def recover_bag(bagdir: str | Path) -> Tuple[int, float]:
    """Rewrite the readable part of ``bagdir``'s MCAP; return (messages kept, last stamp s).

    With an intact summary every undamaged chunk is kept; without one (a killed or
    truncated writer) every record up to the first damaged one.
    """
    from .bag import find_mcap, iter_records

    d = Path(bagdir)
    src = find_mcap(d)
    channels, schemas, it = iter_records(d, [])
    msgs = list(it)
    partial = src.with_name(src.name + ".partial")
    src.replace(partial)
    w = BagWriter(d)
    for ch in channels.values():
        sc = schemas.get(ch.schema_id)
        profiles = yaml.safe_load(ch.metadata.get("offered_qos_profiles") or "[]") or []
        qos = None
        if profiles:  # rosbags matches metadata and channel QoS: keep them equal
            q = profiles[0]
            qos = QosSpec(q["reliability"], q["durability"], q["history"], int(q["depth"]))
        w.add_topic(ch.topic, sc.name if sc else "", qos, ch.metadata.get("topic_type_hash", ""))
    for log_time, cid, pub, data in msgs:
        if cid in channels:
            w.write(channels[cid].topic, log_time, data, pub)
    w.close()
    return len(msgs), (msgs[-1][0] * 1e-9 if msgs else 0.0)


def main(args) -> int:
    from .bag import BagError

    d = Path(args.bag)
    if not d.is_dir():
        raise BagError(d, "no such run directory")
    problems = bag_problems(d)
    if not problems and not args.force:
        print(f"{d}: intact (metadata.yaml, MCAP summary and every chunk checked); nothing to do")
        return 0
    for p in problems:
        print(f"{d}: {p}")
    n, t = recover_bag(d)
    print(f"{d}: recovered {n} messages up to t={t:.2f} s (original kept as .mcap.partial)")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("recover", help="make a bag whose recorder was killed readable again")
    p.add_argument("bag", help="run directory")
    p.add_argument("--force", action="store_true", help="rewrite even if metadata.yaml exists")
    p.set_defaults(func=main)
