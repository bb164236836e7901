"""Reading and writing meshes as OBJ (+MTL), STL (binary or ASCII) and PLY.

OBJ is written and read here directly (it is a few lines of text, and doing it
ourselves keeps face colours as one material per colour and keeps vertex order);
STL and PLY go through trimesh. What each format keeps:

- OBJ: vertices in full precision, polygons, face colours (``usemtl`` + an MTL file
  beside it with one ``Kd`` material per colour), vertex colours (``v x y z r g b``),
  explicit normals (``vn``).
- STL: triangles only, single precision, no colours; shared vertices are re-welded
  on load.
- PLY: vertices, triangles, face or vertex colours (8-bit).

:data:`FORMATS` is the one table of mesh file formats: the exporters, the importers
and the command line all read it. Files are written atomically (see
:mod:`kinegraph.io.atomic`): an existing file is replaced only by a complete one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError, GeometryError
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.polyhedron import polyhedron
from kinegraph.io.atomic import AtomicFile, AtomicFiles

#: extension → what is written (the one table of mesh formats; order is the order shown)
FORMATS = {".obj": "Wavefront OBJ + MTL", ".stl": "STL", ".ply": "PLY"}


def mesh_format(path, verb: str = "write") -> str:
    """The extension of ``path`` (lower case) when it is a mesh format of
    :data:`FORMATS`; else a FormatError listing the valid ones (``verb``: "write" or
    "read", for the message)."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in FORMATS:
        raise FormatError(f"cannot {verb} {str(path)!r}: unknown mesh format "
                          f"{ext or '(no extension)'!r}; valid extensions are "
                          f"{', '.join(FORMATS)}")
    return ext


def save_mesh(mesh: Mesh, path, ascii: bool = False) -> Path:
    """Write ``mesh`` to ``path``; the extension picks the format (.obj, .stl, .ply).

    ``ascii`` chooses text over binary for STL and PLY (OBJ is always text). An OBJ
    with face colours also writes ``<stem>.mtl`` beside it. Returns the path.
    """
    if not isinstance(mesh, Mesh):
        raise FormatError(f"save_mesh: got a {type(mesh).__name__}, not a Mesh")
    path = Path(path)
    ext = mesh_format(path, "write")
    # OBJ writes its MTL beside it: both are staged under their final names
    # (a missing folder is an error here, as for the other exchange formats' writers)
    output = AtomicFiles(path, make_folder=False) if ext == ".obj" else AtomicFile(path, make_folder=False)
    try:
        with output as staged:
            _write(mesh, staged, ext, ascii)
    except OSError as exc:
        raise FormatError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    return path


def _write(mesh: Mesh, path: Path, ext: str, ascii: bool) -> None:
    if ext == ".obj":
        _write_obj(mesh, path)
    else:
        import trimesh.exchange.ply  # imported on first use: start-up speed
        import trimesh.exchange.stl  # imported on first use: start-up speed

        tm = mesh.to_trimesh()
        if ext == ".stl":
            data = (trimesh.exchange.stl.export_stl_ascii(tm).encode() if ascii
                    else trimesh.exchange.stl.export_stl(tm))
        else:
            data = trimesh.exchange.ply.export_ply(
                tm, encoding="ascii" if ascii else "binary", vertex_normal=False)
        path.write_bytes(data)


def load_mesh(path, name: str | None = None) -> Mesh:
    """Read a mesh from an .obj, .stl or .ply file (named after the file's stem)."""
    path = Path(path)
    ext = mesh_format(path, "read")
    name = name or path.stem
    if not path.is_file():
        raise FormatError(f"cannot read {str(path)!r}: no such file")
    try:
        if ext == ".obj":
            return _read_obj(path, name)
        return _read_with_trimesh(path, ext, name)
    except FormatError:
        raise
    except GeometryError as exc:
        raise FormatError(f"cannot read {str(path)!r} as {ext[1:].upper()}: "
                          f"{exc.one_line()}") from None
    except UnicodeDecodeError:
        raise FormatError(f"cannot read {str(path)!r} as {ext[1:].upper()}: it is not a text "
                          f"file ({_READABLE})") from None
    except Exception as exc:  # noqa: BLE001 - any parser failure means "unreadable"
        if ext == ".stl":
            _check_stl(path)  # a file not laid out as an STL is told so in those words
        # a parser's own missing helper module says nothing about the file: leave it out
        reason = "" if isinstance(exc, ImportError) else " ".join(str(exc).split())
        raise FormatError(f"cannot read {str(path)!r} as {ext[1:].upper()}: "
                          f"{reason + ' ' if reason else ''}(the file is damaged or is not "
                          f"{_ARTICLE[ext]} {ext[1:].upper()} mesh; {_READABLE})") from None


_READABLE = "kinegraph reads .obj, .stl (binary or ASCII) and .ply meshes"
_ARTICLE = {".obj": "an", ".stl": "an", ".ply": "a"}


def _check_stl(path: Path) -> None:
    """A FormatError unless ``path`` is laid out as an STL: binary (an 80-byte header,
    a uint32 triangle count n, then 50 bytes per triangle: 84 + 50 n bytes in all) or
    ASCII (text starting with ``solid``). Called once trimesh has failed (it reads
    some slightly malformed files, so it goes first), because its failures on other
    files name its own internals."""
    size = path.stat().st_size
    with path.open("rb") as f:
        head = f.read(84)
    if size >= 84 and 84 + 50 * int.from_bytes(head[80:84], "little") == size:
        return
    if head.lstrip()[:5].lower() == b"solid" and b"\0" not in head:
        return
    raise FormatError(f"cannot read {str(path)!r} as STL: it is neither a binary STL "
                      f"(84 + 50 bytes per triangle; this file has {size} bytes) nor an ASCII "
                      f"STL (text starting with 'solid'); {_READABLE}")


# ------------------------------------------------------------------------ OBJ
def _write_obj(mesh: Mesh, path: Path) -> None:
    lines = [f"# written by kinegraph: {mesh.vertex_count} vertices, "
             f"{mesh.triangle_count} triangles"]
    colors = mesh.face_colors
    if colors is not None:
        palette, which = np.unique(np.round(colors, 6), axis=0, return_inverse=True)
        which = which.reshape(-1)
        mtl = path.with_suffix(".mtl")
        mtl_lines = ["# written by kinegraph"]
        for k, rgb in enumerate(palette):
            mtl_lines += [f"newmtl color_{k}", "Ka 0 0 0",
                          f"Kd {rgb[0]:.6g} {rgb[1]:.6g} {rgb[2]:.6g}", "illum 1", ""]
        mtl.write_text("\n".join(mtl_lines))
        lines.append(f"mtllib {mtl.name}")
    lines.append(f"o {mesh.name}")
    v = mesh.vertices
    if mesh.vertex_colors is not None:
        rows = np.hstack([v, mesh.vertex_colors])
        lines += [f"v {r[0]!r} {r[1]!r} {r[2]!r} {r[3]:.6g} {r[4]:.6g} {r[5]:.6g}"
                  for r in rows.tolist()]
    else:
        lines += [f"v {x!r} {y!r} {z!r}" for x, y, z in v.tolist()]
    normals = mesh.has_explicit_normals
    if normals:
        lines += [f"vn {x!r} {y!r} {z!r}" for x, y, z in mesh.normals.tolist()]
    t = mesh.triangles + 1
    if normals:
        faces = [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in t.tolist()]
    else:
        faces = [f"f {a} {b} {c}" for a, b, c in t.tolist()]
    if colors is None:
        lines += faces
    else:
        # A usemtl line wherever the colour changes: triangle order is kept exactly,
        # and a polyhedron's polygons (consecutive, one colour each) stay compact.
        current = None
        for k in range(len(faces)):
            if which[k] != current:
                current = which[k]
                lines.append(f"usemtl color_{current}")
            lines.append(faces[k])
    path.write_text("\n".join(lines) + "\n")


def _read_mtl(path: Path) -> dict[str, tuple[float, float, float]]:
    out, current = {}, None
    if not path.is_file():
        return out
    for raw in path.read_text(errors="replace").splitlines():
        parts = raw.split()
        if not parts:
            continue
        if parts[0] == "newmtl" and len(parts) > 1:
            current = " ".join(parts[1:])
            out.setdefault(current, (1.0, 1.0, 1.0))
        elif parts[0] == "Kd" and current is not None and len(parts) >= 4:
            out[current] = tuple(min(1.0, max(0.0, float(x))) for x in parts[1:4])
    return out


def _read_obj(path: Path, name: str) -> Mesh:
    verts, vcols, faces, face_mtl = [], [], [], []
    vnormals, corner_normals = [], []     # vn lines; per face, each corner's vn or None
    materials: dict[str, tuple[float, float, float]] = {}
    current = None
    with path.open("r", errors="strict") as fh:
        for lineno, raw in enumerate(fh, 1):
            parts = raw.split("#", 1)[0].split()
            if not parts:
                continue
            key = parts[0]
            try:
                if key == "v":
                    verts.append([float(x) for x in parts[1:4]])
                    if len(parts) >= 7:
                        vcols.append([float(x) for x in parts[4:7]])
                elif key == "vn":
                    vnormals.append([float(x) for x in parts[1:4]])
                elif key == "f":
                    face, normal_ids = [], []
                    for token in parts[1:]:
                        fields = token.split("/")
                        i = int(fields[0])
                        n = int(fields[2]) if len(fields) > 2 and fields[2] else 0
                        normal_ids.append(n - 1 if n > 0 else len(vnormals) + n if n < 0
                                          else None)
                        j = i - 1 if i > 0 else len(verts) + i   # OBJ counts from 1
                        if not 0 <= j < len(verts):
                            raise FormatError(
                                f"cannot read {str(path)!r} as OBJ: line {lineno} "
                                f"{raw.strip()!r} refers to vertex {i}, but only "
                                f"{len(verts)} vertices are defined before it")
                        face.append(j)
                    faces.append(face)
                    corner_normals.append(normal_ids)
                    face_mtl.append(current)
                elif key == "usemtl":
                    current = " ".join(parts[1:])
                elif key == "mtllib":
                    materials.update(_read_mtl(path.parent / " ".join(parts[1:])))
            except ValueError:
                raise FormatError(f"cannot read {str(path)!r} as OBJ: line {lineno} "
                                  f"{raw.strip()!r} is not valid") from None
    if not faces:
        raise FormatError(f"cannot read {str(path)!r} as OBJ: it has no faces")
    if any(len(v) != 3 for v in verts):
        raise FormatError(f"cannot read {str(path)!r} as OBJ: a vertex line has fewer than "
                          "3 coordinates")
    colors = None
    if any(m is not None for m in face_mtl):
        colors = [materials.get(m, (1.0, 1.0, 1.0)) if m else (1.0, 1.0, 1.0)
                  for m in face_mtl]
    mesh = polyhedron(np.array(verts, dtype=np.float64).reshape(-1, 3), faces, colors,
                      name=name)
    if colors is None and len(vcols) == len(verts) and verts:
        mesh = mesh.replace(vertex_colors=np.clip(np.array(vcols), 0.0, 1.0))
    normals = _vertex_normals(vnormals, faces, corner_normals, len(verts))
    if normals is not None:
        mesh = mesh.replace(normals=normals)
    return mesh


def _vertex_normals(vnormals, faces, corner_normals, count: int):
    """Per-vertex normals (count, 3) from the faces' ``v//vn`` references, or None.

    A Mesh has one normal per vertex, so they are kept only when every vertex is
    given one and always the same one (as kinegraph writes them); files that give a
    vertex different normals on different faces (hard edges) fall back to derived
    normals rather than guessing.
    """
    if not vnormals or not faces:
        return None
    table = np.array(vnormals, dtype=np.float64).reshape(-1, 3)
    which = np.full(count, -1, dtype=np.int64)
    for face, ids in zip(faces, corner_normals):
        for v, n in zip(face, ids):
            if n is None or not 0 <= n < len(table) or which[v] not in (-1, n):
                return None
            which[v] = n
    used = np.unique(np.concatenate([np.asarray(f) for f in faces]))
    if np.any(which[used] < 0) or len(used) != count:
        return None
    n = table[which]
    length = np.linalg.norm(n, axis=1, keepdims=True)
    if not np.all(np.isfinite(n)) or np.any(length == 0):
        return None
    return n / length


# ----------------------------------------------------------------- STL and PLY
def _read_with_trimesh(path: Path, ext: str, name: str) -> Mesh:
    import trimesh  # imported on first use: start-up speed

    # STL stores each triangle with its own corners: weld them back (process=True).
    loaded = trimesh.load(str(path), file_type=ext[1:], process=(ext == ".stl"),
                          force="mesh")
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        if ext == ".stl":
            _check_stl(path)
        raise FormatError(f"cannot read {str(path)!r} as {ext[1:].upper()}: it holds no "
                          "triangles")
    return Mesh.from_trimesh(loaded, name=name)
