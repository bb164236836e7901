"""A surface modelled with both windings (each face twice, once each way): every pixel
shows the copy whose front faces the camera — with back-face culling, and without it
(a back side loses a depth tie with a front side), on both backends."""

from __future__ import annotations

import numpy as np
import pytest
from render_scenes import make_frame

from kinegraph.geometry.polyhedron import polyhedron
from kinegraph.render import render
from kinegraph.scene import AmbientLight, DirectionalLight, Material, OrthographicCamera, PerspectiveCamera

IDENTITY = np.eye(4)
OUTSIDE, INSIDE = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)

CUBE_VERTICES = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
# counter-clockwise seen from outside; quads not all starting at their lowest index,
# so a face and its reversed copy are split along different diagonals
CUBE_FACES = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [1, 5, 7, 3],
              [0, 2, 6, 4]]
CUBE_FACES = [f[1:] + f[:1] for f in CUBE_FACES]

CAMERAS = {
    "perspective": PerspectiveCamera(position=(4, -5, 3)),
    "orthographic": OrthographicCamera(position=(4, -5, 3), height=5),
}


def doubled_cube(reversed_first: bool):
    """The cube with every face also given reversed: OUTSIDE on the outward copies,
    INSIDE on the inward ones (listed first when ``reversed_first``)."""
    out = [(f, OUTSIDE) for f in CUBE_FACES]
    inward = [(f[::-1], INSIDE) for f in CUBE_FACES]
    faces = inward + out if reversed_first else out + inward
    return polyhedron(CUBE_VERTICES, [f for f, _ in faces], colors=[c for _, c in faces])


def colours(image):
    """(pixels covered, pixels of OUTSIDE, pixels of INSIDE) on a black background."""
    covered = image.sum(axis=2) > 0
    red = covered & (image[..., 0] > 0) & (image[..., 2] == 0)
    blue = covered & (image[..., 2] > 0) & (image[..., 0] == 0)
    return int(covered.sum()), int(red.sum()), int(blue.sum())


def picture(backend, camera, reversed_first, cull, shading="phong", matrix=IDENTITY):
    material = Material(color=(1, 1, 1), ambient=1, diffuse=0.6, specular=0)
    lights = [AmbientLight(intensity=0.4), DirectionalLight(direction=(-1, 2, -3))]
    frame = make_frame([(doubled_cube(reversed_first), matrix, material)], camera, lights,
                       background=(0, 0, 0))
    return render(frame, size=(160, 120), backend=backend, cull=cull, shading=shading)


def _check_outside_only(backend, camera, reversed_first, cull, shading="phong",
                        matrix=IDENTITY):
    covered, red, blue = colours(picture(backend, camera, reversed_first, cull, shading, matrix))
    assert covered > 3000
    assert (red, blue) == (covered, 0)


@pytest.mark.parametrize("camera", list(CAMERAS))
@pytest.mark.parametrize("reversed_first", [False, True])
@pytest.mark.parametrize("cull", [True, False])
def test_each_face_shows_its_own_front_on_the_cpu(camera, reversed_first, cull):
    _check_outside_only("cpu", CAMERAS[camera], reversed_first, cull)


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_every_shading_and_a_mirroring_matrix_agree(shading):
    mirror = np.diag([-1.0, 1.0, 2.0, 1.0])
    for cull in (True, False):
        _check_outside_only("cpu", CAMERAS["perspective"], True, cull, shading, mirror)


def test_from_inside_the_inward_copy_is_seen():
    camera = PerspectiveCamera(position=(0.3, -0.2, 0.5), target=(1, 1, 0), fov=2.0)
    for cull in (True, False):
        covered, red, blue = colours(picture("cpu", camera, False, cull))
        assert covered == 160 * 120 and (red, blue) == (0, covered)


@pytest.mark.parametrize("camera", list(CAMERAS))
@pytest.mark.parametrize("reversed_first", [False, True])
@pytest.mark.parametrize("cull", [True, False])
def test_each_face_shows_its_own_front_on_gl(camera, reversed_first, cull, gl):
    _check_outside_only("gl", CAMERAS[camera], reversed_first, cull)


def test_cull_is_a_render_setting_and_a_command_line_option(tmp_path):
    """`--cull back` (or the script's cull=True) reaches the renderer: a ground plane
    whose triangles face down, seen from above, disappears when back faces are culled."""
    import numpy as np
    from PIL import Image

    from kinegraph.cli.main import main

    script = tmp_path / "inside_out.py"
    script.write_text(
        "import kinegraph as kg\n"
        "ground = kg.grid(4, 4)\n"
        "down = kg.Mesh(ground.vertices, ground.triangles[:, ::-1])\n"
        "scene = kg.Node('root', children=[kg.Node('ground', mesh=down)])\n"
        "animation = kg.Animation(scene, duration=1, background=(1, 1, 1))\n", encoding="utf-8")
    shown = {}
    for option in ("none", "back"):
        out = tmp_path / f"{option}.png"
        assert main(["still", str(script), "--size", "64x48", "--backend", "cpu", "--aa", "1",
                     "--cull", option, "-o", str(out)]) == 0
        shown[option] = (np.asarray(Image.open(out))[..., :3] < 250).any(axis=2).mean()
    assert shown["none"] > 0.05 and shown["back"] < 0.01
    from kinegraph.render.settings import RenderSettings

    assert RenderSettings(cull=True).cull is True
