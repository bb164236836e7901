"""glTF exports seen in a real viewer: three.js (GLTFLoader + AnimationMixer) in
headless Chromium, with the file's own camera and lights, against kinegraph's CPU
renderer at the same size, camera and times.

The page (tests/browser/), three.js (tools/node/node_modules/three) and the .glb are
served by Playwright's request routing on a made-up origin; every other request is
refused, so nothing leaves the machine. Chromium is Debian's package (the Makefile
installs it); the test skips without it, except in CI (CI=true), where it fails;
without Playwright or three.js (installed wherever chromium is) it fails.
A failing comparison leaves kinegraph | three.js | difference pictures in
out/gltf_browser/ for a person to look at.
"""

from __future__ import annotations

import base64
import io
import shutil
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
from conftest import unavailable
from PIL import Image
from scipy.ndimage import binary_erosion

from kinegraph.cli.script import load_namespace_and_animation
from kinegraph.io.gltf import save_gltf
from kinegraph.render import render

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "tests" / "browser"
THREE = ROOT / "tools" / "node" / "node_modules" / "three"
ARTIFACTS = ROOT / "out" / "gltf_browser"
ORIGIN = "http://kinegraph.test"
SIZE = (320, 240)
FRACTIONS = (0.0, 0.37, 0.8)       # of each film's duration
MAX_MEAN_ERROR = 6.0               # levels of 255, inside the model
MIN_SILHOUETTE = 0.99              # share of pixels on which both agree
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 # software WebGL (SwiftShader), since there is no GPU
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 # no name resolves: the page's origin exists only in the routing below
                 "--host-resolver-rules=MAP * ~NOTFOUND"]
TYPES = {".html": "text/html", ".js": "text/javascript", ".glb": "model/gltf-binary"}


@pytest.fixture(scope="module")
def browser():
    if shutil.which("chromium") is None:
        reason = "Debian's chromium is not installed (make system-packages installs it)"
        unavailable("the browser test", reason)
    # the rest is installed by `make test` wherever chromium is: missing, it is an error
    assert (THREE / "build" / "three.module.js").is_file(), \
        "three.js is not installed in tools/node: run `npm ci --prefix tools/node` (make node-tools)"
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("Python Playwright is not installed: pip install -e '.[test]'")

    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


def _serve(files: dict):
    """A Playwright route handler answering from ``files`` (URL path → file) and
    three.js's folder; anything else is refused."""

    def handle(route):
        url = urlparse(route.request.url)
        path = url.path
        local = files.get(path)
        if local is None and path.startswith("/three/"):
            candidate = (THREE / path[len("/three/"):]).resolve()
            if THREE.resolve() in candidate.parents and candidate.is_file():
                local = candidate
        if f"{url.scheme}://{url.netloc}" != ORIGIN or local is None:
            route.abort()
            return
        route.fulfill(status=200, body=Path(local).read_bytes(),
                      headers={"content-type": TYPES.get(Path(local).suffix, "application/octet-stream")})

    return handle


def _png(data_url: str) -> np.ndarray:
    raw = base64.b64decode(data_url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(raw)).convert("RGBA"), dtype=np.float64)


def _side_by_side(path: Path, ours: np.ndarray, theirs: np.ndarray):
    """kinegraph | three.js | 4 × |difference|, on white."""
    def on_white(rgba):
        a = rgba[..., 3:4] / 255.0
        return rgba[..., :3] * a + 255.0 * (1 - a)

    diff = np.clip(4 * np.abs(on_white(ours) - on_white(theirs)), 0, 255)
    picture = np.concatenate([on_white(ours), on_white(theirs), 255 - diff], axis=1)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(picture.astype(np.uint8)).save(path)


def compare(ours: np.ndarray, theirs: np.ndarray) -> tuple[float, float]:
    """(share of pixels whose coverage agrees, mean colour difference in levels of
    255 over the pixels inside both silhouettes, two pixels in from the edges)."""
    mask_ours, mask_theirs = ours[..., 3] >= 128, theirs[..., 3] >= 128
    agree = float((mask_ours == mask_theirs).mean())
    inside = binary_erosion(mask_ours & mask_theirs, iterations=2)
    mean = float(np.abs(ours[..., :3] - theirs[..., :3])[inside].mean()) if inside.any() else 255.0
    return agree, mean


@contextmanager
def viewer(browser, glb: Path):
    """A page showing ``glb``; yields a function (seconds, mode) → RGBA float array."""
    w, h = SIZE
    page = browser.new_page(viewport={"width": w, "height": h})
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.route("**/*", _serve({"/view.html": PAGE / "view.html", "/view.js": PAGE / "view.js",
                               "/model.glb": glb}))
    try:
        page.goto(f"{ORIGIN}/view.html?model=/model.glb&w={w}&h={h}")
        clips = page.evaluate("window.viewer.then(v => v.clips)")
        assert "film" in clips, (clips, errors)

        def shot(seconds: float, mode: str = "film") -> np.ndarray:
            return _png(page.evaluate("([t, m]) => window.viewer.then(v => v.renderAt(t, m))",
                                      [seconds, mode]))

        yield shot
        assert not errors, errors
    finally:
        page.close()


def _example(name: str):
    return load_namespace_and_animation(str(ROOT / "examples" / f"{name}.py"), None)[1]


@pytest.mark.parametrize("example", ["luxo", "vase", "arm"])
def test_three_js_shows_the_export_as_kinegraph_draws_it(browser, example, tmp_path):
    animation = _example(example)
    glb = save_gltf(animation, tmp_path / f"{example}.glb")
    failures = []
    with viewer(browser, glb) as shot:
        for fraction in FRACTIONS:
            t = fraction * animation.duration
            theirs = shot(t)
            frame = animation.evaluate(t)
            # the export places the lights where they are at the first sample and
            # says nothing of shadows, which three.js does not draw: compare with that
            frame.lights = tuple(light.with_(cast_shadows=False) if hasattr(light, "cast_shadows")
                                 else light for light in animation.evaluate(0.0).lights)
            ours = render(frame, size=SIZE, aa=4, backend="cpu", alpha=True)
            ours = np.asarray(ours, dtype=np.float64)
            agree, mean = compare(ours, theirs)
            # the Luxo lamp's own light follows its head and has a falloff glTF's
            # inverse-square lights cannot state: there only the shapes are compared
            colours_differ = mean > MAX_MEAN_ERROR and example != "luxo"
            if agree < MIN_SILHOUETTE or colours_differ:
                picture = ARTIFACTS / f"{example}_{t:.2f}s.png"
                _side_by_side(picture, ours, theirs)
                failures.append(f"t = {t:.2f} s: silhouettes agree on {agree:.2%} (≥ {MIN_SILHOUETTE:.0%}), "
                                f"mean colour difference {mean:.2f}/255 (≤ {MAX_MEAN_ERROR}); see {picture}")
    assert not failures, "\n".join(failures)


def test_segment_clips_scheduled_by_their_start_times_replay_the_film(browser, tmp_path):
    """The Luxo storyboard's segment clips, each started at its segment's start (from
    the scene extras) and holding its last pose until the next segment of the same
    nodes, show what the clip ``film`` shows — during segments, across a boundary and
    after an actor's last segment has ended."""
    animation = _example("luxo")
    glb = save_gltf(animation, tmp_path / "luxo.glb")
    with viewer(browser, glb) as shot:
        for t in (1.5, 8.9, 15.0, 19.2, 22.0):
            film, scheduled = shot(t, "film"), shot(t, "segments")
            agree, mean = compare(film, scheduled)
            if agree < 0.999 or mean > 0.5:
                picture = ARTIFACTS / f"luxo_segments_{t:.2f}s.png"
                _side_by_side(picture, film, scheduled)
                pytest.fail(f"t = {t} s: scheduled segments differ from film (silhouettes agree on "
                            f"{agree:.2%}, mean difference {mean:.2f}/255); see {picture}")
