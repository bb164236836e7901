"""Shadows in moving scenes: a superimposed still casts them when asked (--shadows
reaches the onion skin, as the other look options do)."""

from __future__ import annotations

import numpy as np
from PIL import Image

from kinegraph.cli.main import main

SIZE = (160, 120)
# a box 1.5 above the ground, moving along x; the sun comes from −x and above, so
# each opaque pose's shadow falls 1.5·0.8 = 1.2 to the +x side of the box on the ground
SCRIPT = """
import kinegraph as kg
box = kg.Node("box", mesh=kg.cuboid((0.6, 0.6, 0.6), center=True), translation=(0, 0, 1.5))
ground = kg.Node("ground", mesh=kg.grid(10.0, 10.0, 1, 1))
animation = kg.Animation(kg.Node("stage", children=[ground, box]), fps=12, duration=1.0,
                         camera=kg.PerspectiveCamera(position=(0, -9, 7), target=(0.5, 0, 0)),
                         lights=(kg.AmbientLight(intensity=0.3),
                                 kg.DirectionalLight(direction=(0.8, 0.0, -1.0), intensity=0.8)))
animation.bind(box, "translation", lambda t: (-1.5 + 2.0 * t, 0.0, 1.5))
keyframes = [0.0, 0.5, 1.0]
"""


def _still(tmp_path, name, *flags):
    script = tmp_path / "moving.py"
    script.write_text(SCRIPT)
    out = tmp_path / f"{name}.png"
    code = main(["still", str(script), "--superimpose", "--size", f"{SIZE[0]}x{SIZE[1]}",
                 "--aa", "1", "--backend", "cpu", "-o", str(out), *flags])
    assert code == 0
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def _pixel(point):
    """Where a world point lands in the picture (the script's camera)."""
    import kinegraph as kg

    cam = kg.PerspectiveCamera(position=(0, -9, 7), target=(0.5, 0, 0))
    clip = cam.projection_matrix(SIZE[0] / SIZE[1]) @ cam.view_matrix @ np.append(point, 1.0)
    ndc = clip[:2] / clip[3]
    return int((0.5 - ndc[1] * 0.5) * SIZE[1]), int((ndc[0] * 0.5 + 0.5) * SIZE[0])


def test_a_superimposed_still_casts_shadows_with_the_shadows_flag(tmp_path):
    plain = _still(tmp_path, "plain")
    shadowed = _still(tmp_path, "shadowed", "--shadows")
    darker = (shadowed.sum(axis=2) < plain.sum(axis=2) - 30)
    assert darker.any()
    # the newest pose (box at x = 0.5) is opaque: its shadow lies on the ground at x ≈ 1.7
    row, col = _pixel((0.5 + 1.2, 0.0, 0.0))
    assert darker[row, col]
    # and where no box can shade the ground (far −x, before the first pose) nothing changes
    row, col = _pixel((-4.0, 2.0, 0.0))
    assert np.array_equal(shadowed[row, col], plain[row, col])
    # only the ground darkens: the sky and the lit boxes stay as they were
    assert darker.sum() < 0.1 * darker.size


def test_a_superimposed_still_goes_over_its_matte(tmp_path):
    matte = tmp_path / "matte.png"
    Image.fromarray(np.full((SIZE[1], SIZE[0], 3), (200, 40, 90), np.uint8)).save(matte)
    image = _still(tmp_path, "matted", "--matte", str(matte))
    assert image[0, 0].tolist() == [200, 40, 90]         # the sky is the matte's
    row, col = _pixel((0.5, 0.0, 1.5))
    assert image[row, col].tolist() != [200, 40, 90]     # the newest box is drawn over it
