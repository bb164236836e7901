"""PLaSM's TEXTURE: pyplasm's signature, its bounding-box projection of texture
coordinates and its coordinate transform; the image reaches the material."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from kinegraph.errors import PlasmError
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm import CUBOID, STRUCT, TEXTURE, XSTRUCT, T
from kinegraph.plasm.attributes import texture_uvs
from kinegraph.scene import flatten


@pytest.fixture
def image(tmp_path):
    path = tmp_path / "grain.png"
    pixels = np.zeros((4, 8, 3), np.uint8)
    pixels[:, :4] = (200, 40, 10)
    Image.fromarray(pixels).save(path)
    return path


def drawn(node):
    inst = flatten(node)
    world = inst.world_matrices(inst.local_matrices())
    return [(world[i], n.mesh, inst.materials[i]) for i, n in enumerate(inst.nodes) if n.mesh is not None]


def test_url_form_projects_the_box_onto_its_two_longest_sides(image):
    (matrix, mesh, mat), = drawn(TEXTURE(str(image))(CUBOID([4, 1, 2])))
    assert mat.texture.pixels[0, 0].tolist() == [200, 40, 10, 255] and mat.texture.wrap == "repeat"
    assert mat.color == (1.0, 1.0, 1.0)
    v = mesh.vertices
    # x is the longest side (u), z the second (v); y is ignored
    assert np.allclose(mesh.uvs, np.column_stack([v[:, 0] / 4, v[:, 2] / 2]))


def test_the_box_is_the_whole_textured_object(image):
    x = XSTRUCT([TEXTURE(str(image)), CUBOID([1, 1, 1]), T(2)(3), CUBOID([1, 1, 1])])
    pieces = sorted(drawn(x), key=lambda item: item[0][1, 3])
    # the box is 1 × 4 × 1: u along y over both cubes, v along x (the first of the ties)
    first, second = pieces[0][1], pieces[1][1]
    assert np.allclose(first.uvs[:, 0], first.vertices[:, 1] / 4)
    assert np.allclose(second.uvs[:, 0], (second.vertices[:, 1] + 3) / 4)
    assert np.allclose(second.uvs[:, 1], second.vertices[:, 0])


def test_list_form_moves_rotates_and_scales_the_coordinates(image):
    params = [str(image), False, False, 0.5, 0.5, np.pi / 2, 2.0, 3.0, 0.1, 0.2]
    (_, mesh, mat), = drawn(TEXTURE(params)(CUBOID([1, 1])))
    assert mat.texture.wrap == "clamp"
    v = mesh.vertices
    u0, v0 = v[:, 0] + 0.1 - 0.5, v[:, 1] + 0.2 - 0.5
    # rotated by −90°: (u, v) → (v, −u), then scaled about the centre
    want = np.column_stack([2.0 * v0 + 0.5, -3.0 * u0 + 0.5])
    assert np.allclose(mesh.uvs, want)
    assert np.allclose(texture_uvs([[0, 0, 0], [2, 1, 0]], [0, 0, 0], [2, 1, 0]), [[0, 0], [1, 1]])


def test_a_builders_own_coordinates_are_kept_and_moved(image):
    quad = Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]],
                uvs=[[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5]], name="quad")
    (_, mesh, _), = drawn(TEXTURE([str(image), True, True, 0, 0, 0, 2, 2])(quad))
    assert np.allclose(mesh.uvs, [[0, 0], [1, 0], [1, 1], [0, 1]])


def test_the_nearer_texture_wins(image, tmp_path):
    other = tmp_path / "other.png"
    Image.new("RGB", (2, 2), (0, 0, 255)).save(other)
    inner = XSTRUCT([TEXTURE(str(other)), CUBOID([1, 1, 1])])
    x = XSTRUCT([TEXTURE(str(image)), CUBOID([1, 1, 1]), T(1)(9), inner])
    pieces = sorted(drawn(x), key=lambda item: item[0][0, 3])
    assert pieces[1][2].texture.pixels[0, 0].tolist() == [0, 0, 255, 255]
    assert np.allclose(pieces[1][1].uvs[:, :1].max(), 1.0)     # its own box, not the outer 10 wide


@pytest.mark.parametrize("params, words", [
    (42, ["TEXTURE", "image path"]),
    (["x.png", True, False], ["repeatS", "repeatT", "both True"]),
    (["x.png", True, True, "a"], ["TEXTURE", "cx"]),
    (["x.png"] + [0] * 10, ["at most 10"]),
    ("/no/such.png", ["no image file", "/no/such.png"]),
])
def test_bad_texture_arguments_name_what_is_wrong(params, words):
    with pytest.raises(PlasmError) as info:
        TEXTURE(params)
    assert all(w in str(info.value) for w in words), str(info.value)


def test_texture_in_a_plain_struct_is_refused(image):
    with pytest.raises(PlasmError, match="XSTRUCT"):
        STRUCT([TEXTURE(str(image)), CUBOID([1])])
