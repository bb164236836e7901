"""Helpers for the studio's reliability tests: a real `kinegraph studio` subprocess on a
free loopback port (its output in a log file, so that a chatty server never blocks on
a full pipe), and real Yjs clients (pycrdt's Provider over a `websockets` connection)
that record every message the server sent them."""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import websockets
from pycrdt import Doc, Map, Provider, YMessageType, YSyncMessageType, read_message
from websockets.asyncio.client import connect

ROOT = Path(__file__).parent.parent


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Studio:
    """A `kinegraph studio DIR` subprocess. ``stop()`` (SIGTERM, then SIGKILL) or
    ``kill()`` (SIGKILL); the ``studio`` context manager always stops it."""

    def __init__(self, folder, *extra, port: int | None = None, host: str = "127.0.0.1"):
        self.folder = Path(folder)
        self.port = port or free_port()
        self.host = host
        self.base = f"http://{host}:{self.port}"
        self.log_path = self.folder.parent / f"{self.folder.name}-studio-{self.port}.log"
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        self._log = open(self.log_path, "ab")  # noqa: SIM115 (closed by stop() and kill())
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "kinegraph", "studio", str(folder), "--port", str(self.port),
             "--host", host, *extra], env=env, stdout=self._log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"studio exited: {self.output()}")
            with contextlib.suppress(OSError), socket.create_connection((host, self.port), 0.2):
                return
            time.sleep(0.05)
        self.stop()
        raise RuntimeError("studio did not start")

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors="replace")

    def alive(self) -> bool:
        return self.proc.poll() is None

    def http(self, **kwargs) -> httpx.Client:
        return httpx.Client(base_url=self.base, timeout=30, **kwargs)

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self._log.close()

    def stop(self, sig=signal.SIGTERM) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
        return self.proc.returncode


@contextlib.contextmanager
def studio(folder, *extra, **kwargs):
    server = Studio(folder, *extra, **kwargs)
    try:
        yield server
    finally:
        server.stop()


def new_project(server: Studio, name="p", template=None, **kwargs) -> str:
    with server.http(**kwargs) as http:
        r = http.post("/api/projects", json={"name": name, "template": template})
        assert r.status_code == 201, r.text
        return r.json()["id"]


def stored_document(server: Studio, pid: str, **kwargs) -> dict:
    with server.http(**kwargs) as http:
        r = http.get(f"/api/projects/{pid}/project.kgproj")
        assert r.status_code == 200, r.text
        return r.json()


class RecordingChannel:
    """A `websockets` connection as the byte channel pycrdt's Provider reads; keeps every
    message received in ``received``. Sends after the connection closed are dropped (the
    test kills servers under live clients)."""

    def __init__(self, ws, path: str):
        self.ws, self._path = ws, path
        self.received: list[bytes] = []

    @property
    def path(self) -> str:
        return self._path

    def __aiter__(self):
        return self

    async def __anext__(self) -> bytes:
        try:
            message = bytes(await self.ws.recv())
        except websockets.ConnectionClosed:
            raise StopAsyncIteration from None
        self.received.append(message)
        return message

    async def send(self, message: bytes) -> None:
        with contextlib.suppress(websockets.ConnectionClosed):
            await self.ws.send(message)

    async def recv(self) -> bytes:
        return await self.__anext__()


def doc_of_received(messages: list[bytes]) -> Doc:
    """A fresh Doc holding exactly the document content in ``messages`` (sync step 2
    and update messages from the server)."""
    doc = Doc()
    for message in messages:
        if message[0] == YMessageType.SYNC and message[1] in (YSyncMessageType.SYNC_STEP2,
                                                              YSyncMessageType.SYNC_UPDATE):
            update = read_message(message[2:])
            if update != b"\x00\x00":
                doc.apply_update(update)
    return doc


def node_ids(doc: Doc) -> set[str]:
    return set(doc.get("nodes", type=Map).to_py() or {})


@contextlib.asynccontextmanager
async def client(server: Studio, pid: str, doc: Doc | None = None, **kwargs):
    """A synced Yjs client of project ``pid``: yields (doc, channel)."""
    path = f"/yjs/{pid}"
    doc = Doc() if doc is None else doc
    async with connect(f"ws://{server.host}:{server.port}{path}", max_size=None, **kwargs) as ws:
        channel = RecordingChannel(ws, path)
        async with Provider(doc, channel) as provider:
            await asyncio.wait_for(provider.synced.wait(), 30)
            yield doc, channel


async def until(condition, timeout=30.0, step=0.02):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        await asyncio.sleep(step)
    raise AssertionError("condition not met in time")
