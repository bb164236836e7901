"""The binary buffer of a glTF export: its bytes, buffer views and accessors, built as
arrays (float32, or uint32 indices) and raw bytes (images) are added; offsets and
lengths in bytes, each view aligned to 4 bytes as glTF asks."""

from __future__ import annotations

import numpy as np

_FLOAT, _UINT = 5126, 5125
_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


class Buffer:
    """The binary buffer, its views and accessors, built as arrays are added."""

    def __init__(self, doc: dict):
        self.doc = doc
        self.chunks: list[bytes] = []
        self.length = 0

    def add(self, array, *, target=None, minmax=False, integer=False) -> int:
        a = np.ascontiguousarray(array, dtype=np.uint32 if integer else np.float32)
        count = a.shape[0]
        width = int(np.prod(a.shape[1:])) if a.ndim > 1 else 1
        data = a.tobytes()
        pad = (-self.length) % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.length += pad
        view = {"buffer": 0, "byteOffset": self.length, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.chunks.append(data)
        self.length += len(data)
        self.doc.setdefault("bufferViews", []).append(view)
        acc = {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": _UINT if integer else _FLOAT,
               "count": int(count), "type": _TYPES[width]}
        if minmax and count:
            flat = a.reshape(count, width)
            acc["min"] = [float(x) for x in flat.min(axis=0)]
            acc["max"] = [float(x) for x in flat.max(axis=0)]
        self.doc.setdefault("accessors", []).append(acc)
        return len(self.doc["accessors"]) - 1

    def add_bytes(self, data: bytes) -> int:
        """A buffer view of raw bytes (an image); returns its index."""
        pad = (-self.length) % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.length += pad
        self.doc.setdefault("bufferViews", []).append({"buffer": 0, "byteOffset": self.length,
                                                        "byteLength": len(data)})
        self.chunks.append(data)
        self.length += len(data)
        return len(self.doc["bufferViews"]) - 1

    def bytes(self) -> bytes:
        blob = b"".join(self.chunks)
        return blob + b"\0" * ((-len(blob)) % 4)
