"""Scene nodes: a named transform with optional geometry, material and children.

Nodes form a directed acyclic graph, not only a tree: one node may be a child of
several parents (PLaSM's structure networks, Puppet Theater's atom shared by several
comps). Each distinct path from the root is a separate *instance* with its own world
transform and its own draw item; the path string ``"root/arm/rod1"`` names it.
:func:`flatten` unrolls the DAG into the instance table (:class:`Instances`) that
evaluation works on with whole arrays: local matrices for all instances at once,
then world matrices level by level (one batched matrix product per depth), which is
what lets 10,000 animated nodes evaluate in a few milliseconds.

Nodes are mutable; every setter (and :meth:`Node.add` / :meth:`Node.remove`) bumps
the scene revision (:mod:`kinegraph.scene.revision`), so an Animation evaluated
before a change sees it at its next evaluation. ``children`` is a tuple: change it
through ``add``, ``remove`` or by assigning a new sequence. The arrays a node hands
out (translation, rotation, scale, matrix) are read-only; assign new values instead
of editing them in place.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from kinegraph import validate
from kinegraph.errors import SceneError
from kinegraph.geometry.mesh import Mesh
from kinegraph.scene import revision
from kinegraph.scene.material import Material
from kinegraph.scene.transform import decompose, trs_matrix


def _array(value, shape, what, node_name):
    """``value`` as a new read-only array of ``shape[0]`` finite floats (a copy: later
    edits of ``value`` don't leak in)."""
    a = np.array(validate.vector(value, f"node {node_name!r} {what}", SceneError, length=shape[0]))
    a.setflags(write=False)
    return a


def _checked_mesh(mesh, node_name):
    """The mesh a node draws: a kinegraph Mesh or None, refused here rather than at
    render time."""
    if mesh is not None and not isinstance(mesh, Mesh):
        raise SceneError(f"node {node_name!r} mesh = {mesh!r} is a {type(mesh).__name__}; expected "
                         "a kinegraph Mesh (kinegraph.geometry.cuboid(...), load_mesh(...)) or None")
    return mesh


def _checked_material(material, node_name):
    if material is not None and not isinstance(material, Material):
        raise SceneError(f"node {node_name!r} material = {material!r} is a {type(material).__name__}; "
                         "expected a kinegraph Material (kinegraph.scene.Material(color=...)) or "
                         "None to inherit the parent's")
    return material


def _checked_visible(visible, node_name, what: str = "visible") -> bool:
    # bool("no") is True: only real booleans say what they mean
    if not isinstance(visible, (bool, np.bool_)):
        raise SceneError(f"node {node_name!r} {what} = {visible!r} is a {type(visible).__name__}; "
                         "expected True or False")
    return bool(visible)


def _check_name(name) -> str:
    if not isinstance(name, str) or not name or "/" in name:
        raise SceneError(f"node name {name!r}: expected a non-empty string without '/'")
    return name


class Parametric(ABC):
    """A scene item that builds its subtree from named degrees of freedom — the base
    of :class:`kinegraph.scene.Model`, declared here so that nodes can hold one and
    :func:`flatten` can build one without this module importing the model module.

    Subclasses give ``name``, ``dofs`` and ``build(**dof_values) -> Node``.
    """

    name: str

    @abstractmethod
    def build(self, *args, **values) -> Node:
        """The Node tree for a configuration of the degrees of freedom."""


class Node:
    """A named transform in the scene graph.

    Parameters
    ----------
    name : label; paths are made of names joined by "/" (so names must not contain "/").
    mesh : optional :class:`kinegraph.geometry.Mesh` drawn with this node's world matrix.
    material : optional :class:`Material`; children without one inherit it.
    children : nodes (or :class:`Model` instances) under this one.
    translation : (x, y, z) in scene units.
    rotation : unit quaternion (w, x, y, z); normalised when set.
    scale : (sx, sy, sz) factors.
    matrix : explicit 4×4 local matrix; when given it replaces T · R · S.
    visible : False hides this node and everything under it.
    cast_shadows : this node's mesh hides lights that cast shadows from what is behind
        it (default True; the light decides whether it casts at all).
    receive_shadows : this node's mesh is darkened by shadows (default True).

    Every one of these is a property that can be set later (each change bumps the
    scene revision). ``hpc`` (the PLaSM complex a leaf was made from) and
    ``plasm_lights`` (lights a PLaSM XSTRUCT attached here) are bookkeeping for the
    PLaSM layer; evaluation does not read them.
    """

    def __init__(self, name: str = "node", mesh=None, material=None, children=(), *,
                 translation=(0.0, 0.0, 0.0), rotation=(1.0, 0.0, 0.0, 0.0),
                 scale=(1.0, 1.0, 1.0), matrix=None, visible: bool = True,
                 cast_shadows: bool = True, receive_shadows: bool = True):
        # the private fields are set directly: a new node is in no cache yet
        self._name = _check_name(name)
        self._mesh = _checked_mesh(mesh, name)
        self._material = _checked_material(material, name)
        self._children: tuple = ()
        self._visible = _checked_visible(visible, name)
        self._cast_shadows = _checked_visible(cast_shadows, name, "cast_shadows")
        self._receive_shadows = _checked_visible(receive_shadows, name, "receive_shadows")
        self._translation = _array(translation, (3,), "translation", name)
        self._rotation = self._unit(rotation)
        self._scale = _array(scale, (3,), "scale", name)
        self._matrix = self._checked_matrix(matrix)
        self._children = self._checked_children(children)
        self.hpc = None          # kinegraph.plasm.Hpc of a PLaSM leaf
        self.plasm_lights = ()   # lights a PLaSM XSTRUCT placed in this node's frame

    def __repr__(self) -> str:
        extra = f", mesh={self._mesh!r}" if self._mesh is not None else ""
        return f"Node({self._name!r}{extra}, {len(self._children)} children)"

    # ------------------------------------------------------------ checks
    def _unit(self, rotation) -> np.ndarray:
        q = _array(rotation, (4,), "rotation", self._name)
        norm = np.linalg.norm(q)
        if norm == 0:
            raise SceneError(f"node {self._name!r} rotation = {rotation!r}: a quaternion must not be zero")
        q = q / norm
        q.setflags(write=False)
        return q

    def _checked_matrix(self, matrix):
        if matrix is None:
            return None
        try:
            m = np.array(matrix, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise SceneError(f"node {self._name!r} matrix = {matrix!r}: expected a finite 4×4 "
                             "matrix of numbers") from None
        if m.shape != (4, 4):
            raise SceneError(f"node {self._name!r} matrix: expected a finite 4×4 matrix, got shape {m.shape}")
        validate.points(m, f"node {self._name!r} matrix", SceneError, dim=4)  # names a non-finite row
        m.setflags(write=False)
        return m

    def _checked_children(self, children) -> tuple:
        if isinstance(children, (Node, Parametric)):
            children = (children,)
        try:
            out = tuple(children)
        except TypeError:
            raise SceneError(f"node {self._name!r} children = {children!r}: expected a sequence of "
                             "Nodes or Models") from None
        for child in out:
            if not isinstance(child, (Node, Parametric)):
                raise SceneError(f"node {self._name!r}: child {child!r} is a {type(child).__name__}; "
                                 "expected a Node or a Model")
        return out

    # -------------------------------------------------------- properties
    @property
    def name(self) -> str:
        return self._name

    @name.setter
    def name(self, value: str):
        self._name = _check_name(value)
        revision.bump()

    @property
    def mesh(self):
        """The Mesh drawn here, or None."""
        return self._mesh

    @mesh.setter
    def mesh(self, value):
        self._mesh = _checked_mesh(value, self._name)
        revision.bump()

    @property
    def material(self):
        """This node's own Material, or None to inherit its parent's."""
        return self._material

    @material.setter
    def material(self, value):
        self._material = _checked_material(value, self._name)
        revision.bump()

    @property
    def visible(self) -> bool:
        return self._visible

    @visible.setter
    def visible(self, value: bool):
        self._visible = _checked_visible(value, self._name)
        revision.bump()

    @property
    def cast_shadows(self) -> bool:
        """Whether this node's mesh casts shadows (of lights with ``cast_shadows``)."""
        return self._cast_shadows

    @cast_shadows.setter
    def cast_shadows(self, value: bool):
        self._cast_shadows = _checked_visible(value, self._name, "cast_shadows")
        revision.bump()

    @property
    def receive_shadows(self) -> bool:
        """Whether shadows darken this node's mesh."""
        return self._receive_shadows

    @receive_shadows.setter
    def receive_shadows(self, value: bool):
        self._receive_shadows = _checked_visible(value, self._name, "receive_shadows")
        revision.bump()

    @property
    def translation(self) -> np.ndarray:
        """(3,) read-only, scene units."""
        return self._translation

    @translation.setter
    def translation(self, value):
        self._translation = _array(value, (3,), "translation", self._name)
        revision.bump()

    @property
    def rotation(self) -> np.ndarray:
        """(4,) read-only unit quaternion (w, x, y, z)."""
        return self._rotation

    @rotation.setter
    def rotation(self, value):
        self._rotation = self._unit(value)
        revision.bump()

    @property
    def scale(self) -> np.ndarray:
        """(3,) read-only factors."""
        return self._scale

    @scale.setter
    def scale(self, value):
        self._scale = _array(value, (3,), "scale", self._name)
        revision.bump()

    @property
    def matrix(self):
        """Explicit (4, 4) read-only local matrix, or None for T · R · S."""
        return self._matrix

    @matrix.setter
    def matrix(self, value):
        self._matrix = self._checked_matrix(value)
        revision.bump()

    @property
    def children(self) -> tuple:
        """The nodes and Models under this one (a tuple: use add/remove or assign)."""
        return self._children

    @children.setter
    def children(self, value):
        self._children = self._checked_children(value)
        revision.bump()

    def add(self, *children) -> Node:
        """Append children (Nodes or Models); returns self so calls can chain."""
        self._children = self._children + self._checked_children(children)
        revision.bump()
        return self

    def remove(self, *children) -> Node:
        """Take children out (each must be a child; the first occurrence goes);
        returns self."""
        kept = list(self._children)
        for child in children:
            for i, c in enumerate(kept):
                if c is child:
                    del kept[i]
                    break
            else:
                raise SceneError(f"node {self._name!r}: {getattr(child, 'name', child)!r} is not one of "
                                 "its children "
                                 f"({', '.join(repr(c.name) for c in kept) or 'none'})")
        self._children = tuple(kept)
        revision.bump()
        return self

    # --------------------------------------------------------- transform
    @property
    def local_matrix(self) -> np.ndarray:
        """The 4×4 local transform (explicit matrix, or T · R · S)."""
        if self._matrix is not None:
            return self._matrix
        return trs_matrix(self._translation, self._rotation, self._scale)

    def trs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(translation, rotation quaternion, scale) of the local transform."""
        if self._matrix is not None:
            return decompose(self._matrix)
        return self._translation, self._rotation, self._scale

    # -------------------------------------------------------------- traversal
    def walk(self, parent_matrix=None) -> Iterator[tuple[str, Node, np.ndarray]]:
        """Every instance under this node: (path, node, world matrix), depth first.

        Models met on the way are built at their default configuration.
        """
        inst = flatten(self)
        world = inst.world_matrices(inst.local_matrices(), parent_matrix)
        for i, node in enumerate(inst.nodes):
            yield inst.paths[i], node, world[i]

    def find(self, name: str) -> Node:
        """The node called ``name`` (or at path ``"a/b/c"`` below this node)."""
        return flatten(self).find(name)


# ------------------------------------------------------------ instance table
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
        if isinstance(item, Parametric):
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
