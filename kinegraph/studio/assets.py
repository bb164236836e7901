"""Uploaded assets: meshes (OBJ, STL, PLY, glTF), pictures (PNG, JPEG) and videos (MP4,
WebM, QuickTime), stored once by content hash.

``DIR/assets/HASH.EXT`` is the uploaded file (HASH: the SHA-256 of its bytes, 64
hex digits; EXT its format) and ``DIR/assets/HASH.json`` what was read from it
(``asset``, ``name``, ``format``, ``kind``, and ``vertices``, ``faces`` for a mesh or
``width``, ``height`` (pixels) for a picture or video, and ``frames`` (decoded at
upload, at most :data:`MAX_COUNTED_FRAMES` counted), ``fps`` for a video). The same file uploaded
twice, to one project or several, is stored once. Which projects use which asset is
a table of each project's database, ``kinegraph_assets`` (``asset``, ``name``,
``added``). Files are parsed with kinegraph's loaders (:func:`load_mesh`,
:func:`load_gltf`; a glTF scene is merged into one mesh at t = 0), pictures with
Pillow and videos with PyAV (a video stream whose first frame decodes); a file that
does not open is not kept.

A recipe ``{"type": "mesh_asset", "asset": HASH}`` builds that mesh
(:meth:`AssetStore.mesh`); a render job's ``matte`` names a picture or video
(:meth:`AssetStore.matte_file`).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import sqlite3
import time
from pathlib import Path

from kinegraph.errors import KinegraphError

MESH_FORMATS = ("obj", "stl", "ply", "glb", "gltf")
PICTURE_FORMATS = ("png", "jpg", "jpeg")
VIDEO_FORMATS = ("mp4", "webm", "mov")
FORMATS = MESH_FORMATS + PICTURE_FORMATS + VIDEO_FORMATS
KINDS = {**{f: "mesh" for f in MESH_FORMATS}, **{f: "image" for f in PICTURE_FORMATS},
         **{f: "video" for f in VIDEO_FORMATS}}
MAX_COUNTED_FRAMES = 100_000   # a video's frames counted at upload (decoding them all)
MAX_PICTURE_PIXELS = 64_000_000  # width × height of a picture or video frame
MAX_ASSET_BYTES = 32 * 1024 * 1024
HASH = re.compile(r"[0-9a-f]{64}")
MAX_NAME = 200


class AssetError(KinegraphError):
    """An asset that cannot be stored or found."""


def check_hash(value, where: str = "asset") -> str:
    if not isinstance(value, str) or not HASH.fullmatch(value):
        raise AssetError(f"{where} = {str(value)[:70]!r}: expected the SHA-256 of an uploaded "
                         "file (64 lower-case hex digits)")
    return value


def asset_format(name) -> str:
    """The format of an uploaded file, from its name's extension."""
    if not isinstance(name, str) or not name.strip() or len(name) > MAX_NAME \
            or any(ord(c) < 32 for c in name):
        raise AssetError(f"name = {str(name)[:40]!r}: expected a file name such as part.obj "
                         f"(1–{MAX_NAME} printable characters)")
    ext = Path(name).suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise AssetError(f"name = {name[:60]!r}: unknown format {ext or '(none)'!r}; valid: "
                         "meshes ." + ", .".join(MESH_FORMATS) + "; pictures ."
                         + ", .".join(PICTURE_FORMATS) + "; videos ." + ", .".join(VIDEO_FORMATS))
    return ext


def _picture_info(path: Path, name: str) -> dict:
    """Width and height of a picture file, opened (and fully decoded) by Pillow."""
    from PIL import Image  # Pillow on first use: start-up speed

    try:
        with Image.open(path) as picture:
            if picture.width * picture.height > MAX_PICTURE_PIXELS:
                raise AssetError(f"{name[:60]!r}: {picture.width}×{picture.height} pixels; at "
                                 f"most {MAX_PICTURE_PIXELS} pixels are accepted")
            picture.load()
            return {"width": int(picture.width), "height": int(picture.height)}
    except AssetError:
        raise
    except Exception as exc:  # Pillow's own errors on a broken file: one line
        raise AssetError(f"{name[:60]!r}: not a readable picture ({' '.join(str(exc).split())[:200]}); "
                         "valid pictures are PNG or JPEG files") from None


def _video_info(path: Path, name: str) -> dict:
    """Size, frame count and rate of a video file, opened by PyAV (its first video
    stream; the frames are decoded to count them, up to MAX_COUNTED_FRAMES)."""
    import av  # PyAV on first use: start-up speed

    try:
        with av.open(str(path)) as container:
            if not container.streams.video:
                raise AssetError(f"{name[:60]!r}: the file has no video stream; valid videos "
                                 "are MP4, WebM or QuickTime files with one")
            stream = container.streams.video[0]
            frames, width, height = 0, 0, 0
            for frame in container.decode(stream):
                if not frames:
                    width, height = frame.width, frame.height
                frames += 1
                if frames >= MAX_COUNTED_FRAMES:
                    break
            rate = float(stream.average_rate) if stream.average_rate else None
    except AssetError:
        raise
    except Exception as exc:  # PyAV's own errors on a broken file: one line
        raise AssetError(f"{name[:60]!r}: not a readable video ({' '.join(str(exc).split())[:200]}); "
                         "valid videos are MP4, WebM or QuickTime files") from None
    if not frames:
        raise AssetError(f"{name[:60]!r}: no video frame decodes; valid videos are MP4, WebM or "
                         "QuickTime files with at least one frame")
    if width * height > MAX_PICTURE_PIXELS:
        raise AssetError(f"{name[:60]!r}: {width}×{height} pixels; at most "
                         f"{MAX_PICTURE_PIXELS} pixels a frame are accepted")
    return {"width": int(width), "height": int(height), "frames": frames, "fps": rate}


def _inspect(path: Path, fmt: str, name: str) -> dict:
    """What is read from an uploaded file: mesh counts, or picture/video size."""
    kind = KINDS[fmt]
    if kind == "image":
        return {"kind": kind, **_picture_info(path, name)}
    if kind == "video":
        return {"kind": kind, **_video_info(path, name)}
    mesh = _read(path, fmt)
    return {"kind": kind, "vertices": int(len(mesh.vertices)), "faces": int(len(mesh.triangles))}


def kind_of(info: dict) -> str:
    """An asset's kind (``mesh``, ``image``, ``video``); entries stored before kinds
    existed are meshes."""
    return info.get("kind") or KINDS.get(info.get("format"), "mesh")


def _read(path: Path, fmt: str):
    """The mesh in a file (parsed by kinegraph's loaders)."""
    if fmt in ("glb", "gltf"):
        from kinegraph.io.gltf import load_gltf  # readers on first use: start-up speed
        from kinegraph.io.meshfiles import frame_mesh  # readers on first use: start-up speed

        return frame_mesh(load_gltf(path), 0.0)
    from kinegraph.geometry.meshio import load_mesh  # trimesh on first use: start-up speed

    return load_mesh(path)


class AssetStore:
    """The assets under ``folder`` (created when missing)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self._meshes: dict = {}

    def info(self, asset: str) -> dict | None:
        check_hash(asset)
        try:
            return json.loads((self.folder / f"{asset}.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def add(self, name: str, data: bytes) -> dict:
        """Store and parse an uploaded file; what was read from it (see the module's
        docstring). Raises AssetError when it is too large or does not parse."""
        fmt = asset_format(name)
        if len(data) > MAX_ASSET_BYTES:
            raise AssetError(f"{name[:60]!r}: {len(data)} bytes; at most {MAX_ASSET_BYTES} are "
                             "accepted")
        asset = hashlib.sha256(data).hexdigest()
        known = self.info(asset)
        if known is not None:
            return {**known, "name": name}
        self.folder.mkdir(parents=True, exist_ok=True)
        staged = self.folder / f".{asset}.{os.getpid()}.{fmt}"
        staged.write_bytes(data)
        try:
            read = _inspect(staged, fmt, name)
        except AssetError:
            staged.unlink(missing_ok=True)
            raise
        except KinegraphError as exc:
            staged.unlink(missing_ok=True)
            raise AssetError(f"{name[:60]!r}: {exc.one_line()}") from None
        except Exception as exc:  # a loader's own error on a hostile file: still one line
            staged.unlink(missing_ok=True)
            raise AssetError(f"{name[:60]!r}: not a readable {fmt.upper()} file "
                             f"({' '.join(str(exc).split())[:200]})") from None
        info = {"asset": asset, "name": name, "format": fmt, **read}
        os.replace(staged, self.folder / f"{asset}.{fmt}")
        meta = self.folder / f".{asset}.json.tmp"
        meta.write_text(json.dumps(info), encoding="utf-8")
        os.replace(meta, self.folder / f"{asset}.json")
        return info

    def mesh(self, asset, where: str = "recipe.asset"):
        """The mesh of an uploaded asset; AssetError naming the hash when missing."""
        asset = check_hash(asset, where)
        if asset in self._meshes:
            return self._meshes[asset]
        info = self.info(asset)
        if info is None or not (self.folder / f"{asset}.{info['format']}").is_file():
            raise AssetError(f"{where} {asset!r}: no such asset in this studio; upload the file "
                             "first (POST /api/projects/ID/assets?name=FILE)")
        if kind_of(info) != "mesh":
            raise AssetError(f"{where} {asset!r}: {info['name'][:60]!r} is a {kind_of(info)}, not "
                             "a mesh; give a mesh asset (." + ", .".join(MESH_FORMATS) + ")")
        mesh = _read(self.folder / f"{asset}.{info['format']}", info["format"])
        if len(self._meshes) > 64:
            self._meshes.clear()
        self._meshes[asset] = mesh
        return mesh

    # ------------------------------------------------------------ per project
    @staticmethod
    def _table(db: sqlite3.Connection) -> None:
        db.execute("CREATE TABLE IF NOT EXISTS kinegraph_assets "
                   "(asset TEXT PRIMARY KEY, name TEXT, added REAL)")

    def link(self, db_path, info: dict) -> None:
        """Record that the project of database ``db_path`` uses an asset."""
        db = sqlite3.connect(db_path, timeout=10)
        try:
            with db:
                self._table(db)
                db.execute("INSERT OR REPLACE INTO kinegraph_assets VALUES (?, ?, ?)",
                           (info["asset"], info["name"], time.time()))
        finally:
            db.close()

    def of_project(self, db_path) -> list[dict]:
        """The assets uploaded to a project, newest first."""
        db = sqlite3.connect(db_path, timeout=10)
        try:
            self._table(db)
            rows = db.execute("SELECT asset, name, added FROM kinegraph_assets "
                              "ORDER BY added DESC").fetchall()
        finally:
            db.close()
        out = []
        for asset, name, added in rows:
            info = self.info(asset)
            if info is not None:
                out.append({**info, "kind": kind_of(info), "name": name, "added": added})
        return out

    def file(self, asset: str) -> Path | None:
        """The stored file of an asset, or None."""
        info = self.info(asset)
        path = None if info is None else self.folder / f"{asset}.{info['format']}"
        return path if path is not None and path.is_file() else None

    def matte_file(self, db_path, asset, where: str = "matte") -> Path:
        """The stored picture or video of ``asset``, which the project of database
        ``db_path`` uploaded; AssetError naming ``where`` otherwise."""
        asset = check_hash(asset, where)
        entry = next((a for a in self.of_project(db_path) if a["asset"] == asset), None)
        if entry is None:
            raise AssetError(f"{where} = {asset!r}: not an asset of this project; upload a "
                             "picture or video first (POST /api/projects/ID/assets?name=FILE)")
        if entry["kind"] not in ("image", "video"):
            raise AssetError(f"{where} = {asset!r}: {entry['name'][:60]!r} is a {entry['kind']}; "
                             "a matte is a picture (." + ", .".join(PICTURE_FORMATS)
                             + ") or a video (." + ", .".join(VIDEO_FORMATS) + ")")
        path = self.file(asset)
        if path is None:
            raise AssetError(f"{where} = {asset!r}: the file is missing from the studio's assets; "
                             "upload it again")
        return path

    def thumbnail(self, asset, side: int = 96) -> bytes:
        """A PNG at most ``side`` pixels across of a picture or a video's first frame."""
        from PIL import Image  # Pillow on first use: start-up speed

        asset = check_hash(asset)
        info, path = self.info(asset), self.file(asset)
        if info is None or path is None or kind_of(info) == "mesh":
            raise AssetError(f"asset {asset!r}: no such picture or video in this studio")
        if kind_of(info) == "image":
            with Image.open(path) as picture:
                small = picture.convert("RGB")
        else:
            import av  # PyAV on first use: start-up speed

            with av.open(str(path)) as container:
                small = next(container.decode(video=0)).to_image().convert("RGB")
        small.thumbnail((side, side))
        out = io.BytesIO()
        small.save(out, format="PNG")
        return out.getvalue()

    def unlink(self, db_path, asset: str, others=()) -> bool:
        """Forget that the project of ``db_path`` uses ``asset``; the stored file goes
        too when none of the projects of databases ``others`` uses it any more.
        Returns whether the file was removed; AssetError when the project has no
        such asset."""
        check_hash(asset)
        db = sqlite3.connect(db_path, timeout=10)
        try:
            with db:
                self._table(db)
                gone = db.execute("DELETE FROM kinegraph_assets WHERE asset = ?", (asset,)).rowcount
        finally:
            db.close()
        if not gone:
            raise AssetError(f"asset {asset!r}: no such asset in this project; its assets are "
                             "listed by GET /api/projects/ID/assets")
        for other in others:
            if Path(other) != Path(db_path) and any(a["asset"] == asset for a in self._linked(other)):
                return False
        info = self.info(asset)
        for name in ([f"{asset}.{info['format']}"] if info else []) + [f"{asset}.json"]:
            (self.folder / name).unlink(missing_ok=True)
        self._meshes.pop(asset, None)
        return True

    def _linked(self, db_path) -> list[dict]:
        """The asset rows of one project's database (none when it cannot be read)."""
        try:
            db = sqlite3.connect(f"file:{Path(db_path)}?mode=ro", uri=True, timeout=10)
        except sqlite3.Error:
            return []
        try:
            rows = db.execute("SELECT asset FROM kinegraph_assets").fetchall()
        except sqlite3.Error:
            return []
        finally:
            db.close()
        return [{"asset": r[0]} for r in rows]


def nodes_using(doc: dict, asset: str) -> list[str]:
    """The ids of the document's nodes that use ``asset``: as their ``mesh_asset``
    recipe or as their material's texture (sorted)."""
    users = []
    for nid, node in (doc.get("nodes") or {}).items():
        if not isinstance(node, dict):
            continue
        recipe, material = node.get("recipe"), node.get("material")
        texture = material.get("texture") if isinstance(material, dict) else None
        if ((isinstance(recipe, dict) and recipe.get("type") == "mesh_asset" and recipe.get("asset") == asset)
                or (isinstance(texture, dict) and texture.get("asset") == asset)):
            users.append(str(nid))
    return sorted(users)
