"""Primitive solids: volumes and areas against formulas, closure, orientation, errors."""

import math

import numpy as np
import pytest

from kinegraph.errors import GeometryError
from kinegraph.geometry import cone, cuboid, cylinder, disc, grid, sphere, torus, truncated_cone


def _face_centres(mesh):
    return mesh.vertices[mesh.triangles].mean(axis=1)


def _no_degenerate(mesh):
    t = mesh.triangles
    assert np.all((t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 2] != t[:, 0]))
    assert mesh.face_areas.min() > 0


def _polygon_area(r, n):
    """Area of the regular n-gon inscribed in a circle of radius r."""
    return 0.5 * n * r * r * math.sin(2 * math.pi / n)


def test_cuboid_volume_bounds_and_orientation():
    box = cuboid((1.0, 2.0, 3.0))
    assert box.vertex_count == 8 and box.triangle_count == 12
    assert box.is_watertight
    assert box.volume == pytest.approx(6.0)
    assert box.area == pytest.approx(2 * (2 + 3 + 6))
    np.testing.assert_allclose(box.bounds, [[0, 0, 0], [1, 2, 3]])
    centred = cuboid(2.0, center=True)
    np.testing.assert_allclose(centred.bounds, [[-1, -1, -1], [1, 1, 1]])
    # every face normal points away from the centre
    out = np.einsum("ij,ij->i", centred.face_normals, _face_centres(centred))
    assert np.all(out > 0)


def test_cylinder_volume_watertight_and_standing_on_z0():
    r, h, n = 1.5, 2.0, 64
    cyl = cylinder(r, h, segments=n)
    assert cyl.is_watertight
    assert cyl.volume == pytest.approx(_polygon_area(r, n) * h, rel=1e-12)
    assert cyl.volume == pytest.approx(math.pi * r * r * h, rel=5e-3)
    np.testing.assert_allclose(cyl.bounds[:, 2], [0.0, h])
    _no_degenerate(cyl)
    c = _face_centres(cyl)
    side = np.abs(cyl.face_normals[:, 2]) < 1e-9
    radial = np.einsum("ij,ij->i", cyl.face_normals[side, :2], c[side, :2])
    assert np.all(radial > 0)
    top = c[:, 2] > h - 1e-9
    bottom = c[:, 2] < 1e-9
    assert np.all(cyl.face_normals[top & ~side, 2] > 0.999)
    assert np.all(cyl.face_normals[bottom & ~side, 2] < -0.999)


def test_open_cylinder_is_an_outward_tube():
    tube = cylinder(1.0, 1.0, segments=16, caps=False)
    assert not tube.is_watertight
    assert tube.triangle_count == 32
    assert tube.area == pytest.approx(16 * 2 * math.sin(math.pi / 16) * 1.0)
    c = _face_centres(tube)
    assert np.all(np.einsum("ij,ij->i", tube.face_normals[:, :2], c[:, :2]) > 0)


def test_cone_and_truncated_cone_volumes():
    r, h, n = 1.0, 3.0, 64
    c = cone(r, h, segments=n)
    assert c.is_watertight
    assert c.volume == pytest.approx(_polygon_area(r, n) * h / 3, rel=1e-12)
    # the apex is one vertex (a fan), not a ring of coincident ones
    assert np.sum(np.all(np.isclose(c.vertices, [0, 0, h]), axis=1)) == 1
    _no_degenerate(c)
    t = cone(2.0, 1.0, top_radius=1.0, segments=n)
    exact = math.pi * 1.0 / 3 * (4 + 1 + 2)
    assert t.is_watertight
    assert t.volume == pytest.approx(exact, rel=5e-3)
    alias = truncated_cone(2.0, 1.0, top_radius=1.0, segments=n)
    np.testing.assert_allclose(alias.vertices, t.vertices)
    inverted = cone(0.0, 1.0, top_radius=1.0, segments=n)
    assert inverted.is_watertight and inverted.volume > 0


def test_sphere_volume_poles_and_outward_normals():
    r = 2.0
    s = sphere(r, segments=64, rings=32)
    assert s.is_watertight
    assert s.volume == pytest.approx(4 / 3 * math.pi * r ** 3, rel=1e-2)
    assert s.volume < 4 / 3 * math.pi * r ** 3          # inscribed
    # 31 rings of 64 vertices plus the two poles
    assert s.vertex_count == 31 * 64 + 2
    _no_degenerate(s)
    out = np.einsum("ij,ij->i", s.face_normals, _face_centres(s))
    assert np.all(out > 0)
    np.testing.assert_allclose(np.linalg.norm(s.vertices, axis=1), r)


def test_torus_volume_and_orientation():
    big, small = 2.0, 0.5
    t = torus(big, small, segments=64, tube_segments=32)
    assert t.is_watertight
    assert t.volume == pytest.approx(2 * math.pi ** 2 * big * small ** 2, rel=1e-2)
    c = _face_centres(t)
    axis_point = big * c[:, :2] / np.linalg.norm(c[:, :2], axis=1, keepdims=True)
    away = c - np.column_stack([axis_point, np.zeros(len(c))])
    assert np.all(np.einsum("ij,ij->i", t.face_normals, away) > 0)


def test_disc_annulus_and_grid_face_up():
    d = disc(1.0, segments=64)
    assert d.area == pytest.approx(_polygon_area(1.0, 64))
    assert np.all(d.face_normals[:, 2] > 0.999)
    a = disc(2.0, segments=64, inner_radius=1.0)
    assert a.area == pytest.approx(_polygon_area(2.0, 64) - _polygon_area(1.0, 64))
    assert np.all(a.face_normals[:, 2] > 0.999)
    g = grid(4.0, 2.0, nx=4, ny=3)
    assert g.vertex_count == 5 * 4 and g.triangle_count == 4 * 3 * 2
    assert g.area == pytest.approx(8.0)
    assert np.all(g.face_normals[:, 2] > 0.999)
    np.testing.assert_allclose(g.bounds, [[-2, -1, 0], [2, 1, 0]])


@pytest.mark.parametrize("build, fragment", [
    (lambda: cuboid((1, -1, 1)), "size y"),
    (lambda: cuboid((1, 2)), "three"),
    (lambda: cylinder(-1.0, 1.0), "radius = -1.0"),
    (lambda: cylinder(1.0, 0.0), "height = 0.0"),
    (lambda: cylinder(1.0, 1.0, segments=2), "segments = 2"),
    (lambda: cylinder(1.0, 1.0, segments=True), "segments = True"),
    (lambda: cone(0.0, 1.0, top_radius=0.0), "both 0"),
    (lambda: cone(1.0, 1.0, top_radius=float("nan")), "top_radius = nan"),
    (lambda: sphere(1.0, rings=1), "rings = 1"),
    (lambda: sphere("big"), "not a number"),
    (lambda: torus(1.0, 1.0), "smaller than major"),
    (lambda: torus(1.0, 0.2, tube_segments=0), "tube_segments = 0"),
    (lambda: disc(1.0, inner_radius=1.0), "inner_radius=1.0"),
    (lambda: grid(1.0, 1.0, nx=0), "nx = 0"),
])
def test_bad_parameters_raise_geometry_error_naming_them(build, fragment):
    with pytest.raises(GeometryError, match=None) as info:
        build()
    assert fragment in str(info.value)


def test_watertight_check_sees_one_flipped_triangle():
    s = sphere(1.0, 16, 8)
    t = s.triangles.copy()
    t[5] = t[5, ::-1]
    assert s.is_watertight
    assert not s.replace(triangles=t).is_watertight
    edges, counts = s.edges_unique_counts
    assert len(edges) == 3 * s.triangle_count // 2 and np.all(counts == 2)
    assert np.all(edges[:, 0] < edges[:, 1])


def test_transformed_normals_are_the_inverse_transpose_even_when_singular():
    s = sphere(1.0, 16, 8)
    m = s.replace(normals=s.vertex_normals)
    rng = np.random.default_rng(4)
    for _ in range(4):
        matrix = np.eye(4)
        matrix[:3, :3] = rng.normal(size=(3, 3))   # both signs of determinant
        expected = m.normals @ np.linalg.inv(matrix[:3, :3])
        expected /= np.linalg.norm(expected, axis=1, keepdims=True)
        np.testing.assert_allclose(m.transformed(matrix).normals, expected, atol=1e-12)
    # a scale keyed to 0 flattens the mesh: no LinAlgError, normals across the plane
    flat = m.transformed(np.diag([1.0, 1.0, 0.0, 1.0]))
    assert np.all(np.isfinite(flat.normals))
    top = s.vertices[:, 2] > 1e-9
    np.testing.assert_allclose(flat.normals[top], np.tile([0, 0, 1.0], (top.sum(), 1)))


def test_cuboid_accepts_a_zero_dimensional_array_as_its_side():
    assert cuboid(np.array(2.0)).volume == pytest.approx(8.0)
