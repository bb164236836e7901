"""The one (u, v) grid triangulation: masked ids, winding, wrap, order."""

import numpy as np

from kinegraph.geometry import grid_triangles, sphere
from kinegraph.geometry.surface_grid import grid_index


def test_quads_with_a_missing_corner_are_left_out_and_winding_follows_du_cross_dv():
    ids = np.arange(12).reshape(3, 4)
    ids[1, 2] = -1                         # four quads touch this point
    tris = grid_triangles(ids)
    assert tris.dtype == np.int64 and len(tris) == 2 * (2 * 3 - 4)
    assert -1 not in tris
    u, v = np.meshgrid(np.arange(3.0), np.arange(4.0), indexing="ij")
    pts = np.stack([u, v, np.zeros_like(u)], -1).reshape(-1, 3)
    a, b, c = (pts[tris[:, k]] for k in range(3))
    assert np.all(np.cross(b - a, c - a)[:, 2] > 0)     # ∂/∂u × ∂/∂v = +z


def test_paired_and_split_orders_hold_the_same_triangles():
    ids = np.arange(20).reshape(4, 5)
    ids[2, 0] = -1
    paired, split = grid_triangles(ids), grid_triangles(ids, paired=False)
    n = len(split) // 2
    assert np.array_equal(paired[0::2], split[:n]) and np.array_equal(paired[1::2], split[n:])
    assert np.array_equal(paired[0], [0, 5, 6]) and np.array_equal(paired[1], [0, 6, 1])


def test_closed_directions_wrap_onto_the_first_row_and_column():
    ids = np.arange(12).reshape(3, 4)
    assert len(grid_triangles(ids, closed_v=True)) == 2 * 2 * 4
    both = grid_triangles(ids, closed_u=True, closed_v=True)
    assert len(both) == 2 * 3 * 4
    # every edge of a torus-like grid is shared by exactly two triangles
    edges = np.sort(np.concatenate([both[:, [0, 1]], both[:, [1, 2]], both[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    assert len(grid_triangles(np.arange(4).reshape(1, 4))) == 0


def test_grid_index_drops_the_triangles_a_pole_collapses():
    mesh = sphere(1.0, 8, 4)
    assert mesh.is_watertight
    theta, phi = np.meshgrid(np.linspace(0, np.pi, 5), np.arange(8) * np.pi / 4, indexing="ij")
    pts = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    index, tris = grid_index(pts, closed_u=False, closed_v=True)
    assert len(set(index[0])) == 1 and len(set(index[-1])) == 1
    assert len(tris) == 2 * 4 * 8 - 2 * 8          # one triangle of each pole quad goes
    assert np.all((tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2])
                  & (tris[:, 2] != tris[:, 0]))
