"""The scene at one time: what renderers, the onion skin and exporters read.

A :class:`Frame` is a snapshot made by :meth:`Animation.evaluate`: parallel sequences
describing every drawn instance (path, world matrix, mesh, material, node), plus the
world matrix of every instance drawn or not, the camera, the lights and the
background. Nothing in a frame refers back to the animation's caches.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinegraph.errors import AnimationError
from kinegraph.scene.material import Material
from kinegraph.scene.node import Node


@dataclass(frozen=True, eq=False)
class DrawItem:
    """One thing to draw: a mesh placed by a world matrix (4×4), with its material."""

    path: str
    matrix: np.ndarray
    mesh: Any
    material: Material
    node: Node


@dataclass(eq=False, repr=False)
class Frame:
    """The scene at one time, flattened for renderers and exporters.

    ``time`` (s), ``index`` (frame number or None), ``camera``, ``lights`` (tuple),
    ``background`` (RGB, or a (top, bottom) pair for a vertical gradient), and for
    the draw list parallel sequences ``paths``, ``matrices`` (K×4×4), ``meshes``,
    ``materials``, ``nodes``; :attr:`items` gives them as :class:`DrawItem` s.
    ``instance_paths`` and ``world_matrices`` cover every instance, drawn or not
    (they default to the draw list).
    """

    time: float
    index: int | None
    paths: Sequence[str]
    matrices: np.ndarray
    meshes: Sequence
    materials: Sequence
    nodes: Sequence
    camera: Any
    lights: tuple
    background: Any
    instance_paths: Sequence[str] | None = None
    world_matrices: np.ndarray | None = None
    _lookup: tuple | None = field(default=None, init=False)  # (path → row, name → rows)

    def __post_init__(self):
        self.time = float(self.time)
        self.lights = tuple(self.lights)
        if self.instance_paths is None:
            self.instance_paths = list(self.paths)
        if self.world_matrices is None:
            self.world_matrices = self.matrices

    def __len__(self) -> int:
        return len(self.paths)

    def __repr__(self) -> str:
        return f"Frame(t={self.time:g}, {len(self.paths)} items, {self.triangle_count} triangles)"

    @property
    def items(self) -> tuple[DrawItem, ...]:
        return tuple(DrawItem(p, m, mesh, mat, n) for p, m, mesh, mat, n in
                     zip(self.paths, self.matrices, self.meshes, self.materials, self.nodes))

    @property
    def triangle_count(self) -> int:
        return int(sum(m.triangle_count for m in self.meshes))

    def world(self, path: str) -> np.ndarray:
        """World matrix of any instance (drawn or not) by its path, or by a bare node
        name when only one instance has it."""
        if self._lookup is None:
            index = {p: i for i, p in enumerate(self.instance_paths)}
            names: dict[str, list[int]] = {}
            for p, i in index.items():
                names.setdefault(p.rsplit("/", 1)[-1], []).append(i)
            self._lookup = (index, names)
        index, names = self._lookup
        i = index.get(path)
        if i is None:
            hits = names.get(path, [])
            if len(hits) != 1 and "/" in path:  # a path relative to the root
                hits = [k for p, k in index.items() if p.endswith("/" + path)]
            if len(hits) != 1:
                shown = [self.instance_paths[k] for k in hits] or self.instance_paths
                raise AnimationError(f"frame has no single instance {path!r} ({len(hits)} match); "
                                     f"paths: {', '.join(shown[:10])}")
            i = hits[0]
        return self.world_matrices[i]

    def position(self, path: str) -> np.ndarray:
        """World position (x, y, z) of an instance's origin."""
        return self.world(path)[:3, 3].copy()

    def sample_points(self, per_mesh: int = 2000, paths=None) -> np.ndarray:
        """Up to ``per_mesh`` vertices of every drawn mesh, in world space (N×3):
        enough to frame the picture tightly without touching every vertex. ``paths``:
        only the items at or below these instance paths (None: all)."""
        out = []
        for path, m, mesh in zip(self.paths, self.matrices, self.meshes):
            if paths is not None and not any(path == p or path.startswith(p + "/") for p in paths):
                continue
            v = mesh.vertices
            if len(v) > per_mesh:
                v = v[:: int(np.ceil(len(v) / per_mesh))]
            if len(v):
                out.append(v @ m[:3, :3].T + m[:3, 3])
        return np.concatenate(out) if out else np.zeros((0, 3))

    def bounds(self) -> np.ndarray:
        """(2, 3) world-space bounding box of everything drawn."""
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for m, mesh in zip(self.matrices, self.meshes):
            if mesh.vertex_count == 0:
                continue
            corners = np.array(np.meshgrid(*mesh.bounds.T)).reshape(3, -1).T
            world = corners @ m[:3, :3].T + m[:3, 3]
            lo, hi = np.minimum(lo, world.min(0)), np.maximum(hi, world.max(0))
        if not np.all(np.isfinite(lo)):
            return np.zeros((2, 3))
        return np.stack([lo, hi])


# Farther out than this (scene units), float64 cannot place a unit-sized part and a
# camera framing it apart: the automatic camera refuses rather than fail obscurely.
FRAMABLE_EXTENT = 1e12


def check_framable(frame: Frame) -> None:
    """An AnimationError naming the outermost node whose world position is not finite
    or lies beyond ±FRAMABLE_EXTENT, for the automatic camera."""
    bad = [(path, m) for path, m in zip(frame.instance_paths, frame.world_matrices, strict=True)
           if not np.all(np.isfinite(m)) or np.abs(m[:3, 3]).max() > FRAMABLE_EXTENT]
    if bad:
        path, m = min(bad, key=lambda item: item[0].count("/"))
        where = ", ".join(f"{v:.3g}" for v in m[:3, 3])
        raise AnimationError(f"node {path!r} reaches ({where}): too far out to frame; its "
                             f"translation (or a parent's) must keep it within "
                             f"±{FRAMABLE_EXTENT:g} scene units")
