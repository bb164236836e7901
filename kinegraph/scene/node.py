"""Scene nodes: a named transform with optional geometry, material and children.

Nodes form a directed acyclic graph, not only a tree: one node may be a child of
several parents (PLaSM's structure networks, Puppet Theater's atom shared by several
comps). Each distinct path from the root is a separate *instance* with its own world
transform and its own draw item; the path string ``"root/arm/rod1"`` names it.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from kinegraph.errors import SceneError
from kinegraph.scene.transform import decompose, trs_matrix


def _array(value, shape, what, node_name):
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.shape != shape or not np.all(np.isfinite(a)):
        raise SceneError(f"node {node_name!r} {what} = {value!r}: expected {shape[0]} finite numbers")
    return a


class Node:
    """A named transform in the scene graph.

    Parameters
    ----------
    name : label; paths are made of names joined by "/" (so names must not contain "/").
    mesh : optional :class:`kinegraph.geometry.Mesh` drawn with this node's world matrix.
    material : optional :class:`Material`; children without one inherit it.
    children : nodes (or :class:`Model` instances) under this one.
    translation : (x, y, z) in scene units.
    rotation : unit quaternion (w, x, y, z).
    scale : (sx, sy, sz) factors.
    matrix : explicit 4×4 local matrix; when given it replaces T · R · S.
    visible : False hides this node and everything under it.
    """

    def __init__(self, name: str = "node", mesh=None, material=None, children=(), *,
                 translation=(0.0, 0.0, 0.0), rotation=(1.0, 0.0, 0.0, 0.0),
                 scale=(1.0, 1.0, 1.0), matrix=None, visible: bool = True):
        if not isinstance(name, str) or not name or "/" in name:
            raise SceneError(f"node name {name!r}: expected a non-empty string without '/'")
        self.name = name
        self.mesh = mesh
        self.material = material
        self.children: list = []
        self.visible = bool(visible)
        self.translation = _array(translation, (3,), "translation", name)
        q = _array(rotation, (4,), "rotation", name)
        norm = np.linalg.norm(q)
        if norm == 0:
            raise SceneError(f"node {name!r} rotation = {rotation!r}: a quaternion must not be zero")
        self.rotation = q / norm
        self.scale = _array(scale, (3,), "scale", name)
        self.matrix = None
        if matrix is not None:
            m = np.asarray(matrix, dtype=np.float64)
            if m.shape != (4, 4) or not np.all(np.isfinite(m)):
                raise SceneError(f"node {name!r} matrix: expected a finite 4×4 matrix, got shape {m.shape}")
            self.matrix = m
        self.add(*children)

    def __repr__(self) -> str:
        extra = f", mesh={self.mesh!r}" if self.mesh is not None else ""
        return f"Node({self.name!r}{extra}, {len(self.children)} children)"

    def add(self, *children) -> "Node":
        """Append children (Nodes or Models); returns self so calls can chain."""
        from kinegraph.scene.model import Model

        for child in children:
            if not isinstance(child, (Node, Model)):
                raise SceneError(f"node {self.name!r}: child {child!r} is a {type(child).__name__}; "
                                 "expected a Node or a Model")
            self.children.append(child)
        return self

    @property
    def local_matrix(self) -> np.ndarray:
        """The 4×4 local transform (explicit matrix, or T · R · S)."""
        if self.matrix is not None:
            return self.matrix
        return trs_matrix(self.translation, self.rotation, self.scale)

    def trs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(translation, rotation quaternion, scale) of the local transform."""
        if self.matrix is not None:
            return decompose(self.matrix)
        return self.translation, self.rotation, self.scale

    # -------------------------------------------------------------- traversal
    def walk(self, parent_matrix=None) -> Iterator[tuple[str, "Node", np.ndarray]]:
        """Every instance under this node: (path, node, world matrix), depth first.

        Models met on the way are built at their default configuration.
        """
        from kinegraph.scene.flatten import flatten

        inst = flatten(self)
        world = inst.world_matrices(inst.local_matrices(), parent_matrix)
        for i, node in enumerate(inst.nodes):
            yield inst.paths[i], node, world[i]

    def find(self, name: str) -> "Node":
        """The node called ``name`` (or at path ``"a/b/c"`` below this node)."""
        from kinegraph.scene.flatten import flatten

        return flatten(self).find(name)
