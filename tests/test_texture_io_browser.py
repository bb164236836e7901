"""Textured glTF exports seen in a real viewer: three.js in headless Chromium (the
set-up of tests/test_gltf_browser.py) draws them as kinegraph's CPU renderer draws
the scene — the image the right way up and round, which a round trip through
kinegraph's own reader cannot show (a wrong v convention would survive it)."""

from __future__ import annotations

import numpy as np
from test_gltf_browser import ARTIFACTS, SIZE, _example, _side_by_side, browser, compare, viewer

import kinegraph as kg
from kinegraph.io.gltf import save_gltf
from kinegraph.motion import Channel
from kinegraph.render import render

__all__ = ["browser"]   # the fixture, shared with tests/test_gltf_browser.py

# levels of 255 inside the model that a texture may add to the difference the same
# scene shows untextured (kinegraph's display-space shading and a viewer's linear
# shading are fitted, not equal; see kinegraph.io.gltf.look)
MAX_ADDED_ERROR = 4.0


def _ours(frame) -> np.ndarray:
    return np.asarray(render(frame, size=SIZE, aa=4, backend="cpu", alpha=True), dtype=np.float64)


def _card() -> kg.Animation:
    """A square card facing the camera, its image four coloured quadrants (red top
    left, green top right, blue bottom left, yellow bottom right), drifting a little
    (the viewer page plays the clip ``film``)."""
    image = np.zeros((32, 32, 3), np.uint8)
    image[:16, :16], image[:16, 16:] = (220, 30, 30), (30, 200, 40)
    image[16:, :16], image[16:, 16:] = (30, 40, 220), (230, 210, 20)
    card = kg.Node("card", mesh=kg.grid(2.0, 2.0, uvs=True, name="card"),
                   material=kg.Material(color=(1, 1, 1), texture=kg.Texture(image, filter="nearest"),
                                        name="quadrants"))
    camera = kg.PerspectiveCamera(fov=np.radians(40), position=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0),
                                  up=(0.0, 1.0, 0.0))
    animation = kg.Animation(kg.Node("table", children=[card]), duration=1.0, fps=4, camera=camera,
                             lights=[kg.AmbientLight(intensity=0.4),
                                     kg.DirectionalLight(direction=(0.0, 0.0, -1.0), intensity=0.8)])
    animation.bind(card, "translation", Channel([0.0, 1.0], [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]))
    return animation


def _shown(browser, animation, t: float, path) -> tuple[np.ndarray, np.ndarray]:
    """(kinegraph's CPU picture, three.js's picture of the exported .glb) at ``t``."""
    glb = save_gltf(animation, path)
    with viewer(browser, glb) as shot:
        theirs = shot(t)
    return _ours(animation.evaluate(t)), theirs


def _turned_over(frame, suffix: str):
    """``frame`` with the uvs of the item at a path ending in ``suffix`` read v → 1 − v."""
    i = next(k for k, p in enumerate(frame.paths) if p.endswith(suffix))
    meshes = list(frame.meshes)
    uv = meshes[i].uvs
    meshes[i] = meshes[i].replace(uvs=np.column_stack([uv[:, 0], 1.0 - uv[:, 1]]))
    frame.meshes = type(frame.meshes)(meshes)
    return frame


def test_three_js_shows_textures_as_kinegraph_draws_them(browser, tmp_path):
    # the card's quadrants show which way up and round the image is; the torus's
    # pattern repeats around the tube, so it checks the colours only
    cases = (("card", _card(), "card", True), ("textured_torus", _example("textured_torus"), "torus", False))
    for name, animation, holder, oriented in cases:
        t = 0.5 * animation.duration
        ours, theirs = _shown(browser, animation, t, tmp_path / f"{name}.glb")
        agree, mean = compare(ours, theirs)
        flipped = np.inf
        if oriented:
            _, flipped = compare(_ours(_turned_over(animation.evaluate(t), "/" + holder)), theirs)
        # the same scene without the image, for the shading's own share of the difference
        node = next(n for _, n, _ in animation.scene.walk() if n.name == holder)
        node.material = node.material.with_(texture=None)
        _, plain = compare(*_shown(browser, animation, t, tmp_path / f"{name}_plain.glb"))
        if agree < 0.99 or mean > plain + MAX_ADDED_ERROR or flipped < 2 * mean:
            picture = ARTIFACTS / f"{name}.png"
            _side_by_side(picture, ours, theirs)
            raise AssertionError(
                f"{name}: silhouettes agree on {agree:.2%} (≥ 99 %); mean colour difference "
                f"{mean:.2f}/255, untextured {plain:.2f}/255 (the texture may add ≤ {MAX_ADDED_ERROR}); "
                f"{flipped:.2f}/255 against the image turned over (≥ twice {mean:.2f}); see {picture}")
