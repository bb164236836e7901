"""examples/textured_torus.py: Puppet Theater's textured torus, turning; the image is
visible on the torus in a render, and the film and the glTF export carry it."""

from __future__ import annotations

import numpy as np
from conftest import load_example

from kinegraph.io.gltf import to_gltf
from kinegraph.render.film import render_film, render_still

SIZE = (160, 120)


def test_the_texture_is_visible_on_the_torus():
    names = load_example("textured_torus")
    animation, ring = names["animation"], names["ring"]
    textured = render_still(animation, 1.0, size=SIZE, aa=1).astype(np.float64)
    ring.material = names["skin"].with_(texture=None)
    plain = render_still(animation, 1.0, size=SIZE, aa=1).astype(np.float64)
    mesh, ring.mesh = ring.mesh, None
    empty = render_still(animation, 1.0, size=SIZE, aa=1).astype(np.float64)
    ring.mesh = mesh
    on_torus = np.abs(plain - empty).sum(axis=2) > 12      # where the torus is drawn
    assert on_torus.mean() > 0.08                          # it fills a good part of the frame

    def spread(img):
        """The spread of the torus's chromaticity (r, g, b over their sum): lighting
        scales a colour and leaves it unchanged, so an untextured torus has almost
        none and the image's hue bands a lot."""
        rgb = img[on_torus]
        rgb = rgb[rgb.sum(axis=1) > 60]                  # not the dark grid lines
        return float((rgb / rgb.sum(axis=1, keepdims=True)).std(axis=0).mean())

    def chroma(img):
        return float(np.ptp(img[on_torus], axis=1).mean())   # 0 for greys

    assert spread(textured) > 5 * spread(plain) + 0.02, (spread(textured), spread(plain))
    assert chroma(textured) > 40 > 8 > chroma(plain), (chroma(textured), chroma(plain))


def test_the_film_turns_the_pattern(tmp_path):
    names = load_example("textured_torus")
    animation = names["animation"]
    a = render_still(animation, 0.0, size=SIZE, aa=1).astype(np.float64)
    b = render_still(animation, 0.5, size=SIZE, aa=1).astype(np.float64)
    assert np.abs(a - b).mean() > 2                        # the bands moved
    film = render_film(animation, tmp_path / "torus.mp4", frames=(0, 3), size=(96, 64), aa=1, progress=False)
    assert film.stat().st_size > 1000
    doc, _ = to_gltf(animation, time=0.0)
    assert len(doc["images"]) == 1 and doc["images"][0]["mimeType"] == "image/png"
