"""examples/textured_torus.py: Puppet Theater's textured torus, turning; the image is
visible on the torus in a render, and the film and the glTF export carry it."""

from __future__ import annotations

import numpy as np
from conftest import load_example

from kinegraph.io.gltf import to_gltf
from kinegraph.render.film import render_film, render_still

SIZE = (160, 120)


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
