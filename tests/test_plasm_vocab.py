# ruff: noqa: F405 - the names come from the star import, as in pyplasm programs
"""pyplasm's vocabulary in kinegraph.plasm: the names the comparison with pyplasm
(test_plasm_pyplasm.py) cannot check — where kinegraph keeps PLaSM's meaning and
pyplasm's own answer is wrong, names pyplasm cannot evaluate, VIEW, and errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import kinegraph.plasm as plasm
from kinegraph.errors import PlasmError
from kinegraph.plasm import *  # noqa: F403 - the star import is what pyplasm programs use
from kinegraph.scene.node import Node

FIXTURE = Path(__file__).resolve().parent / "fixtures" / "pyplasm_reference.json"
LEFT_OUT = {"CELLSPERLEVEL", "DOWNCELLS", "UPCELLS"}


def test_every_pyplasm_language_name_but_the_documented_four_is_there():
    names = set(json.loads(FIXTURE.read_text())["names"])
    assert len(names) == 352
    missing = {n for n in names if not hasattr(plasm, n)}
    assert missing == LEFT_OUT
    star: dict = {}
    exec("from kinegraph.plasm import *", star)
    assert names - LEFT_OUT <= set(star)


def test_predicates_keep_plasm_meaning_where_pyplasm_differs():
    assert [ISEVEN(4), ISEVEN(3), ISODD(3), ISODD(4)] == [True, False, True, False]
    assert ISREAL(1) and ISREAL(2.5) and not ISREAL(True) and not ISINT(True)
    assert ISMATOF(ISINT)([[1, 2], [3, 4]]) and not ISMATOF(ISINT)([[1, 2.5]])
    assert [ISLT([3, 2]), ISGT([3, 2])] == [True, False]  # pyplasm's order: LT(a)(b)


def test_octahedron_is_the_3d_cross_polytope():
    assert OCTAHEDRON.dim == 3 and OCTAHEDRON.measure == pytest.approx(4 / 3)
    np.testing.assert_allclose(OCTAHEDRON.bounds, [[-1, -1, -1], [1, 1, 1]])


def test_simplexgrid_cuts_every_box_into_simplices():
    grid = SIMPLEXGRID([1, 2])([2, 2])
    assert (grid.dim, grid.cell_count) == (2, 8) and grid.measure == pytest.approx(2.0)
    solid = SIMPLEXGRID([1, 1, 1])([1, 1, 2])
    assert solid.cell_count == 12 and solid.measure == pytest.approx(1.0)


def test_tensor_product_patches_interpolate_their_corners():
    corners = [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 1]]]
    assert BILINEARSURFACE(corners)([0.5, 0.5]) == pytest.approx([0.5, 0.5, 0.25])
    patch = BEZIERSURFACE([[[0, 0, 0], [0, 1, 1], [0, 2, 0]], [[1, 0, 1], [1, 1, 2], [1, 2, 1]]])
    assert patch([0, 0]) == pytest.approx([0, 0, 0]) and patch([1, 1]) == pytest.approx([1, 2, 1])
    grid = [[[i, j, i * j] for j in range(3)] for i in range(3)]
    assert BIQUADRATICSURFACE(grid)([1.0, 1.0]) == pytest.approx([0, 0, 0])  # pyplasm's basis order
    hermite = HERMITESURFACE([[[0, 0, 0], [0, 1, 0], [0, 0, 0], [0, 0, 0]],
                              [[1, 0, 0], [1, 1, 0], [0, 0, 0], [0, 0, 0]],
                              [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]],
                              [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]])
    assert hermite([0.0, 1.0]) == pytest.approx([0, 1, 0])
    cube = [[[[i, j, k] for k in range(2)] for j in range(2)] for i in range(2)]
    assert BEZIERMANIFOLD([1, 1, 1])(cube)([0.25, 0.5, 0.75]) == pytest.approx([0.25, 0.5, 0.75])
    flat = BEZIERSURFACE([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]])
    assert THINSOLID(flat)([0.5, 0.5, 0.25]) == pytest.approx([0.5, 0.5, 0.25])
    bilinear = TENSORPRODSURFACE([BERNSTEINBASIS(S1)(1), BERNSTEINBASIS(S1)(1)])(corners)
    assert bilinear([0.5, 0.5]) == pytest.approx([0.5, 0.5, 0.25])
    stripe = BEZIERSTRIPE([[[0, 0], [1, 0], [2, 0]], 0.5, 8])  # a straight stripe 2 × 0.5
    assert stripe.dim == 2 and stripe.measure == pytest.approx(1.0, rel=1e-4)
    curve = MAP(BEZIERCURVE([[0, 0], [1, 1]]))(INTERVALS(1)(4))
    assert GMAP(lambda p: [2 * p[0], p[1]])(curve).bounds[1] == pytest.approx([2, 1])


def test_shearing_screws_and_projections():
    sheared = H(1)([2])(CUBOID([1, 1]))
    assert sheared.bounds[1] == pytest.approx([1, 3]) and sheared.measure == pytest.approx(1)
    screw = SEX([0, PI / 2])(4)(CUBOID([1, 1]))
    assert screw.dim == 3 and screw.cell_count == 4
    point4d = MKPOL([[[1.0, 2.0, 3.0, 2.0]], [[1]], [[1]]])
    assert SCHLEGEL3D(1)(point4d).vertices.tolist() == [[0.5, 1.0, 1.5]]
    assert CIRCLE_POINTS(2, 4)[1] == pytest.approx([0, 2])
    assert [S6, S7, S8, S9, S10][4](list(range(10))) == 9
    assert SKEL_3(CUBOID([1, 1, 1])).cell_count == 1 and SKEL_4(CUBOID([1, 1])).dim == 2
    assert all(k(CUBOID([1, 1, 1])).cell_count == 1 for k in (SKEL_5, SKEL_6, SKEL_7, SKEL_8, SKEL_9))
    assert SHEARING(2)([1, 0])(CUBOID([1, 1, 1])).bounds[1] == pytest.approx([2, 1, 1])


def test_spline_displays_and_joints_are_structures():
    points = [[1, 0, 1], [1, 1, 0.7], [0, 1, 1]]
    shown = DISPLAYNURBSPLINE([2, [0, 0, 0, 1, 1, 1], points])
    assert isinstance(shown, Node)
    joints = JOINTS(CUBICUBSPLINE)([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]])
    assert isinstance(joints, Node) and len(list(joints.walk())) >= 2
    solid = TENSORPRODSOLID([BERNSTEINBASIS(S1)(1)] * 3)
    assert callable(solid)


def test_polymorphic_arithmetic():
    assert DIFF(5) == -5 and SUM([1, 2, 3]) == 6 and PROD([[1, 2], [3, 4]]) == 11
    f = SUM([SIN, COS])
    assert f(0.3) == pytest.approx(np.sin(0.3) + np.cos(0.3))
    assert POWER([2, 3]) == 8 and POWER([QUOTE([1]), QUOTE([2])]).measure == pytest.approx(2)
    with pytest.raises(PlasmError, match="PROD"):
        PROD([QUOTE([1])])
    with pytest.raises(PlasmError, match="UNITVECT"):
        UNITVECT([0, 0])


def test_xor_is_the_symmetric_difference():
    a, b = CUBOID([2, 2, 2]), T(1)(1)(CUBOID([2, 2, 2]))
    assert XOR([a, b]).volume == pytest.approx(8.0)
    assert DIFF([a, b]).volume == pytest.approx(4.0)
    assert SUM([a, b]).volume == pytest.approx(12.0)


def test_plane_booleans_give_complexes_with_cells():
    plate = DIFF([CUBOID([3, 3]), T([1, 2])([1, 1])(CUBOID([1, 1]))])
    assert plate.dim == 2 and plate.measure == pytest.approx(8.0)
    assert len(UKPOL(plate)[1]) == plate.cell_count > 0
    assert PROD([plate, QUOTE([2])]).measure == pytest.approx(16.0)  # extruded: a solid with a hole
    outline = POLYLINE([[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]])
    assert SOLIDIFY(outline).measure == pytest.approx(2.0)
    with pytest.raises(PlasmError, match="SOLIDIFY: .* closed outline in the plane"):
        SOLIDIFY(CUBOID([1, 1, 1]))


def test_booleans_refuse_lower_dimensional_and_open_values():
    with pytest.raises(PlasmError, match=r"UNION: argument 2 .* is 2-dimensional .* not a mix"):
        UNION([CUBOID([1, 1, 1]), CUBOID([1, 1])])
    with pytest.raises(PlasmError, match=r"UNION: argument 1 .* is 2-dimensional in 3 coordinates"):
        UNION([EMBED(1)(CUBOID([1, 1])), CUBOID([1, 1, 1])])
    with pytest.raises(PlasmError, match=r"XOR: argument 1 .*truncone.* is 2-dimensional"):
        XOR([TRUNCONE([1, 1, 1])(8), CUBOID([1, 1, 1])])


def test_colours_and_materials_apply_to_values():
    red = COLOR(RED)(CUBOID([1, 1, 1]))
    assert isinstance(red, Node)
    materials = [n.material for _, n, _ in red.walk() if n.material is not None]
    assert len(materials) == 1
    assert materials[0].color == (1.0, 0.0, 0.0) and materials[0].opacity == 1.0
    assert COLOR([0, 0, 1, 0.5])(CUBOID([1])).children[0].material.opacity == 0.5
    assert HEX("#00ff00")(CUBOID([1])) is not None
    with pytest.raises(PlasmError, match="hex colour"):
        HEX("#12")
    shiny = MATERIAL([0.1, 0.1, 0.1, 1, 0.5, 0.2, 0.2, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.2])
    assert shiny.material.color == pytest.approx((0.5, 0.2, 0.2))


def test_struct_applies_any_function_to_what_follows():
    moved = STRUCT([lambda pol: T(1)(5)(pol), CUBOID([1, 1])])
    assert SIZE(1)(moved) == pytest.approx(1) and MIN(1)(moved) == pytest.approx(5)
    arm = STRUCT([CUBOID([1, 1]), COMP([T(1)(2), R([1, 2])(PI / 2)]), CUBOID([1, 1])])
    assert MIN(1)(arm) == pytest.approx(0) and MAX(2)(arm) == pytest.approx(1)


def test_view_returns_its_value_and_gives_a_script_its_animation(tmp_path):
    from kinegraph.cli.script import load_animation

    box = CUBOID([1, 2, 3])
    assert VIEW(box) is box and VIEWED[-1] is box
    script = tmp_path / "viewer.py"
    script.write_text("from kinegraph.plasm import *\nVIEW(CUBOID([1, 1, 1]))\n"
                      "VIEW(T(1)(3)(CUBOID([1, 1, 1])))\n")
    animation = load_animation(script)  # both views of the script: a STRUCT of its two cubes
    assert MAX(1)(animation.scene) == pytest.approx(4) and MIN(1)(animation.scene) == pytest.approx(0)
    assert SIZE([2, 3])(animation.scene) == pytest.approx([1, 1])  # not the 1 × 2 × 3 box viewed above
