"""`kinegraph studio` starting and stopping: the URL and the one-line summary of the
projects found, a damaged database that does not stop the server, `--open`, and a
clean stop on Ctrl-C or SIGTERM (rooms flushed, databases closed, exit 0)."""

import asyncio
import contextlib
import signal
import sys
import time

import pytest
import websockets
from pycrdt import Map
from studio_proc import Studio, client, new_project, stored_document, studio

from kinegraph.studio.store import ProjectStore


def test_start_up_prints_the_url_and_a_summary_and_skips_a_damaged_database(tmp_path):
    folder = tmp_path / "projects"
    store = ProjectStore(folder)
    store.create("older")
    newest = store.create("newest")
    store.touch(newest)
    (folder / "projects" / "damaged.sqlite").write_bytes(b"not a database" * 64)
    with studio(folder) as s:
        with s.http() as http:
            assert http.get("/").status_code == 200
            assert {p["name"] for p in http.get("/api/projects").json()} == {"older", "newest"}
            r = http.get("/api/projects/damaged")
            assert r.status_code == 400 and "damaged.sqlite is unreadable" in r.json()["error"]
        url, summary = s.output().splitlines()[:2]
        assert url == f"kinegraph studio: http://127.0.0.1:{s.port}/"
        assert summary == (f"kinegraph studio: 2 projects in {folder}, newest 'newest'; "
                           "1 unreadable file left alone (damaged.sqlite)")

        async def refused():
            with pytest.raises(websockets.InvalidStatus):
                async with client(s, "damaged"):
                    pass
        asyncio.run(refused())
        assert s.alive()


def test_open_opens_the_printed_url_in_a_browser(tmp_path, monkeypatch):
    opened = tmp_path / "opened.txt"
    browser = tmp_path / "browser.py"
    browser.write_text(f"import sys, pathlib\npathlib.Path({str(opened)!r}).write_text(sys.argv[1])\n")
    monkeypatch.setenv("BROWSER", f"{sys.executable} {browser} %s")   # read by webbrowser
    with studio(tmp_path / "projects", "--open") as s:
        for _ in range(400):
            if opened.exists() and opened.read_text():
                break
            time.sleep(0.05)
        assert opened.read_text() == f"http://127.0.0.1:{s.port}/"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_flushes_closes_the_databases_and_exits_0(tmp_path, sig):
    folder = tmp_path / "projects"
    s = Studio(folder)
    try:
        pid = new_project(s, "x", "vase")

        async def main():
            async with client(s, pid) as (doc, _):
                doc.get("nodes", type=Map)["last"] = Map({"name": "last", "kind": "group"})
                doc.get("meta", type=Map)["fps"] = 30.0
                await asyncio.sleep(0.3)   # the edit is in; a rebuild may be under way
                s.proc.send_signal(sig)
                return await asyncio.to_thread(s.proc.wait, 30)
        with contextlib.suppress(websockets.ConnectionClosed):
            assert asyncio.run(main()) == 0
        assert s.proc.returncode == 0
        assert s.output().rstrip().endswith("kinegraph studio: stopped")
        assert "Traceback" not in s.output()
        # SQLite removes a WAL file when its last connection closes: none is left open
        assert not list((folder / "projects").glob("*-wal")), list((folder / "projects").iterdir())
    finally:
        s.stop()
    with studio(folder) as again:
        doc = stored_document(again, pid)
        assert "last" in doc["nodes"] and doc["meta"]["fps"] == 30
