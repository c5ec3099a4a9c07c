"""Live parameter changes of a run, from the ``/diagnostics`` its nodes published.

Every node reports an accepted ``ros2 param set`` in its diagnostics
(``parameter changes`` = count, ``last parameter change`` = text), so the bag
holds them; this module turns them into the report's timeline.  Only the
diagnostics messages that mention a change are decoded.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List


def last_diagnostics(bagdir: str | Path) -> Dict[str, Dict[str, str]]:
    """The last ``/diagnostics`` key/values each node published in a run (``{node: {key: value}}``).

    The plant publishes its final counters (retransmits, waits for the recorder, missed
    periods) just before ``done``, so they are in the bag.
    """
    from rosbags.typesys import Stores, get_typestore

    from .bag import iter_raw

    ts = get_typestore(Stores.ROS2_KILTED)
    out: Dict[str, Dict[str, str]] = {}
    for topic, msg_type, _, data in iter_raw(bagdir, []):
        if topic != "/diagnostics":
            continue
        try:
            status = ts.deserialize_cdr(data, msg_type).status
        except Exception:  # a corrupt message inside an intact chunk
            continue
        for st in status:
            out[st.name] = {v.key: v.value for v in st.values}
    return out


def parameter_changes(bagdir: str | Path) -> List[Dict[str, object]]:
    """``[{t, node, change}, ...]`` in bag order, one entry per accepted change."""
    from rosbags.typesys import Stores, get_typestore

    from .bag import iter_raw

    ts = get_typestore(Stores.ROS2_KILTED)
    seen: Dict[str, int] = {}
    out: List[Dict[str, object]] = []
    # iter_raw reads around damage (read_run has already reported it)
    for topic, msg_type, log_time, data in iter_raw(bagdir, []):
        if topic != "/diagnostics" or b"last parameter change" not in data:
            continue
        try:
            status = ts.deserialize_cdr(data, msg_type).status
        except Exception:  # a corrupt message inside an intact chunk: not a change
            continue
        for st in status:
            kv = {v.key: v.value for v in st.values}
            n = int(kv.get("parameter changes", "0") or 0)
            if n > seen.get(st.name, 0):
                seen[st.name] = n
                out.append({"t": log_time * 1e-9, "node": st.name,
                            "change": kv.get("last parameter change", "")})
    return out
