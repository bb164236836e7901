"""One pose of the instance table: animated values turned into local matrices,
visibility, materials and the draw list (row by row; rows are depth first, so a
parent's row always comes before its children's)."""

from __future__ import annotations

import numpy as np

from kinegraph import validate
from kinegraph.animation.plan import TRS
from kinegraph.errors import AnimationError
from kinegraph.motion.quaternion import quat_multiply
from kinegraph.scene.flatten import Instances
from kinegraph.scene.material import DEFAULT_MATERIAL, Material
from kinegraph.scene.node import Node
from kinegraph.scene.transform import compose


def visibility(inst: Instances, own: dict[int, bool]) -> list[bool]:
    """Visibility of every row: its own flag (a binding's value, else the node's),
    and its parent's — rows are depth first, so parents come before children."""
    out = [False] * len(inst)
    for i, node in enumerate(inst.nodes):
        flag = own.get(i, node.visible)
        parent = inst.parents[i]
        out[i] = flag and (parent < 0 or out[parent])
    return out


def row_materials(inst: Instances, override: dict[int, Material], changed: dict[int, dict]) -> list:
    """The material of every row: an override (inherited by children without a
    material of their own), else the node's own or inherited one; then the changes
    animated on Material objects themselves."""
    if not override:
        out = [m or DEFAULT_MATERIAL for m in inst.materials]
    else:
        out = []
        for i, node in enumerate(inst.nodes):
            if i in override:
                m = override[i]
            elif node.material is not None or inst.parents[i] < 0:
                m = inst.materials[i] or DEFAULT_MATERIAL
            else:
                m = out[inst.parents[i]]
            out.append(m)
    if changed:
        cache: dict[int, Material] = {}
        for i, m in enumerate(out):
            if id(m) in changed:
                if id(m) not in cache:
                    cache[id(m)] = m.with_(**changed[id(m)])
                out[i] = cache[id(m)]
    return out


def draw_list(inst: Instances, visible, meshes_override: dict, materials_of_rows: list):
    """Paths, meshes, materials, nodes and instance rows of everything drawn."""
    paths, meshes, materials, nodes, keep = [], [], [], [], []
    for i, node in enumerate(inst.nodes):
        if not visible[i]:
            continue
        mesh = meshes_override.get(i, node.mesh)
        if mesh is None:  # no geometry (or a time-varying mesh absent at this time)
            continue
        keep.append(i)
        paths.append(inst.paths[i])
        meshes.append(mesh)
        materials.append(materials_of_rows[i])
        nodes.append(node)
    return paths, meshes, materials, nodes, keep


def plain(value):
    """An animated value as a Python number or tuple of numbers (arrays of one
    number become a float), as records' fields expect."""
    if isinstance(value, np.ndarray):
        flat = value.reshape(-1)
        return float(flat[0]) if flat.size == 1 else tuple(float(x) for x in flat)
    return value


def node_matrix(node: Node, values: dict):
    """The local matrix of a node given its animated values, or None if unchanged."""
    if "matrix" in values:
        return _sized(values["matrix"], (4, 4), node, "matrix", "a 4×4 matrix")
    if not any(k in values for k in (*TRS, "increments", "path")):
        return None
    t, r, s = (np.array(x, dtype=np.float64) for x in node.trs())
    if "translation" in values:
        t = _sized(values["translation"], (3,), node, "translation", "(x, y, z)")
    if "rotation" in values:
        r = _sized(values["rotation"], (4,), node, "rotation",
                   "a quaternion (w, x, y, z) — for angles use kinegraph.motion.euler_to_quaternion")
    if "scale" in values:
        v = np.asarray(values["scale"], dtype=np.float64).reshape(-1)
        s = np.full(3, v[0]) if v.size == 1 else _sized(v, (3,), node, "scale",
                                                         "(sx, sy, sz) or one number")
    offset = np.zeros(3)
    inc = values.get("increments")
    if inc is not None:
        offset = np.asarray(inc["translation"], dtype=np.float64)
        r = quat_multiply(np.asarray(inc["rotation"], dtype=np.float64), r)
        s = s * np.asarray(inc["scale"], dtype=np.float64)
    path = values.get("path")
    if path is not None:
        t = np.asarray(path["translation"], dtype=np.float64)
        if "rotation" in path:
            r = quat_multiply(np.asarray(path["rotation"], dtype=np.float64), r)
    return compose(t + offset, r, s)[0]


def _sized(value, shape, node: Node, prop: str, valid: str) -> np.ndarray:
    """An animated value as a float array of ``shape``, or an error naming the node,
    the property and what it should be (NaN and inf named as such)."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    n = int(np.prod(shape))
    if a is None or a.size != n:
        got = "no numbers" if a is None else f"{a.size} value(s)"
        raise AnimationError(f"node {node.name!r} {prop}: its source gave {got} ({str(value)[:60]}); "
                             f"expected {valid}")
    # the right count; now one rule for finiteness, the message showing nan or inf
    validate.vector(a.reshape(-1), f"node {node.name!r} {prop}", AnimationError, length=n)
    return a.reshape(shape)
