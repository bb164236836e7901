"""The instance table: a node DAG unrolled into the paths from its root.

Evaluation works on this table with whole arrays: local matrices for all instances
at once, then world matrices level by level (one batched matrix product per depth),
which is what lets 10,000 animated nodes evaluate in a few milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinegraph.errors import SceneError


@dataclass
class Instances:
    """Parallel lists/arrays, one entry per instance (path) of the DAG, depth first."""

    nodes: list = field(default_factory=list)
    paths: list = field(default_factory=list)
    parents: list = field(default_factory=list)      # instance index of the parent, −1 at the root
    depths: list = field(default_factory=list)
    visible: list = field(default_factory=list)      # False when the node or an ancestor is hidden
    materials: list = field(default_factory=list)    # effective material (inherited)
    models: list = field(default_factory=list)       # (path, Model, Node built) for each Model met

    def __post_init__(self):
        self._levels = None

    def __len__(self) -> int:
        return len(self.nodes)

    @property
    def levels(self) -> list[np.ndarray]:
        """Instance indices grouped by depth (the root level first)."""
        if self._levels is None:
            depths = np.asarray(self.depths, dtype=np.int64)
            self._levels = [np.flatnonzero(depths == d) for d in range(int(depths.max()) + 1)] \
                if len(depths) else []
            self._parents = np.asarray(self.parents, dtype=np.int64)
        return self._levels

    def local_matrices(self) -> np.ndarray:
        """(K, 4, 4) rest local matrices of every instance."""
        out = np.empty((len(self.nodes), 4, 4))
        cache: dict[int, np.ndarray] = {}
        for i, node in enumerate(self.nodes):
            m = cache.get(id(node))
            if m is None:
                m = cache[id(node)] = node.local_matrix
            out[i] = m
        return out

    def world_matrices(self, local: np.ndarray, parent_matrix=None) -> np.ndarray:
        """(K, 4, 4) world matrices from local ones, one batched product per depth."""
        world = np.array(local, dtype=np.float64, copy=True)
        levels = self.levels
        if not levels:
            return world
        if parent_matrix is not None:
            world[levels[0]] = np.asarray(parent_matrix) @ world[levels[0]]
        for level in levels[1:]:
            world[level] = world[self._parents[level]] @ local[level]
        return world


def flatten(root, dof_values=None, material=None) -> Instances:
    """Unroll the DAG under ``root`` into an :class:`Instances` table.

    ``dof_values`` maps a :class:`Model` (or its name) to a dict of DOF values used to
    build it; Models not mentioned are built at their defaults. A node that is its own
    ancestor raises a :class:`SceneError` naming the loop.
    """
    from kinegraph.scene.model import Model
    from kinegraph.scene.node import Node

    dof_values = dof_values or {}
    inst = Instances()
    on_path: list = []

    def visit(item, parent: int, path: str, depth: int, visible: bool, inherited):
        if isinstance(item, Model):
            values = dof_values.get(item, dof_values.get(item.name, {}))
            built = item.build(**values)
            inst.models.append((path + "/" + built.name if path else built.name, item, built))
            item = built
        if not isinstance(item, Node):
            raise SceneError(f"{path or 'scene'}: {item!r} is a {type(item).__name__}; expected a Node")
        if any(item is n for n in on_path):
            loop = " → ".join(n.name for n in on_path[[id(n) for n in on_path].index(id(item)):])
            raise SceneError(f"node {item.name!r} is its own ancestor ({loop} → {item.name}); "
                             "the scene graph must not loop")
        here = f"{path}/{item.name}" if path else item.name
        index = len(inst.nodes)
        mat = item.material if item.material is not None else inherited
        vis = visible and item.visible
        inst.nodes.append(item)
        inst.paths.append(here)
        inst.parents.append(parent)
        inst.depths.append(depth)
        inst.visible.append(vis)
        inst.materials.append(mat)
        on_path.append(item)
        for child in item.children:
            visit(child, index, here, depth + 1, vis, mat)
        on_path.pop()

    visit(root, -1, "", 0, True, material)
    return inst
