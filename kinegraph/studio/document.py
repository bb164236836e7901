"""Writing studio documents from Python, and reading/writing ``.kgproj`` files.

A ``.kgproj`` file is the document's JSON form (UTF-8), the same dict the builder
reads and the studio's "download project" writes. :class:`Document` writes one::

    doc = Document("vase", fps=24)
    vase = doc.node("vase", recipe={"type": "revolve", "profile": [...]})
    doc.track(vase, "translation", [key(0, [0, 0, 0]), key(2, [1, 0, 0])])
    doc.save("vase.kgproj")

Ids are made here (random, like a browser client's); every method returns the id
of what it added, for later references.
"""

from __future__ import annotations

import json
import secrets
from pathlib import Path

from kinegraph.errors import FormatError
from kinegraph.studio.builder import build
from kinegraph.studio.migrate import migrate
from kinegraph.studio.schema import SCHEMA_VERSION, TOP_LEVEL

MAX_FILE_BYTES = 64 * 1024 * 1024


def new_id(prefix: str = "") -> str:
    """A random item id (12 hex digits after ``prefix``), as clients make them."""
    return f"{prefix}{secrets.token_hex(6)}"


def empty_document(name: str = "untitled", fps: float = 24.0) -> dict:
    """A document with every top-level key and nothing in it."""
    return {"meta": {"schema_version": SCHEMA_VERSION, "name": name, "fps": float(fps),
                     "duration": None, "width": 640, "height": 360,
                     "background": [1.0, 1.0, 1.0], "timing": "seconds"},
            "nodes": {}, "tracks": {}, "paths": {}, "increments": {},
            "storyboard": {"mode": "average", "segments": {}},
            "status": {"scene_version": None, "errors": {}}}


def key(time, value, interpolation: str = "linear", **extra) -> dict:
    """One track key: ``time`` (seconds, or a 0–1 fraction in a segment), ``value``;
    ``extra``: in_handle, out_handle ([dt, dvalue]), tension, continuity, bias."""
    value = [float(v) for v in value] if isinstance(value, (list, tuple)) else value
    return {"time": float(time), "value": value, "interpolation": interpolation, **extra}


def _plain(value):
    """Tuples and numpy values to JSON types (lists, floats)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):
        return _plain(value.tolist())
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value) if isinstance(value, float) else value
    raise FormatError(f"document value {value!r:.40} is not JSON (numbers, strings, lists, "
                      "objects)")


class Document:
    """A studio document being written from Python; ``data`` is its JSON form."""

    def __init__(self, name: str = "untitled", fps: float = 24.0, **meta):
        self.data = empty_document(name, fps)
        self.data["meta"].update(_plain(meta))

    def node(self, name: str, recipe: dict | None = None, *, parent: str | None = None,
             kind: str | None = None, translation=(0.0, 0.0, 0.0), rotation=(1.0, 0.0, 0.0, 0.0),
             scale=(1.0, 1.0, 1.0), material: dict | None = None, visible: bool = True,
             order: float | None = None, id: str | None = None, **extra) -> str:
        """Add a node (kind "mesh" when a recipe is given, else "group"); its id."""
        nid = id or new_id("n")
        siblings = [n for n in self.data["nodes"].values() if n["parent"] == parent]
        self.data["nodes"][nid] = _plain({
            "name": name, "parent": parent,
            "order": float(len(siblings) if order is None else order),
            "kind": kind or ("mesh" if recipe is not None else "group"), "recipe": recipe,
            "translation": translation, "rotation": rotation, "scale": scale,
            "material": material, "visible": visible, **extra})
        return nid

    def instance(self, name: str, of: str, **kwargs) -> str:
        """An instance node showing node ``of`` (sharing its subtree) again."""
        return self.node(name, kind="instance", instance_of=of, **kwargs)

    def track(self, target: str, prop: str, keys, *, start: float = 0.0,
              id: str | None = None) -> str:
        """A keyframe track of ``prop`` of node ``target`` (keys from :func:`key`)."""
        tid = id or new_id("t")
        self.data["tracks"][tid] = _plain({"target": target, "property": prop, "keys": list(keys),
                                           "start": start})
        return tid

    def path(self, target: str, control_points, *, degree: int = 3, orient: bool = False,
             speed: str = "parametric", start: float = 0.0, end: float | None = None,
             id: str | None = None, **extra) -> str:
        """A B-spline path that node ``target`` follows from ``start`` to ``end``."""
        pid = id or new_id("p")
        self.data["paths"][pid] = _plain({"target": target, "control_points": control_points,
                                          "degree": degree, "orient": orient, "speed": speed,
                                          "start": start, "end": end, **extra})
        return pid

    def increments(self, target: str, sequences, *, start: float = 0.0,
                   id: str | None = None) -> str:
        """Incremental motion: ``sequences`` of {frames, rotation (degrees/frame),
        scale, translation} applied to node ``target`` from ``start``."""
        iid = id or new_id("i")
        self.data["increments"][iid] = _plain({"target": target, "sequences": list(sequences),
                                               "start": start})
        return iid

    def segment(self, source, target, duration: float, *, tracks=(), actor: str | None = None,
                subtiming=None, id: str | None = None, timing: str | None = None) -> str:
        """A storyboard segment from event ``source`` to ``target`` driving ``tracks``
        (track, path or increments ids); ``timing`` its own timing mode (None: the
        storyboard's)."""
        sid = id or new_id("s")
        self.data["storyboard"]["segments"][sid] = _plain({
            "from": source, "to": target, "duration": duration, "actor": actor,
            "subtiming": subtiming, "tracks": list(tracks), "timing": timing})
        return sid

    def to_json(self) -> dict:
        return json.loads(json.dumps(self.data))

    def save(self, path) -> Path:
        return save(self.data, path)


def dumps(doc: dict) -> str:
    """The ``.kgproj`` text of a document (status left out: the server recomputes it)."""
    data = {k: v for k, v in doc.items() if k != "status"}
    return json.dumps(_plain(data), indent=1, sort_keys=True, allow_nan=False) + "\n"


def loads(text: str | bytes, where: str = "project file") -> dict:
    """A document from ``.kgproj`` text, migrated to the current schema version.
    Raises FormatError (its message starts with ``where``) for text that is not a JSON
    object; the fields themselves are checked by the builder."""
    try:
        if isinstance(text, bytes):
            text = text.decode("utf-8")   # JSON files are UTF-8; json would guess others
        data = json.loads(text)
    except (ValueError, UnicodeDecodeError) as exc:
        raise FormatError(f"{where}: not a JSON project ({' '.join(str(exc).split())})") from None
    if not isinstance(data, dict):
        raise FormatError(f"{where}: expected a JSON object with meta, nodes, tracks, …")
    unknown = set(data) - set(TOP_LEVEL)
    if unknown:
        raise FormatError(f"{where}: unknown top-level key(s) {sorted(unknown)}; valid: "
                          + ", ".join(TOP_LEVEL))
    return migrate(data)


def save(doc: dict, path) -> Path:
    path = Path(path)
    path.write_text(dumps(doc), encoding="utf-8")
    return path


def load(path) -> dict:
    path = Path(path)
    if path.stat().st_size > MAX_FILE_BYTES:
        raise FormatError(f"project file {str(path)!r}: larger than {MAX_FILE_BYTES} bytes")
    return loads(path.read_bytes(), f"project file {str(path)!r}")


def project_namespace(path) -> dict:
    """What a ``.kgproj`` file gives the command line, shaped like a script's names:
    ``animation`` (the built Animation), ``errors`` (item id → message, the items that
    were left out) and ``document`` (the JSON form). Raises FormatError when the file
    is missing or not a project."""
    path = Path(path)
    if not path.is_file():
        raise FormatError(f"project file {str(path)!r} not found")
    doc = load(path)
    result = build(doc)
    return {"animation": result.animation, "errors": result.errors, "document": doc}
