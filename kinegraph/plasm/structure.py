"""STRUCT and XSTRUCT: PLaSM's hierarchical structures as kinegraph Nodes.

In a structure every transform applies to *all the items after it* in the sequence
(PHIGS semantics, the paper's §4.2). ``STRUCT([a, T1, b, T2, c])`` is therefore built
as nested nodes::

    struct ─┬─ a
            └─ T1 ─┬─ b
                   └─ T2 ── c

which is also what makes a DOF-bearing transform one node whose matrix exporters
can animate. ``XSTRUCT`` also takes the non-geometric nodes of
:mod:`kinegraph.plasm.attributes` (COLOR, MATERIAL, LIGHT, TEXTURE), which apply to
what follows them in the same way. Items may be polyhedral complexes, meshes, Nodes,
Models, transforms or nested lists (sub-structures).
"""

from __future__ import annotations

from kinegraph.errors import PlasmError
from kinegraph.plasm.attributes import Attribute
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.transforms import Transform


def leaf_node(item, index: int, op: str):
    """A geometric value as a Node (complexes remember their cells in ``node.hpc``)."""
    from kinegraph.geometry.mesh import Mesh
    from kinegraph.scene.model import Model
    from kinegraph.scene.node import Node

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
    from kinegraph.scene.node import Node

    if isinstance(items, (Hpc, Fun)) or not isinstance(items, (list, tuple)):
        raise PlasmError(f"{op}: expected a sequence (list) of items, got {items!r:.60}")
    items = list(items)
    if not items:
        raise PlasmError(f"{op}: the sequence is empty; give at least one geometric item")
    root = Node(name)
    current = root
    geometric = 0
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
        elif callable(item) and not hasattr(item, "dofs"):
            raise PlasmError(f"{op}: item {k + 1} is a function ({getattr(item, 'name', item)!r}), "
                             "not a value; apply it first (e.g. R([1, 2])(angle), not R([1, 2]))")
        else:
            current.add(leaf_node(item, k, op))
            geometric += 1
    if not geometric:
        raise PlasmError(f"{op}: the sequence has transforms or attributes but no geometry to "
                         "apply them to")
    return root


@operator
def STRUCT(items, name: str = "struct"):
    """A hierarchical structure (a Node) of the items; transforms apply to what follows."""
    return _build(items, "STRUCT", False, name)


@operator
def XSTRUCT(items, name: str = "xstruct"):
    """STRUCT with non-geometric nodes (COLOR, MATERIAL, LIGHT, TEXTURE) allowed."""
    return _build(items, "XSTRUCT", True, name)
