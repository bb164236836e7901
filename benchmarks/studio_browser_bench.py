"""The browser studio, measured in headless Chromium against a real ``kinegraph
studio`` on this machine, with the Luxo template:

* edit to pixels: a node moved in browser A (a document edit) until browser B has drawn
  the rebuilt scene (B's replica updated, the server's rebuild, B's glb reload and its
  next frame), p50 / p95 over repeated edits, in milliseconds on one clock;
* edit to replica: the same edit until it is in B's document (no rebuild), and until
  B has drawn it (a transform edit moves B's copy at once, before the rebuild);
* viewport frames per second: A's viewport drawing continuously while the camera orbits;
* page load to interactive: navigation until the workspace is connected and the
  scene is shown;
* bundle size: the built app's files, raw and gzip-compressed.

Needs Debian's chromium and the built app (``make web``); without them it says so and
exits 0.

    .venv/bin/python benchmarks/studio_browser_bench.py [--edits 20]
"""

from __future__ import annotations

import argparse
import gzip
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "browser"))

from studio_fixture import BUILD, CHROMIUM_ARGS, StudioServer  # noqa: E402

STATIC = BUILD.parent


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def open_user(browser, url, name):
    context = browser.new_context(viewport={"width": 1100, "height": 700})
    user = json.dumps(json.dumps({"name": name, "color": "#4363d8"}))
    context.add_init_script(f"localStorage.setItem('kinegraph.user', {user});")
    page = context.new_page()
    started = time.perf_counter()
    page.goto(url)
    page.get_by_label("Connection").filter(has_text="Connected").wait_for(timeout=60_000)
    page.wait_for_function("() => window.kinegraphStudio.sceneVersion.get() !== ''", timeout=60_000)
    page.evaluate("() => new Promise((r) => requestAnimationFrame(() => r()))")
    return context, page, time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edits", type=int, default=20)
    args = parser.parse_args()
    if shutil.which("chromium") is None or not BUILD.is_file():
        print("studio browser bench: skipped (needs Debian's chromium and `make web`)")
        return 0
    from playwright.sync_api import sync_playwright

    assets = sorted((STATIC / "assets").iterdir())
    raw = sum(p.stat().st_size for p in assets)
    packed = sum(len(gzip.compress(p.read_bytes(), 9)) for p in assets)
    for p in assets:
        kib, gz = p.stat().st_size / 1024, len(gzip.compress(p.read_bytes(), 9)) / 1024
        print(f"bundle  {p.name:40s} {kib:8.1f} KiB  gzip {gz:7.1f} KiB")
    print(f"bundle  total {raw / 1024:.1f} KiB, gzip {packed / 1024:.1f} KiB")

    with tempfile.TemporaryDirectory() as tmp:
        server = StudioServer(Path(tmp))
        server.start()
        try:
            pid = server.create_project("bench", "luxo")
            url = f"{server.url}/p/{pid}"
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
                try:
                    ca, a, _ = open_user(browser, url, "A")
                    cb, b, load = open_user(browser, url, "B")
                    print(f"load    page load to interactive (Luxo): {load * 1000:.0f} ms")
                    b.evaluate("""() => { const s = window.kinegraphStudio, r = s.viewport.renderer;
                      window.marks = []; let waiting = false;
                      const render = r.render.bind(r);
                      r.render = (scene, camera) => { render(scene, camera);
                        if (waiting) { waiting = false; window.marks.push(['drawn', Date.now()]); } };
                      s.doc.getMap('nodes').observeDeep(() => {
                        waiting = true; window.marks.push(['doc', Date.now()]); });
                      s.sceneVersion.subscribe(() => requestAnimationFrame(() =>
                        requestAnimationFrame(() => window.marks.push(['pixels', Date.now()])))); }""")
                    # a node no motion drives (a driven node's pose comes from the clip)
                    still = a.evaluate("""() => { const d = window.kinegraphStudio.doc, driven = new Set();
                      for (const k of ['tracks', 'paths', 'increments'])
                        d.getMap(k).forEach((item) => driven.add(item.get('target')));
                      return [...d.getMap('nodes').keys()].sort().find((id) => !driven.has(id)
                        && d.getMap('nodes').get(id).get('kind') === 'mesh'); }""")
                    to_doc, to_drawn, to_pixels = [], [], []
                    for i in range(args.edits):
                        b.evaluate("() => { window.marks = []; }")
                        t0 = a.evaluate("""([id, x]) => { const s = window.kinegraphStudio; const t = Date.now();
                          const node = s.doc.getMap('nodes').get(id);
                          s.doc.transact(() => node.set('translation', [x, 0, 0]), s.origin);
                          return t; }""", [still, 0.5 + (i % 2) * 0.5 + i * 1e-3])
                        b.wait_for_function("() => window.marks.some((m) => m[0] === 'pixels')", timeout=60_000)
                        marks = b.evaluate("window.marks")
                        to_doc.append(next(t for k, t in marks if k == "doc") - t0)
                        to_drawn.append(next(t for k, t in marks if k == "drawn") - t0)
                        to_pixels.append(next(t for k, t in marks if k == "pixels") - t0)
                    for label, values in (("edit to B's replica", to_doc),
                                          ("edit drawn in B (live transform)", to_drawn),
                                          ("edit to B's rebuilt scene drawn", to_pixels)):
                        print(f"latency {label}: p50 {statistics.median(values):.0f} ms, "
                              f"p95 {percentile(values, 0.95):.0f} ms over {len(values)} edits")
                    fps = a.evaluate("""() => new Promise((done) => { const v = window.kinegraphStudio.viewport;
                      const c = v.camera, start = performance.now(); let frames = 0;
                      const r = Math.hypot(c.position.x, c.position.y), z = c.position.z;
                      function step() { const t = (performance.now() - start) / 1000;
                        c.position.set(r * Math.cos(t), r * Math.sin(t), z); c.lookAt(0, 0, 0);
                        v.renderer.render(v.scene, c); frames++;
                        if (t < 3) requestAnimationFrame(step); else done(frames / t); }
                      requestAnimationFrame(step); })""")
                    print(f"render  viewport, Luxo, 1100x700 window, software WebGL: {fps:.1f} frames/s")
                    ca.close()
                    cb.close()
                finally:
                    browser.close()
        finally:
            server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
