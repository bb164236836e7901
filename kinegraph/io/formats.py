"""Exporting by extension: the one table of exchange formats and :func:`export`.

========  ==========================  =========  =================================
ext       format                      motion     files written
========  ==========================  =========  =================================
.glb      glTF 2.0 binary             animated   one file
.gltf     glTF 2.0 JSON + .bin        animated   FILE.gltf, FILE.bin, FILE_*.png
.wrl      VRML97                      animated   FILE.wrl, FILE.SEGMENT.motion
.iv       Open Inventor 2.1           animated   FILE.iv, FILE.SEGMENT.motion
.obj      Wavefront OBJ + MTL         still      FILE.obj, FILE.mtl, FILE_*.png
.stl      STL                         still      one file
.ply      PLY                         still      one file
========  ==========================  =========  =================================

``FILE_*.png`` (or ``.jpg``): one image per distinct texture, beside the file; the
.wrl and .iv exports write them too, a .glb holds them inside. The mesh rows come
from :data:`kinegraph.geometry.meshio.FORMATS`. Every export is atomic (see
:mod:`kinegraph.io.atomic`): the files are written under temporary names and moved
over the old ones only when all are complete.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from kinegraph.animation import Animation
from kinegraph.errors import FormatError
from kinegraph.geometry.meshio import FORMATS as MESH_FORMATS
from kinegraph.geometry.meshio import save_mesh
from kinegraph.io.atomic import ensure_folder
from kinegraph.io.gltf import save_gltf
from kinegraph.io.inventor import save_inventor
from kinegraph.io.meshfiles import frame_mesh_textures
from kinegraph.io.vrml import save_vrml


class ExportFormat(NamedTuple):
    """One row of :data:`FORMATS`."""

    description: str
    animated: bool   # keeps the motion (else a still of one time)


FORMATS: dict[str, ExportFormat] = {
    ".glb": ExportFormat("glTF 2.0 binary", True),
    ".gltf": ExportFormat("glTF 2.0 JSON + .bin", True),
    ".wrl": ExportFormat("VRML97", True),
    ".iv": ExportFormat("Open Inventor 2.1", True),
    **{ext: ExportFormat(text, False) for ext, text in MESH_FORMATS.items()},
}


def export_format(path) -> str:
    """The extension of ``path`` (lower case) when :func:`export` writes it; else a
    FormatError listing the valid extensions."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise FormatError(f"cannot export {str(path)!r}: unknown format "
                          f"{ext or '(no extension)'!r}; valid extensions: {', '.join(FORMATS)}")
    return ext


def _as_animation(item):
    if isinstance(item, Animation):
        return item
    try:
        return Animation(item, name=getattr(item, "name", None) or "scene")
    except Exception:  # noqa: BLE001 - anything but a scene: say what is accepted
        raise FormatError(f"export: got a {type(item).__name__}; expected an Animation, or a "
                          "scene (a Node or a Model)") from None


def export(animation_or_scene, path, *, time: float | None = None,
           samples: float | None = None, ascii: bool = False) -> Path:
    """Write an Animation (or a scene: a Node or a Model, exported as it stands) to
    ``path`` in the format of its extension (see :data:`FORMATS`); return the path.

    time : seconds; write a still of the scene at that time instead of the animation.
        Mesh formats are always stills (at 0 s by default).
    samples : samples per second for sampled motion (default: the animation's fps).
    ascii : text STL/PLY instead of binary (other formats ignore it).

    The folder is created when missing. Nothing replaces an existing file until the
    whole export is written; on any failure the old files stay as they were.
    """
    ext = export_format(path)
    target = Path(path)
    animation = _as_animation(animation_or_scene)
    if time is not None:
        time = float(time)
        if not 0.0 <= time <= animation.duration:
            raise FormatError(f"--time {time:g}: the animation {animation.name!r} lasts "
                              f"{animation.duration:g} s; give a time in "
                              f"[0, {animation.duration:g}]")
    if ext in MESH_FORMATS:  # save_mesh writes atomically itself
        if target.is_dir():
            raise FormatError(f"cannot write {str(target)!r}: it is a folder")
        ensure_folder(target.parent, target)
        mesh, textures = frame_mesh_textures(animation, time or 0.0)
        return save_mesh(mesh, target, ascii=ascii, textures=textures if ext == ".obj" else None)
    if target.is_dir():
        raise FormatError(f"cannot write {str(target)!r}: it is a folder")
    ensure_folder(target.parent, target)
    _write(animation, target, ext, time, samples)   # each writer is atomic itself
    return target


def _write(animation, path: Path, ext: str, time, samples) -> None:
    if ext in (".glb", ".gltf"):
        save_gltf(animation, path, samples=samples, time=time)
    elif ext == ".wrl":
        save_vrml(animation, path, samples=samples, time=time)
    else:
        save_inventor(animation, path, samples=samples, time=time)
