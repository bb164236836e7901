"""Transforms with axis selection, STRUCT's transform order, XSTRUCT attributes."""

import numpy as np
import pytest

from kinegraph.errors import PlasmError
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm import (
    COLOR,
    CUBOID,
    LIGHT,
    MATERIAL,
    MAX,
    MED,
    MIN,
    PI,
    QUOTE,
    SIZE,
    STRUCT,
    TEXTURE,
    XSTRUCT,
    R,
    S,
    T,
    lights_of,
)
from kinegraph.scene import Node, flatten


def leaves(node):
    """(world matrix, mesh, material) of every drawn leaf."""
    inst = flatten(node)
    world = inst.world_matrices(inst.local_matrices())
    return [(world[i], n.mesh, inst.materials[i]) for i, n in enumerate(inst.nodes)
            if n.mesh is not None]


def test_translation_scale_rotation_on_complexes():
    c = CUBOID([1, 1, 1])
    moved = T([1, 3])([2, -1])(c)
    assert [MIN(1)(moved), MIN(2)(moved), MIN(3)(moved)] == pytest.approx([2, 0, -1])
    assert SIZE(2)(S(2)(3)(c)) == pytest.approx(3.0)
    turned = R([1, 2])(PI / 2)(c)  # about z: x goes to y
    assert [MIN(1)(turned), MAX(1)(turned), MIN(2)(turned), MAX(2)(turned)] == \
        pytest.approx([-1, 0, 0, 1], abs=1e-12)
    about_x = R([2, 3])(PI / 2)(c)  # y goes to z
    assert [MIN(2)(about_x), MAX(3)(about_x)] == pytest.approx([-1, 1], abs=1e-12)


def test_a_2d_complex_is_embedded_when_moved_along_z():
    square = QUOTE([1]) * QUOTE([1])
    up = T(3)(2)(square)
    assert up.rn == 3 and up.dim == 2
    assert MIN(3)(up) == pytest.approx(2.0)
    assert T(1)(1)(square).rn == 2


def test_transform_composition_is_matrix_product_rotate_first():
    a = 0.3
    dof = T(2)(-18) @ R([1, 2])(a)
    assert np.allclose(dof.matrix, T(2)(-18).matrix @ R([1, 2])(a).matrix)
    p = dof.matrix @ np.array([1.0, 0, 0, 1])
    assert p[:3] == pytest.approx([np.cos(a), np.sin(a) - 18, 0])


def test_struct_applies_each_transform_to_everything_after_it():
    box = CUBOID([1, 1, 1])
    s = STRUCT([box, T(1)(5), box, T(2)(3), box])
    positions = sorted(tuple(np.round(w[:3, 3], 9)) for w, _, _ in leaves(s))
    assert positions == [(0, 0, 0), (5, 0, 0), (5, 3, 0)]
    assert SIZE([1, 2])(s) == pytest.approx([6, 4])


def test_struct_order_of_two_transforms_is_right_to_left_on_the_geometry():
    box = CUBOID([1, 1, 1])
    ts = STRUCT([T(1)(1), S(1)(2), box])   # scale first, then translate
    assert [MIN(1)(ts), MAX(1)(ts)] == pytest.approx([1, 3])
    st = STRUCT([S(1)(2), T(1)(1), box])   # translate first, then scale
    assert [MIN(1)(st), MAX(1)(st)] == pytest.approx([2, 4])


def test_struct_nodes_keep_their_complexes_and_nest_structures():
    inner = STRUCT([T(3)(1), CUBOID([1, 1, 1])])
    outer = STRUCT([T(1)(2), inner, [T(2)(1), CUBOID([1, 1, 1])]])
    assert isinstance(outer, Node)
    assert len(leaves(outer)) == 2
    assert [MED(1)(outer), MAX(3)(outer)] == pytest.approx([2.5, 2.0])
    hpc_leaf = next(n for _, n, _ in outer.walk() if n.mesh is not None)
    assert hpc_leaf.hpc.cell_count == 1


def test_struct_takes_meshes_and_nodes():
    mesh = CUBOID([1, 2, 3]).mesh
    assert isinstance(mesh, Mesh)
    s = STRUCT([mesh, T(1)(10), Node("empty"), mesh])
    assert len(leaves(s)) == 2 and MAX(1)(s) == pytest.approx(11.0)


def test_xstruct_colours_apply_to_what_follows():
    rod = CUBOID([1, 1, 1])
    x = XSTRUCT([COLOR("red"), rod, T(1)(2), rod, COLOR([0, 0, 1]), rod])
    colours = [tuple(mat.color) for _, _, mat in sorted(leaves(x), key=lambda leaf: leaf[0][0, 3])]
    assert colours == [(1, 0, 0), (1, 0, 0), (0, 0, 1)]


def test_material_texture_and_light(tmp_path):
    from PIL import Image

    image = tmp_path / "wood.png"
    Image.new("RGB", (4, 4), (255, 128, 0)).save(image)
    x = XSTRUCT([MATERIAL({"color": (0.2, 0.3, 0.4), "shininess": 80}), CUBOID([1, 1, 1]),
                 T(1)(3), LIGHT("point", position=(0, 0, 5)), TEXTURE(str(image)), CUBOID([1, 1, 1])])
    mats = [mat for _, _, mat in sorted(leaves(x), key=lambda leaf: leaf[0][0, 3])]
    assert mats[0].shininess == 80 and mats[0].color == pytest.approx((0.2, 0.3, 0.4))
    assert mats[1].name == "texture:wood.png"
    # the image itself, on a white material (no longer its mean colour)
    assert mats[1].color == pytest.approx((1.0, 1.0, 1.0))
    assert mats[1].texture.pixels[0, 0].tolist() == [255, 128, 0, 255]
    (light,) = lights_of(x)
    assert light.position == pytest.approx((3, 0, 5))  # moved by the T before it


@pytest.mark.parametrize("call, words", [
    (lambda: T([1])([1, 2]), ["T([1]) given 2 value(s)", "one value per axis"]),
    (lambda: T([1, 4]), ["T", "axis 4"]),
    (lambda: R([1, 2, 3]), ["R", "expected 2 axes"]),
    (lambda: R([1, 1]), ["R", "repeated"]),
    (lambda: S([1])([0]), ["S([1])", "factor 0"]),
    (lambda: COLOR("chartreuse"), ["COLOR", "'chartreuse' is not a colour name", "red"]),
    (lambda: COLOR([2, 0, 0]), ["COLOR", "[0, 1]"]),
    (lambda: STRUCT([COLOR("red"), CUBOID([1])]), ["STRUCT", "XSTRUCT"]),
    (lambda: STRUCT([]), ["STRUCT", "empty"]),
    (lambda: STRUCT([T(1)(1)]), ["STRUCT", "no geometry"]),
    (lambda: STRUCT([CUBOID([1]), 42]), ["STRUCT", "item 2", "int"]),
    (lambda: STRUCT([R([1, 2]), CUBOID([1])]), ["STRUCT", "apply it first"]),
    (lambda: TEXTURE("/no/such/file.png"), ["TEXTURE", "/no/such/file.png"]),
    (lambda: LIGHT("laser"), ["LIGHT", "unknown light 'laser'"]),
])
def test_errors_name_the_operator_and_the_argument(call, words):
    with pytest.raises(PlasmError) as info:
        call()
    for w in words:
        assert w in str(info.value)


def test_rotation_given_several_angles_names_the_rotation_not_one_axis():
    from kinegraph.plasm import R

    for wrong in (np.array([0.1, 0.2]), [0.1], True):
        with pytest.raises(PlasmError, match=r"R\(\[1, 2\]\) given .*one angle in radians"):
            R([1, 2])(wrong)
    with pytest.raises(PlasmError, match=r"R\(\[1, 2\]\): the angle nan must be a finite number"):
        R([1, 2])(float("nan"))
    assert R([1, 2])(np.array([PI / 2])).matrix[:2, :2] == pytest.approx(np.array([[0, -1], [1, 0]]))
