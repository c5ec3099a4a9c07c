"""The HTML reports in a real browser (headless Chromium over the DevTools protocol).

Every image must load, every link must resolve, and the page must log no
console error.  Chromium comes from Debian's ``chromium`` package, which the
Makefile's bootstrap installs (``make browser``).
"""
from __future__ import annotations

import asyncio
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

import websockets  # noqa: E402
REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "tests" / "scenarios" / "graph_60s.yaml"


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    if os.environ.get("CI"):
        pytest.fail("no Chromium: the Makefile bootstrap (make browser) installs Debian's chromium")
    pytest.skip("no Chromium on this machine (make browser installs it)")


async def _inspect(exe: str, page: Path, profile: Path) -> dict:
    proc = await asyncio.create_subprocess_exec(
        exe, "--headless=new", "--no-sandbox", "--disable-gpu", "--remote-debugging-port=0",
        f"--user-data-dir={profile}", "about:blank",
        stdout=asyncio.subprocess.DEVNULL, stderr=asyncio.subprocess.PIPE)
    try:
        url = None
        while url is None:  # the event: Chromium announces its DevTools endpoint
            line = (await asyncio.wait_for(proc.stderr.readline(), 60)).decode()
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                url = m.group(1)
        async with websockets.connect(url, max_size=None) as ws:
            ids = iter(range(1, 10**6))
            events: list = []

            async def call(method, session=None, **params):
                i = next(ids)
                msg = {"id": i, "method": method, "params": params}
                if session:
                    msg["sessionId"] = session
                await ws.send(json.dumps(msg))
                while True:
                    r = json.loads(await asyncio.wait_for(ws.recv(), 60))
                    if r.get("id") == i:
                        if "error" in r:
                            raise RuntimeError(r["error"])
                        return r.get("result", {})
                    events.append(r)

            target = (await call("Target.createTarget", url="about:blank"))["targetId"]
            sid = (await call("Target.attachToTarget", targetId=target, flatten=True))["sessionId"]
            for m in ("Page.enable", "Runtime.enable", "Log.enable"):
                await call(m, sid)
            await call("Page.navigate", sid, url=page.resolve().as_uri())
            while not any(e.get("method") == "Page.loadEventFired" for e in events):
                events.append(json.loads(await asyncio.wait_for(ws.recv(), 60)))
            res = await call("Runtime.evaluate", sid, returnByValue=True, expression=(
                "JSON.stringify({images: Array.from(document.images).map(i => "
                "[i.getAttribute('src'), i.complete, i.naturalWidth]),"
                " links: Array.from(document.links).map(a => a.href), title: document.title})"))
            data = json.loads(res["result"]["value"])
            errors = []
            for e in events:
                p = e.get("params", {})
                if e.get("method") == "Runtime.exceptionThrown":
                    errors.append(p.get("exceptionDetails", {}).get("text", "exception"))
                elif e.get("method") == "Runtime.consoleAPICalled" and p.get("type") == "error":
                    errors.append(str(p.get("args")))
                elif e.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                    errors.append(p["entry"].get("text", ""))
            data["errors"] = errors
            return data
    finally:
        proc.kill()
        await proc.wait()


def _check(page: Path, tmp_path: Path) -> dict:
    data = asyncio.run(_inspect(_chromium(), page, tmp_path / f"profile-{page.stem}"))
    assert data["images"], "the report shows no figure"
    for src, complete, width in data["images"]:
        assert complete and width > 0, f"image {src} did not load"
    for href in data["links"]:
        u = urlparse(href)
        if u.scheme == "file":
            assert Path(unquote(u.path)).exists(), f"broken link {href}"
        else:
            assert u.scheme in ("http", "https", "mailto") and not u.netloc.startswith("127."), href
    assert not data["errors"], data["errors"]
    return data


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    d = tmp_path_factory.mktemp("html")
    bags = d / "bags"
    for algo in ("pi", "fopid"):
        r = subprocess.run([sys.executable, "-m", "windftc.cli", "sim", str(SCENARIO), "--duration", "50",
                            "--pitch", algo, "--bags", str(bags), "--run-id", algo, "--report"],
                           capture_output=True, text=True, timeout=300, cwd=d)
        assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-m", "windftc.cli", "report", str(bags / "pi"), str(bags / "fopid"),
                        "--compare", "--out", str(d / "compare")], capture_output=True, text=True,
                       timeout=300, cwd=d)
    assert r.returncode == 0, r.stderr
    return d


def test_summary_html_in_chromium(reports, tmp_path):
    data = _check(reports / "reports" / "pi" / "summary.html", tmp_path)
    srcs = [s for s, _, _ in data["images"]]
    assert any("zoom_" in s for s in srcs)  # the zoomed fault figures are on the page
    assert len(srcs) >= 8


def test_compare_html_in_chromium(reports, tmp_path):
    page = next((reports / "compare").glob("*.html"))
    _check(page, tmp_path)
