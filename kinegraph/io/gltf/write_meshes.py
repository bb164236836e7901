"""glTF export of meshes, materials and textures: the parts of :class:`MeshesMixin`,
which the document writer (:mod:`~kinegraph.io.gltf.write`) inherits. Positions in
metres, colours as the look module turns them into linear light (see
:mod:`~kinegraph.io.gltf.look`), texture coordinates with v turned over."""

from __future__ import annotations

from urllib.parse import quote

import numpy as np

from kinegraph.io.gltf.images import flip_v, sampler_entry
from kinegraph.io.gltf.look import material_factors
from kinegraph.io.sampling import mesh_key
from kinegraph.io.texture_files import image_bytes
from kinegraph.scene.material import DEFAULT_MATERIAL
from kinegraph.vectors import unit_rows

_ARRAY, _ELEMENTS = 34962, 34963


UP = (0.0, 0.0, 1.0)   # the normal given to a degenerate face, which has none


def _mesh_arrays(mesh, flat: bool):
    """(positions, normals, colours or None, indices or None, corner map) of a mesh as
    glTF wants them. Flat shading or per-face colours need one vertex per corner."""
    v, tri = mesh.vertices, mesh.triangles
    if flat or mesh.face_colors is not None:
        corners = tri.reshape(-1)
        pos = v[corners]
        if flat:
            nrm = np.repeat(unit_rows(mesh.face_normals, fallback=UP), 3, axis=0)
        else:
            nrm = unit_rows(mesh.vertex_normals, fallback=UP)[corners]
        col = None
        if mesh.face_colors is not None:
            col = np.repeat(np.asarray(mesh.face_colors), 3, axis=0)
        elif mesh.vertex_colors is not None:
            col = np.asarray(mesh.vertex_colors)[corners]
        return pos, nrm, col, None, corners
    nrm = unit_rows(mesh.vertex_normals, fallback=UP)
    col = None if mesh.vertex_colors is None else np.asarray(mesh.vertex_colors)
    return v, nrm, col, tri.reshape(-1), None


class MeshesMixin:
    """Meshes, materials and textures of the document writer, each written once: uses
    its ``doc``, ``buf``, ``materials``, ``meshes``, ``textures``, ``samplers`` and
    ``image_files``."""

    def material(self, mat, double_sided: bool) -> int:
        """The glTF material for a kinegraph Material (the renderer's default when
        None) seen from one side or, for open surfaces, from both (kinegraph draws
        both sides of every triangle; a viewer culls back faces unless told)."""
        mat = DEFAULT_MATERIAL if mat is None else mat
        texture = getattr(mat, "texture", None)
        fields = {k: v for k, v in mat.to_dict().items() if k != "texture"}  # the image: baseColorTexture
        key = (tuple(sorted((k, str(v)) for k, v in fields.items())), double_sided,
               None if texture is None else texture.key)
        if key in self.materials:
            return self.materials[key]
        f = material_factors(mat)
        entry = {"name": mat.name,
                 "pbrMetallicRoughness": {"baseColorFactor": f["baseColorFactor"],
                                          "metallicFactor": 0.0, "roughnessFactor": f["roughnessFactor"]},
                 "extras": {"kinegraph": {k: (list(v) if isinstance(v, tuple) else v)
                                          for k, v in fields.items()}}}
        if texture is not None:
            entry["pbrMetallicRoughness"]["baseColorTexture"] = {"index": self.texture(texture)}
        if any(f["emissiveFactor"]):
            entry["emissiveFactor"] = f["emissiveFactor"]
        # a texture's own alpha multiplies the opacity, as in kinegraph's renderer
        if mat.opacity < 1.0 or (texture is not None and bool((texture.pixels[..., 3] < 255).any())):
            entry["alphaMode"] = "BLEND"
        if double_sided:
            entry["doubleSided"] = True
        self.doc.setdefault("materials", []).append(entry)
        self.materials[key] = len(self.doc["materials"]) - 1
        return self.materials[key]

    def texture(self, texture) -> int:
        """The glTF texture (image + sampler) of a kinegraph Texture."""
        if texture.key in self.textures:
            return self.textures[texture.key]
        if self.image_files is not None:
            image = {"uri": quote(self.image_files.name(texture))}
        else:
            data, mime = image_bytes(texture)
            image = {"bufferView": self.buf.add_bytes(data), "mimeType": mime}
        image["name"] = texture.name
        self.doc.setdefault("images", []).append(image)
        spec = sampler_entry(texture)
        skey = tuple(sorted(spec.items()))
        if skey not in self.samplers:
            self.doc.setdefault("samplers", []).append(spec)
            self.samplers[skey] = len(self.doc["samplers"]) - 1
        self.doc.setdefault("textures", []).append({"sampler": self.samplers[skey],
                                                     "source": len(self.doc["images"]) - 1,
                                                     "name": texture.name})
        self.textures[texture.key] = len(self.doc["textures"]) - 1
        return self.textures[texture.key]

    def mesh(self, mesh, mat, morphs=None) -> int:
        """A glTF mesh (one primitive); ``morphs`` are later shapes of the same
        topology, written as morph targets."""
        flat = bool(mat is not None and mat.flat)
        key = (mesh_key(mesh), id(mat), flat) if morphs is None else None
        if key is not None and key in self.meshes:
            return self.meshes[key]
        pos, nrm, col, idx, corners = _mesh_arrays(mesh, flat)
        attrs = {"POSITION": self.buf.add(pos, target=_ARRAY, minmax=True),
                 "NORMAL": self.buf.add(nrm, target=_ARRAY)}
        if col is not None:
            attrs["COLOR_0"] = self.buf.add(np.clip(col, 0, 1), target=_ARRAY)
        if mat is not None:
            mat.check_uvs(mesh)   # a texture needs coordinates
        if mesh.has_uvs:
            uv = mesh.uvs if corners is None else np.asarray(mesh.uvs)[corners]
            attrs["TEXCOORD_0"] = self.buf.add(flip_v(uv), target=_ARRAY)
        prim = {"attributes": attrs, "mode": 4}
        if idx is not None:
            prim["indices"] = self.buf.add(idx, target=_ELEMENTS, integer=True)
        # a closed surface's inside is never seen; an open one's back is
        prim["material"] = self.material(mat, double_sided=not mesh.is_watertight)
        entry = {"name": mesh.name, "primitives": [prim]}
        if morphs:
            base = np.asarray(pos, dtype=np.float32)
            targets = []
            for other in morphs:
                p = other.vertices if corners is None else other.vertices[corners]
                delta = np.asarray(p, dtype=np.float32) - base
                targets.append({"POSITION": self.buf.add(delta, target=_ARRAY, minmax=True)})
            prim["targets"] = targets
            entry["weights"] = [0.0] * len(targets)
        self.doc.setdefault("meshes", []).append(entry)
        index = len(self.doc["meshes"]) - 1
        if key is not None:
            self.meshes[key] = index
        return index
