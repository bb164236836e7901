"""Mesh files of any frame (OBJ + MTL, STL binary or ASCII, PLY) and mesh import
(OBJ, STL, PLY, glTF) as kinegraph :class:`~kinegraph.geometry.Mesh` objects.

A frame is written as one mesh in world coordinates (Z-up, metres): every drawn item
placed by its world matrix, its material colour baked into per-face colours (mesh
colours win where the mesh has them), so OBJ gets one MTL material per colour (and
per texture: its ``map_Kd`` image written beside the MTL) and PLY coloured faces; STL
keeps geometry only. The file formats themselves are read and
written by :mod:`kinegraph.geometry.meshio`; this module adds frames and glTF.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.geometry.mesh import Mesh, merge
from kinegraph.geometry.meshio import FORMATS, load_mesh, mesh_format, save_mesh
from kinegraph.io.gltf import load_gltf

MESH_FORMATS = tuple(FORMATS)  # the extensions of geometry.meshio's table
IMPORT_FORMATS = MESH_FORMATS + (".glb", ".gltf")


def _colored(mesh: Mesh, material) -> Mesh:
    if mesh.face_colors is not None:
        return mesh
    if mesh.vertex_colors is not None:
        # one colour per face: the mean of its corners (PLY/OBJ faces carry one)
        return mesh.replace(face_colors=np.asarray(mesh.vertex_colors)[mesh.triangles].mean(axis=1),
                            vertex_colors=None)
    color = material.color if material is not None else (0.8, 0.8, 0.8)
    return mesh.with_color(np.clip(color, 0, 1))


def frame_mesh(animation, time: float = 0.0) -> Mesh:
    """Everything drawn at ``time`` (seconds) as one world-space mesh with face colours."""
    return frame_mesh_textures(animation, time)[0]


def frame_mesh_textures(animation, time: float = 0.0) -> tuple[Mesh, list | None]:
    """:func:`frame_mesh` and each of its triangles' texture (a Texture or None; None
    for the whole list when nothing drawn is textured). A textured item must have
    texture coordinates (a SceneError names it otherwise); untextured items get
    (0, 0) when others have coordinates."""
    frame = animation.evaluate(float(time))
    parts, textures = [], []
    for m, mesh, mat in zip(frame.matrices, frame.meshes, frame.materials):
        if mesh is None or mesh.triangle_count == 0 or abs(np.linalg.det(m[:3, :3])) < 1e-300:
            continue  # nothing, or collapsed to a point
        texture = getattr(mat, "texture", None)
        if texture is not None:
            mat.check_uvs(mesh)
        parts.append(_colored(mesh.transformed(m), mat))
        textures += [texture] * mesh.triangle_count
    if not parts:
        raise FormatError(f"animation {animation.name!r} draws nothing at t = {time:g} s; "
                          "there is no mesh to write")
    merged = merge(parts, name=animation.name)
    return merged, (textures if any(t is not None for t in textures) else None)


def save_frame(animation, path, time: float = 0.0, ascii: bool = False) -> Path:
    """Write the frame at ``time`` to an .obj (+ .mtl and its texture images), .stl
    or .ply file; ``ascii`` picks text STL/PLY instead of binary."""
    ext = mesh_format(path)  # a bad extension fails before the frame is built
    mesh, textures = frame_mesh_textures(animation, time)
    return save_mesh(mesh, path, ascii=ascii, textures=textures if ext == ".obj" else None)


def gltf_meshes(path, time: float = 0.0) -> dict[str, Mesh]:
    """The meshes of a glTF file in world coordinates (Z-up) at ``time``, by instance
    path, each with its material colour as face colours."""
    anim = load_gltf(path)
    frame = anim.evaluate(float(time))
    out = {}
    for p, m, mesh, mat in zip(frame.paths, frame.matrices, frame.meshes, frame.materials):
        if abs(np.linalg.det(m[:3, :3])) < 1e-300:
            continue  # a hidden flipbook page
        out[p] = _colored(mesh.transformed(m), mat).replace(name=p.rsplit("/", 1)[-1])
    return out


def import_mesh(path) -> Mesh:
    """One :class:`Mesh` from an .obj, .stl, .ply, .glb or .gltf file (a glTF scene's
    meshes are merged in world coordinates)."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in IMPORT_FORMATS:
        raise FormatError(f"cannot import {str(path)!r}: unknown mesh format {ext or '(none)'!r}; "
                          f"valid: {', '.join(IMPORT_FORMATS)}")
    if ext in MESH_FORMATS:
        return load_mesh(path)
    meshes = list(gltf_meshes(path).values())
    if not meshes:
        raise FormatError(f"{str(path)!r} holds no triangle meshes")
    return merge(meshes, name=path.stem)
