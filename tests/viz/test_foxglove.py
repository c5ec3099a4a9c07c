"""The live Foxglove view: a WebSocket client subscribes to two channels during a run."""
from __future__ import annotations

import asyncio
import json
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros
import websockets  # noqa: E402

from windftc_interfaces import cdr  # noqa: E402
from windftc_interfaces.contract import TOPICS  # noqa: E402

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "graph_60s.yaml"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def _client(port: int, want: tuple, n_each: int, timeout: float) -> dict:
    uri = f"ws://127.0.0.1:{port}"
    deadline = time.monotonic() + timeout
    while True:  # the server comes up with the graph: retry until it accepts
        try:
            ws = await websockets.connect(uri, subprotocols=["foxglove.sdk.v1"])
            break
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.1)
    got = {t: [] for t in want}
    subs = {}
    async with ws:
        while time.monotonic() < deadline:
            msg = await asyncio.wait_for(ws.recv(), timeout=max(0.1, deadline - time.monotonic()))
            if isinstance(msg, str):
                m = json.loads(msg)
                if m.get("op") == "advertise":
                    req = []
                    for ch in m["channels"]:
                        if ch["topic"] in want and ch["topic"] not in subs.values():
                            assert ch["encoding"] == "cdr" and ch["schemaEncoding"] == "ros2msg"
                            sid = len(subs) + 1
                            subs[sid] = ch["topic"]
                            req.append({"id": sid, "channelId": ch["id"]})
                    if req:
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": req}))
                continue
            if msg[0] != 0x01:  # MessageData
                continue
            sid, log_time = struct.unpack_from("<IQ", msg, 1)
            got[subs[sid]].append((log_time, bytes(msg[13:])))
            if all(len(v) >= n_each for v in got.values()):
                return got
    return got


def test_live_view_serves_decodable_messages_during_a_run(tmp_path):
    """A live view of a wall-clock run (20 s of wall time for the client to connect and
    subscribe: a lockstep run of 20 s, a few seconds of wall time, ended before a client
    on a loaded machine had its 20 messages, and the server closed)."""
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "windftc.cli", "run", str(SCENARIO), "--duration", "20",
                             "--clock", "wall",
                             "--bags", str(tmp_path), "--run-id", "fx", "--foxglove",
                             "--foxglove-port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    want = (TOPICS["truth"].name, TOPICS["cmd_pitch"].name)
    try:
        got = asyncio.run(_client(port, want, 20, timeout=120))
    finally:
        out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, out + err
    for topic in want:
        assert len(got[topic]) >= 20, (topic, len(got[topic]))
        key = next(k for k, t in TOPICS.items() if t.name == topic)
        names = TOPICS[key].channel_names
        for log_time, data in got[topic][:20]:
            t, values = cdr.codec(names).decode(data)
            assert len(values) == len(names)
            assert log_time == cdr.time_ns(*cdr.split_time(t))  # log time = the sample's stamp
    beta = [cdr.codec(TOPICS["cmd_pitch"].channel_names).decode(d)[1][0] for _, d in got[want[1]]]
    assert all(-0.06 <= b <= 1.58 for b in beta)


def test_shipped_layout_is_current_and_names_real_channels():
    import json as _json

    from windftc.foxglove_layout import PANELS, render
    from windftc_interfaces.diagram import CH4

    shipped = (Path(__file__).resolve().parents[2] / "docs" / "foxglove" / "windftc.json").read_text()
    assert shipped == render(), "regenerate: python -m windftc.foxglove_layout > docs/foxglove/windftc.json"
    lay = _json.loads(shipped)
    recorded = {TOPICS[k].name: k for k in CH4.recorded_topics()}
    n = 0
    for panel in lay["configById"].values():
        for p in panel["paths"]:
            topic, _, rest = p["value"].partition(".position[")
            idx = int(rest.rstrip("]"))
            key = recorded[topic]  # only topics the bag (and the live view) carry
            assert TOPICS[key].channel_names[idx] == p["label"].split(".", 1)[1]
            n += 1
    assert n == sum(len(s) for _, s in PANELS)
