"""The result of scheduling a storyboard: where every segment lies in global time.

A :class:`Timeline` is plain data: the total length, one critical path, the event
times (t, T, tm) and one :class:`ScheduledSegment` per segment with its chosen
interval ``[start, end]`` (seconds) and its sub-timing. ``Animation`` plays one MOVE
per scheduled segment; :meth:`ScheduledSegment.local_time` turns global times into
the segment's behaviour parameter.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np

from kinegraph.errors import StoryboardError


class EventTimes(NamedTuple):
    """Times of one event, seconds: earliest ``t``, latest ``T``, average ``tm``."""

    t: float
    T: float
    tm: float


@dataclass(frozen=True, eq=False)
class ScheduledSegment:
    """A segment placed on the time line.

    ``duration`` is the expected duration (seconds); ``start``/``end`` the interval
    the timing mode chose (it may be longer than ``duration`` in the *fluid* and
    *average* modes); ``slack`` the float S_ij = T_j − t_i − T_ij; ``time_map`` the
    ``kinegraph.motion.BezierTimeMap`` of its sub-timing, or ``None`` for linear
    time (the convention of ``Animation.bind``'s ``time_map``); ``inner`` the
    timeline of the segment's own storyboard in its local time (0 … its total), or
    ``None`` for an elementary segment.
    """

    name: str
    source: Hashable
    target: Hashable
    duration: float
    slack: float
    critical: bool
    start: float
    end: float
    time_map: Any = None
    actor: str | None = None
    behaviour: Any = None
    payload: Any = None
    inner: Timeline | None = field(default=None, repr=False)
    timing: str | None = None  # the timing mode that placed it (its own, or the storyboard's)

    def local_time(self, t) -> np.ndarray:
        """The behaviour parameter u ∈ [0, 1] at global times ``t`` (seconds, array).

        ``u`` is 0 before ``start``, 1 after ``end``, and in between
        ``time_map(s)`` where ``s = (t − start) / (end − start)`` is the fraction of
        the interval elapsed (``u = s`` without a sub-timing).
        """
        t = np.asarray(t, dtype=float)
        span = self.end - self.start
        if span <= 0.0:  # an instantaneous segment has happened once t reaches it
            return np.where(t < self.start, 0.0, 1.0)
        s = np.clip((t - self.start) / span, 0.0, 1.0)
        return s if self.time_map is None else np.asarray(self.time_map(s), dtype=float)

    def active(self, t) -> np.ndarray:
        """True where the global time ``t`` (seconds, array) is in [start, end]."""
        t = np.asarray(t, dtype=float)
        return (t >= self.start) & (t <= self.end)

    @property
    def is_dummy(self) -> bool:
        """A pure constraint: zero duration, no behaviour and no inner storyboard."""
        return self.duration == 0.0 and self.behaviour is None and self.inner is None


@dataclass(frozen=True, eq=False)
class Timeline:
    """A scheduled storyboard (seconds throughout).

    ``events`` maps each event id to its :class:`EventTimes`; ``critical_path`` lists
    event ids from source to sink; ``segments`` are in the storyboard's order;
    ``actors`` maps actor names to the models given with ``Storyboard.actor``.
    """

    total: float
    mode: str
    critical_path: list
    events: dict
    segments: list
    actors: dict = field(default_factory=dict)

    def to_dict(self, start: float = 0.0, scale: float = 1.0) -> dict:
        """The JSON object of ``kinegraph storyboard --json``: times in seconds.

        A segment holding a nested storyboard gets ``"storyboard"``: that board's
        object, its times in global seconds (its local times scaled into the
        segment's interval; ``total`` stays its own). ``start`` and ``scale`` place
        this board's local times ``x`` at ``start + x * scale`` (0 and 1 at the top).
        """
        def at(x: float) -> float:
            return float(start + x * scale)

        segments = []
        for s in self.segments:
            entry = {"name": s.name, "from": s.source, "to": s.target,
                     "duration": float(s.duration * scale), "slack": float(s.slack * scale),
                     "critical": s.critical, "timing": s.timing or self.mode,
                     "start": at(s.start), "end": at(s.end)}
            if s.inner is not None:
                span, total = (s.end - s.start) * scale, s.inner.total
                entry["storyboard"] = s.inner.to_dict(at(s.start), span / total if total > 0 else 0.0)
            segments.append(entry)
        return {
            "total": float(self.total),
            "critical_path": list(self.critical_path),
            "events": {str(k): {"t": at(v.t), "T": at(v.T), "tm": at(v.tm)}
                       for k, v in self.events.items()},
            "segments": segments,
        }

    def flatten(self, dummies: bool = False) -> list[ScheduledSegment]:
        """Elementary segments with global intervals, nested storyboards expanded.

        An inner timeline (local time 0 … its total) is scaled into its segment's
        interval. A leaf inside a segment is named ``"outer/inner"``, inherits the
        outer actor when it has none, is critical when both are, and has its duration
        and slack scaled to global seconds. Dummy segments are left out unless
        ``dummies`` is true.
        """
        leaves: list[ScheduledSegment] = []
        for segment in self.segments:
            if segment.inner is None:
                if dummies or not segment.is_dummy:
                    leaves.append(segment)
                continue
            span = segment.end - segment.start
            total = segment.inner.total

            def scaled(x, span=span, total=total):
                # a fraction of the inner total times the span: never overflows, as
                # span / total might (a span of 1e300 s around an inner 1e-10 s)
                return x / total * span if total > 0 else 0.0

            for leaf in segment.inner.flatten(dummies):
                leaves.append(replace(
                    leaf,
                    name=f"{segment.name}/{leaf.name}",
                    start=segment.start + scaled(leaf.start),
                    end=segment.start + scaled(leaf.end),
                    duration=scaled(leaf.duration),
                    slack=scaled(leaf.slack),
                    critical=segment.critical and leaf.critical,
                    actor=leaf.actor if leaf.actor is not None else segment.actor))
        return leaves

    def segment(self, name: str) -> ScheduledSegment:
        """The scheduled segment called ``name``; an unknown name raises StoryboardError."""
        for s in self.segments:
            if s.name == name:
                return s
        raise StoryboardError(f"no segment named {name!r}; segments are "
                              + ", ".join(repr(s.name) for s in self.segments))
