"""The instance table: a node DAG unrolled into the paths from its root.

Evaluation works on this table with whole arrays: local matrices for all instances
at once, then world matrices level by level (one batched matrix product per depth),
which is what lets 10,000 animated nodes evaluate in a few milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinegraph.errors import SceneError
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node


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
    deferred: list = field(default_factory=list)     # Models not built yet (see flatten)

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

    def find(self, name: str):
        """The node called ``name``, or at path ``"a/b/c"`` (from the root, whose name
        may be left out), among these instances; a SceneError names what exists."""
        root = self.paths[0] if self.paths else ""
        if "/" in name:
            full = name if name.split("/")[0] == root else f"{root}/{name}"
            for path, node in zip(self.paths, self.nodes):
                if path == full:
                    return node
            raise SceneError(f"no node at path {name!r} under {root!r}; "
                             f"paths: {', '.join(self.paths[:12])}{' …' if len(self.paths) > 12 else ''}")
        found = {id(n): n for n in self.nodes if n.name == name}
        if not found:
            names = sorted({n.name for n in self.nodes})
            raise SceneError(f"no node named {name!r} under {root!r}; "
                             f"names: {', '.join(names[:20])}{' …' if len(names) > 20 else ''}")
        if len(found) > 1:
            paths = [p for p, n in zip(self.paths, self.nodes) if n.name == name]
            raise SceneError(f"{len(found)} different nodes are named {name!r}; "
                             f"use a path instead: {', '.join(paths[:6])}")
        return next(iter(found.values()))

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


def flatten(root, dof_values=None, material=None, defer_models: bool = False) -> Instances:
    """Unroll the DAG under ``root`` into an :class:`Instances` table.

    ``dof_values`` maps a :class:`Model` (or its name) to a dict of DOF values used to
    build it; Models not mentioned are built at their defaults. With
    ``defer_models`` the Models are not built: each is recorded in
    ``inst.deferred`` and :func:`expand` appends their subtrees later — so the rows
    of everything else stay put from one configuration to the next. A node that is
    its own ancestor raises a :class:`SceneError` naming the loop.
    """
    inst = Instances()
    _Visitor(inst, dof_values or {}, defer_models).visit(root, -1, "", 0, True, material)
    return inst


def expand(prefix: Instances, dof_values=None) -> Instances:
    """``prefix`` (made with ``defer_models=True``) with its Models built for
    ``dof_values`` and their subtrees appended after the prefix rows (parents still
    come before their children, which is all the evaluation needs)."""
    inst = Instances(list(prefix.nodes), list(prefix.paths), list(prefix.parents),
                     list(prefix.depths), list(prefix.visible), list(prefix.materials),
                     list(prefix.models))
    visitor = _Visitor(inst, dof_values or {}, False)
    for model, parent, path, depth, visible, inherited in prefix.deferred:
        # the Model's ancestors are on the path, so a loop through them is reported
        # as flatten reports it
        ancestors, row = [], parent
        while row >= 0:
            ancestors.append(inst.nodes[row])
            row = inst.parents[row]
        visitor.on_path = ancestors[::-1]
        visitor.visit(model, parent, path, depth, visible, inherited)
    return inst


class _Visitor:
    """Depth-first walk appending rows to an Instances table."""

    def __init__(self, inst: Instances, dof_values: dict, defer_models: bool):
        self.inst, self.dof_values, self.defer = inst, dof_values, defer_models
        self.on_path: list = []
        self.models_on_path: list = []  # Models being built above the current item

    def visit(self, item, parent: int, path: str, depth: int, visible: bool, inherited):
        inst, on_path = self.inst, self.on_path
        if isinstance(item, Model):
            if self.defer:
                inst.deferred.append((item, parent, path, depth, visible, inherited))
                return
            if any(item is m for m in self.models_on_path):
                # a new tree at every build: the node check below would never fire
                loop = " → ".join(m.name for m in self.models_on_path[
                    [id(m) for m in self.models_on_path].index(id(item)):])
                raise SceneError(f"model {item.name!r} contains itself ({loop} → {item.name}); "
                                 "a Model must not build a tree holding the same Model")
            values = self.dof_values.get(item, self.dof_values.get(item.name, {}))
            built = item.build(**values)
            inst.models.append((path + "/" + built.name if path else built.name, item, built))
            self.models_on_path.append(item)
            try:
                self.visit(built, parent, path, depth, visible, inherited)
            finally:
                self.models_on_path.pop()
            return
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
            self.visit(child, index, here, depth + 1, vis, mat)
        on_path.pop()
