"""Studio document → kinegraph Scene + Animation, purely and without ever raising.

:func:`build` reads a document's JSON form (a plain dict, the Yjs document's
``to_py()``) and returns a :class:`BuildResult`: a fresh :class:`kinegraph.Animation`
and ``errors``, a dict item id → one-line message. Every schema violation — a wrong
type, a missing target, a cycle of parents, an absurd size — becomes an entry naming
the item and the field and what would be valid; everything else still builds. An
item with an error is left out (a node keeps its place, with default values for the
fields that were wrong, or its last good mesh).

A :class:`Builder` keeps a mesh cache keyed by the hash of each recipe across builds,
so an edit to one node rebuilds one mesh. Only kinegraph's public API is used. The
nodes and their meshes are read by :mod:`kinegraph.studio.builder_nodes`, the
storyboard, tracks, paths and increments by :mod:`kinegraph.studio.builder_motion`;
errors are collected by :mod:`kinegraph.studio.builder_errors`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import kinegraph as kg
from kinegraph.errors import KinegraphError
from kinegraph.studio import readers
from kinegraph.studio import schema as S
from kinegraph.studio.builder_errors import Errors, message
from kinegraph.studio.builder_motion import MotionMixin
from kinegraph.studio.builder_nodes import NodesMixin
from kinegraph.studio.migrate import migrate
from kinegraph.studio.textures import TextureCache


@dataclass
class BuildResult:
    """What :func:`build` returns; unpacks as ``animation, errors = build(doc)``.

    ``animation`` is always an Animation (an empty scene for a hopeless document);
    ``errors`` maps item ids (node, track, path, increments or segment ids, or
    ``"meta"``, ``"storyboard"``, ``"document"``) to one-line messages; ``nodes``
    maps node ids to their kinegraph Nodes; ``timeline`` is the scheduled storyboard
    (or None); ``size`` the frame size (width, height) in pixels.
    """

    animation: object
    errors: dict = field(default_factory=dict)
    nodes: dict = field(default_factory=dict)
    timeline: object = None
    size: tuple = (640, 360)

    def __iter__(self):
        return iter((self.animation, self.errors))


class Builder(NodesMixin, MotionMixin):
    """Builds documents, remembering meshes between builds.

    ``meshes`` maps recipe hashes to meshes; ``last_good`` maps node ids to the last
    mesh that built for them (kept when a later recipe fails); ``mesh_builds``
    counts recipes actually built (cache misses). ``assets``: where ``mesh_asset``
    recipes find their meshes (a :class:`kinegraph.studio.assets.AssetStore` or its
    folder; None: such recipes are status errors naming the asset).
    """

    def __init__(self, max_cached: int = 4096, assets=None):
        self.meshes: dict = {}
        self.assets = assets
        self._cached_triangles = 0   # of every mesh in self.meshes
        self.last_good: dict = {}
        self.mesh_builds = 0
        self.max_cached = int(max_cached)
        self.textures = TextureCache()

    # ------------------------------------------------------------------ entry point
    def build(self, doc) -> BuildResult:
        """A fresh Scene + Animation of ``doc`` and its errors (never raises)."""
        errors = Errors()
        self._triangles, self._counted = 0, set()
        try:
            return self._build(doc, errors)
        except Exception as exc:  # a bug, not a document problem: still never raise
            errors.add("document", f"the document could not be built: {message(exc)}")
            return BuildResult(readers.empty_animation(), dict(errors))

    def storyboard(self, doc) -> tuple:
        """``(timeline, errors)``: the document's storyboard scheduled alone (no mesh is
        built); ``timeline`` is None when there are no segments or it cannot be
        scheduled, ``errors`` as for :meth:`build` (``storyboard`` and segment ids)."""
        errors = Errors()
        try:
            doc = migrate(doc) if isinstance(doc, dict) else {}
        except KinegraphError as exc:
            return None, {"meta": message(exc)}
        meta = self._meta(doc.get("meta"), errors)
        scale_t = 1.0 / meta["fps"] if meta["timing"] == "frames" else 1.0
        timeline, _ = self._storyboard(doc.get("storyboard"), errors, scale_t)
        return timeline, dict(errors)

    def _build(self, doc, errors: Errors) -> BuildResult:
        if not isinstance(doc, dict):
            errors.add("document", f"the document is {type(doc).__name__}; expected an object "
                       "with meta, nodes, tracks, paths, increments, storyboard")
            return BuildResult(readers.empty_animation(), dict(errors))
        try:
            doc = migrate(doc)
        except KinegraphError as exc:
            errors.add("meta", message(exc))
            return BuildResult(readers.empty_animation(), dict(errors))
        meta = self._meta(doc.get("meta"), errors)
        scale_t = 1.0 / meta["fps"] if meta["timing"] == "frames" else 1.0
        nodes, roots, camera, lights = self._nodes(readers.section(doc, "nodes", errors), errors)
        timeline, driven = self._storyboard(doc.get("storyboard"), errors, scale_t)
        motion = {k: readers.section(doc, k, errors) for k in ("tracks", "paths", "increments")}
        for item, seg in sorted(driven.items()):
            if not any(item in section for section in motion.values()):
                errors.add(seg.name, f"segment {seg.name!r} tracks: {item!r} is not a track, "
                           "path or increments id of this document")
        root = kg.Node("scene", children=[nodes[i] for i in roots])
        try:
            animation = kg.Animation(root, duration=meta["duration"], fps=meta["fps"],
                                     camera=camera, lights=lights or None,
                                     background=meta["background"], name=meta["name"])
        except KinegraphError as exc:
            errors.add("meta", message(exc))
            animation = kg.Animation(root)
        self._tracks(motion["tracks"], nodes, driven, animation, errors, scale_t)
        self._paths(motion["paths"], nodes, driven, animation, errors, scale_t)
        self._increments(motion["increments"], nodes, driven, animation, errors, scale_t)
        return BuildResult(animation, dict(errors), nodes, timeline, meta["size"])

    # ------------------------------------------------------------------ meta
    def _meta(self, meta, errors: Errors) -> dict:
        out = {"name": "studio", "fps": 24.0, "duration": None, "size": (640, 360),
               "background": (1.0, 1.0, 1.0), "timing": "seconds"}
        if meta is None:
            return out
        if not isinstance(meta, dict):
            errors.add("meta", f"meta = {meta!r:.40}: expected an object")
            return out

        def read(key, fn):
            if meta.get(key) is None:
                return
            try:
                out[key] = fn(meta[key])
            except KinegraphError as exc:
                errors.add("meta", message(exc))

        read("name", lambda v: S.text(v, "meta.name") or "studio")
        read("fps", lambda v: S.number(v, "meta.fps", 1.0, 1000.0))
        read("duration", lambda v: S.number(v, "meta.duration", 1e-3, S.MAX_DURATION))
        read("timing", lambda v: S.choice(v, S.TIMING, "meta.timing"))
        read("background", readers.background)
        size = [640, 360]
        for n, key in enumerate(("width", "height")):
            if meta.get(key) is not None:
                try:
                    size[n] = S.integer(meta[key], f"meta.{key}", 16, 8192)
                except KinegraphError as exc:
                    errors.add("meta", message(exc))
        out["size"] = tuple(size)
        if "/" in out["name"]:
            out["name"] = out["name"].replace("/", "-")
        return out


def build(doc, builder: Builder | None = None) -> BuildResult:
    """Build a studio document (its JSON form, a dict) into a Scene + Animation.

    Never raises on a bad document: problems are in ``result.errors``. Pass a
    :class:`Builder` to reuse its mesh cache between builds.
    """
    return (builder or Builder()).build(doc)
