"""Checked access to a parsed glTF document: every index, field and byte range the
reader uses is looked at before it is used, and a bad one raises a FormatError that
names the file and the item ("accessor 3: bufferView 9 does not exist (2 buffer
views)"). The reader therefore needs no blanket ``except``: a mistake in kinegraph's
own code stays a Python error instead of being blamed on the file."""

from __future__ import annotations

import math

import numpy as np

from kinegraph.errors import FormatError

COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
              5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
# top-level array → (one item, several items), as messages name them
_KINDS = {"accessors": ("accessor", "accessors"), "bufferViews": ("buffer view", "buffer views"),
          "buffers": ("buffer", "buffers"), "nodes": ("node", "nodes"), "meshes": ("mesh", "meshes"),
          "materials": ("material", "materials"), "cameras": ("camera", "cameras"),
          "scenes": ("scene", "scenes"), "animations": ("animation", "animations"),
          "images": ("image", "images"), "samplers": ("sampler", "samplers"),
          "textures": ("texture", "textures")}
_REQUIRED = object()


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    """A JSON number that is a finite float64 (a 400-digit integer is not)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def _shown(v) -> str:
    """``v`` for a message: short, and never failing (a 5000-digit integer has no repr)."""
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) > 10**40:
        return f"an integer of about {v.bit_length() * 0.30103:.0f} digits"
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


class Document:
    """A glTF JSON document and its buffers, read through checks.

    ``where`` names the file in messages. Every method returning part of the
    document raises :class:`~kinegraph.errors.FormatError` when that part is missing
    or of the wrong kind.
    """

    def __init__(self, doc: dict, blobs: list, where: str):
        self.doc, self.blobs, self.where = doc, blobs, where

    def error(self, message: str) -> FormatError:
        return FormatError(f"{self.where}: {message}")

    # ------------------------------------------------------------ structure
    def items(self, kind: str, doc: dict | None = None, owner: str | None = None) -> list:
        """A list of objects: a top-level array (``kind`` as in the file, e.g.
        "nodes") or, with ``doc``/``owner``, an array field of one object."""
        source = self.doc if doc is None else doc
        value = source.get(kind, [])
        where = kind if owner is None else f"{owner}: {kind}"
        if not isinstance(value, list):
            raise self.error(f"{where} is a {type(value).__name__}; expected a list")
        for i, item in enumerate(value):
            if not isinstance(item, dict):
                raise self.error(f"{where}[{i}] is a {type(item).__name__}; expected an object")
        return value

    def ref(self, kind: str, index, owner: str, field: str):
        """``index`` (the value of ``owner``'s ``field``) as an item of the top-level
        array ``kind``; returns (index, item)."""
        one, many = _KINDS[kind]
        items = self.items(kind)
        if not _is_int(index):
            raise self.error(f"{owner}: {field} is {index!r}; expected the index of a {one}")
        if not 0 <= index < len(items):
            raise self.error(f"{owner}: {field} {index} does not exist ({len(items)} {many})")
        return index, items[index]

    def field(self, entry: dict, key: str, owner: str, kind, default=_REQUIRED):
        """``entry[key]`` checked to be of ``kind`` (a type, or "number"); ``default``
        when absent (required when no default is given)."""
        if key not in entry:
            if default is _REQUIRED:
                raise self.error(f"{owner} has no {key!r}")
            return default
        v = entry[key]
        ok = _is_number(v) if kind == "number" else (_is_int(v) if kind is int else isinstance(v, kind))
        if not ok:
            want = "a finite number" if kind == "number" else f"a {getattr(kind, '__name__', kind)}"
            raise self.error(f"{owner}: {key} is {_shown(v)}; expected {want}")
        return v

    def numbers(self, entry: dict, key: str, owner: str, length: int, default=_REQUIRED) -> np.ndarray:
        """``entry[key]`` as a float64 array of ``length`` finite numbers."""
        if key not in entry:
            if default is _REQUIRED:
                raise self.error(f"{owner} has no {key!r}")
            return np.asarray(default, dtype=np.float64)
        v = entry[key]
        if not (isinstance(v, list) and len(v) == length and all(_is_number(x) for x in v)):
            raise self.error(f"{owner}: {key} is {v!r}; expected {length} finite numbers")
        return np.asarray(v, dtype=np.float64)

    def extras(self, entry: dict) -> dict:
        """kinegraph's own extras of an object ({} when absent or not ours)."""
        extras = entry.get("extras")
        ours = extras.get("kinegraph") if isinstance(extras, dict) else None
        return ours if isinstance(ours, dict) else {}

    # ------------------------------------------------------------ binary data
    def accessor(self, index, owner: str = "", field: str = "accessor") -> np.ndarray:
        """Accessor ``index`` as a float64 (count, width) array, its byte range
        checked against its buffer view and buffer."""
        index, acc = self.ref("accessors", index, owner or f"accessor {index}", field)
        me = f"accessor {index}"
        kind = self.field(acc, "type", me, str)
        if kind not in WIDTH:
            raise self.error(f"{me}: type {kind!r}; valid: {', '.join(WIDTH)}")
        component = self.field(acc, "componentType", me, int)
        if component not in COMPONENTS:
            raise self.error(f"{me}: componentType {component}; valid: "
                             f"{', '.join(str(c) for c in COMPONENTS)}")
        width, dtype = WIDTH[kind], np.dtype(COMPONENTS[component])
        count = self.field(acc, "count", me, int)
        if count < 0:
            raise self.error(f"{me}: count {count}; expected ≥ 0")
        if "sparse" in acc:
            raise self.error(f"{me} is sparse; sparse accessors are not read")
        if "bufferView" not in acc:
            return np.zeros((count, width))
        v_index, view = self.ref("bufferViews", acc["bufferView"], me, "bufferView")
        mv = f"buffer view {v_index}"
        b_index, _ = self.ref("buffers", self.field(view, "buffer", mv, int), mv, "buffer")
        blob = self.blobs[b_index]
        view_start = self.field(view, "byteOffset", mv, int, 0)
        view_length = self.field(view, "byteLength", mv, int)
        if view_start < 0 or view_length < 0 or view_start + view_length > len(blob):
            raise self.error(f"{mv}: bytes {view_start}..{view_start + view_length} lie outside "
                             f"buffer {b_index} ({len(blob)} bytes)")
        offset = self.field(acc, "byteOffset", me, int, 0)
        item = dtype.itemsize * width
        stride = self.field(view, "byteStride", mv, int, item)
        if offset < 0 or stride < item:
            raise self.error(f"{me}: byteOffset {offset} / byteStride {stride}; expected offset ≥ 0 "
                             f"and stride ≥ {item} (one {kind} of {dtype.name})")
        end = offset + (stride * (count - 1) + item if count else 0)
        if end > view_length:
            raise self.error(f"{me}: {count} × {kind} of {dtype.name} need {end} bytes; "
                             f"{mv} has {view_length}")
        rows = np.ndarray((count, width), dtype=dtype, buffer=blob, offset=view_start + offset,
                          strides=(stride, dtype.itemsize))
        out = rows.astype(np.float64)
        if acc.get("normalized") is True and dtype.kind in "iu":
            out /= float(np.iinfo(dtype).max)
        if not np.isfinite(out).all():
            raise self.error(f"{me} holds values that are not finite numbers")
        return out
