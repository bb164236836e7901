"""Make the pictures of the studio's workspace for docs/studio.md and the README.

    python tools/studio_screenshots.py [--out docs/images]

Starts ``kinegraph studio`` over a temporary folder on a free loopback port, opens
projects in Debian's headless chromium (Playwright) and writes, each at 1100 × 700
pixels and reduced to a 256-colour palette to stay small:

* ``studio_workspace.png``: the Luxo template in the workspace (outliner, viewport,
  properties);
* ``studio_lathe.png``: a vase profile drawn on the lathe, previewed in the viewport;
* ``studio_polygons.png``: the typed-polygons tables with a face naming a missing
  vertex.

The browser app must be built first (``make web``). The server is always stopped.
"""

from __future__ import annotations

import argparse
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
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SIZE = {"width": 1100, "height": 700}
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def request(url: str, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, headers={"Content-Type": "application/json"} if data else {})
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.loads(r.read())


def wait_served(url: str, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise SystemExit("kinegraph studio exited at start")
        try:
            request(f"{url}/api/projects")
            return
        except (urllib.error.URLError, OSError):
            time.sleep(0.2)
    raise SystemExit(f"kinegraph studio did not answer within {timeout:g} s")


def save_small(png: bytes, path: Path) -> None:
    """The screenshot as a 256-colour PNG (a UI picture loses nothing visible)."""
    import io

    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    image.save(path, optimize=True)
    print(path, f"{path.stat().st_size // 1024} KiB")


def menu(page, top: str, item: str) -> None:
    page.get_by_role("menubar").get_by_role("menuitem", name=top, exact=True).click()
    page.get_by_role("menu", name=top).get_by_role("menuitem", name=item).click()


def open_project(browser, url: str, pid: str):
    context = browser.new_context(viewport=SIZE)
    context.add_init_script("localStorage.setItem('kinegraph.user', "
                            + json.dumps(json.dumps({"name": "Ada", "color": "#e6194b"})) + ");")
    page = context.new_page()
    page.goto(f"{url}/p/{pid}")
    page.get_by_label("Connection").filter(has_text="Connected").wait_for(timeout=30_000)
    # the status line names the scene version once the page shows the built scene
    page.get_by_role("status", name="Status").filter(has_text=re.compile(r"scene [0-9a-f]{16}")).wait_for(
        timeout=60_000)
    page.wait_for_timeout(800)    # its materials are made and drawn
    return context, page


def shoot(url: str, out: Path) -> None:
    from playwright.sync_api import sync_playwright

    luxo = request(f"{url}/api/projects", {"name": "luxo", "template": "luxo"})["id"]
    empty = request(f"{url}/api/projects", {"name": "vase", "template": "empty"})["id"]
    shapes = request(f"{url}/api/projects", {"name": "polygons", "template": "empty"})["id"]
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=ARGS)
        try:
            context, page = open_project(browser, url, luxo)
            page.get_by_role("tree").get_by_role("treeitem", name="shade").click()
            page.wait_for_timeout(500)
            save_small(page.screenshot(), out / "studio_workspace.png")
            context.close()

            context, page = open_project(browser, url, empty)
            menu(page, "Add", "Lathe…")
            canvas = page.get_by_role("application", name="Lathe profile")
            px = canvas.bounding_box()["width"] / 320
            unit = (320 - 48) / 4
            for r, z in [(0.0, 0.0), (1.0, 0.0), (1.5, 1.0), (0.8, 2.0), (0.7, 2.6), (1.2, 3.2)]:
                canvas.click(position={"x": (24 + r * unit) * px, "y": (320 - 24 - z * unit) * px})
            steps = page.get_by_label("Rotation steps")
            steps.fill("32")
            steps.dispatch_event("input")
            page.get_by_role("button", name="Create").click()
            vase = page.get_by_role("tree").get_by_role("treeitem", name="Lathe")
            vase.wait_for()
            page.wait_for_timeout(2500)     # the server builds the mesh; the page loads it
            vase.click()
            page.keyboard.press("f")        # frame the selection
            page.get_by_role("button", name="Edit profile").click()
            page.wait_for_timeout(800)
            save_small(page.screenshot(), out / "studio_lathe.png")
            context.close()

            context, page = open_project(browser, url, shapes)
            menu(page, "Add", "Polygons…")
            panel = page.get_by_role("region", name="Polygons")
            face = panel.get_by_label("face 2 vertices")
            face.fill("1 2 7")
            face.dispatch_event("change")
            panel.scroll_into_view_if_needed()
            page.wait_for_timeout(500)
            save_small(page.screenshot(), out / "studio_polygons.png")
            context.close()
        finally:
            browser.close()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "images"), help="folder for the PNGs")
    args = parser.parse_args(argv)
    if not (ROOT / "kinegraph" / "studio" / "static" / "index.html").is_file():
        raise SystemExit("the browser app is not built: run `make web`")
    if shutil.which("chromium") is None:
        raise SystemExit("Debian's chromium is not installed (make system-packages)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryDirectory(prefix="kinegraph-shots-") as tmp:
        proc = subprocess.Popen([sys.executable, "-m", "kinegraph", "studio", str(Path(tmp) / "projects"),
                                 "--port", str(port)], cwd=tmp, stdout=subprocess.DEVNULL,
                                stderr=subprocess.STDOUT,
                                env={**os.environ, "PYTHONPATH": str(ROOT)})
        try:
            wait_served(url, proc)
            shoot(url, out)
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())
