"""glTF 2.0 import, the file itself: the JSON document and the bytes of each buffer
of a .glb (its JSON and BIN chunks) or of a .gltf (buffers in data URIs or in files
beside it), and accessors read from them; sizes and offsets in bytes.

A damaged file raises a :class:`~kinegraph.errors.FormatError` naming the file and
the item at fault.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.io.gltf.checked import Document

_JSON, _BIN = 0x4E4F534A, 0x004E4942


def read_gltf(path) -> tuple[dict, list[bytes]]:
    """The JSON document and the bytes of each buffer of a .glb or .gltf file."""
    path = Path(path)
    where = repr(str(path))
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise FormatError(f"cannot read {where}: {exc.strerror or exc}") from None
    if data[:4] == b"glTF":
        doc, bin_chunk = _glb_chunks(data, where)
    else:
        try:
            doc = json.loads(data.decode("utf-8"))
        except ValueError as exc:  # bad UTF-8, bad JSON, or an integer of over 4300 digits
            raise FormatError(f"{where} is neither a .glb nor glTF JSON ({exc})") from None
        bin_chunk = None
    if not isinstance(doc, dict):
        raise FormatError(f"{where}: the glTF JSON is a {type(doc).__name__}, not an object "
                          "with asset, nodes, meshes …")
    checked = Document(doc, [], where)
    blobs: list[bytes] = []
    for i, b in enumerate(checked.items("buffers")):
        uri = checked.field(b, "uri", f"buffer {i}", str, None)
        if uri is None:
            if bin_chunk is None:
                raise FormatError(f"{where}: buffer {i} has no uri and there is no BIN chunk")
            blobs.append(bin_chunk)
        elif uri.startswith("data:"):
            try:
                blobs.append(base64.b64decode(uri.partition(",")[2], validate=True))
            except binascii.Error as exc:
                raise FormatError(f"{where}: buffer {i}: its data URI is not base64 ({exc})") from None
        else:
            try:
                blobs.append((path.parent / unquote(uri)).read_bytes())
            except OSError as exc:
                raise FormatError(f"{where}: buffer file {uri!r} cannot be read "
                                  f"({exc.strerror or exc})") from None
    return doc, blobs


def _glb_chunks(data: bytes, where: str) -> tuple[object, bytes | None]:
    """The parsed JSON chunk and the BIN chunk (or None) of a .glb's bytes."""
    if len(data) < 12:
        raise FormatError(f"{where}: a .glb of {len(data)} bytes; its header alone takes 12")
    _, version, length = struct.unpack_from("<III", data, 0)
    if version != 2:
        raise FormatError(f"{where} is glTF version {version}; only 2.0 is read")
    offset, doc, bin_chunk = 12, None, None
    end = min(length, len(data))
    while offset + 8 <= end:
        size, kind = struct.unpack_from("<II", data, offset)
        if offset + 8 + size > len(data):
            raise FormatError(f"{where}: a .glb chunk at byte {offset} declares {size} bytes; the "
                              f"file ends {len(data) - offset - 8} bytes later (cut short?)")
        chunk = data[offset + 8: offset + 8 + size]
        if kind == _JSON:
            try:
                doc = json.loads(chunk.decode("utf-8"))
            except ValueError as exc:  # bad UTF-8, bad JSON, or an integer of over 4300 digits
                raise FormatError(f"{where}: the JSON chunk of the .glb is damaged ({exc})") from None
        elif kind == _BIN:
            bin_chunk = chunk
        offset += 8 + size
    if doc is None:
        raise FormatError(f"{where}: a .glb without a JSON chunk")
    return doc, bin_chunk


def _accessor(doc, blobs, index: int) -> np.ndarray:
    """Accessor ``index`` of a document and its buffers (as :func:`read_gltf` returns
    them) as a float64 (count, width) array."""
    return Document(doc, blobs, "glTF").accessor(index)
