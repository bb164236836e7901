"""Image textures in both renderers: a checkerboard seen straight on is the analytic
image, wrap modes, mipmapping against aliasing, backend agreement, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import require_gl
from render_scenes import make_frame, textured_frame

from kinegraph.errors import SceneError
from kinegraph.geometry.mesh import Mesh
from kinegraph.render import render
from kinegraph.render.compare import mean_difference, ssim
from kinegraph.render.texture_maps import mip_chain
from kinegraph.scene import AmbientLight, Material, OrthographicCamera, PerspectiveCamera, Texture

BACKENDS = ["cpu", "gl"]
# ambient light only, with ambient weight 1: the colour is exactly the base colour
LIGHTS = (AmbientLight(intensity=1.0),)
TINT = (1.0, 0.5, 0.25)


@pytest.fixture
def backend(request):
    """The backend a test runs on ("gl" tests skip off CI without EGL, as the others)."""
    if request.param == "gl":
        require_gl()
    return request.param


def unlit(texture, color=TINT):
    return Material(color=color, ambient=1.0, diffuse=0.0, specular=0.0, texture=texture)


def square(uv_max=1.0, half=1.0, name="square"):
    h, m = half, uv_max
    return Mesh([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [(0, 1, 2), (0, 2, 3)],
                uvs=[(0, 0), (m, 0), (m, m), (0, m)], name=name)


def head_on(mesh, material, height=2.0):
    camera = OrthographicCamera(height=height, position=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0))
    return make_frame([(mesh, np.eye(4), material)], camera, LIGHTS, background=(0, 1, 0))


def checker(u, v, squares):
    """1 where (u, v) is on a square of the first colour (the bottom-left one)."""
    return ((np.floor(u * squares) + np.floor(v * squares)) % 2 == 0).astype(float)


def expected_rgb(first):
    return np.where(first[..., None] > 0.5, np.array(TINT) * 255, 0.0)


def interior(first):
    """Pixels whose 8 neighbours have the same analytic colour (away from boundaries)."""
    pad = np.pad(first, 1, mode="edge")
    same = np.ones(first.shape, bool)
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            same &= pad[1 + dj:1 + dj + first.shape[0], 1 + di:1 + di + first.shape[1]] == first
    return same


@pytest.mark.parametrize("backend", BACKENDS, indirect=True)
@pytest.mark.parametrize("filter", ["mipmap", "linear", "nearest"])
def test_checkerboard_straight_on_is_the_analytic_image(backend, filter):
    size = 128
    tex = Texture.checkerboard(squares=8, size=128, filter=filter)
    image = render(head_on(square(), unlit(tex)), size=(size, size), backend=backend)
    centres = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(centres, 1.0 - centres)          # row 0 is the top: v = 1
    first = checker(u, v, 8)
    diff = np.abs(image.astype(float) - expected_rgb(first))
    assert diff.max() <= 3, f"largest difference {diff.max()} levels"
    # the bottom-left pixel is on the first (white × tint) square
    assert np.allclose(image[-1, 0], np.array(TINT) * 255, atol=1)


@pytest.mark.parametrize("backend", BACKENDS, indirect=True)
def test_checkerboard_in_perspective_is_perspective_correct(backend):
    """A plane tilted 60° from the view: every pixel away from a square's edge has
    the colour the ray through its centre hits."""
    w, h = 160, 120
    fov = math.radians(40)
    camera = PerspectiveCamera(fov=fov, position=(0, -4, 2.5), target=(0, 0, 0), near=0.5,
                               far=50.0)
    plane = square(uv_max=1.0, half=3.0, name="plane")
    tex = Texture.checkerboard(squares=6, size=96, filter="nearest")
    frame = make_frame([(plane, np.eye(4), unlit(tex))], camera, LIGHTS, background=(0, 1, 0))
    image = render(frame, size=(w, h), backend=backend).astype(float)
    # rays through pixel centres, intersected with z = 0
    eye, target = np.array(camera.position, float), np.zeros(3)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, (0, 0, 1))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    t = math.tan(fov / 2)
    px = ((np.arange(w) + 0.5) / w * 2 - 1) * t * w / h
    py = (1 - (np.arange(h) + 0.5) / h * 2) * t
    gx, gy = np.meshgrid(px, py)
    rays = forward + gx[..., None] * right + gy[..., None] * up
    hit = eye - rays * (eye[2] / rays[..., 2])[..., None]
    u, v = (hit[..., 0] + 3) / 6, (hit[..., 1] + 3) / 6
    inside = (rays[..., 2] < 0) & (u > 0) & (u < 1) & (v > 0) & (v < 1)
    first = checker(u, v, 6)
    keep = interior(first) & interior(inside.astype(float)) & inside
    assert keep.sum() > 0.3 * w * h
    diff = np.abs(image - expected_rgb(first))[keep]
    assert diff.max() <= 3
    # an affine (not perspective-correct) interpolation would be off by a square
    # at the far side: here the pixels there match too
    far = keep & (np.arange(h)[:, None] < h // 3)
    assert far.sum() > 200 and np.abs(image - expected_rgb(first))[far].max() <= 3


@pytest.mark.parametrize("backend", BACKENDS, indirect=True)
def test_repeat_tiles_and_clamp_extends_the_border(backend):
    tex = Texture.checkerboard(squares=2, size=64, filter="nearest", colors=("white", "black"))
    size = 128
    rep = render(head_on(square(uv_max=2.0), unlit(tex, (1, 1, 1))), size=(size, size),
                 backend=backend).astype(int)
    clamp = render(head_on(square(uv_max=2.0), unlit(tex.with_(wrap="clamp"), (1, 1, 1))),
                   size=(size, size), backend=backend).astype(int)
    half = size // 2
    # repeat: uv 1..2 shows the image again
    assert np.array_equal(rep[:, :half], rep[:, half:]) and np.array_equal(rep[:half], rep[half:])
    assert np.abs(rep[half:, :half] - clamp[half:, :half]).max() == 0   # uv in [0, 1]²: same
    # clamp: beyond u = 1 every column repeats the last texel column; the top-right
    # quadrant is the corner texel (the top-right square: the first colour, white)
    assert np.all(clamp[half:, half:] == clamp[half:, half:half + 1])
    assert np.all(clamp[:half, half:] == 255)
    assert not np.array_equal(rep, clamp)


@pytest.mark.parametrize("backend", BACKENDS, indirect=True)
def test_mipmaps_average_a_far_checkerboard_to_grey(backend):
    """256 squares of 4 texels across a quad 61 pixels wide: 17 texels a pixel.
    Trilinear filtering gives mid grey; nearest picks single texels and aliases."""
    camera = PerspectiveCamera(fov=math.radians(3), position=(0, 0, 60), target=(0, 0, 0),
                               up=(0, 1, 0), near=1.0, far=200.0)
    tex = Texture.checkerboard(squares=256, size=1024)

    def draw(texture):
        frame = make_frame([(square(half=1.0), np.eye(4), unlit(texture, (1, 1, 1)))], camera,
                           LIGHTS, background=(0, 1, 0))
        image = render(frame, size=(96, 96), backend=backend).astype(float)
        core = image[24:72, 24:72, 0]          # inside the quad (about 18..78)
        return core.mean(), core.std()

    mean, std = draw(tex)
    assert abs(mean - 127.5) < 4 and std < 4
    mean, std = draw(tex.with_(filter="nearest"))
    assert std > 60


def test_mip_chain_is_a_box_filter_down_to_one_texel():
    tex = Texture(np.array([[[0, 0, 0], [255, 255, 255], [10, 20, 30]],
                            [[255, 255, 255], [0, 0, 0], [10, 20, 30]]], np.uint8))
    chain = mip_chain(tex)
    assert [lv.shape[:2] for lv in chain] == [(2, 3), (1, 1)]
    assert chain[0][0, 0].tolist() == [255, 255, 255, 255]       # bottom row first
    assert chain[1][0, 0].tolist() == [128, 128, 128, 255]      # 510 / 4 rounded half up
    assert mip_chain(tex) is chain                              # kept by key
    assert len(mip_chain(tex.with_(filter="linear"))) == 1


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_backends_agree_on_a_textured_scene(shading, gl):
    frame = textured_frame()
    cpu = render(frame, size=(320, 240), backend="cpu", shading=shading)
    gpu = render(frame, size=(320, 240), backend="gl", shading=shading)
    assert mean_difference(cpu, gpu) <= 1.5
    assert ssim(cpu, gpu) >= 0.99


def test_textures_change_the_picture_and_lines_ignore_them():
    frame = textured_frame()
    plain = make_frame([(m, x, mat.with_(texture=None)) for m, x, mat in
                        zip(frame.meshes, frame.matrices, frame.materials)],
                       frame.camera, frame.lights, frame.background)
    assert mean_difference(render(frame, size=(80, 60), backend="cpu"),
                           render(plain, size=(80, 60), backend="cpu")) > 10
    for mode in ("wireframe", "hidden-line"):
        assert np.array_equal(render(frame, size=(80, 60), backend="cpu", shading=mode),
                              render(plain, size=(80, 60), backend="cpu", shading=mode))


def test_a_textured_material_on_a_mesh_without_uvs_is_an_error():
    mesh = Mesh([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], name="bare")
    frame = head_on(mesh, unlit(Texture.checkerboard()).with_(name="checks"))
    with pytest.raises(SceneError, match="mesh 'bare' with textured material 'checks' has no "
                                         "texture coordinates"):
        render(frame, size=(16, 16), backend="cpu")


def test_far_out_texture_coordinates_read_the_border_or_wrap():
    tex = Texture.checkerboard(squares=2, size=4, filter="linear", colors=("white", "black"))
    for wrap, uv_max in (("clamp", 1e12), ("repeat", 1e6)):
        image = render(head_on(square(uv_max=uv_max), unlit(tex.with_(wrap=wrap), (1, 1, 1))),
                       size=(32, 32), backend="cpu")
        assert image.dtype == np.uint8 and np.all(np.isin(image[..., 1], np.arange(256)))
        if wrap == "clamp":     # all but the first texel's corner is the far corner: white
            assert np.all(image[:28, 4:] == 255)


@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
def test_backends_agree_on_a_noisy_odd_sized_texture_at_a_grazing_angle(wrap, gl):
    """Every mip level of a 300 × 200 image (odd sizes on the way down) is read, far
    beyond [0, 1]: the two backends' levels, wraps and LOD agree."""
    rng = np.random.default_rng(1)
    image = rng.integers(0, 256, (200, 300, 3), dtype=np.uint8)
    image[::7] = 255
    plane = Mesh([(-3, -3, 0), (3, -3, 0), (3, 3, 0), (-3, 3, 0)], [(0, 1, 2), (0, 2, 3)],
                 uvs=[(-0.5, -0.5), (2.5, -0.5), (2.5, 2.5), (-0.5, 2.5)], name="plane")
    camera = PerspectiveCamera(fov=math.radians(50), position=(0, -4, 1.5), target=(0, 0, 0),
                               near=0.3, far=50.0)
    frame = make_frame([(plane, np.eye(4), unlit(Texture(image, wrap=wrap), (1, 1, 1)))],
                       camera, LIGHTS)
    cpu = render(frame, size=(200, 150), backend="cpu")
    gpu = render(frame, size=(200, 150), backend="gl")
    assert mean_difference(cpu, gpu) <= 1.5 and ssim(cpu, gpu) >= 0.99
