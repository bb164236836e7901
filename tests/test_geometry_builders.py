"""Builders: revolve, polyhedron, extrude, sweep, parametric surfaces, booleans."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinegraph.errors import GeometryError
from kinegraph.geometry import (
    cuboid,
    cylinder,
    difference,
    extrude,
    intersection,
    parametric_surface,
    polygon_of_triangle,
    polyhedron,
    revolve,
    rotation_minimizing_frames,
    sphere,
    sweep,
    triangulate_polygon,
    union,
)
from kinegraph.geometry.revolve import pappus_moment


def _centres(mesh):
    return mesh.vertices[mesh.triangles].mean(axis=1)


def _no_degenerate(mesh):
    t = mesh.triangles
    assert np.all((t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 2] != t[:, 0]))
    assert mesh.face_areas.min() > 0


# ---------------------------------------------------------------- triangulation
def _tri_areas(points, tris):
    p = np.asarray(points, float)
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                  - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


@pytest.mark.parametrize("reverse", [False, True])
def test_ear_clipping_covers_a_non_convex_star(reverse):
    k = np.arange(10)
    radius = np.where(k % 2, 0.4, 1.0)
    star = np.column_stack([radius * np.cos(k * np.pi / 5), radius * np.sin(k * np.pi / 5)])
    if reverse:
        star = star[::-1]
    tris = triangulate_polygon(star)
    assert tris.shape == (8, 3)
    areas = _tri_areas(star, tris)
    assert np.all(areas > 0)                 # counter-clockwise, none folded
    exact = 10 * 0.5 * 1.0 * 0.4 * math.sin(math.pi / 5)
    assert areas.sum() == pytest.approx(exact)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.2, 1.0), min_size=3, max_size=40), st.booleans())
def test_ear_clipping_any_star_shaped_outline(radii, reverse):
    # a star-shaped polygon (radii at evenly spread angles) is always simple
    n = len(radii)
    angle = 2 * np.pi * np.arange(n) / n
    p = np.column_stack([np.cos(angle), np.sin(angle)]) * np.array(radii)[:, None]
    if reverse:
        p = p[::-1]
    tris = triangulate_polygon(p)
    assert tris.shape == (n - 2, 3)
    areas = _tri_areas(p, tris)
    assert np.all(areas > -1e-12)
    exact = 0.5 * np.sum(np.array(radii) * np.roll(radii, -1)) * np.sin(2 * np.pi / n)
    assert areas.sum() == pytest.approx(exact, rel=1e-9)


def test_ear_clipping_rejects_a_flat_outline():
    with pytest.raises(GeometryError, match="no area"):
        triangulate_polygon([(0, 0), (1, 0), (2, 0)])


# ---------------------------------------------------------------------- revolve
@pytest.mark.parametrize("reverse", [False, True])
def test_revolved_rectangle_volume_and_watertight(reverse):
    r, h = 1.5, 2.0
    profile = [(0, 0), (r, 0), (r, h), (0, h)]
    if reverse:
        profile = profile[::-1]
    m = revolve(profile, segments=64)
    assert m.is_watertight
    assert m.volume == pytest.approx(math.pi * r * r * h, rel=5e-3)
    _no_degenerate(m)
    # each axis point is one vertex closing its disc with a fan
    on_axis = np.linalg.norm(m.vertices[:, :2], axis=1) == 0
    assert on_axis.sum() == 2


def test_revolve_open_vase_faces_outward_whichever_way_drawn():
    vase = [(0.0, 0.0), (1.0, 0.0), (1.3, 0.5), (0.6, 1.5), (0.9, 2.0)]
    for profile in (vase, vase[::-1]):
        m = revolve(profile, segments=32)
        assert not m.is_watertight          # open at the rim
        _no_degenerate(m)
        c, n = _centres(m), m.face_normals
        side = np.abs(n[:, 2]) < 0.99
        # outward: away from the axis on the walls, down on the bottom
        assert np.all(np.einsum("ij,ij->i", n[side, :2], c[side, :2]) > 0)
        assert np.all(n[~side, 2] < 0)


def test_revolve_partial_angle_open_or_capped():
    r, h = 1.0, 1.0
    profile = [(0, 0), (r, 0), (r, h), (0, h)]
    open_half = revolve(profile, segments=32, angle=math.pi)
    assert not open_half.is_watertight
    half = revolve(profile, segments=32, angle=math.pi, caps=True)
    assert half.is_watertight
    sector = 32 * 0.5 * r * r * math.sin(math.pi / 32)       # inscribed half-polygon
    assert half.volume == pytest.approx(sector * h, rel=1e-12)
    # start cap lies in y = 0 and faces −y; end cap (θ = π) also in y = 0, faces −y too
    flat = np.abs(_centres(half)[:, 1]) < 1e-12
    assert np.all(half.face_normals[flat, 1] < -0.999)


def test_revolve_non_convex_profile_with_caps():
    # an L-shaped profile (non-convex), a quarter turn, capped
    profile = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 3), (0, 3)]
    m = revolve(profile, segments=16, angle=math.pi / 2, caps=True)
    assert m.is_watertight
    moment = pappus_moment(np.array(profile, float))
    exact = (math.pi / 2) * moment                 # Pappus, for the smooth solid
    assert 0 < m.volume < exact
    assert m.volume == pytest.approx(exact, rel=2e-2)


def test_revolve_partial_caps_where_the_profile_touches_the_axis_in_the_middle():
    # Two cones meeting at an axis point: the cap outline touches itself there, and
    # a zero-area sliver along the axis used to leave the solid open.
    for profile in ([(1, 0), (0, 1), (1, 2)], [(1, 0), (0, 1), (1, 2), (0, 3), (1, 4)]):
        m = revolve(profile, segments=12, angle=1.0, caps=True)
        assert m.is_watertight
        _no_degenerate(m)
        full = revolve(profile, segments=12, caps=True)
        assert m.volume == pytest.approx(full.volume * 12 * math.sin(1.0 / 12)
                                         / (12 * math.sin(2 * math.pi / 12)), rel=1e-9)
    # a ring touching the axis at several vertices (a comb) is simple: unchanged
    comb = [(2, 0), (2, 3), (1, 3), (0, 2.5), (1, 2), (0, 1.5), (1, 1), (0, 0.5),
            (1, 0.5), (1, 0), (2, 0)]
    m = revolve(comb, segments=12, angle=1.0, caps=True)
    assert m.is_watertight
    _no_degenerate(m)


def test_revolve_caps_close_a_tube_and_closed_loop_is_a_torus():
    tube = revolve([(1.0, 0.0), (1.0, 2.0)], segments=48, caps=True)
    assert tube.is_watertight and tube.volume > 0
    t = np.linspace(0, 2 * math.pi, 33)
    ring = np.column_stack([2 + 0.5 * np.cos(t), 0.5 * np.sin(t)])
    torus_like = revolve(ring, segments=64)
    assert torus_like.is_watertight
    assert torus_like.volume == pytest.approx(2 * math.pi ** 2 * 2 * 0.25, rel=1e-2)
    quarter = revolve(ring[::-1], segments=16, angle=math.pi / 2, caps=True)
    assert quarter.is_watertight
    assert quarter.volume == pytest.approx(torus_like.volume / 4, rel=1e-2)


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(profile=[(0, 0), (1, 0), (-0.5, 1)]), "point 2 (-0.5, 1) has negative radius"),
    (dict(profile=[(1, 0)]), "at least 2"),
    (dict(profile=[(0, 0), (float("nan"), 1)]), "point 1 (nan, 1) is not finite"),
    (dict(profile=[(0, 0), (1, 0)], segments=0), "segments for a full turn = 0"),
    (dict(profile=[(0, 0), (1, 0)], segments=2), "≥ 3"),
    (dict(profile=[(0, 0), (1, 0)], angle=0.0), "angle=0"),
    (dict(profile=[(0, 0), (1, 0)], angle=7.0), "outside (0, 2π]"),
    (dict(profile=[(0, 0), (0, 1)]), "on the axis"),
    (dict(profile=[[0, 0, 0], [1, 0, 0]]), "(radius, height)"),
    (dict(profile=[(1, 1), (1, 1)]), "all its points coincide"),
])
def test_revolve_errors_name_the_problem(kwargs, fragment):
    with pytest.raises(GeometryError) as info:
        revolve(**kwargs)
    assert fragment in str(info.value)


# ------------------------------------------------------------------- polyhedron
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_F = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]


def test_polyhedron_quads_with_colours():
    colours = np.eye(3).tolist() * 2
    m = polyhedron(CUBE_V, CUBE_F, colors=colours)
    assert m.triangle_count == 12
    assert m.is_watertight and m.volume == pytest.approx(1.0)
    owner = polygon_of_triangle(CUBE_F)
    np.testing.assert_array_equal(owner, np.repeat(np.arange(6), 2))
    np.testing.assert_allclose(m.face_colors, np.array(colours)[owner])
    # quads split along their 0–2 diagonal
    np.testing.assert_array_equal(m.triangles[:2], [[0, 3, 2], [0, 2, 1]])


def test_polyhedron_non_convex_quad_splits_inside():
    # a dart whose reflex corner is vertex 1: the 0–2 diagonal would run outside
    v = [(0, 0, 0), (1, 0.5, 0), (2, 0, 0), (1, 2, 0)]
    m = polyhedron(v, [[0, 1, 2, 3]])
    assert np.all(m.face_normals[:, 2] > 0.999)   # both halves face +z, none folded
    assert m.area == pytest.approx(0.5 * 2 * 2 - 0.5 * 2 * 0.5)


def test_polyhedron_ngons_fan_or_ear_clip():
    hexagon = [(math.cos(a), math.sin(a), 0.0) for a in np.arange(6) * math.pi / 3]
    m = polyhedron(hexagon, [list(range(6))], colors=(1, 0, 0))
    assert m.triangle_count == 4
    assert m.area == pytest.approx(3 * math.sqrt(3) / 2)
    np.testing.assert_array_equal(m.triangles[:, 0], 0)     # a fan from vertex 0
    ell = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)]
    lm = polyhedron(ell, [list(range(6))])
    assert lm.area == pytest.approx(3.0)
    assert np.all(lm.face_normals[:, 2] > 0.999)


@pytest.mark.parametrize("vertices, faces, fragment", [
    (CUBE_V, CUBE_F[:3] + [[0, 1, 9]], "face 3 [0, 1, 9]: vertex index 9 is out of range"),
    (CUBE_V, [[0, 1]], "face 0 [0, 1]: has 2 vertices"),
    (CUBE_V, [[0, 1, 2], [0, 1, 2], [2, 3, 3]], "face 2 [2, 3, 3]: vertex 3 repeats"),
    (CUBE_V[:3] + [(float("nan"), 0, 0)], [[0, 1, 2], [1, 2, 3]], "face 1 [1, 2, 3]: vertex 3"),
    (CUBE_V, [[0, 1, -1]], "vertex index -1 is out of range"),
    (CUBE_V, [[0, 1, 2.5]], "not a vertex index"),
])
def test_polyhedron_errors_name_the_face(vertices, faces, fragment):
    with pytest.raises(GeometryError) as info:
        polyhedron(vertices, faces)
    assert fragment in str(info.value)


def test_polyhedron_needs_faces_and_xyz_vertices():
    with pytest.raises(GeometryError, match="no faces"):
        polyhedron(CUBE_V, [])
    with pytest.raises(GeometryError, match=r"\(N, 3\)"):
        polyhedron([(0, 0), (1, 0), (0, 1)], [[0, 1, 2]])


def test_polyhedron_bad_colours():
    with pytest.raises(GeometryError, match="face 1 colour"):
        polyhedron(CUBE_V, CUBE_F[:2], colors=[(0, 0, 0), (2, 0, 0)])
    with pytest.raises(GeometryError, match="one per face"):
        polyhedron(CUBE_V, CUBE_F[:2], colors=[(0, 0, 0)] * 3)
    with pytest.raises(GeometryError, match="face 0 colour = 'rouge' is not a colour name"):
        polyhedron(CUBE_V, CUBE_F[:2], colors=["rouge", "red"])


def test_polyhedron_takes_colour_names_as_material_does():
    named = polyhedron(CUBE_V, CUBE_F[:2], colors=["red", (0, 0, 1)])
    assert named.face_colors is not None
    np.testing.assert_array_equal(named.face_colors[0], (1, 0, 0))
    np.testing.assert_array_equal(named.face_colors[-1], (0, 0, 1))


# ------------------------------------------------------------------------ extrude
ELL = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]


@pytest.mark.parametrize("outline", [ELL, ELL[::-1], ELL + [ELL[0]]])
def test_extrude_non_convex_any_winding(outline):
    m = extrude(outline, 3.0)
    assert m.is_watertight
    assert m.volume == pytest.approx(9.0)
    assert m.area == pytest.approx(2 * 3 + 8 * 3)
    _no_degenerate(m)
    c, n = _centres(m), m.face_normals
    assert np.all(n[c[:, 2] == 3.0, 2] > 0.999) and np.all(n[c[:, 2] == 0.0, 2] < -0.999)


@pytest.mark.parametrize("outline, height, fragment", [
    ([(0, 0), (1, 1), (1, 0), (0, 1)], 1.0, "crosses edge"),
    (ELL, 0.0, "height = 0.0"),
    ([(0, 0), (1, 0)], 1.0, "at least 3"),
    ([(0, 0), (1, 0), (2, 0)], 1.0, "no area"),
    ([(0, 0), (1, float("inf")), (2, 0)], 1.0, "point 1"),
])
def test_extrude_errors(outline, height, fragment):
    with pytest.raises(GeometryError) as info:
        extrude(outline, height)
    assert fragment in str(info.value)


# -------------------------------------------------------------------------- sweep
def _circle(r, n):
    t = 2 * math.pi * np.arange(n) / n
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def test_sweep_straight_path_is_a_prism():
    m = sweep(_circle(0.1, 24), [(0, 0, 0), (0, 1, 1), (0, 2, 2)])
    assert m.is_watertight
    poly = 0.5 * 24 * 0.01 * math.sin(2 * math.pi / 24)
    assert m.volume == pytest.approx(poly * 2 * math.sqrt(2), rel=1e-9)


def test_sweep_closed_path_is_a_watertight_ring():
    def ring(u):
        return np.column_stack([2 * np.cos(2 * np.pi * u), 2 * np.sin(2 * np.pi * u), np.zeros_like(u)])

    m = sweep(_circle(0.25, 32), ring, samples=129)
    assert m.is_watertight
    assert m.volume == pytest.approx(2 * math.pi ** 2 * 2 * 0.25 ** 2, rel=1e-2)


def test_sweep_frames_do_not_twist_along_a_helix():
    a, c = 1.0, 0.3                       # helix radius and rise per radian
    s = np.linspace(0, 4 * math.pi, 801)
    pts = np.column_stack([a * np.cos(s), a * np.sin(s), c * s])
    t, r, b = rotation_minimizing_frames(pts)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t, r), 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(np.cross(t, r) - b, axis=1), 0, atol=1e-12)
    # rotation about the tangent from one frame to the next (the antisymmetric part
    # of the frame change, free of the tangent's own turning); Frenet frames turn by
    # torsion × step, rotation-minimizing frames by (almost) nothing
    spin = 0.5 * np.abs(np.einsum("ij,ij->i", r[1:], b[:-1])
                        - np.einsum("ij,ij->i", b[1:], r[:-1]))
    step = math.hypot(a, c) * (s[1] - s[0])
    torsion = c / (a * a + c * c)
    assert spin.max() < 1e-3 * torsion * step
    tube = sweep(_circle(0.05, 12), pts)
    assert tube.is_watertight and tube.volume > 0


def test_sweep_open_profile_and_errors():
    ribbon = sweep([(-0.5, 0), (0.5, 0)], [(0, 0, 0), (1, 0, 0), (2, 1, 0)],
                   closed_profile=False)
    assert not ribbon.is_watertight and ribbon.triangle_count == 4
    with pytest.raises(GeometryError, match="returned shape"):
        sweep(_circle(0.1, 8), lambda u: np.zeros((len(u), 2)))
    with pytest.raises(GeometryError, match="at least 2"):
        sweep(_circle(0.1, 8), [(0, 0, 0)])
    with pytest.raises(GeometryError, match="samples=1"):
        sweep(_circle(0.1, 8), lambda u: np.zeros((len(u), 3)), samples=1)
    with pytest.raises(GeometryError, match="parallel"):
        sweep(_circle(0.1, 8), [(0, 0, 0), (0, 0, 1)], up=(0, 0, 1))


# -------------------------------------------------------------- parametric surface
def _unit_sphere(u, v):
    return np.cos(u) * np.cos(v), np.sin(u) * np.cos(v), np.sin(v)


@pytest.mark.parametrize("v", [(-math.pi / 2, math.pi / 2, 33), (math.pi / 2, -math.pi / 2, 33)])
def test_parametric_sphere_is_watertight_and_outward(v):
    m = parametric_surface(_unit_sphere, (0, 2 * math.pi, 65), v)
    assert m.is_watertight
    assert m.volume == pytest.approx(4 / 3 * math.pi, rel=1e-2)
    _no_degenerate(m)
    assert m.vertex_count == 64 * 31 + 2


def test_parametric_torus_stacked_output():
    def torus(u, v):
        return np.stack([(2 + 0.5 * np.cos(v)) * np.cos(u), (2 + 0.5 * np.cos(v)) * np.sin(u),
                         0.5 * np.sin(v)], axis=-1)
    m = parametric_surface(torus, np.linspace(0, 2 * math.pi, 65),
                           np.linspace(0, 2 * math.pi, 33))
    assert m.is_watertight and m.vertex_count == 64 * 32
    assert m.volume == pytest.approx(2 * math.pi ** 2 * 2 * 0.25, rel=1e-2)


def test_parametric_open_patch_orientation_and_broadcast():
    m = parametric_surface(lambda u, v: (u, v, 0.0), (0, 2, 3), (0, 1, 4))
    assert m.triangle_count == 2 * 3 * 2
    assert m.area == pytest.approx(2.0)
    assert np.all(m.face_normals[:, 2] > 0.999)     # ∂/∂u × ∂/∂v = x × y = +z


@pytest.mark.parametrize("f, u, fragment", [
    (_unit_sphere, [0.0], "u domain has 1 value"),
    (_unit_sphere, [], "u domain has 0 value"),
    (lambda u, v: (u, v), (0, 1, 3), "returned 2 arrays"),
    (lambda u, v: np.zeros((2, 2)), (0, 1, 3), "returned shape (2, 2)"),
    (lambda u, v: (u, v, np.zeros(7)), (0, 1, 3), "shapes"),
    (lambda u, v: (u, v, np.where(u > 0.4, np.nan, 0.0)), (0, 1, 3), "f(u=0.5, v=0)"),
    (lambda u, v: (u, v, 1 / 0), (0, 1, 3), "ZeroDivisionError"),
    (_unit_sphere, (0, 1, 1), "count 1"),
])
def test_parametric_errors(f, u, fragment):
    with pytest.raises(GeometryError) as info:
        parametric_surface(f, u, (0, 1, 3))
    assert fragment in str(info.value)


# ------------------------------------------------------------------------ booleans
def test_booleans_of_overlapping_boxes_are_exact():
    a = cuboid(2.0).with_color((1, 0, 0))
    b = cuboid(2.0).translated((1, 1, 1)).with_color((0, 0, 1))
    u, d, i = union(a, b), difference(a, b), intersection(a, b)
    for m, volume in ((u, 15.0), (d, 7.0), (i, 1.0)):
        assert m.is_watertight
        assert m.volume == pytest.approx(volume, rel=1e-9)
    # the faces of the cut that come from b keep b's colour
    c = _centres(d)
    inner = np.any(np.isclose(c, 1.0), axis=1) & np.all(c > 1.0 - 1e-9, axis=1)
    assert inner.any()
    np.testing.assert_allclose(d.face_colors[inner], [[0, 0, 1]] * int(inner.sum()))
    outer = np.any(np.isclose(c, 0.0), axis=1)
    np.testing.assert_allclose(d.face_colors[outer], [[1, 0, 0]] * int(outer.sum()))


def test_boolean_of_several_and_of_curved_solids():
    drilled = difference(cuboid(2.0, center=True),
                         cylinder(0.5, 4.0, segments=32).translated((0, 0, -2)))
    hole = 0.5 * 32 * 0.25 * math.sin(2 * math.pi / 32) * 2.0
    assert drilled.is_watertight
    assert drilled.volume == pytest.approx(8.0 - hole, rel=1e-9)
    assert drilled.face_colors is None
    lens = intersection(sphere(1.0, 32, 16), sphere(1.0, 32, 16).translated((1, 0, 0)))
    assert lens.is_watertight and 0 < lens.volume < 4 / 3 * math.pi
    assert union(sphere(1.0), sphere(1.0).translated((5, 0, 0))).volume == pytest.approx(
        2 * sphere(1.0).volume)


def test_booleans_reject_open_meshes_by_name():
    tube = cylinder(1.0, 1.0, caps=False, name="pipe")
    with pytest.raises(GeometryError) as info:
        union(cuboid(1.0), tube)
    message = str(info.value)
    assert "'pipe'" in message and "watertight" in message and "argument 1" in message
    with pytest.raises(GeometryError, match="at least 2"):
        difference(cuboid(1.0))
    with pytest.raises(GeometryError, match="not a Mesh"):
        intersection(cuboid(1.0), "box")


def test_closed_path_frames_meet_at_the_seam():
    u = np.linspace(0, 1, 400, endpoint=False)
    knot = np.column_stack([np.sin(2 * np.pi * u) + 2 * np.sin(4 * np.pi * u),
                            np.cos(2 * np.pi * u) - 2 * np.cos(4 * np.pi * u),
                            -np.sin(6 * np.pi * u)])
    t, r, b = rotation_minimizing_frames(knot, closed=True)
    nxt = np.roll(np.arange(len(u)), -1)
    spin = 0.5 * np.abs(np.einsum("ij,ij->i", r[nxt], b) - np.einsum("ij,ij->i", b[nxt], r))
    # the leftover twist is spread evenly: the seam step is no worse than the others
    assert spin[-1] < 2 * np.median(spin) + 1e-9
    assert spin.max() < 0.05
