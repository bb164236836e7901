"""Shadow maps (kinegraph.render.shadow): an analytic shadow on both backends, the
per-light and per-node switches, the render settings, and the two backends' agreement."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_images_agree
from render_scenes import golden_frame, make_frame, quad, shadow_frame, translate

from kinegraph.errors import RenderError, SceneError
from kinegraph.render import RenderSettings, render
from kinegraph.scene import (
    AmbientLight,
    DirectionalLight,
    Material,
    Node,
    OrthographicCamera,
    PointLight,
    SpotLight,
)

SIZE = (200, 200)
HEIGHT = 1.0               # the square's height over the plane
SLANT = 1.2                # the light moves 1.2 units in x per unit down


class _Node:
    def __init__(self, cast=True, receive=True):
        self.cast_shadows, self.receive_shadows = cast, receive


def square_scene(cast=True, square_casts=True, ground_receives=True):
    """A unit square at z = 1 over an 8×8 plane, a directional light slanting in +x,
    seen straight down by an orthographic camera (50 pixels per unit)."""
    items = [(quad(1.0, name="square"), translate(0, 0, HEIGHT), Material(specular=0.0)),
             (quad(8.0, name="ground"), np.eye(4), Material(specular=0.0))]
    lights = (AmbientLight(intensity=0.2),
              DirectionalLight(direction=(SLANT, 0.0, -1.0), intensity=0.8, cast_shadows=cast))
    camera = OrthographicCamera(height=4.0, position=(0, 0, 5), target=(0, 0, 0))
    frame = make_frame(items, camera, lights)
    frame.nodes = [_Node(cast=square_casts), _Node(receive=ground_receives)]
    return frame


def _pixels(frame, points):
    """World points → (column, row) in pixels of a SIZE picture."""
    vp = np.asarray(frame.camera.projection_matrix(SIZE[0] / SIZE[1])) @ \
        np.asarray(frame.camera.view_matrix)
    h = np.c_[points, np.ones(len(points))] @ vp.T
    ndc = h[:, :2] / h[:, 3:]
    return np.c_[(ndc[:, 0] + 1) / 2 * SIZE[0], (1 - ndc[:, 1]) / 2 * SIZE[1]]


def _check_analytic(backend):
    frame = square_scene()
    image = render(frame, size=SIZE, backend=backend, shading="phong").astype(float)[..., 0]
    lit, dark = np.max(image), np.min(image)
    assert lit - dark > 40                  # there is a shadow, and it is deep
    shadow = image < (lit + dark) / 2
    # the analytic shadow: the square moved by HEIGHT·SLANT along x on the plane
    corners = np.array([[x + HEIGHT * SLANT, y, 0.0] for x in (-0.5, 0.5) for y in (-0.5, 0.5)])
    px = _pixels(frame, corners)
    c0, c1 = px[:, 0].min(), px[:, 0].max()
    r0, r1 = px[:, 1].min(), px[:, 1].max()
    rows, cols = np.nonzero(shadow)
    # position: the covered pixel centres span the analytic edges within one pixel
    assert abs(cols.min() + 0.5 - c0) <= 1.0 and abs(cols.max() + 0.5 - c1) <= 1.0
    assert abs(rows.min() + 0.5 - r0) <= 1.0 and abs(rows.max() + 0.5 - r1) <= 1.0
    # area: within one pixel row along the perimeter
    area = (c1 - c0) * (r1 - r0)
    assert abs(shadow.sum() - area) <= (c1 - c0), (shadow.sum(), area)
    # the square itself is lit (no acne) and so is the plane away from the shadow
    centre = _pixels(frame, np.array([[0.0, 0.0, HEIGHT]]))[0].astype(int)
    assert image[centre[1], centre[0]] == lit
    return image


def test_analytic_square_shadow_on_the_cpu():
    _check_analytic("cpu")


def test_analytic_square_shadow_on_gl(gl):
    _check_analytic("gl")


def test_lights_cast_no_shadows_by_default():
    frame = square_scene(cast=False)
    image = render(frame, size=SIZE, backend="cpu")
    assert len(np.unique(image[..., 0])) == 1        # all lit alike: no shadow
    assert np.array_equal(render(frame, size=SIZE, backend="cpu", shadows=True),
                          render(square_scene(), size=SIZE, backend="cpu"))


def test_nodes_that_do_not_cast_or_receive():
    plain = render(square_scene(cast=False), size=SIZE, backend="cpu")
    assert np.array_equal(render(square_scene(square_casts=False), size=SIZE, backend="cpu"),
                          plain)
    assert np.array_equal(render(square_scene(ground_receives=False), size=SIZE, backend="cpu"),
                          plain)


def test_shadow_switches_are_checked():
    with pytest.raises(SceneError, match="cast_shadows"):
        DirectionalLight(cast_shadows="yes")
    with pytest.raises(SceneError, match="receive_shadows"):
        Node("n", receive_shadows=1)
    with pytest.raises(RenderError, match="shadows"):
        render(square_scene(), size=SIZE, backend="cpu", shadows="on")
    with pytest.raises(RenderError, match="shadows"):
        RenderSettings(shadows="on")
    assert RenderSettings(shadows=True).resolved()["shadows"] is True
    node = Node("n")
    assert node.cast_shadows and node.receive_shadows
    node.cast_shadows = False
    assert not node.cast_shadows
    assert SpotLight(cast_shadows=True).to_dict()["cast_shadows"] is True
    assert not hasattr(PointLight(), "cast_shadows")   # point lights do not cast


@pytest.mark.parametrize("shading", ["phong", "flat", "gouraud"])
def test_backends_agree_on_a_shadowed_scene(shading, gl):
    frame = shadow_frame()
    a = render(frame, size=(192, 144), backend="cpu", shading=shading)
    b = render(frame, size=(192, 144), backend="gl", shading=shading)
    assert_images_agree(a, b)
    if shading != "gouraud":   # Gouraud shadows only at vertices: the ground has four
        plain = render(golden_frame(), size=(192, 144), backend="cpu", shading=shading)
        darker = np.sum(plain.astype(int) - a.astype(int), axis=-1) > 30
        assert darker.sum() > 500


def test_the_luxo_head_is_a_spot_light_that_casts():
    from conftest import load_example

    animation = load_example("luxo")["animation"]
    frame = animation.evaluate(12.0)
    spot = next(light for light in frame.lights if isinstance(light, SpotLight))
    assert spot.cast_shadows
    # the light sits in the head's shade, whose axis it follows
    row = next(i for i, p in enumerate(frame.instance_paths) if p.endswith("/head"))
    head = frame.world_matrices[row]
    local = np.linalg.solve(head, np.r_[spot.position, 1.0])[:3]
    assert np.allclose(local[:2], 0, atol=1e-9) and 4.9 < local[2] < 7.0
    assert np.allclose(spot.direction, head[:3, 2] / np.linalg.norm(head[:3, 2]))
    shadowed = render(frame, size=(160, 120), backend="cpu")
    frame.lights = tuple(light.with_(cast_shadows=False) if hasattr(light, "cast_shadows")
                         else light for light in frame.lights)
    plain = render(frame, size=(160, 120), backend="cpu")
    darker = np.sum(plain.astype(int) - shadowed.astype(int), axis=-1) > 30
    assert darker.sum() > 100      # the lamp's and the ball's shadows on the table


def test_gltf_export_writes_the_shadow_switches_in_extras():
    from kinegraph.animation import Animation
    from kinegraph.io.gltf.write import to_gltf

    floor = Node("floor", mesh=quad(4.0), receive_shadows=False)
    block = Node("block", mesh=quad(1.0, z=1.0), cast_shadows=False)
    spot = SpotLight(position=(0, 0, 4), cast_shadows=True, name="key")
    doc, _ = to_gltf(Animation(Node("root", children=[floor, block]), duration=1.0,
                               lights=[AmbientLight(), spot]))
    extras = {n["name"]: n.get("extras", {}).get("kinegraph", {}) for n in doc["nodes"]}
    assert extras["floor"].get("receive_shadows") is False and "cast_shadows" not in extras["floor"]
    assert extras["block"].get("cast_shadows") is False
    assert extras["key"]["light"]["cast_shadows"] is True


def test_still_with_shadows_on_the_command_line(tmp_path):
    from conftest import EXAMPLES
    from PIL import Image

    from kinegraph.cli.main import main

    pictures = []
    for extra in ([], ["--shadows"]):
        out = tmp_path / f"arm{len(extra)}.png"
        assert main(["still", str(EXAMPLES / "arm.py"), "--size", "96x72", "--backend", "cpu",
                     "-o", str(out), *extra]) == 0
        pictures.append(np.asarray(Image.open(out)).astype(int))
    assert (np.abs(pictures[0] - pictures[1]).sum(axis=-1) > 10).sum() > 50
