"""STRUCT and XSTRUCT: PLaSM's hierarchical structures as kinegraph Nodes.

In a structure every transform applies to *all the items after it* in the sequence
(PHIGS semantics, as in PLaSM). ``STRUCT([a, T1, b, T2, c])`` is therefore built
as nested nodes::

    struct ─┬─ a
            └─ T1 ─┬─ b
                   └─ T2 ── c

which is also what makes a DOF-bearing transform one node whose matrix exporters
can animate. ``XSTRUCT`` also takes the non-geometric nodes of
:mod:`kinegraph.plasm.attributes` (COLOR, MATERIAL, LIGHT, TEXTURE), which apply to
what follows them in the same way. Items may be polyhedral complexes, meshes, Nodes,
Models, transforms or nested lists (sub-structures).

:class:`Transform` lives here rather than with the T, S, R operators that make it
(:mod:`kinegraph.plasm.transforms`): a transform applied to a list builds a STRUCT,
and a STRUCT nests its nodes on transforms, so the two are one piece.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import KinegraphError, PlasmError
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm import attributes
from kinegraph.plasm.attributes import Attribute
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node


class Transform(Fun):
    """A 4×4 affine matrix (column vectors, p' = M p) that moves the first
    ``max_axis`` coordinates; ``label`` names it in scene graphs ("T1,2", "R1,2")."""

    __slots__ = ("matrix", "max_axis", "label")

    def __init__(self, matrix, max_axis: int, label: str):
        self.matrix = np.asarray(matrix, dtype=np.float64)
        self.matrix.setflags(write=False)
        self.max_axis = int(max_axis)
        self.label = label
        super().__init__(self._apply, label)

    def __repr__(self) -> str:
        return f"Transform({self.label})"

    def __matmul__(self, other):
        if isinstance(other, Transform):
            return Transform(self.matrix @ other.matrix, max(self.max_axis, other.max_axis),
                             f"{self.label}~{other.label}")
        return super().__matmul__(other)

    def _apply(self, value):
        if isinstance(value, Hpc):
            return value.transformed(self.matrix, self.max_axis)
        if isinstance(value, Mesh):
            return value.transformed(self.matrix)
        if isinstance(value, Node):
            return Node(self.label, matrix=self.matrix, children=[value])
        if isinstance(value, (list, tuple)):
            return self._apply(STRUCT(list(value)))
        raise PlasmError(f"{self.label}: cannot transform {value!r:.60}, a {type(value).__name__}; "
                         "expected a polyhedral complex, a Mesh or a STRUCT")


def leaf_node(item, index: int, op: str):
    """A geometric value as a Node (complexes remember their cells in ``node.hpc``)."""
    if isinstance(item, Hpc):
        node = Node(f"{index}_{_clean(item.name)}", mesh=item.mesh)
        node.hpc = item
        return node
    if isinstance(item, Mesh):
        return Node(f"{index}_{_clean(item.name)}", mesh=item)
    if isinstance(item, (Node, Model)):
        return item
    if isinstance(item, (list, tuple)):
        return _build(item, op, op == "XSTRUCT", f"{index}_{op.lower()}")
    extra = ", COLOR, MATERIAL, LIGHT, TEXTURE" if op == "XSTRUCT" else ""
    raise PlasmError(f"{op}: item {index + 1} is {item!r:.60}, a {type(item).__name__}; expected a "
                     f"polyhedral complex, a Mesh, a STRUCT, a Model or a transform (T, S, R){extra}")


def _clean(name: str) -> str:
    return (name or "pol").replace("/", "_")


def _build(items, op: str, extended: bool, name: str):
    if isinstance(items, (Hpc, Fun)) or not isinstance(items, (list, tuple)):
        raise PlasmError(f"{op}: expected a sequence (list) of items, got {items!r:.60}")
    items = list(items)
    if not items:
        raise PlasmError(f"{op}: the sequence is empty; give at least one geometric item")
    root = Node(name)
    current = root
    geometric = 0
    textured = []     # (node, uv map) of each TEXTURE: mapped once what follows it is built
    for k, item in enumerate(items):
        if isinstance(item, Transform):
            child = Node(f"{k}_{item.label.replace('~', '.')}", matrix=item.matrix)
            current.add(child)
            current = child
        elif isinstance(item, Attribute):
            if not extended:
                raise PlasmError(f"STRUCT: item {k + 1} is {item.label}, a non-geometric node; "
                                 "use XSTRUCT for colours, materials, lights and textures")
            if item.kind == "light":
                current.plasm_lights = current.plasm_lights + (item.light,)
            else:
                child = Node(f"{k}_{item.label}", material=item.material)
                current.add(child)
                current = child
                if item.uv_map is not None:
                    textured.append((child, item.uv_map))
        elif callable(item) and not hasattr(item, "dofs"):
            # pyplasm's STRUCT applies any other function to the structure of the items
            # after it; one that gives no geometric value was meant to be applied first
            rest = _geometric(item, items[k + 1:], k, op, extended, name)
            current.add(rest)
            geometric += 1
            break
        else:
            current.add(leaf_node(item, k, op))
            geometric += 1
    if not geometric:
        raise PlasmError(f"{op}: the sequence has transforms or attributes but no geometry to "
                         "apply them to")
    for node, uv_map in reversed(textured):   # a later TEXTURE maps its part first
        attributes.map_texture(node, uv_map)
    return root


def _geometric(fn, rest, k: int, op: str, extended: bool, name: str):
    hint = (f"{op}: item {k + 1} is a function ({getattr(fn, 'name', fn)!r}), not a value; apply "
            "it first (e.g. R([1, 2])(angle), not R([1, 2]))")
    if not rest:
        raise PlasmError(hint)
    try:
        value = fn(_build(rest, op, extended, f"{k + 1}_{name}"))
    except (KinegraphError, TypeError, ValueError, IndexError):
        raise PlasmError(hint) from None
    if not isinstance(value, (Hpc, Mesh, Node, Model)):
        raise PlasmError(hint)
    return leaf_node(value, k, op)


@operator
def STRUCT(items, name: str = "struct"):
    """A hierarchical structure (a Node) of the items; transforms apply to what follows."""
    return _build(items, "STRUCT", False, name)


@operator
def XSTRUCT(items, name: str = "xstruct"):
    """STRUCT with non-geometric nodes (COLOR, MATERIAL, LIGHT, TEXTURE) allowed."""
    return _build(items, "XSTRUCT", True, name)


attributes.WRAP = lambda attribute, value: XSTRUCT([attribute, value])  # COLOR(c)(pol)
