"""Exports of a studio document: one downloadable file per exchange format.

:func:`export_document` builds the document (its JSON form) and writes it through
:func:`kinegraph.io.export` into a private temporary folder, so that a download is
always a whole file and nothing half-written is ever served. Formats that write
several files are made into one: a ``.gltf`` gets its ``.bin`` embedded as a base64
``data:`` URI; VRML and Inventor files carry their interpolators inline, and the
``.motion`` side files (one per storyboard segment) are left out of the download.
Mesh formats (obj, stl, ply) are stills of the scene at 0 s; the OBJ's ``.mtl``
is left out too (the colours are lost, the geometry is whole).
"""

from __future__ import annotations

import base64
import json
import shutil
import tempfile
from pathlib import Path
from urllib.parse import unquote

from kinegraph.errors import FormatError
from kinegraph.io import export
from kinegraph.studio.builder import Builder
from kinegraph.studio.document import dumps

#: format → media type of the download
MEDIA_TYPES = {
    "glb": "model/gltf-binary",
    "gltf": "model/gltf+json",
    "wrl": "model/vrml",
    "iv": "application/x-inventor",
    "obj": "model/obj",
    "stl": "model/stl",
    "ply": "application/x-ply",
    "kgproj": "application/json",
}
FORMATS = tuple(MEDIA_TYPES)


def check_format(fmt: str) -> str:
    if fmt not in MEDIA_TYPES:
        raise FormatError(f"export format {str(fmt)[:20]!r}: expected one of "
                          + ", ".join(FORMATS))
    return fmt


def _embed_buffers(path: Path) -> bytes:
    """The text of a ``.gltf`` with every buffer file beside it embedded as a data URI."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    for buffer in doc.get("buffers", []):
        uri = buffer.get("uri")
        if uri and not uri.startswith("data:"):
            blob = (path.parent / unquote(uri)).read_bytes()
            buffer["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return json.dumps(doc, separators=(",", ":")).encode("utf-8")


def export_document(doc: dict, fmt: str, builder=None, scratch=None) -> bytes:
    """The bytes of ``doc`` (a document's JSON form) exported as ``fmt`` (one of
    :data:`FORMATS`). ``builder``: a :class:`kinegraph.studio.builder.Builder` to
    build with (its mesh cache and asset store); ``scratch``: the folder for the
    temporary files (default: the system's). Raises a KinegraphError when the
    exporter refuses the scene."""
    check_format(fmt)
    if fmt == "kgproj":
        return dumps(doc).encode("utf-8")
    result = (builder or Builder()).build(doc)
    if scratch is not None:
        Path(scratch).mkdir(parents=True, exist_ok=True)
    folder = Path(tempfile.mkdtemp(prefix=".export-", dir=scratch))
    try:
        path = folder / f"scene.{fmt}"
        export(result.animation, path)
        if fmt == "gltf":
            return _embed_buffers(path)
        return path.read_bytes()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
