"""The studio builder's storyboard and motion: segments scheduled, tracks bound.

:class:`MotionMixin` (mixed into :class:`kinegraph.studio.builder.Builder`) reads a
document's ``storyboard`` (nested boards included) into a scheduled
:class:`kinegraph.storyboard.Timeline` and {driven item id: ScheduledSegment in global
time}, and binds its ``tracks`` (key times in seconds, or frames with
``meta.timing = "frames"``; fractions 0–1 of the segment for a track a segment
drives), ``paths`` (B-spline control points in scene units) and ``increments``
(rotations in degrees) to their target nodes. Every problem becomes an error naming
the item; the rest still binds.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kinegraph.errors import KinegraphError
from kinegraph.motion import BSpline, Channel, FollowPath, Increments
from kinegraph.storyboard import MODES, Storyboard
from kinegraph.studio import readers
from kinegraph.studio import schema as S
from kinegraph.studio.builder_errors import Errors, message

MAX_NESTING = 8              # storyboards nested inside segments, below the top board
TRACK_PROPERTIES = ("translation", "rotation", "scale", "visible") + tuple(
    f"material.{k}" for k in (*S.MATERIAL_COLOURS, *S.MATERIAL_NUMBERS))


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


class MotionMixin:
    """The storyboard and the tracks, paths and increments of
    :class:`~kinegraph.studio.builder.Builder`; it keeps no state of its own."""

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
