"""Natural texture coordinates from the builders (uvs=True)."""

import math

import numpy as np
import pytest

import kinegraph as kg
from kinegraph.errors import GeometryError

VASE = [(0, 0), (1, 0), (0.6, 1), (0.8, 2), (0, 2)]


def sphere_f(u, v):
    return np.cos(u) * np.cos(v), np.sin(u) * np.cos(v), np.sin(v)


BUILDERS = {
    "cuboid": lambda uvs: kg.cuboid((1, 2, 3), uvs=uvs),
    "sphere": lambda uvs: kg.sphere(segments=12, rings=6, uvs=uvs),
    "cylinder": lambda uvs: kg.cylinder(segments=10, uvs=uvs),
    "cone": lambda uvs: kg.cone(segments=10, uvs=uvs),
    "truncated_cone": lambda uvs: kg.truncated_cone(segments=10, uvs=uvs),
    "torus": lambda uvs: kg.torus(segments=12, tube_segments=8, uvs=uvs),
    "disc": lambda uvs: kg.disc(segments=12, uvs=uvs),
    "annulus": lambda uvs: kg.disc(segments=12, inner_radius=0.5, uvs=uvs),
    "grid": lambda uvs: kg.grid(2, 3, 4, 5, uvs=uvs),
    "revolve": lambda uvs: kg.revolve(VASE, segments=12, uvs=uvs),
    "revolve_partial": lambda uvs: kg.revolve(VASE, segments=6, angle=2, caps=True, uvs=uvs),
    "revolve_loop": lambda uvs: kg.revolve([(1, 0), (2, 0), (2, 1), (1, 1), (1, 0)], segments=8,
                                           uvs=uvs),
    "extrude": lambda uvs: kg.extrude([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], 2, uvs=uvs),
    "sweep": lambda uvs: kg.sweep([(0.3, 0), (0, 0.3), (-0.3, 0), (0, -0.3)],
                                  [(0, 0, 0), (1, 0, 0), (2, 1, 0), (2, 2, 1)], uvs=uvs),
    "sweep_ring": lambda uvs: kg.sweep([(0.2, 0), (0, 0.2), (-0.2, 0), (0, -0.2)],
                                       lambda t: np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t),
                                                           0 * t], 1), samples=17, uvs=uvs),
    "parametric": lambda uvs: kg.parametric_surface(sphere_f, (0, 2 * math.pi, 13),
                                                    (-math.pi / 2, math.pi / 2, 7), uvs=uvs),
}


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_uvs_span_the_unit_square_and_leave_the_shape_alone(name):
    plain, textured = BUILDERS[name](False), BUILDERS[name](True)
    assert plain.uvs is None and textured.has_uvs
    uv = textured.uvs
    assert np.allclose(uv.min(axis=0), 0) and np.allclose(uv.max(axis=0), 1)
    # the same surface: same triangles in space, same orientation
    assert textured.triangle_count == plain.triangle_count
    assert textured.area == pytest.approx(plain.area, rel=1e-12)
    assert textured.volume == pytest.approx(plain.volume, rel=1e-12, abs=1e-12)
    assert np.allclose(textured.bounds, plain.bounds)
    # welding by position alone closes the seams again where the plain mesh is closed
    if plain.is_watertight:
        assert textured.replace(uvs=None).welded(1e-9).is_watertight


def test_full_turn_seam_has_u_0_and_u_1():
    m = kg.revolve(VASE, segments=12, uvs=True)
    seam = np.flatnonzero((np.abs(m.vertices[:, 1]) < 1e-12) & (m.vertices[:, 0] > 1e-9))
    us = sorted(set(np.round(m.uvs[seam, 0], 9)))
    assert us == [0.0, 1.0]
    # v is the arc length along the profile: (1, 0) is 1 of the 1 + √1.16 + √1.04 + 0.8
    total = 1 + math.hypot(0.4, 1) + math.hypot(0.2, 1) + 0.8
    k = int(np.flatnonzero(np.all(np.abs(m.vertices - (1, 0, 0)) < 1e-12, axis=1))[0])
    assert m.uvs[k, 1] == pytest.approx(1 / total)
    # a quarter turn round: u = 0.25
    k = int(np.flatnonzero(np.all(np.abs(m.vertices - (0, 1, 0)) < 1e-9, axis=1))[0])
    assert m.uvs[k] == pytest.approx((0.25, 1 / total))


def test_poles_get_one_vertex_per_fan_triangle_at_mid_u():
    m = kg.sphere(segments=4, rings=2, uvs=True)
    south = np.flatnonzero(m.vertices[:, 2] < -0.999)
    assert sorted(np.round(m.uvs[south, 0], 9)) == [0.125, 0.375, 0.625, 0.875]
    assert np.all(m.uvs[south, 1] == 0)
    assert m.uvs[np.flatnonzero(m.vertices[:, 2] > 0.999), 1].tolist() == [1.0] * 4


def test_known_vertices_per_builder():
    def uv_at(mesh, point):
        hits = np.flatnonzero(np.all(np.abs(mesh.vertices - point) < 1e-9, axis=1))
        return {tuple(np.round(mesh.uvs[k], 9)) for k in hits}

    # each cuboid corner is three vertices, one per face; the faces' quads start at
    # the corner nearest the origin, so (0, 0, 0) is (0, 0) on all three and (1, 1, 1) is (1, 1)
    box = kg.cuboid(uvs=True)
    assert box.vertex_count == 24
    assert uv_at(box, (0, 0, 0)) == {(0.0, 0.0)} and uv_at(box, (1, 1, 1)) == {(1.0, 1.0)}
    assert uv_at(box, (1, 0, 0)) == {(0.0, 0.0), (0.0, 1.0), (1.0, 0.0)}
    assert uv_at(kg.grid(2, 4, uvs=True), (1, -2, 0)) == {(1.0, 0.0)}
    assert uv_at(kg.disc(2, segments=4, uvs=True), (0, 2, 0)) == {(0.5, 1.0)}
    assert uv_at(kg.cylinder(1, 3, segments=4, uvs=True), (1, 0, 3)) == {(0.0, 4 / 5), (1.0, 4 / 5)}
    assert uv_at(kg.torus(2, 0.5, segments=4, tube_segments=4, uvs=True), (0, 2.5, 0)) == \
        {(0.25, 0.0), (0.25, 1.0)}
    ext = kg.extrude([(0, 0), (2, 0), (2, 2), (0, 2)], 4, uvs=True)
    assert uv_at(ext, (2, 0, 4)) == {(0.25, 1.0), (1.0, 0.0)}     # side, then bottom-right of the cap box
    assert uv_at(ext, (0, 2, 0)) == {(0.75, 0.0), (0.0, 1.0)}
    surf = kg.parametric_surface(lambda u, v: (u, v, u * v), (0, 2, 3), (0, 1, 5), uvs=True)
    assert uv_at(surf, (1, 0.25, 0.25)) == {(0.5, 0.25)}


def test_uvs_flag_is_checked():
    with pytest.raises(GeometryError, match="sphere|revolve: uvs = 'yes': expected True or False"):
        kg.sphere(uvs="yes")
    with pytest.raises(GeometryError, match="cuboid: uvs = 2"):
        kg.cuboid(uvs=2)
