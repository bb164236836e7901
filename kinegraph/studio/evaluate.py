"""What the server evaluates for the browser: storyboard timing and node transforms.

:func:`storyboard_timing` schedules a document's storyboard (critical path method)
and returns it as JSON; :func:`node_samples` evaluates one node's local transform at
a list of times. All times are seconds (a document timed in frames is converted).
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import KinegraphError
from kinegraph.motion.quaternion import quat_from_matrix
from kinegraph.studio.builder import Builder

MAX_TIMES = 2000


class EvaluationError(KinegraphError):
    """A storyboard that cannot be scheduled, or a bad sampling request."""


def _number(x) -> float:
    return float(x)


def storyboard_timing(doc: dict, builder=None) -> dict:
    """``{"mode", "total", "critical_path", "events", "segments"}`` of the document's
    storyboard (seconds). ``events``: ``[{"id", "earliest", "latest", "average",
    "slack"}]``; ``segments``: ``[{"id", "from", "to", "duration", "start", "end",
    "slack", "critical", "actor", "timing"}]``, and for a segment holding a nested
    storyboard ``"storyboard"``: its timing in the same shape, every time in global
    seconds (``total`` its own). Raises EvaluationError naming the segment (or
    the storyboard) when it cannot be scheduled: a cycle, a disconnected part, a bad
    field."""
    timeline, errors = (builder or Builder()).storyboard(doc)
    problems = {k: v for k, v in errors.items() if k != "meta"}
    if problems:
        message = "; ".join(problems[k] for k in sorted(problems))
        if "storyboard" in problems:
            involved = offending_segments(doc)
            if involved:
                message = f"segments {', '.join(involved)}: {message}"
        raise EvaluationError(message)
    board = doc.get("storyboard") if isinstance(doc.get("storyboard"), dict) else {}
    mode = board.get("mode") or "average"
    if timeline is None:
        return {"mode": mode, "total": 0.0, "critical_path": [], "events": [], "segments": []}
    return _timing(timeline, 0.0, 1.0)


def _timing(timeline, start: float, scale: float) -> dict:
    """One board's timing in global seconds: its local times ``x`` become ``start +
    x * scale`` (the top board: 0 and 1; a nested board: its segment's start and
    interval / total). A segment holding a board gets ``"storyboard"``: that board's
    timing, nested the same way (``total``: its own total, in its local seconds)."""
    def at(x) -> float:
        return _number(start + x * scale)

    segments = []
    for s in timeline.segments:
        entry = {"id": s.name, "from": s.source, "to": s.target,
                 "duration": _number(s.duration * scale), "start": at(s.start),
                 "end": at(s.end), "slack": _number(s.slack * scale),
                 "critical": bool(s.critical), "actor": s.actor,
                 "timing": s.timing or timeline.mode}
        if s.inner is not None:
            span, total = (s.end - s.start) * scale, s.inner.total
            entry["storyboard"] = _timing(s.inner, at(s.start), span / total if total > 0 else 0.0)
        segments.append(entry)
    return {
        "mode": timeline.mode,
        "total": _number(timeline.total),
        "critical_path": list(timeline.critical_path),
        "events": [{"id": k, "earliest": at(v.t), "latest": at(v.T),
                    "average": at(v.tm), "slack": _number((v.T - v.t) * scale)}
                   for k, v in timeline.events.items()],
        "segments": segments,
    }


def offending_segments(doc: dict) -> list[str]:
    """The ids of the segments that keep a storyboard from being scheduled: those on a
    cycle, and, when there are several start (or end) events, those leaving the starts
    (entering the ends)."""
    board = doc.get("storyboard") if isinstance(doc.get("storyboard"), dict) else {}
    segments = board.get("segments") if isinstance(board.get("segments"), dict) else {}
    edges = {sid: (str(seg.get("from")), str(seg.get("to"))) for sid, seg in segments.items()
             if isinstance(seg, dict)}
    after: dict = {}
    for source, target in edges.values():
        after.setdefault(source, set()).add(target)

    def reaches(start, goal) -> bool:
        stack, seen = [start], set()
        while stack:
            event = stack.pop()
            if event == goal:
                return True
            if event not in seen:
                seen.add(event)
                stack.extend(after.get(event, ()))
        return False

    involved = {sid for sid, (source, target) in edges.items() if reaches(target, source)}
    events = {e for edge in edges.values() for e in edge}
    starts = events - {t for _, t in edges.values()}
    ends = events - {s for s, _ in edges.values()}
    if len(starts) > 1:
        involved |= {sid for sid, (source, _) in edges.items() if source in starts}
    if len(ends) > 1:
        involved |= {sid for sid, (_, target) in edges.items() if target in ends}
    return sorted(involved)


def parse_times(text) -> list[float]:
    """``"0,0.5,1"`` → ``[0.0, 0.5, 1.0]`` (1–2000 finite numbers)."""
    if not isinstance(text, str) or not text.strip():
        raise EvaluationError("times: missing; give times=0,0.5,1 (seconds, comma-separated)")
    parts = text.split(",")
    if len(parts) > MAX_TIMES:
        raise EvaluationError(f"times: {len(parts)} given; at most {MAX_TIMES} per request")
    out = []
    for i, part in enumerate(parts):
        try:
            value = float(part)
        except ValueError:
            raise EvaluationError(f"times[{i}] = {part.strip()[:20]!r}: not a number of "
                                  "seconds") from None
        if not np.isfinite(value) or abs(value) > 1e7:
            raise EvaluationError(f"times[{i}] = {part.strip()[:20]!r}: expected a finite "
                                  "number of seconds")
        out.append(value)
    return out


def _trs(m: np.ndarray):
    """Translation, rotation (w, x, y, z) and scale of an affine 4×4 matrix."""
    linear = m[:3, :3]
    scale = np.linalg.norm(linear, axis=0)
    if np.linalg.det(linear) < 0:
        scale[0] = -scale[0]  # a mirror: kept in the scale, so the rotation is proper
    safe = np.where(np.abs(scale) > 1e-300, scale, 1.0)
    rotation = quat_from_matrix(linear / safe)
    return m[:3, 3], rotation, scale


def _flag(animation, node, t: float) -> bool:
    """A node's own visible flag at ``t`` (its track's value when one drives it)."""
    try:
        return bool(animation.sample(node, "visible", [t])[0])
    except KinegraphError:   # nothing drives it
        return bool(node.visible)


def node_samples(result, target, times) -> dict:
    """The local transform of node ``target`` of a :class:`BuildResult` at ``times``
    (seconds): ``{"times", "translation", "rotation", "scale", "visible"}``. The
    transform is the node's world matrix relative to its parent's, so keyframes,
    paths and increments all count."""
    if not isinstance(target, str) or target not in result.nodes:
        raise EvaluationError(f"target {str(target)[:70]!r}: not a node that builds; give the "
                              "id of a node of this document")
    node = result.nodes[target]
    animation = result.animation
    out = {"times": [], "translation": [], "rotation": [], "scale": [], "visible": []}
    for t in times:
        frame = animation.evaluate(float(t))
        paths = list(frame.instance_paths)
        rows = [i for i, p in enumerate(paths) if p.rsplit("/", 1)[-1] == target]
        if not rows:
            raise EvaluationError(f"target {target!r}: the node is not in the scene at "
                                  f"t = {t:g} s")
        row = rows[0]
        world = np.asarray(frame.world_matrices[row], dtype=np.float64)
        parent_path = paths[row].rsplit("/", 1)[0]
        parent = paths.index(parent_path) if parent_path in paths else None
        local = world if parent is None else \
            np.linalg.solve(np.asarray(frame.world_matrices[parent], dtype=np.float64), world)
        translation, rotation, scale = _trs(local)
        visible = paths[row] in set(frame.paths) if node.mesh is not None else \
            _flag(animation, node, t)
        out["times"].append(float(t))
        out["translation"].append([float(v) for v in translation])
        out["rotation"].append([float(v) for v in rotation])
        out["scale"].append([float(v) for v in scale])
        out["visible"].append(bool(visible))
    return out


__all__ = ["EvaluationError", "node_samples", "parse_times",
           "storyboard_timing"]
