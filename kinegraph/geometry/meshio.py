"""Reading and writing meshes as OBJ (+MTL), STL (binary or ASCII) and PLY.

OBJ is written and read here directly (it is a few lines of text, and doing it
ourselves keeps face colours as one material per colour and keeps vertex order);
STL and PLY go through trimesh. What each format keeps:

- OBJ: vertices in full precision, polygons, face colours (``usemtl`` + an MTL file
  beside it with one ``Kd`` material per colour), vertex colours (``v x y z r g b``),
  explicit normals (``vn``), texture coordinates (``vt``, v up as in kinegraph) and
  texture images (``map_Kd`` in the MTL, ``-clamp on`` for clamped textures, the image
  written beside the MTL; :func:`load_obj` reads them back).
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
from kinegraph.io.texture_files import TextureFiles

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


def save_mesh(mesh: Mesh, path, ascii: bool = False, textures=None) -> Path:
    """Write ``mesh`` to ``path``; the extension picks the format (.obj, .stl, .ply).

    ``ascii`` chooses text over binary for STL and PLY (OBJ is always text). An OBJ
    with face colours also writes ``<stem>.mtl`` beside it. ``textures`` (OBJ only): a
    :class:`~kinegraph.scene.texture.Texture` for the whole mesh, or one Texture or
    None per triangle; the MTL then names each image (``map_Kd``) and the images are
    written beside it (``<stem>_<texture name>.png``). Returns the path.
    """
    if not isinstance(mesh, Mesh):
        raise FormatError(f"save_mesh: got a {type(mesh).__name__}, not a Mesh")
    path = Path(path)
    ext = mesh_format(path, "write")
    face_textures = _face_textures(mesh, textures)
    if face_textures is not None and ext != ".obj":
        raise FormatError(f"cannot write textures to {str(path)!r}: {ext[1:].upper()} keeps no "
                          "images; write an .obj (+ .mtl), .glb, .gltf, .wrl or .iv file")
    # OBJ writes its MTL beside it: both are staged under their final names
    # (a missing folder is an error here, as for the other exchange formats' writers)
    output = AtomicFiles(path, make_folder=False) if ext == ".obj" else AtomicFile(path, make_folder=False)
    try:
        with output as staged:
            _write(mesh, staged, ext, ascii, face_textures)
    except OSError as exc:
        raise FormatError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    return path


def _face_textures(mesh: Mesh, textures):
    """``textures`` as one Texture or None per triangle (None when no face has one)."""
    if textures is None:
        return None
    per_face = [textures] * mesh.triangle_count if not isinstance(textures, (list, tuple)) else list(textures)
    if len(per_face) != mesh.triangle_count:
        raise FormatError(f"save_mesh: {len(per_face)} textures for the {mesh.triangle_count} triangles "
                          f"of mesh {mesh.name!r}; give one Texture, or one Texture or None per triangle")
    if all(t is None for t in per_face):
        return None
    if not mesh.has_uvs:
        raise FormatError(f"mesh {mesh.name!r} has a texture but no texture coordinates; build it "
                          "with a builder that makes UVs or give uvs=")
    return per_face


def _write(mesh: Mesh, path: Path, ext: str, ascii: bool, face_textures=None) -> None:
    if ext == ".obj":
        if face_textures is None:
            _write_obj(mesh, path)
        else:
            _write_obj(mesh, path, face_textures)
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
            return _read_obj(path, name)[0]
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
def _obj_materials(mesh: Mesh, face_textures):
    """(per-face material index or None, MTL material lines by name) of a mesh: one
    ``Kd`` material per face colour, one ``map_Kd`` material per texture (and per
    colour × texture where both are given), the texture of each or None."""
    colors = mesh.face_colors
    if colors is None and face_textures is None:
        return None, {}
    n = mesh.triangle_count
    if colors is not None:
        palette, which = np.unique(np.round(colors, 6), axis=0, return_inverse=True)
        which = which.reshape(-1)
    else:
        palette, which = None, np.full(n, -1)
    tex_of = np.full(n, -1)
    keys: dict = {}          # texture key → (index, texture)
    if face_textures is not None:
        for k, t in enumerate(face_textures):
            if t is not None:
                tex_of[k] = keys.setdefault(t.key, (len(keys), t))[0]
    textures = {i: t for i, t in keys.values()}
    pairs, face_mtl = {}, np.zeros(n, dtype=np.int64)
    for k, pair in enumerate(zip(which.tolist(), tex_of.tolist())):
        face_mtl[k] = pairs.setdefault(pair, len(pairs))
    names, lines = [], {}
    for (c, t), _ in sorted(pairs.items(), key=lambda item: item[1]):
        name = "_".join(([f"color_{c}"] if c >= 0 else []) + ([f"texture_{t}"] if t >= 0 else [])) \
            or "untextured"
        body = ["Ka 0 0 0"]
        if c >= 0:
            rgb = palette[c]
            body.append(f"Kd {rgb[0]:.6g} {rgb[1]:.6g} {rgb[2]:.6g}")
        elif t < 0:
            body.append("Kd 0.8 0.8 0.8")   # the renderer's default grey
        body.append("illum 1")
        names.append(name)
        lines[name] = (body, textures.get(t))
    return [names[i] for i in face_mtl], lines


def _write_obj(mesh: Mesh, path: Path, face_textures=None) -> None:
    lines = [f"# written by kinegraph: {mesh.vertex_count} vertices, "
             f"{mesh.triangle_count} triangles"]
    face_mtl, materials = _obj_materials(mesh, face_textures)
    if face_mtl is not None:
        images = TextureFiles(path.stem)
        mtl = path.with_suffix(".mtl")
        mtl_lines = ["# written by kinegraph"]
        for name, (body, texture) in materials.items():
            if texture is not None:
                clamp = "-clamp on " if texture.wrap == "clamp" else ""
                body = [*body, f"map_Kd {clamp}{images.name(texture)}"]
            mtl_lines += [f"newmtl {name}", *body, ""]
        mtl.write_text("\n".join(mtl_lines))
        images.write(path.parent)
        lines.append(f"mtllib {mtl.name}")
    lines.append(f"o {mesh.name}")
    v = mesh.vertices
    if mesh.vertex_colors is not None:
        rows = np.hstack([v, mesh.vertex_colors])
        lines += [f"v {r[0]!r} {r[1]!r} {r[2]!r} {r[3]:.6g} {r[4]:.6g} {r[5]:.6g}"
                  for r in rows.tolist()]
    else:
        lines += [f"v {x!r} {y!r} {z!r}" for x, y, z in v.tolist()]
    uvs = mesh.has_uvs
    if uvs:
        lines += [f"vt {u!r} {w!r}" for u, w in np.asarray(mesh.uvs).tolist()]
    normals = mesh.has_explicit_normals
    if normals:
        lines += [f"vn {x!r} {y!r} {z!r}" for x, y, z in mesh.normals.tolist()]
    t = mesh.triangles + 1
    # v, v/vt, v//vn or v/vt/vn: kinegraph's uvs and normals are per vertex, so their
    # indices are the vertex's own
    corner = {(False, False): "{0}", (True, False): "{0}/{0}", (False, True): "{0}//{0}",
              (True, True): "{0}/{0}/{0}"}[uvs, normals]
    faces = ["f " + " ".join(corner.format(i) for i in tri) for tri in t.tolist()]
    if face_mtl is None:
        lines += faces
    else:
        # A usemtl line wherever the material changes: triangle order is kept exactly,
        # and a polyhedron's polygons (consecutive, one colour each) stay compact.
        current = None
        for k in range(len(faces)):
            if face_mtl[k] != current:
                current = face_mtl[k]
                lines.append(f"usemtl {current}")
            lines.append(faces[k])
    path.write_text("\n".join(lines) + "\n")


# map_Kd options and how many values each takes (the file name follows them)
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1, "-imfchan": 1,
                "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1}


def _map_file(parts: list[str]) -> tuple[str, bool]:
    """(file name, clamped) of a ``map_Kd [options] file`` line's words after map_Kd."""
    clamp, i = False, 0
    while i < len(parts) - 1 and parts[i].lower() in _MAP_OPTIONS:
        option, most = parts[i].lower(), _MAP_OPTIONS[parts[i].lower()]
        i += 1
        if option == "-clamp":
            clamp = parts[i].lower() == "on"
        taken = 0
        # -o, -s and -t take one to three numbers; the last word is always the file
        while taken < most and i < len(parts) - 1 and (option not in ("-o", "-s", "-t")
                                                       or _is_number(parts[i])):
            i, taken = i + 1, taken + 1
    return " ".join(parts[i:]), clamp


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_mtl(path: Path) -> dict[str, dict]:
    """Material name → {"Kd": RGB or None, "map": (image path, clamped) or None}."""
    out, current = {}, None
    if not path.is_file():
        return out
    for raw in path.read_text(errors="replace").splitlines():
        parts = raw.split()
        if not parts:
            continue
        if parts[0] == "newmtl" and len(parts) > 1:
            current = " ".join(parts[1:])
            out.setdefault(current, {"Kd": None, "map": None})
        elif parts[0] == "Kd" and current is not None and len(parts) >= 4:
            out[current]["Kd"] = tuple(min(1.0, max(0.0, float(x))) for x in parts[1:4])
        elif parts[0] == "map_Kd" and current is not None and len(parts) > 1:
            name, clamp = _map_file(parts[1:])
            if name:
                out[current]["map"] = (path.parent / name, clamp)
    return out


def load_obj(path, name: str | None = None):
    """An .obj file's mesh and the texture of its faces: ``(Mesh, Texture or None)``.

    The texture is the ``map_Kd`` image of the first textured material the faces use
    (a Mesh carries one texture; further images are not read), its wrap ``clamp``
    when the MTL says ``-clamp on``. The mesh keeps the file's ``vt`` coordinates as
    its uvs: a position given several texture coordinates (a seam) becomes one vertex
    per coordinate.
    """
    path = Path(path)
    mesh_format(path, "read")
    if not path.is_file():
        raise FormatError(f"cannot read {str(path)!r}: no such file")
    try:
        mesh, image = _read_obj(path, name or path.stem)
    except GeometryError as exc:
        raise FormatError(f"cannot read {str(path)!r} as OBJ: {exc.one_line()}") from None
    except UnicodeDecodeError:
        raise FormatError(f"cannot read {str(path)!r} as OBJ: it is not a text file "
                          f"({_READABLE})") from None
    if image is None:
        return mesh, None
    from kinegraph.scene.texture import Texture  # Pillow behind it, on first use: start-up speed

    file, clamp = image
    texture = Texture(file, wrap="clamp" if clamp else "repeat", name=Path(file).stem)
    return mesh, texture


def _index(token: str, count: int) -> int | None:
    """A 1-based (or negative, counted back) OBJ index as 0-based; None when empty."""
    if not token:
        return None
    i = int(token)
    return i - 1 if i > 0 else count + i


def _split_seams(count: int, faces, corner_uvs, texcoords):
    """(source vertex of each vertex, faces on those vertices, uvs (M, 2)): each
    (position, texture coordinate) pair used becomes one vertex. A position keeps its
    own index for the first coordinate it is given, so a file without seams keeps its
    vertex order; corners without a coordinate get (0, 0)."""
    table = np.array(texcoords, dtype=np.float64).reshape(-1, 2)
    source, uvs = list(range(count)), [(0.0, 0.0)] * count
    new_of: dict[tuple, int] = {}
    claimed: set[int] = set()
    new_faces = []
    for face, ids in zip(faces, corner_uvs):
        out = []
        for v, t in zip(face, ids):
            if t is not None and not 0 <= t < len(table):
                raise FormatError(f"a face refers to texture coordinate {t + 1}, but only "
                                  f"{len(table)} vt lines are given")
            key = (v, t)
            if key not in new_of:
                if v in claimed:
                    new_of[key] = len(source)
                    source.append(v)
                    uvs.append((0.0, 0.0))
                else:
                    new_of[key] = v
                    claimed.add(v)
                uvs[new_of[key]] = tuple(table[t]) if t is not None else (0.0, 0.0)
            out.append(new_of[key])
        new_faces.append(out)
    return np.asarray(source), new_faces, np.asarray(uvs, dtype=np.float64).reshape(-1, 2)


def _read_obj(path: Path, name: str):
    verts, vcols, faces, face_mtl = [], [], [], []
    vnormals, corner_normals = [], []     # vn lines; per face, each corner's vn or None
    texcoords, corner_uvs = [], []        # vt lines; per face, each corner's vt or None
    materials: dict[str, dict] = {}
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
                elif key == "vt":
                    u = float(parts[1])
                    texcoords.append([u, float(parts[2]) if len(parts) > 2 else 0.0])
                elif key == "vn":
                    vnormals.append([float(x) for x in parts[1:4]])
                elif key == "f":
                    face, normal_ids, uv_ids = [], [], []
                    for token in parts[1:]:
                        fields = token.split("/")
                        i = int(fields[0])
                        normal_ids.append(_index(fields[2], len(vnormals)) if len(fields) > 2 else None)
                        uv_ids.append(_index(fields[1], len(texcoords)) if len(fields) > 1 else None)
                        j = i - 1 if i > 0 else len(verts) + i   # OBJ counts from 1
                        if not 0 <= j < len(verts):
                            raise FormatError(
                                f"cannot read {str(path)!r} as OBJ: line {lineno} "
                                f"{raw.strip()!r} refers to vertex {i}, but only "
                                f"{len(verts)} vertices are defined before it")
                        face.append(j)
                    faces.append(face)
                    corner_normals.append(normal_ids)
                    corner_uvs.append(uv_ids)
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
    # a material with only an image (no Kd) colours nothing: the texture does
    used = [materials.get(m) if m else None for m in face_mtl]
    if any(u is not None and u["Kd"] is not None for u in used) or \
            any(m is not None and m not in materials for m in face_mtl):
        colors = [(u["Kd"] or (1.0, 1.0, 1.0)) if u else (1.0, 1.0, 1.0) for u in used]
    vertex_rows = np.array(verts, dtype=np.float64).reshape(-1, 3)
    uvs = None
    has_vt = any(t is not None for ids in corner_uvs for t in ids)
    if has_vt:
        try:
            source, faces_used, uvs = _split_seams(len(verts), faces, corner_uvs, texcoords)
        except FormatError as exc:
            raise FormatError(f"cannot read {str(path)!r} as OBJ: {exc}") from None
    else:
        source, faces_used = np.arange(len(verts)), faces
    mesh = polyhedron(vertex_rows[source], faces_used, colors, name=name)
    if colors is None and len(vcols) == len(verts) and verts:
        mesh = mesh.replace(vertex_colors=np.clip(np.array(vcols)[source], 0.0, 1.0))
    normals = _vertex_normals(vnormals, faces_used, corner_normals, len(source))
    if normals is not None:
        mesh = mesh.replace(normals=normals)
    if uvs is not None:
        mesh = mesh.replace(uvs=uvs)
    # the image of the first textured material used: (path, clamped) or None
    return mesh, next((u["map"] for u in used if u is not None and u["map"] is not None), None)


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
