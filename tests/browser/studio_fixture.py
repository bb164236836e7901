"""Shared fixtures of the studio's browser tests (tests/browser/test_studio_*.py).

One real ``kinegraph studio`` subprocess per test module, on a free loopback port over
a temporary folder, always stopped (also on failure); it can be stopped and started
again on the same port (the offline test). One headless Debian Chromium per module
(Playwright with the system browser, never a downloaded one). :func:`open_page` opens a
project's page as one user (one browser context each: separate localStorage) and
collects console errors and uncaught exceptions, which :meth:`StudioPage.assert_clean`
turns into a failure.

Use from a test module::

    import studio_fixture
    studio = studio_fixture.studio                  # fixtures: the server, the browser
    studio_browser = studio_fixture.studio_browser

Without chromium the tests skip, except under CI (``CI=true``), where they fail; so
does a missing build of the browser app (``make web``).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from conftest import unavailable

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "kinegraph" / "studio" / "static" / "index.html"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 # software WebGL (SwiftShader): there is no GPU
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
START_TIMEOUT = 60.0   # s, for the server to answer after start
BROWSER_TESTS = "the studio's browser tests"   # what unavailable() names
TIMEOUT_MS = 20_000    # Playwright's default wait, this machine being slow




def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StudioServer:
    """A ``kinegraph studio DIR --port PORT`` subprocess."""

    def __init__(self, root: Path, port: int | None = None):
        self.root = Path(root)
        self.port = port or free_port()
        self.proc: subprocess.Popen | None = None
        self.log = self.root / "server.log"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self) -> None:
        assert self.proc is None, "the studio server is running already"
        env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
        with open(self.log, "ab") as log:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "kinegraph", "studio", str(self.root / "projects"), "--port", str(self.port)],
                cwd=self.root, env=env, stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + START_TIMEOUT
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                self.proc = None
                pytest.fail(f"kinegraph studio exited at start:\n{self.log.read_text()[-3000:]}")
            try:
                with urllib.request.urlopen(f"{self.url}/api/projects", timeout=2):
                    return
            except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
                time.sleep(0.2)
        self.stop()
        pytest.fail(f"kinegraph studio did not answer within {START_TIMEOUT} s:\n{self.log.read_text()[-3000:]}")

    def stop(self) -> None:
        proc, self.proc = self.proc, None
        if proc is None:
            return
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)

    def request(self, method: str, path: str, body=None) -> tuple[int, bytes, dict]:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"} if data else {})
        try:
            with urllib.request.urlopen(req, timeout=60) as response:
                return response.status, response.read(), dict(response.headers)
        except urllib.error.HTTPError as exc:
            return exc.code, exc.read(), dict(exc.headers)

    def api(self, method: str, path: str, body=None):
        """A JSON request; asserts a 2xx answer and returns the decoded body."""
        status, data, _ = self.request(method, path, body)
        if not 200 <= status < 300:
            log = self.log.read_text(errors="replace")[-3000:] if self.log.is_file() else ""
            raise AssertionError(f"{method} {path}: HTTP {status}: {data[:300]!r}\nserver log:\n{log}")
        return json.loads(data)

    def create_project(self, name: str = "test", template: str | None = None) -> str:
        return self.api("POST", "/api/projects", {"name": name, "template": template})["id"]


@pytest.fixture(scope="module")
def studio():
    """The module's studio server (started; stopped at the end, also on failure)."""
    if not BUILD.is_file():
        unavailable(BROWSER_TESTS, f"the browser app is not built ({BUILD} is missing): run `make web`")
    with tempfile.TemporaryDirectory(prefix="kinegraph-studio-") as tmp:
        server = StudioServer(Path(tmp))
        try:
            server.start()
            yield server
        finally:
            server.stop()


@pytest.fixture(scope="module")
def studio_browser():
    """The module's headless Chromium (Debian's package)."""
    if shutil.which("chromium") is None:
        unavailable(BROWSER_TESTS, "Debian's chromium is not installed (make system-packages installs it)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("Python Playwright is not installed: pip install -e '.[test]'")
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()


@dataclass
class StudioPage:
    """One user's page: ``page`` (Playwright), its context, and what went wrong in it."""

    page: object
    context: object
    errors: list = field(default_factory=list)

    def assert_clean(self, allow: tuple[str, ...] = ()) -> None:
        """Fails on console errors or uncaught exceptions, except messages matching a
        pattern in ``allow`` (regular expressions)."""
        bad = [e for e in self.errors if not any(re.search(p, e) for p in allow)]
        assert not bad, "errors in the page:\n" + "\n".join(bad)

    def close(self) -> None:
        self.context.close()


def open_page(browser, server: StudioServer, path: str = "/", user: tuple[str, str] | None = ("Ada", "#e6194b"),
              wait_connected: bool = True) -> StudioPage:
    """Opens ``path`` (``/`` or ``/p/ID``) in a new browser context as ``user`` (name,
    colour), stored as if asked before; None leaves the question to the page."""
    context = browser.new_context(viewport={"width": 1100, "height": 700})
    context.set_default_timeout(TIMEOUT_MS)
    if user is not None:
        context.add_init_script(
            f"localStorage.setItem('kinegraph.user', {json.dumps(json.dumps({'name': user[0], 'color': user[1]}))});")
    page = context.new_page()
    sp = StudioPage(page, context)
    page.on("console", lambda msg: sp.errors.append(f"console {msg.type}: {msg.text} ({msg.location.get('url')})")
            if msg.type == "error" else None)
    page.on("pageerror", lambda exc: sp.errors.append(f"uncaught: {exc}"))
    page.goto(server.url + path)
    if wait_connected and path.startswith("/p/"):
        page.get_by_label("Connection").filter(has_text="Connected").wait_for()
    return sp


def edit_document(server: StudioServer, pid: str, edit, timeout: float = 20.0) -> None:
    """Connects a Python Yjs client (pycrdt) to project ``pid``, runs ``edit(doc)`` on
    its synced replica and waits until the server's document has the edit (``edit``
    returns a predicate over the downloaded ``.kgproj`` JSON that says so)."""
    import asyncio

    from pycrdt import Doc, Provider
    from studio_proc import RecordingChannel  # tests/: the one byte channel of the tests
    from websockets.asyncio.client import connect

    async def main():
        path = f"/yjs/{pid}"
        async with connect(f"ws://127.0.0.1:{server.port}{path}") as ws:
            doc = Doc()
            async with Provider(doc, RecordingChannel(ws, path)) as provider:
                await asyncio.wait_for(provider.synced.wait(), timeout)
                done = edit(doc)
                deadline = time.monotonic() + timeout
                while time.monotonic() < deadline:
                    status, data, _ = await asyncio.to_thread(
                        server.request, "GET", f"/api/projects/{pid}/project.kgproj")
                    if status == 200 and done(json.loads(data)):
                        return
                    await asyncio.sleep(0.1)
                raise AssertionError("the server's document did not get the Python client's edit")

    # Playwright's sync API runs an event loop in this thread: the client gets its own
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as pool:
        pool.submit(asyncio.run, main()).result()


def glb_json(data: bytes) -> dict:
    """The JSON chunk of a binary glTF file."""
    assert data[:4] == b"glTF", "not a binary glTF file"
    length = int.from_bytes(data[12:16], "little")
    return json.loads(data[20:20 + length])


def project_document(server: StudioServer, pid: str) -> dict:
    """The project's document as the server stores it (its ``.kgproj`` download)."""
    status, data, _ = server.request("GET", f"/api/projects/{pid}/project.kgproj")
    assert status == 200, data[:200]
    return json.loads(data)


def wait_for(predicate, what="the condition", timeout: float = 60.0, every: float = 0.25):
    """Polls ``predicate`` until it returns a true value (returned), or fails after
    ``timeout`` seconds saying ``what`` (a text, or a function giving it then)."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what() if callable(what) else what}")
        time.sleep(every)
