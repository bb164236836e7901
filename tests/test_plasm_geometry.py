"""PLaSM geometry: sizes, vertex and cell counts, measures of products, MAP surfaces
against their formulas, curves, booleans, and the error messages."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinegraph.errors import PlasmError
from kinegraph.plasm import (
    BEZIER,
    BOTTOM,
    BSPLINE,
    CIRCLE,
    COS,
    CUBOID,
    CYLINDER,
    DIFFERENCE,
    EMBED,
    INTERSECTION,
    INTERVALS,
    JOIN,
    LEFT,
    MAP,
    MAX,
    MED,
    MIN,
    MKPOL,
    PI,
    PROD,
    QUOTE,
    RIGHT,
    ROTATIONALSURFACE,
    S1,
    S2,
    SIMPLEX,
    SIN,
    SIZE,
    SPHERE,
    TOP,
    TORUS,
    TRUNCONE,
    UKPOL,
    UNION,
    UP,
    Hpc,
    K,
    Q,
    T,
)


# ---------------------------------------------------------------- cells and products
def test_quote_with_gaps():
    q = QUOTE([1, -1, 1])
    assert q.dim == 1 and q.cell_count == 2
    assert q.vertex_count == 4
    assert q.measure == pytest.approx(2.0)
    assert SIZE(1)(q) == pytest.approx(3.0)
    assert Q(2.5).measure == pytest.approx(2.5)


def test_product_volume_and_cells():
    p = QUOTE([1, -1, 1]) * QUOTE([2]) * QUOTE([3])
    assert p.dim == 3 and p.rn == 3
    assert p.cell_count == 2
    assert p.vertex_count == 16
    assert p.measure == pytest.approx(12.0)
    assert SIZE([1, 2, 3])(p) == pytest.approx([3.0, 2.0, 3.0])
    mesh = p.mesh
    assert mesh.is_watertight and mesh.volume == pytest.approx(12.0)
    assert mesh.triangle_count == 2 * 12
    assert PROD([QUOTE([1, -1, 1]), QUOTE([2]), QUOTE([3])]).measure == pytest.approx(12.0)


def test_adjacent_cells_share_their_face_and_it_is_not_drawn():
    grid = QUOTE([1, 1, 1]) * QUOTE([1, 1]) * QUOTE([1])
    assert grid.cell_count == 6 and grid.vertex_count == 4 * 3 * 2
    mesh = grid.mesh
    # the outside of a 3 × 2 × 1 block of unit cubes: 2·(3·2 + 3·1 + 2·1) = 22 squares
    assert mesh.triangle_count == 44
    assert mesh.is_watertight and mesh.volume == pytest.approx(6.0)


def test_2d_products_lie_at_z0_and_face_up():
    rect = QUOTE([2]) * QUOTE([1, 1])
    assert rect.dim == 2 and rect.cell_count == 2 and rect.measure == pytest.approx(4.0)
    mesh = rect.mesh
    assert np.all(mesh.vertices[:, 2] == 0)
    assert np.all(mesh.face_normals[:, 2] > 0.99)
    assert mesh.area == pytest.approx(4.0)


def test_cuboid_and_simplex():
    c = CUBOID([1, 2, 3])
    assert c.cell_count == 1 and c.vertex_count == 8 and c.measure == pytest.approx(6.0)
    assert [MIN(1)(c), MAX(2)(c), MED(3)(c)] == pytest.approx([0.0, 2.0, 1.5])
    s = SIMPLEX(3)
    assert s.vertex_count == 4 and s.measure == pytest.approx(1 / 6)
    assert s.mesh.volume == pytest.approx(1 / 6)
    assert SIMPLEX(2).measure == pytest.approx(0.5)
    assert CUBOID([2, 3]).dim == 2


def test_intervals():
    i = INTERVALS(PI)(8)
    assert i.cell_count == 8 and i.vertex_count == 9
    assert i.measure == pytest.approx(PI)


def test_mkpol_ukpol_round_trip_and_join():
    square = MKPOL([[[0, 0], [1, 0], [1, 1], [0, 1]], [[1, 2, 3, 4]], [[1]]])
    assert square.dim == 2 and square.cell_count == 1
    assert square.measure == pytest.approx(1.0)
    verts, cells, pols = UKPOL(square)
    assert len(verts) == 4 and cells == [[1, 2, 3, 4]] and pols == [[1]]
    again = MKPOL(UKPOL(QUOTE([1, 1]) * QUOTE([2])))
    assert again.cell_count == 2 and again.measure == pytest.approx(4.0)
    # general convex cells: the face two cells share is found and left out too
    block = MKPOL(UKPOL(QUOTE([1, 1]) * QUOTE([1, 1]) * QUOTE([1])))
    assert block.cell_count == 4 and block.mesh.is_watertight
    assert block.mesh.volume == pytest.approx(4.0) and block.mesh.triangle_count == 32
    hull = JOIN([CUBOID([1, 1, 1]), T(1)(2)(CUBOID([1, 1, 1]))])
    assert hull.cell_count == 1 and hull.measure == pytest.approx(3.0)
    tri = JOIN(MKPOL([[[0, 0], [1, 0], [0, 1], [0.2, 0.2]], [[1], [2], [3], [4]], []]))
    assert tri.dim == 2 and tri.vertex_count == 3 and tri.measure == pytest.approx(0.5)


def test_embed_adds_zero_coordinates():
    e = EMBED(1)(QUOTE([1]) * QUOTE([2]))
    assert e.rn == 3 and e.dim == 2 and e.measure == pytest.approx(2.0)
    assert np.all(e.vertices[:, 2] == 0)


# ---------------------------------------------------------------- MAP and curved primitives
def test_map_of_a_cylinder_surface_matches_its_formula():
    r, h, n = 2.0, 3.0, 24
    domain = INTERVALS(2 * PI)(n) * INTERVALS(h)(4)
    surface = MAP([K(r) * (COS @ S1), K(r) * (SIN @ S1), S2])(domain)
    assert surface.dim == 2 and surface.rn == 3
    # welded: the seam θ = 0 / 2π closes, (n) × (4 + 1) vertices
    assert surface.vertex_count == n * 5
    assert surface.cell_count == 2 * n * 4
    assert np.allclose(np.hypot(surface.vertices[:, 0], surface.vertices[:, 1]), r)
    polygon_perimeter = n * 2 * r * np.sin(np.pi / n)
    assert surface.measure == pytest.approx(polygon_perimeter * h)


def test_map_accepts_plain_python_point_functions():
    import math

    def paraboloid(p):  # math.* needs numbers: MAP falls back to point by point
        u, v = p
        return [u, v, math.sqrt(u * u + v * v)]

    s = MAP(paraboloid)(INTERVALS(1)(3) * INTERVALS(1)(3))
    z = s.vertices[:, 2]
    assert np.allclose(z, np.hypot(s.vertices[:, 0], s.vertices[:, 1]))


def test_circle_cylinder_sphere_torus_truncone_measures():
    n = 24
    polygon_area = n / 2 * np.sin(2 * np.pi / n)
    disc = CIRCLE(1)(n)
    assert disc.dim == 2 and disc.cell_count == n and disc.vertex_count == n + 1
    assert disc.measure == pytest.approx(polygon_area)
    cyl = CYLINDER([1, 2])(n)
    assert cyl.dim == 3 and cyl.cell_count == n
    assert cyl.measure == pytest.approx(2 * polygon_area)
    assert cyl.mesh.is_watertight and cyl.mesh.volume == pytest.approx(2 * polygon_area)
    sph = SPHERE(1)([16, 32])
    assert sph.vertex_count == 32 * 15 + 2 and sph.cell_count == 2 * 32 * 14 + 2 * 32
    assert np.allclose(np.linalg.norm(sph.vertices, axis=1), 1.0)
    assert sph.mesh.is_watertight
    assert sph.measure == pytest.approx(4 * np.pi, rel=0.01)
    normals, centres = sph.mesh.face_normals, sph.mesh.vertices[sph.mesh.triangles].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", normals, centres) > 0)  # facing outwards
    tor = TORUS([1, 3])([24, 48])
    assert tor.mesh.is_watertight
    assert tor.measure == pytest.approx(4 * np.pi ** 2 * 2 * 1, rel=0.01)
    cone = TRUNCONE([1.0, 1.0, 2.0])(n)
    assert cone.measure == pytest.approx(n * 2 * np.sin(np.pi / n) * 2.0)
    assert MAX(3)(cone) == pytest.approx(2.0)


def test_bezier_curve_of_any_degree_interpolates_its_ends():
    pts = [[0, 0], [1, 2], [3, 3], [4, 0], [5, 1]]
    curve = BEZIER(S1)(pts)
    assert curve([0.0]) == pytest.approx([0, 0]) and curve([1.0]) == pytest.approx([5, 1])
    assert curve(0.5) == pytest.approx(curve([0.5]))
    # degree 4 at u = 1/2: Bernstein weights 1, 4, 6, 4, 1 over 16
    w = np.array([1, 4, 6, 4, 1]) / 16
    assert curve([0.5]) == pytest.approx(list(w @ np.array(pts, float)))
    polyline = MAP(curve)(INTERVALS(1)(16))
    assert polyline.dim == 1 and polyline.rn == 2 and polyline.cell_count == 16


def test_bezier_tensor_surface_is_the_bilinear_patch_for_degree_one():
    c0 = BEZIER(S1)([[0, 0, 0], [1, 0, 0]])
    c1 = BEZIER(S1)([[0, 1, 0], [1, 1, 1]])
    patch = BEZIER(S2)([c0, c1])
    u, v = 0.3, 0.8
    assert patch([u, v]) == pytest.approx([u, v, u * v])
    surface = MAP(patch)(INTERVALS(1)(5) * INTERVALS(1)(5))
    x, y, z = surface.vertices.T
    assert np.allclose(z, x * y)


def test_bspline_with_clamped_knots_ends_at_its_end_points():
    ctrl = [[0, 0], [1, 2], [2, -1], [3, 1], [4, 0]]
    curve = BSPLINE(2)([0, 0, 0, 1, 2, 3, 3, 3])(ctrl)
    assert curve([0.0]) == pytest.approx([0, 0]) and curve([3.0]) == pytest.approx([4, 0])
    with pytest.raises(PlasmError, match="knots"):
        BSPLINE(2)([0, 1, 2])(ctrl)


def test_rotational_surface_is_a_surface_of_revolution():
    profile = BEZIER(S1)([[1, 0, 0], [2, 0, 1], [1, 0, 2]])
    surface = MAP(ROTATIONALSURFACE(profile))(INTERVALS(1)(8) * INTERVALS(2 * PI)(24))
    r = np.hypot(surface.vertices[:, 0], surface.vertices[:, 1])
    # on every vertex the radius is the profile's radius at the same height
    u = np.linspace(0, 1, 9)
    prof = np.array([profile([x]) for x in u])
    for radius, height in zip(r, surface.vertices[:, 2]):
        k = np.argmin(np.abs(prof[:, 2] - height))
        assert radius == pytest.approx(prof[k, 0], abs=1e-9)


# ---------------------------------------------------------------- alignments
def test_top_puts_the_second_value_on_the_first_centred():
    base = CUBOID([4, 4, 1])
    block = CUBOID([2, 2, 3])
    tower = TOP([base, block])
    assert isinstance(tower, Hpc) and tower.cell_count == 2
    assert SIZE(3)(tower) == pytest.approx(4.0)
    assert MED(1)(tower) == pytest.approx(2.0) and MED(2)(tower) == pytest.approx(2.0)
    under = BOTTOM([base, block])
    assert MIN(3)(under) == pytest.approx(-3.0)
    row = RIGHT([base, block])
    assert MAX(1)(row) == pytest.approx(6.0) and MIN(3)(row) == pytest.approx(0.0)
    assert MIN(1)(LEFT([base, block])) == pytest.approx(-2.0)
    assert MAX(2)(UP([base, block])) == pytest.approx(6.0)
    stacked = TOP([base, block, block])
    assert SIZE(3)(stacked) == pytest.approx(7.0)


# ---------------------------------------------------------------- booleans
def test_booleans_on_solids():
    a = CUBOID([2, 2, 2])
    b = T([1, 2, 3])([1, 1, 1])(CUBOID([2, 2, 2]))
    assert UNION([a, b]).volume == pytest.approx(15.0)
    assert INTERSECTION([a, b]).volume == pytest.approx(1.0)
    assert DIFFERENCE([a, b]).volume == pytest.approx(7.0)
    with pytest.raises(PlasmError, match="UNION.*2-dimensional"):
        UNION([a, QUOTE([1]) * QUOTE([1])])


# ---------------------------------------------------------------- errors
@pytest.mark.parametrize("call, words", [
    (lambda: CUBOID([1, -2, 3]), ["CUBOID", "side 2", "-2", "positive"]),
    (lambda: QUOTE([1, 0, 2]), ["QUOTE", "length 2 is 0"]),
    (lambda: QUOTE([-1, -2]), ["QUOTE", "only gaps"]),
    (lambda: MAP([S1, S2])(QUOTE([1])), ["MAP", "domain point", "S2", "only 1 element"]),
    (lambda: MAP(lambda p: [p[0], 1 / 0])(QUOTE([1])), ["MAP", "ZeroDivisionError", "point"]),
    (lambda: MAP([S1, S2])(Hpc(np.zeros((0, 2)), (), 2)), ["MAP", "empty", "domain"]),
    (lambda: MAP([S1, lambda p: np.log(p[0] - 1)])(QUOTE([1])), ["MAP", "not finite"]),
    (lambda: PROD([QUOTE([1])]), ["PROD", "at least two"]),
    (lambda: MKPOL([[[0, 0], [1, 0]], [[1, 3]], []]), ["MKPOL", "cell 1", "outside 1..2"]),
    (lambda: CIRCLE(-1), ["CIRCLE", "radius", "> 0"]),
    (lambda: SIZE(4)(CUBOID([1])), ["SIZE", "axis 4"]),
    (lambda: BEZIER(S1)([]), ["BEZIER", "control points"]),
    (lambda: EMBED(2)(CUBOID([1, 1])), ["EMBED", "exceed"]),
])
def test_errors_name_the_operator_and_the_argument(call, words):
    with pytest.raises(PlasmError) as info:
        call()
    text = str(info.value)
    for w in words:
        assert w in text


# ---------------------------------------------------------------- properties

lengths = st.lists(st.floats(0.1, 5).map(lambda x: round(x, 3)) |
                   st.floats(-5, -0.1).map(lambda x: round(x, 3)), min_size=1, max_size=5)


@settings(max_examples=30, deadline=None)
@given(lengths.filter(lambda a: any(x > 0 for x in a)),
       lengths.filter(lambda a: any(x > 0 for x in a)),
       lengths.filter(lambda a: any(x > 0 for x in a)))
def test_product_measure_is_the_product_of_the_factors(a, b, c):
    qa, qb, qc = QUOTE(a), QUOTE(b), QUOTE(c)
    solid = qa * qb * qc
    assert solid.cell_count == qa.cell_count * qb.cell_count * qc.cell_count
    assert solid.measure == pytest.approx(qa.measure * qb.measure * qc.measure)
    assert solid.mesh.volume == pytest.approx(solid.measure)
    assert solid.mesh.is_watertight
    assert SIZE([1, 2, 3])(solid) == pytest.approx([_span(a), _span(b), _span(c)])


def _span(lengths):
    """Extent of a QUOTE: leading and trailing gaps hold no cells."""
    ends = np.cumsum(np.abs(lengths))
    starts = ends - np.abs(lengths)
    solid = np.asarray(lengths) > 0
    return ends[solid].max() - starts[solid].min()


def test_torus_with_radii_swapped_says_which_order_is_valid():
    with pytest.raises(PlasmError, match=r"outer radius 1 must exceed the inner radius 3; give "
                                         r"\[inner, outer\], e.g. TORUS\(\[1, 3\]\)"):
        TORUS([3, 1])
