"""The CPU backend draws the same bytes on every run and for any thread count."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from render_scenes import golden_frame

from kinegraph.render import Renderer, render


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong", "hidden-line"])
def test_same_bytes_for_one_and_two_threads(shading):
    frame = golden_frame()
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = render(frame, size=(160, 120), shading=shading, backend="cpu")
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = render(frame, size=(160, 120), shading=shading, backend="cpu")
    finally:
        numba.set_num_threads(before)
    assert one.tobytes() == two.tobytes()


def test_renderer_repeats_itself_and_keeps_meshes():
    frame = golden_frame()
    r = Renderer((120, 90), shading="phong", backend="cpu")
    assert r.backend == "cpu"
    first = r.render(frame)
    cached = len(r._backend.meshes)
    again = r.render(frame)
    assert first.tobytes() == again.tobytes()
    assert len(r._backend.meshes) == cached == len(frame.meshes)
    # a different size reuses the same meshes and gives another picture size
    assert Renderer((60, 45), backend="cpu").render(frame).shape == (45, 60, 3)


def test_moving_an_object_changes_only_where_it_moves():
    frame = golden_frame()
    moved = golden_frame()
    moved.matrices = frame.matrices.copy()
    moved.matrices[1][0, 3] += 0.3      # the cube slides along x
    a = render(frame, size=(96, 72), backend="cpu")
    b = render(moved, size=(96, 72), backend="cpu")
    changed = np.any(a != b, axis=-1)
    assert 0 < changed.sum() < 0.25 * changed.size


def test_mesh_cache_lets_go_of_old_meshes():
    from render_scenes import uv_sphere

    from kinegraph.render.prepare import MeshCache

    cache = MeshCache(capacity=3, max_vertices=10_000)
    meshes = [uv_sphere(1.0, 24, 12) for _ in range(5)]     # 266 vertices each
    for m in meshes:
        cache.get(m)
    assert len(cache) == 3 and len(cache.evicted) == 2
    assert cache.get(meshes[-1]) is cache.get(meshes[-1])
    big = MeshCache(capacity=100, max_vertices=600)
    for m in meshes:
        big.get(m)
    assert len(big) == 2                 # 2 × 266 ≤ 600 < 3 × 266
