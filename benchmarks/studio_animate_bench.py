"""The studio's animation tools in headless Chromium: playback frames per second of the
Luxo project, time from a key edit to the new pose's scene being loaded, and from
"Render" to the first progress event. Needs a built browser app (``make web``) and
Debian's chromium; starts its own ``kinegraph studio`` on a free loopback port.

    .venv/bin/python benchmarks/studio_animate_bench.py [--seconds 4]

Playback is measured in the page (requestAnimationFrame, performance.now()); the two
latencies are polled from Python every 10 ms, so they include a few ms of Playwright
round trips. Software WebGL (SwiftShader) on a small machine is slow: the
numbers say what a user without a GPU sees.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "browser"))

from studio_fixture import CHROMIUM_ARGS, StudioServer, open_page  # noqa: E402

# counts animation frames and playhead moves for `ms` milliseconds of playback
PLAYBACK = """async (ms) => {
  const slider = document.querySelector('[role=slider][aria-label=Playhead]');
  let moves = 0, ticks = 0, last = slider.getAttribute('aria-valuenow');
  const seen = new MutationObserver(() => {
    const now = slider.getAttribute('aria-valuenow');
    if (now !== last) { moves++; last = now; }
  });
  seen.observe(slider, { attributes: true });
  const t0 = performance.now();
  await new Promise((done) => {
    const tick = () => { ticks++; if (performance.now() - t0 < ms) requestAnimationFrame(tick); else done(); };
    requestAnimationFrame(tick);
  });
  seen.disconnect();
  const s = (performance.now() - t0) / 1000;
  return { displayed: ticks / s, playhead: moves / s, status: document.querySelector('.kg-tl-status').textContent };
}"""

def until_changes(locator, before: str, limit: float = 60.0) -> float:
    """Seconds until the locator's text differs from ``before`` (polled every 10 ms;
    inf past ``limit``)."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < limit:
        if locator.inner_text() != before:
            return time.perf_counter() - t0
        time.sleep(0.01)
    return float("inf")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0, help="playback measured (s)")
    args = parser.parse_args()
    if shutil.which("chromium") is None:
        print("Debian's chromium is not installed")
        return 2
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        server = StudioServer(Path(tmp))
        server.start()
        try:
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
                luxo = server.create_project("luxo", "luxo")
                sp = open_page(browser, server, f"/p/{luxo}")
                page = sp.page
                page.wait_for_timeout(3000)   # the first glb
                page.locator("body").press("Space")
                result = page.evaluate(PLAYBACK, int(args.seconds * 1000))
                page.locator("body").press("Space")
                print(f"playback of luxo: {result['displayed']:.1f} frames/s displayed, "
                      f"{result['playhead']:.1f} playhead frames/s ({result['status']})")

                # key edit → the rebuilt scene loaded (the status line names its version)
                empty = server.create_project("edit", "empty")
                sp2 = open_page(browser, server, f"/p/{empty}")
                p2 = sp2.page
                p2.get_by_role("menuitem", name="Add").click()
                p2.get_by_role("menu", name="Add").get_by_role("menuitem", name="Cuboid").click()
                p2.get_by_role("region", name="Timeline").get_by_role("button", name="Insert key").click()
                p2.wait_for_timeout(2000)
                version = p2.get_by_label("Scene version")
                waits = []
                for value in ("1", "2", "3"):
                    before = version.inner_text()
                    field = p2.get_by_role("spinbutton", name="Translation X")
                    field.fill(value)
                    field.press("Tab")
                    waits.append(until_changes(version, before))
                    p2.wait_for_timeout(500)
                print("key edit → the new scene loaded: " + ", ".join(f"{w * 1000:.0f} ms" for w in waits))

                # Render → first progress event
                panel = p2.get_by_role("group", name="Render settings")
                status = panel.get_by_role("status", name="Render status")
                before = status.inner_text()
                panel.get_by_role("button", name="Render", exact=True).click()
                print(f"Render → first progress shown: {until_changes(status, before) * 1000:.0f} ms")
                browser.close()
        finally:
            server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
