"""Studio document → kinegraph Scene + Animation, purely and without ever raising.

:func:`build` reads a document's JSON form (a plain dict, the Yjs document's
``to_py()``) and returns a :class:`BuildResult`: a fresh :class:`kinegraph.Animation`
and ``errors``, a dict item id → one-line message. Every schema violation — a wrong
type, a missing target, a cycle of parents, an absurd size — becomes an entry naming
the item and the field and what would be valid; everything else still builds. An
item with an error is left out (a node keeps its place, with default values for the
fields that were wrong, or its last good mesh).

A :class:`Builder` keeps a mesh cache keyed by the hash of each recipe across builds,
so an edit to one node rebuilds one mesh. Only kinegraph's public API is used.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

import kinegraph as kg
from kinegraph.errors import KinegraphError
from kinegraph.motion import BSpline, Channel, FollowPath, Increments
from kinegraph.storyboard import MODES, Storyboard
from kinegraph.studio import readers
from kinegraph.studio import schema as S
from kinegraph.studio.builder_errors import Errors, message
from kinegraph.studio.migrate import migrate
from kinegraph.studio.recipes import build_recipe, recipe_key
from kinegraph.studio.textures import TextureCache, node_texture, scaled_uvs, textured_material

MAX_DEPTH = 256              # nesting of parents (and instances) below the root
MAX_EXPANDED = 200_000       # node instances after expanding the instance DAG
MAX_NESTING = 8              # storyboards nested inside segments, below the top board
TRACK_PROPERTIES = ("translation", "rotation", "scale", "visible") + tuple(
    f"material.{k}" for k in (*S.MATERIAL_COLOURS, *S.MATERIAL_NUMBERS))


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


def _where(path: tuple) -> str:
    """How errors name a segment: ``segment 'a'``, nested ``segment 'a' / 'b'``."""
    return "segment " + " / ".join(repr(p) for p in path)


def _placed(segments, outer: tuple):
    """(segment path, ScheduledSegment in global time) of every segment, nested ones
    included, scaled into their holder's interval as ``Timeline.flatten`` does."""
    for seg in segments:
        path = (*outer, seg.name)
        yield path, seg
        if seg.inner is not None:
            span, total = seg.end - seg.start, seg.inner.total
            inner = [replace(leaf, start=seg.start + _scaled(leaf.start, span, total),
                             end=seg.start + _scaled(leaf.end, span, total),
                             duration=_scaled(leaf.duration, span, total),
                             slack=_scaled(leaf.slack, span, total))
                     for leaf in seg.inner.segments]
            yield from _placed(inner, path)


def _scaled(x: float, span: float, total: float) -> float:
    # a fraction of the inner total times the span (never overflows, as span/total might)
    return x / total * span if total > 0 else 0.0


class Builder:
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

    # ------------------------------------------------------------------ nodes
    def _nodes(self, items: dict, errors: Errors):
        fields: dict[str, dict] = {}
        for nid, item in items.items():
            try:
                S.check_id(nid, "node id")
                fields[nid] = self._node_fields(nid, S.mapping(item, f"node {nid!r}"), errors)
            except KinegraphError as exc:
                errors.add(str(nid)[:64], message(exc))
        parents = self._parents(fields, errors)
        self._inheritors(fields, parents, errors)
        instance_of = self._instance_links(fields, parents, errors)
        nodes = {nid: kg.Node(nid, mesh=f["mesh"], material=f["material"],
                              translation=f["translation"], rotation=f["rotation"],
                              scale=f["scale"], visible=f["visible"])
                 for nid, f in fields.items() if nid in parents}
        children: dict[str, list] = {}
        for nid, parent in parents.items():
            children.setdefault(parent, []).append(nid)
        def order(nid):
            return fields[nid]["order"], nid

        for parent, kids in children.items():
            if parent is not None:
                nodes[parent].add(*(nodes[k] for k in sorted(kids, key=order)))
        for nid, target in instance_of.items():
            nodes[nid].add(nodes[target])
        roots = sorted(children.get(None, []), key=order)
        camera = None
        lights = []
        for nid in sorted(parents, key=order):
            f = fields[nid]
            try:
                if f["kind"] == "camera" and camera is None and f["visible"]:
                    camera = readers.camera(nid, f)
                elif f["kind"] == "light" and f["visible"]:
                    lights.append(readers.light(nid, f))
            except KinegraphError as exc:
                errors.add(nid, message(exc))
        return nodes, roots, camera, lights

    def _node_fields(self, nid: str, item: dict, errors: Errors) -> dict:
        where = f"node {nid!r}"
        out = {"name": nid, "parent": None, "order": 0.0, "kind": "group", "recipe": None,
               "translation": (0.0, 0.0, 0.0), "rotation": (1.0, 0.0, 0.0, 0.0),
               "scale": (1.0, 1.0, 1.0), "material": None, "visible": True, "mesh": None,
               "instance_of": None, "camera": {}, "light": {}}
        fields_read = {
            "name": lambda v: S.text(v, f"{where} name"),
            "parent": lambda v: S.check_id(v, f"{where} parent"),
            "order": lambda v: S.number(v, f"{where} order", -1e12, 1e12),
            "kind": lambda v: S.choice(v, S.NODE_KINDS, f"{where} kind"),
            "translation": lambda v: S.vector(v, 3, f"{where} translation"),
            "rotation": lambda v: S.quaternion(v, f"{where} rotation"),
            "scale": lambda v: S.vector(v, 3, f"{where} scale"),
            "visible": lambda v: S.boolean(v, f"{where} visible"),
            "material": lambda v: readers.material(v, f"{where} material"),
            "instance_of": lambda v: S.check_id(v, f"{where} instance_of"),
            "camera": lambda v: S.mapping(v, f"{where} camera"),
            "light": lambda v: S.mapping(v, f"{where} light"),
        }
        for key, read in fields_read.items():
            if item.get(key) is not None:
                try:
                    out[key] = read(item[key])
                except KinegraphError as exc:
                    errors.add(nid, message(exc))
        out["recipe"] = item.get("recipe")
        out["texture"] = spec = self._texture_spec(nid, item, out["kind"], errors)
        if out["kind"] == "mesh":
            out["mesh"] = self._mesh(nid, out["recipe"], errors, spec)
            if spec is not None:
                out["material"] = self._textured(nid, out, spec, errors)
        elif out["kind"] == "instance" and out["instance_of"] is None:
            errors.add(nid, f"{where} instance_of: missing; an instance node names the node "
                       "it shows")
        return out

    # ------------------------------------------------------------------ textures
    def _texture_spec(self, nid: str, item: dict, kind: str, errors: Errors):
        """The checked ``material.texture`` of a node, or None (none, or in error)."""
        try:
            return node_texture(nid, item, kind)
        except KinegraphError as exc:
            errors.add(nid, message(exc))
            return None

    def _textured(self, nid: str, f: dict, spec, errors: Errors):
        """The node's material with its texture (untextured, with an error naming the
        node, when the picture or the mesh's coordinates fail)."""
        try:
            return textured_material(nid, f["recipe"], f["mesh"], f["material"], spec,
                                     self.textures, self.assets)
        except KinegraphError as exc:
            errors.add(nid, message(exc))
            return f["material"]

    def _inheritors(self, fields: dict, parents: dict, errors: Errors) -> None:
        """Mesh nodes without a material of their own below a textured node: rebuilt
        with that texture's coordinates where their recipe makes them; otherwise given
        the material without its texture and an error (kinegraph refuses to draw a
        texture on a mesh without coordinates; the rest of the scene builds)."""
        for nid, f in fields.items():
            if nid not in parents or f["material"] is not None or f["mesh"] is None \
                    or f["mesh"].uvs is not None:
                continue
            cur = parents[nid]
            while cur is not None and fields[cur]["material"] is None:
                cur = parents[cur]
            inherited = fields[cur]["material"] if cur is not None else None
            if inherited is None or inherited.texture is None:
                continue
            mesh = self._mesh(nid, f["recipe"], errors, fields[cur]["texture"])
            if mesh is not None and mesh.uvs is not None:
                f["mesh"] = mesh
                continue
            f["material"] = inherited.with_(texture=None)
            errors.add(nid, f"node {nid!r} material: inherits the texture of {cur!r} but its "
                       "mesh has no texture coordinates; it is drawn untextured")

    def _mesh(self, nid: str, recipe, errors: Errors, texture=None):
        """The mesh of a node's recipe (cached); with ``texture`` (a TextureSpec) built
        with natural texture coordinates, multiplied by the texture's scale."""
        if recipe is None:
            errors.add(nid, f"node {nid!r} recipe: missing; a mesh node needs a recipe such as "
                       '{"type": "cuboid"}')
            return self.last_good.get(nid)
        uvs = texture is not None
        key = recipe_key(recipe) + (f":uvs{texture.scale!r}" if uvs else "")
        mesh = self.meshes.get(key)
        if mesh is None and self._triangles >= S.MAX_TRIANGLES:
            # the document's budget is spent: nothing more is built (each build costs time
            # and memory), so a document of thousands of big recipes cannot stall a room
            errors.add(nid, f"node {nid!r} recipe: the document's meshes already reach "
                       f"{S.MAX_TRIANGLES} triangles; use fewer segments or nodes")
            return None
        if mesh is None:
            try:
                self.mesh_builds += 1
                mesh = build_recipe(recipe, f"node {nid!r} recipe", assets=self.assets, uvs=uvs)
                if uvs and mesh.uvs is not None:
                    mesh = scaled_uvs(mesh, texture.scale)
            except Exception as exc:
                errors.add(nid, message(exc))
                return self.last_good.get(nid)
            self.meshes[key] = mesh
            self._cached_triangles += len(mesh.triangles)
            # bounded by count and by size: the oldest meshes go first
            while len(self.meshes) > self.max_cached or (
                    self._cached_triangles > 2 * S.MAX_TRIANGLES and len(self.meshes) > 1):
                self._cached_triangles -= len(self.meshes.pop(next(iter(self.meshes))).triangles)
        if key not in self._counted:  # a mesh shared by several nodes counts once
            if self._triangles + len(mesh.triangles) > S.MAX_TRIANGLES:
                errors.add(nid, f"node {nid!r} recipe: the document's meshes would exceed "
                           f"{S.MAX_TRIANGLES} triangles; use fewer segments or nodes")
                self._triangles = S.MAX_TRIANGLES   # spent: no further recipe is built
                return None
            self._counted.add(key)
            self._triangles += len(mesh.triangles)
        self.last_good[nid] = mesh
        return mesh

    def _parents(self, fields: dict, errors: Errors) -> dict:
        """id → parent id (None at the root) for every node that has a place; nodes in
        a cycle of parents, or below one, or nested too deep, get an error."""
        parents: dict = {}
        depth: dict = {None: 0}
        for nid in sorted(fields):
            chain, seen, cur, problem = [], set(), nid, None
            while cur is not None and cur not in parents:
                if cur in seen:
                    loop = chain[chain.index(cur):] + [cur]
                    problem = (f"node {nid!r} parent: the parents form a cycle "
                               f"{' → '.join(loop)}; a node cannot be its own ancestor")
                    break
                seen.add(cur)
                chain.append(cur)
                parent = fields[cur]["parent"]
                if parent is not None and parent not in fields:
                    errors.add(cur, f"node {cur!r} parent {parent!r}: not a node of the "
                               "document; the node is placed at the root")
                    fields[cur]["parent"] = parent = None
                cur = parent
            if problem is None and depth[cur] + len(chain) > MAX_DEPTH:
                problem = f"node {nid!r} parent: nested more than {MAX_DEPTH} levels deep"
            if problem is not None:
                errors.add(nid, problem)
                continue
            for k, c in enumerate(reversed(chain)):
                parents[c] = fields[c]["parent"]
                depth[c] = depth[cur] + k + 1
        return parents

    def _instance_links(self, fields: dict, parents: dict, errors: Errors) -> dict:
        """instance node id → shown node id, for links that exist, make no cycle and
        keep the expanded scene under MAX_EXPANDED node instances."""
        children: dict = {}
        for nid, parent in parents.items():
            children.setdefault(parent, []).append(nid)
        links: dict = {}

        def reaches(start, goal) -> bool:
            stack, seen = [start], set()
            while stack:
                n = stack.pop()
                if n == goal:
                    return True
                if n in seen:
                    continue
                seen.add(n)
                stack.extend(children.get(n, ()))
                if n in links:
                    stack.append(links[n])
            return False

        def expanded() -> int:
            memo: dict = {}
            order = list(parents)
            # iterative post-order over the DAG (no recursion: depth is bounded but large)
            for start in order:
                stack = [(start, False)]
                while stack:
                    n, done = stack.pop()
                    if n in memo:
                        continue
                    below = list(children.get(n, ())) + ([links[n]] if n in links else [])
                    if done:
                        memo[n] = min(MAX_EXPANDED + 1, 1 + sum(memo[c] for c in below))
                    else:
                        stack.append((n, True))
                        stack.extend((c, False) for c in below if c not in memo)
            return sum(memo[r] for r in children.get(None, ()))

        for nid in sorted(parents):
            target = fields[nid]["instance_of"]
            if fields[nid]["kind"] != "instance" or target is None:
                continue
            if target not in parents:
                errors.add(nid, f"node {nid!r} instance_of {target!r}: not a node that builds "
                           "(missing, or in error)")
                continue
            if reaches(target, nid):
                errors.add(nid, f"node {nid!r} instance_of {target!r}: the instance would contain "
                           "itself (a cycle); show a node that is not its ancestor")
                continue
            links[nid] = target
            if expanded() > MAX_EXPANDED:
                del links[nid]
                errors.add(nid, f"node {nid!r} instance_of {target!r}: the scene would expand to "
                           f"more than {MAX_EXPANDED} node instances")
        return links

    # ------------------------------------------------------------------ storyboard
    def _storyboard(self, board, errors: Errors, scale_t: float):
        """The scheduled timeline and {driven item id: ScheduledSegment}.

        A segment may hold a nested storyboard (``storyboard``: the same shape,
        ``mode`` and ``segments``; its total is the segment's duration). Items a
        nested segment drives follow that segment's interval in global time."""
        if board is None:
            return None, {}
        try:
            sb, drives = self._board(board, errors, scale_t, None, (), ())
        except KinegraphError as exc:
            errors.add("storyboard", message(exc))
            return None, {}
        if sb is None:
            return None, {}
        try:
            timeline = sb.schedule()
        except KinegraphError as exc:
            errors.add("storyboard", message(exc))
            return None, {}
        placed = dict(_placed(timeline.segments, ()))
        return timeline, {item: placed[path] for item, path in drives.items() if path in placed}

    def _board(self, board, errors: Errors, scale_t: float, top: str | None, outer: tuple,
               holders: tuple):
        """A :class:`Storyboard` of a document board (None without segments) and
        {driven item id: segment path (ids from the top board)}. ``top``: the top-level
        segment holding this board (errors are listed under it), ``outer``: the path
        of the segment holding it; ``holders``: the boards it is nested in (a board
        inside itself is refused). Raises for a bad ``mode`` or ``segments``."""
        where_board = "storyboard" if not outer else _where(outer) + " storyboard"
        board = S.mapping(board, where_board)
        mode = S.choice(S.get(board, "mode", "average"), S.STORYBOARD_MODES, f"{where_board} mode")
        segments = S.mapping(S.get(board, "segments", {}), f"{where_board} segments")
        if not segments:
            return None, {}
        sb = Storyboard(mode=mode, name="/".join(outer) or None)
        drives: dict = {}
        for sid, seg in sorted(segments.items()):
            key = top if top is not None else str(sid)[:64]
            try:
                S.check_id(sid, "segment id")
                path = (*outer, sid)
                where = _where(path)
                seg = S.mapping(seg, where)
                src = readers.event_id(seg.get("from"), f"{where} from")
                dst = readers.event_id(seg.get("to"), f"{where} to")
                duration = S.number(S.get(seg, "duration", 0.0), f"{where} duration", 0.0,
                                    S.MAX_DURATION / scale_t) * scale_t
                inner, inner_drives = None, {}
                if seg.get("storyboard") is not None:
                    if len(path) > MAX_NESTING:
                        raise S.DocumentError(f"{where} storyboard: nested more than "
                                              f"{MAX_NESTING} levels deep; nest fewer boards")
                    if any(seg["storyboard"] is b for b in (*holders, board)):
                        raise S.DocumentError(f"{where} storyboard: the board is nested inside "
                                              "itself; nesting must end somewhere")
                    inner, inner_drives = self._board(seg["storyboard"], errors, scale_t,
                                                      key, path, (*holders, board))
                    if inner is None:
                        raise S.DocumentError(f"{where} storyboard: it has no segments; give it "
                                              "one or more, or remove the storyboard")
                    duration = None   # the nested board's total replaces the duration
                actor = seg.get("actor")
                if actor is not None:
                    actor = S.text(actor, f"{where} actor")
                sub = seg.get("subtiming")
                if sub is not None:
                    if not isinstance(sub, list) or not 2 <= len(sub) <= 32:
                        raise S.DocumentError(f"{where} subtiming: expected 2–32 numbers "
                                              "(Bézier time-map control values, 0 … 1)")
                    sub = [S.number(v, f"{where} subtiming[{i}]", -10, 10) for i, v in enumerate(sub)]
                timing = seg.get("timing")
                if timing is not None and timing not in MODES:
                    raise S.DocumentError(f"{where} timing = {timing!r:.40}: expected one of "
                                          + ", ".join(MODES) + " (or null: the storyboard's mode)")
                ids = S.get(seg, "tracks", [])
                if not isinstance(ids, list) or len(ids) > S.MAX_ITEMS:
                    raise S.DocumentError(f"{where} tracks: expected a list of track, path or "
                                          "increments ids")
                for i, item in enumerate(ids):
                    S.check_id(item, f"{where} tracks[{i}]")
                sb.segment(src, dst, duration, name=sid, actor=actor, subtiming=sub, timing=timing,
                           storyboard=inner)
                for item, owner in [*((i, path) for i in ids), *inner_drives.items()]:
                    if item in drives:
                        errors.add(key, f"{where} tracks: {item!r} is already driven by segment "
                                   f"{'/'.join(drives[item])!r}; an item follows one segment")
                    else:
                        drives[item] = owner
            except KinegraphError as exc:
                errors.add(key, message(exc))
        return sb, drives

    # ------------------------------------------------------------------ motion
    def _each(self, items: dict, kind: str, errors: Errors):
        for iid, item in sorted(items.items()):
            try:
                S.check_id(iid, f"{kind} id")
                yield iid, S.mapping(item, f"{kind} {iid!r}")
            except KinegraphError as exc:
                errors.add(str(iid)[:64], message(exc))

    @staticmethod
    def _target(item: dict, where: str, nodes: dict):
        target = item.get("target")
        if not isinstance(target, str) or target not in nodes:
            raise S.DocumentError(f"{where} target {target!r:.60}: not a node that builds; "
                                  "give the id of a node of this document")
        return nodes[target]

    def _tracks(self, items, nodes, driven, animation, errors, scale_t):
        for tid, item in self._each(items, "track", errors):
            try:
                where = f"track {tid!r}"
                node = self._target(item, where, nodes)
                prop = S.choice(item.get("property"), TRACK_PROPERTIES, f"{where} property")
                seg = driven.get(tid)
                span = (seg.end - seg.start) if seg is not None else None
                # keys of a track a segment drives are fractions (0–1) of the segment
                t_scale = (span if span else 1.0) if seg is not None else scale_t
                hi = 1.0 if seg is not None else S.MAX_DURATION / scale_t
                keys = item.get("keys")
                if not isinstance(keys, list) or not 1 <= len(keys) <= S.MAX_KEYS:
                    raise S.DocumentError(f"{where} keys: expected a list of 1–{S.MAX_KEYS} keys "
                                          "{time, value, interpolation}")
                parsed = [readers.track_key(k, n, prop, where, hi) for n, k in enumerate(keys)]
                for n in range(1, len(parsed)):
                    if parsed[n]["time"] <= parsed[n - 1]["time"]:
                        raise S.DocumentError(f"{where} keys[{n}].time = {parsed[n]['time']:g}: "
                                              "key times must increase strictly")
                channel = Channel(
                    [k["time"] * t_scale for k in parsed], [k["value"] for k in parsed],
                    [k["interpolation"] for k in parsed], rotation=prop == "rotation",
                    in_handles=[readers.scaled_handle(k["in"], t_scale) for k in parsed],
                    out_handles=[readers.scaled_handle(k["out"], t_scale) for k in parsed],
                    tension=[k["tension"] for k in parsed],
                    continuity=[k["continuity"] for k in parsed],
                    bias=[k["bias"] for k in parsed], name=tid)
                if seg is not None:
                    animation.bind(node, prop, channel, start=seg.start, end=seg.end,
                                   time_map=seg.time_map, segment=seg.name)
                else:
                    start = S.number(S.get(item, "start", 0.0), f"{where} start", -S.MAX_DURATION / scale_t,
                                     S.MAX_DURATION / scale_t) * scale_t
                    animation.bind(node, prop, channel, start=start)
            except Exception as exc:
                errors.add(tid, message(exc))

    def _interval(self, item, where, seg, scale_t):
        if seg is not None:
            return seg.start, seg.end, seg.time_map, seg.name
        lim = S.MAX_DURATION / scale_t
        start = S.number(S.get(item, "start", 0.0), f"{where} start", -lim, lim) * scale_t
        end = item.get("end")
        if end is not None:
            end = S.number(end, f"{where} end", -lim, lim) * scale_t
            if end < start:
                raise S.DocumentError(f"{where} end = {end:g}: expected end ≥ start ({start:g})")
        return start, end, None, None

    def _paths(self, items, nodes, driven, animation, errors, scale_t):
        for pid, item in self._each(items, "path", errors):
            try:
                where = f"path {pid!r}"
                node = self._target(item, where, nodes)
                degree = S.integer(S.get(item, "degree", 3), f"{where} degree", 1, 5)
                control = S.points(item.get("control_points"), 3, f"{where} control_points",
                                   degree + 1)
                follow = FollowPath(
                    BSpline(control, degree=degree),
                    speed=S.choice(S.get(item, "speed", "parametric"), ("parametric", "arc_length"),
                                   f"{where} speed"),
                    orient=S.boolean(S.get(item, "orient", False), f"{where} orient"),
                    up=S.vector(S.get(item, "up", [0.0, 0.0, 1.0]), 3, f"{where} up"),
                    forward=S.vector(S.get(item, "forward", [1.0, 0.0, 0.0]), 3, f"{where} forward"))
                start, end, time_map, label = self._interval(item, where, driven.get(pid), scale_t)
                animation.bind(node, "path", follow, start=start, end=end, time_map=time_map,
                               segment=label)
            except Exception as exc:
                errors.add(pid, message(exc))

    def _increments(self, items, nodes, driven, animation, errors, scale_t):
        for iid, item in self._each(items, "increments", errors):
            try:
                where = f"increments {iid!r}"
                node = self._target(item, where, nodes)
                seqs = item.get("sequences")
                if not isinstance(seqs, list) or not 1 <= len(seqs) <= 1000:
                    raise S.DocumentError(f"{where} sequences: expected a list of 1–1000 "
                                          "{frames, rotation, scale, translation}")
                parts = []
                for n, seq in enumerate(seqs):
                    w = f"{where} sequences[{n}]"
                    seq = S.mapping(seq, w)
                    part = {"frames": S.integer(S.get(seq, "frames", 24), f"{w}.frames", 1,
                                                S.MAX_FRAMES)}
                    if seq.get("rotation") is not None:
                        part["rotation"] = tuple(np.radians(S.vector(seq["rotation"], 3,
                                                                     f"{w}.rotation", -360, 360)))
                    if seq.get("scale") is not None:
                        part["scale"] = S.vector(seq["scale"], 3, f"{w}.scale", 1e-3, 1e3)
                    if seq.get("translation") is not None:
                        part["translation"] = S.vector(seq["translation"], 3, f"{w}.translation")
                    parts.append(part)
                start, end, time_map, label = self._interval(item, where, driven.get(iid), scale_t)
                animation.bind(node, "increments", Increments.sequence(parts), start=start,
                               end=end, time_map=time_map, segment=label)
            except Exception as exc:
                errors.add(iid, message(exc))


def build(doc, builder: Builder | None = None) -> BuildResult:
    """Build a studio document (its JSON form, a dict) into a Scene + Animation.

    Never raises on a bad document: problems are in ``result.errors``. Pass a
    :class:`Builder` to reuse its mesh cache between builds.
    """
    return (builder or Builder()).build(doc)
