"""Pictures whose pixels can be worked out by hand (CPU backend)."""

from __future__ import annotations

import numpy as np
import pytest
from render_scenes import box, make_frame, quad, uv_sphere

from kinegraph.geometry.mesh import Mesh
from kinegraph.render import render
from kinegraph.render.shading import lambert_value
from kinegraph.scene import (
    AmbientLight,
    DirectionalLight,
    Material,
    OrthographicCamera,
    PerspectiveCamera,
    PointLight,
    SpotLight,
)

BLACK = (0.0, 0.0, 0.0)


def glow(rgb, **kw):
    """A material that shows exactly ``rgb`` whatever the lights."""
    return Material(color=BLACK, ambient=0, diffuse=0, specular=0, emissive=rgb, **kw)


def top_camera(height=4.0):
    return OrthographicCamera(height=height, position=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0))


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_lambert_sphere_centre_matches_formula(shading):
    base, amb_w, amb_i, dif_w, light_i = np.array([0.8, 0.6, 0.4]), 0.2, 0.5, 0.7, 0.9
    mat = Material(color=tuple(base), ambient=amb_w, diffuse=dif_w, specular=0.0)
    cam = OrthographicCamera(height=2.5, position=(0, -5, 0), target=(0, 0, 0), up=(0, 0, 1))
    lights = [AmbientLight(intensity=amb_i), DirectionalLight(direction=(0, 1, 0), intensity=light_i)]
    # 48 segments put a meridian through (0, −1, 0): the centre pixel sees a vertex's exact normal
    frame = make_frame([(uv_sphere(1.0, 48, 24), np.eye(4), mat)], cam, lights)
    image = render(frame, size=(33, 33), shading=shading, backend="cpu")
    expected = lambert_value(base, amb_w, amb_i, dif_w, light_i, 1.0) * 255
    assert np.all(np.abs(image[16, 16].astype(float) - expected) <= 1.0), (image[16, 16], expected)
    # and off-centre the brightness falls as the cosine does
    assert image[16, 16].sum() > image[16, 24].sum() > image[16, 28].sum()


def test_point_light_attenuation_and_spot_cone():
    cam = top_camera(4.0)
    plane = quad(4.0)
    mat = Material(color=(1, 1, 1), ambient=0, diffuse=1.0, specular=0.0)
    lamp = PointLight(position=(0, 0, 2), intensity=1.0, attenuation=(1.0, 0.5, 0.25))
    img = render(make_frame([(plane, np.eye(4), mat)], cam, [lamp]), size=(41, 41),
                 shading="phong", backend="cpu")
    # straight below the lamp: N·L = 1, d = 2, 1 / (1 + 0.5·2 + 0.25·4) = 1/3
    assert abs(int(img[20, 20, 0]) - 255 / 3) <= 1
    spot = SpotLight(position=(0, 0, 2), direction=(0, 0, -1), angle=np.radians(30), blend=0.0)
    img = render(make_frame([(plane, np.eye(4), mat)], cam, [spot]), size=(41, 41),
                 shading="phong", backend="cpu")
    r = 2 * np.tan(np.radians(30))          # cone radius on the plane: 1.155 units ≈ 11.5 px
    assert img[20, 20, 0] == 255
    assert img[20, 20 + int(10 * r) - 2, 0] > 150      # inside the cone
    assert img[20, 20 + int(10 * r) + 2, 0] == 0       # outside it


def test_interpenetrating_triangles_resolve_per_pixel():
    flat = Mesh([(-1, -1, 0), (1, -1, 0), (0, 1, 0)], [(0, 1, 2)], name="flat")
    tilted = Mesh([(-1, -1, -1), (1, -1, 1), (0, 1, 0)], [(0, 1, 2)], name="tilted")   # z = x
    frame = make_frame([(flat, np.eye(4), glow((1, 0, 0))), (tilted, np.eye(4), glow((0, 0, 1)))],
                       top_camera(2.4), [], background=(0, 0, 0))
    img = render(frame, size=(48, 48), shading="flat", backend="cpu")
    xs = (np.arange(48) + 0.5) / 20.0 - 1.2        # world x of each pixel column
    covered = img.sum(axis=-1) > 0
    red = (img[..., 0] == 255) & covered
    blue = (img[..., 2] == 255) & covered
    assert red.sum() > 100 and blue.sum() > 100
    assert np.all(xs[np.nonzero(red)[1]] < 0.03)
    assert np.all(xs[np.nonzero(blue)[1]] > -0.03)


def test_cube_along_an_axis_covers_the_expected_rectangle():
    frame = make_frame([(box((2, 2, 2)), np.eye(4), glow((0, 1, 0)))], top_camera(4.0), [],
                       background=(0, 0, 0))
    img = render(frame, size=(40, 40), shading="phong", backend="cpu")
    expected = np.zeros((40, 40), dtype=bool)
    expected[10:30, 10:30] = True          # 10 pixels per unit, the cube spans −1..1
    assert np.array_equal(img[..., 1] == 255, expected)
    assert np.array_equal(img.sum(axis=-1) > 0, expected)


def test_shared_edges_are_drawn_once():
    # a translucent quad split into two triangles: a pixel drawn twice would be darker
    frame = make_frame([(quad(2.0), np.eye(4), glow((1, 1, 1), opacity=0.5))], top_camera(3.0),
                       [], background=(0, 0, 0))
    img = render(frame, size=(30, 30), shading="flat", backend="cpu")
    covered = img[..., 0] > 0
    assert covered.sum() == 20 * 20
    assert set(np.unique(img[covered][:, 0])) == {128}


def test_transparency_blends_sorted_back_to_front():
    red = (quad(2.0, z=0.0, name="back"), np.eye(4), glow((1, 0, 0)))
    green = (quad(2.0, z=0.5, name="mid"), np.eye(4), glow((0, 1, 0), opacity=0.5))
    blue = (quad(2.0, z=1.0, name="front"), np.eye(4), glow((0, 0, 1), opacity=0.25))
    cam = top_camera(3.0)
    one = render(make_frame([red, green, blue], cam, []), size=(30, 30), backend="cpu")
    other = render(make_frame([blue, green, red], cam, []), size=(30, 30), backend="cpu")
    assert np.array_equal(one, other)      # order in the frame does not matter
    # red, then green at ½ over it, then blue at ¼ over that
    r, g, b = 0.75 * 0.5, 0.75 * 0.5, 0.25
    assert tuple(one[15, 15]) == tuple(int(np.floor(v * 255 + 0.5)) for v in (r, g, b))
    assert tuple(one[0, 0]) == (255, 255, 255)


def test_alpha_output_is_straight_rgba_over_transparent_background():
    frame = make_frame([(quad(2.0), np.eye(4), glow((1, 0.5, 0), opacity=0.5))], top_camera(4.0), [])
    img = render(frame, size=(40, 40), backend="cpu", alpha=True)
    assert img.shape == (40, 40, 4)
    assert tuple(img[0, 0]) == (0, 0, 0, 0)
    assert tuple(img[20, 20]) == (255, 128, 0, 128)


def test_supersampling_averages_partial_coverage():
    # a square whose edge runs through the middle of a pixel column
    sq = Mesh([(-1, -1, 0), (0.05, -1, 0), (0.05, 1, 0), (-1, 1, 0)], [(0, 1, 2), (0, 2, 3)])
    frame = make_frame([(sq, np.eye(4), glow((1, 1, 1)))], top_camera(2.0), [], background=(0, 0, 0))
    one = render(frame, size=(20, 20), aa=1, backend="cpu")
    four = render(frame, size=(20, 20), aa=4, backend="cpu")
    sixteen = render(frame, size=(20, 20), aa=16, backend="cpu")
    # column 10 spans x 0..0.1; the square covers half of it
    assert one[10, 10, 0] in (0, 255)
    assert four[10, 10, 0] in (127, 128)
    assert sixteen[10, 10, 0] in (127, 128)
    assert four[10, 5, 0] == sixteen[10, 5, 0] == 255 and four[10, 15, 0] == 0


def test_gradient_background_rows():
    frame = make_frame([], top_camera(), [], background=((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)))
    img = render(frame, size=(8, 10), backend="cpu")
    t = (np.arange(10) + 0.5) / 10
    assert np.array_equal(img[:, 3, 0], np.floor((1 - t) * 255 + 0.5).astype(np.uint8))
    assert np.array_equal(img[:, 3, 2], np.floor(t * 255 + 0.5).astype(np.uint8))
    assert np.all(img == img[:, :1])


def test_perspective_correct_interpolation():
    # a quad receding from the camera, black at the near edge and white at the far one
    q = Mesh([(-1, 0, 0), (1, 0, 0), (1, 4, 0), (-1, 4, 0)], [(0, 1, 2), (0, 2, 3)],
             vertex_colors=[(0, 0, 0), (0, 0, 0), (1, 1, 1), (1, 1, 1)])
    cam = PerspectiveCamera(fov=np.radians(60), position=(0, -2, 1), target=(0, 2, 0), near=0.1)
    img = render(make_frame([(q, np.eye(4), glow(BLACK) .with_(ambient=1.0, color=(1, 1, 1)))],
                            cam, [AmbientLight()], background=(1, 0, 0)), size=(64, 64),
                 shading="gouraud", backend="cpu")
    col = img[:, 32]
    quad_rows = np.flatnonzero((col != (255, 0, 0)).any(axis=-1))
    mid = quad_rows[len(quad_rows) // 2]
    # the near half of the quad fills more of the screen than the far half, so the
    # middle row on screen shows a point nearer than the quad's middle (linear
    # interpolation in screen space would give ≈ 0.5 there)
    vp = cam.projection_matrix(1.0) @ cam.view_matrix
    ys = np.linspace(0, 4, 4001)
    pts = np.stack([np.zeros_like(ys), ys, np.zeros_like(ys), np.ones_like(ys)])
    clip = vp @ pts
    rows = (0.5 - clip[1] / clip[3] * 0.5) * 64
    y_at_mid = np.interp(mid + 0.5, rows[::-1], ys[::-1])
    assert abs(col[mid, 1] / 255 - y_at_mid / 4) < 0.02
    assert col[mid, 1] / 255 < 0.45


def test_near_plane_clipping_keeps_the_visible_part():
    # a long floor running under and behind the camera
    floor = Mesh([(-5, -20, 0), (5, -20, 0), (5, 20, 0), (-5, 20, 0)], [(0, 1, 2), (0, 2, 3)])
    cam = PerspectiveCamera(fov=np.radians(60), position=(0, 0, 1), target=(0, 5, 0.2), near=0.1)
    frame = make_frame([(floor, np.eye(4), glow((0, 1, 0)))], cam, [], background=(0, 0, 0))
    img = render(frame, size=(64, 48), shading="phong", backend="cpu")
    green = img[..., 1] == 255
    assert green[-1].all()                 # the floor reaches the bottom of the picture
    assert not green[0].any()              # and the sky stays clear
    rows = green.any(axis=1)
    assert rows[np.argmax(rows):].all()    # one contiguous block down to the bottom


def test_back_face_culling_and_two_sided_lighting():
    cam = top_camera()
    down = quad(2.0).flipped()             # its front faces −z, away from the camera
    mat = Material(color=(1, 1, 1), ambient=0, diffuse=1, specular=0)
    light = [DirectionalLight(direction=(0, 0, -1))]
    seen = render(make_frame([(down, np.eye(4), mat)], cam, light, background=(0, 0, 0)),
                  size=(20, 20), backend="cpu")
    culled = render(make_frame([(down, np.eye(4), mat)], cam, light, background=(0, 0, 0)),
                    size=(20, 20), backend="cpu", cull=True)
    assert tuple(seen[10, 10]) == (255, 255, 255)   # the back side is lit as if turned to us
    assert culled.max() == 0


def test_wireframe_and_hidden_line():
    cube = box((2, 2, 2))
    cam = OrthographicCamera(height=4, position=(3, -4, 2.5), target=(0, 0, 0))
    frame = make_frame([(cube, np.eye(4), Material())], cam, [], background=(1, 1, 1))
    wire = render(frame, size=(80, 80), shading="wireframe", backend="cpu")
    hidden = render(frame, size=(80, 80), shading="hidden-line", backend="cpu")
    dark_w = (wire.sum(-1) == 0).sum()
    dark_h = (hidden.sum(-1) == 0).sum()
    assert dark_w > dark_h > 0.5 * dark_w * 9 / 12 * 0.8   # 12 edges drawn, 9 of them seen
    assert set(np.unique(wire)) == {0, 255}
    red = render(frame, size=(80, 80), shading="wireframe", backend="cpu", line_color=(1, 0, 0))
    assert np.array_equal(red[..., 0], np.full((80, 80), 255, np.uint8))
    assert np.array_equal(red[..., 1] == 0, wire[..., 1] == 0)


def test_flat_shading_gives_one_colour_per_polygon():
    cam = OrthographicCamera(height=3, position=(3, -4, 2.5), target=(0, 0, 0))
    frame = make_frame([(box((2, 2, 2)), np.eye(4), Material())], cam,
                       [DirectionalLight(direction=(-1, 2, -3)), PointLight(position=(2, -3, 3))],
                       background=(0, 0, 0))
    img = render(frame, size=(60, 60), shading="flat", backend="cpu")
    colours = np.unique(img.reshape(-1, 3), axis=0)
    assert len(colours) <= 1 + 6     # background and at most the 6 faces' 2 triangles alike
    assert len(colours) >= 3 + 1
