"""glTF 2.0 import of meshes and materials: one triangle primitive as a kinegraph
:class:`~kinegraph.geometry.mesh.Mesh` with its morph-target deltas (metres), and a
glTF material as a kinegraph :class:`~kinegraph.scene.material.Material` (linear
colours back to display values), read through
:class:`~kinegraph.io.gltf.checked.Document`.
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

from kinegraph.errors import KinegraphError
from kinegraph.geometry.mesh import Mesh
from kinegraph.io.gltf.checked import Document
from kinegraph.io.gltf.images import flip_v, read_texture
from kinegraph.io.gltf.look import linear_to_srgb
from kinegraph.scene.material import Material


def morphed(base, deltas: np.ndarray, weights):
    """The base mesh with its morph-target deltas (T, N, 3) blended by ``weights`` (T,)."""
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    return Mesh(base.vertices + np.tensordot(w, deltas, axes=1), base.triangles,
                face_colors=base.face_colors, vertex_colors=base.vertex_colors, uvs=base.uvs,
                name=base.name)


def read_material(d: Document, index: int, entry: dict, folder: Path | None = None, textures=None):
    """A kinegraph Material: the one kinegraph wrote in the extras when there is one,
    else from the PBR factors (linear colours back to display values); its
    ``baseColorTexture`` as its texture (images as buffer views, data URIs or files
    in ``folder``; ``textures`` caches them by texture index)."""
    owner = f"material {index}"
    pbr = d.field(entry, "pbrMetallicRoughness", owner, dict, {})
    texture = None
    if "baseColorTexture" in pbr:
        info = d.field(pbr, "baseColorTexture", owner, dict)
        texture = read_texture(d, info, f"{owner} baseColorTexture", folder or Path("."),
                               {} if textures is None else textures)
    extra = d.extras(entry)
    known = {f.name for f in fields(Material)} - {"texture"}
    if extra and set(extra) - {"type"} <= known:
        try:
            values = {k: (tuple(v) if isinstance(v, list) else v) for k, v in extra.items() if k != "type"}
            if texture is not None:
                values["texture"] = texture
            return Material(**values)
        except KinegraphError:
            extra = None  # values kinegraph would not make: the PBR terms below instead
    base = d.numbers(pbr, "baseColorFactor", owner, 4, [1, 1, 1, 1])
    rough = float(d.field(pbr, "roughnessFactor", owner, "number", 1.0))
    shininess = float(np.clip(2.0 / max(rough, 1e-3) ** 4 - 2.0, 1.0, 1000.0))
    emissive = d.numbers(entry, "emissiveFactor", owner, 3, [0, 0, 0])
    extra = {} if texture is None else {"texture": texture}
    return Material(color=tuple(linear_to_srgb(base[:3])), opacity=float(np.clip(base[3], 0, 1)),
                    shininess=shininess, emissive=tuple(linear_to_srgb(emissive)),
                    name=str(entry.get("name", "material")), **extra)


def primitive_mesh(d: Document, mesh_index: int, p_index: int, prim: dict, name: str):
    """(Mesh, morph deltas (T, N, 3) or None) of one triangle primitive."""
    owner = f"mesh {mesh_index} primitive {p_index}"
    mode = d.field(prim, "mode", owner, int, 4)
    if mode != 4:
        raise d.error(f"mesh {name!r}: primitive mode {mode} is not triangles; "
                      "only triangle meshes (mode 4) are read")
    attrs = d.field(prim, "attributes", owner, dict)
    if "POSITION" not in attrs:
        raise d.error(f"{owner} has no POSITION attribute")
    pos = d.accessor(attrs["POSITION"], owner, "POSITION")
    if pos.shape[1] != 3:
        raise d.error(f"{owner}: POSITION holds {pos.shape[1]}-vectors; expected VEC3")
    if "indices" in prim:
        _, acc = d.ref("accessors", prim["indices"], owner, "indices")
        if acc.get("type") != "SCALAR" or acc.get("componentType") not in (5121, 5123, 5125):
            raise d.error(f"{owner}: indices are accessor {prim['indices']} of {acc.get('type')} "
                          f"{acc.get('componentType')}; expected SCALAR unsigned integers "
                          "(componentType 5121, 5123 or 5125)")
        idx = d.accessor(prim["indices"], owner, "indices").reshape(-1)
        if len(idx) and idx.max() >= len(pos):
            raise d.error(f"{owner}: indices reach {int(idx.max())}; there are {len(pos)} vertices")
        idx = idx.astype(np.int64)
    else:
        idx = np.arange(len(pos))
    if len(idx) % 3:
        raise d.error(f"{owner}: {len(idx)} corners do not make whole triangles")

    def attribute(key, widths):
        if key not in attrs:
            return None
        a = d.accessor(attrs[key], owner, key)
        if a.shape[0] != len(pos) or a.shape[1] not in widths:
            raise d.error(f"{owner}: {key} has {a.shape[0]} × {a.shape[1]} values; expected "
                          f"{len(pos)} × {' or '.join(map(str, widths))} (one per vertex)")
        return a

    normals = attribute("NORMAL", (3,))
    colors = attribute("COLOR_0", (3, 4))
    uvs = attribute("TEXCOORD_0", (2,))
    mesh = Mesh(pos, idx.reshape(-1, 3), normals=normals,
                vertex_colors=None if colors is None else colors[:, :3],
                uvs=None if uvs is None else flip_v(uvs), name=name)
    deltas = None
    targets = d.items("targets", prim, owner)
    if targets:
        deltas = []
        for t_index, target in enumerate(targets):
            delta = (d.accessor(target["POSITION"], f"{owner} target {t_index}", "POSITION")
                     if "POSITION" in target else np.zeros_like(pos))
            if delta.shape != pos.shape:
                raise d.error(f"{owner} target {t_index}: POSITION has {delta.shape[0]} × "
                              f"{delta.shape[1]} values; expected {len(pos)} × 3")
            deltas.append(delta)
        deltas = np.stack(deltas)
    return mesh, deltas
