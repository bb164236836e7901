"""Storyboards: a DAG of events (nodes) and segments (arcs) with expected durations.

docs/algorithms.md#critical-path-method: one source event (the animation's start), one
sink event (its end), segments with expected durations in seconds (dummy segments
last 0 s and only constrain the order). A segment may hold its own storyboard
(hierarchy): its duration defaults to the inner storyboard's total, and its inner
timeline is scaled into the interval the outer schedule gives it. An *actor* is a
chain of segments sharing one geometric model: its segments must follow one another
along a path of the graph, so that no timing mode makes them overlap.

Build one in Python::

    sb = Storyboard(mode="average")
    sb.segment(0, 1, 3.0, name="jump", actor="luxo")
    sb.segment(1, 2, 5.0, name="look", actor="luxo", subtiming=[0, .1, .6, 1])
    timeline = sb.schedule()

or load one with :meth:`Storyboard.from_toml`.
"""

from __future__ import annotations

import functools
from collections import defaultdict, deque
from collections.abc import Hashable
from dataclasses import dataclass
from math import isfinite
from numbers import Integral, Real
from typing import Any

import numpy as np

from kinegraph.errors import StoryboardError
from kinegraph.storyboard import toml_io
from kinegraph.storyboard.cpm import (
    MODES,
    DurationOverflow,
    check_mode,
    critical_path_method,
    intervals,
    structure,
)
from kinegraph.storyboard.subtiming import check_subtiming
from kinegraph.storyboard.timeline import EventTimes, ScheduledSegment, Timeline


def check_event_id(value, role: str = "event"):
    """An event id is an integer or a string; numpy integers become ``int``."""
    if isinstance(value, bool) or not isinstance(value, (Integral, str)):
        raise StoryboardError(
            f"{role} {value!r} is not a valid event id; event ids are integers "
            "(0, 1, …) or strings (\"start\", …)")
    return int(value) if isinstance(value, Integral) else value


def _arrow(source, target) -> str:
    return f"{source}→{target}"


@dataclass(frozen=True, eq=False)
class Segment:
    """One arc of a storyboard, as the user gave it.

    ``duration`` in seconds (``None`` only when ``storyboard`` gives it);
    ``subtiming`` the control values of its Bézier time map (or ``None``: linear);
    ``timing`` its own timing mode (``None``: the storyboard's);
    ``behaviour`` and ``payload`` are carried through to the timeline untouched.
    """

    source: Hashable
    target: Hashable
    duration: Any
    name: str
    actor: str | None = None
    subtiming: Any = None
    behaviour: Any = None
    storyboard: Storyboard | None = None
    payload: Any = None
    named: bool = False  # True when the user chose the name
    timing: str | None = None

    @property
    def label(self) -> str:
        """How errors name this segment: ``segment 'jump' (0→1)``."""
        if self.named:
            return f"segment {self.name!r} ({_arrow(self.source, self.target)})"
        return f"segment {_arrow(self.source, self.target)}"

    @property
    def time_map(self):
        """The sub-timing as a ``BezierTimeMap``, or ``None`` (linear) without one."""
        if self.subtiming is None:
            return None
        try:
            key = tuple(float(v) for v in self.subtiming)
        except (TypeError, ValueError, OverflowError):
            return check_subtiming(self.subtiming, self.label)  # raises, naming the segment
        return _cached_time_map(key, self.label)


@functools.lru_cache(maxsize=1024)
def _cached_time_map(values: tuple, label: str):
    """A sub-timing's map, built (and its monotonicity checked) once per value list."""
    return check_subtiming(list(values), label)


class Storyboard:
    """A storyboard: segments between events, scheduled by the critical path method.

    ``mode`` is the timing mode used by :meth:`schedule`: ``"earliest"``,
    ``"latest"``, ``"fluid"`` or ``"average"`` (the paper's recommendation: never
    overlaps and is fluid on the critical path).
    """

    def __init__(self, mode: str = "average", name: str | None = None):
        check_mode(mode)  # checked again by validate(), in case it is reassigned
        self.mode = mode
        self.name = name
        self._segments: list[Segment] = []
        self._names: set[str] = set()
        self._actors: dict[str, Any] = {}
        self._checking = False  # guards against a storyboard nested inside itself

    # -- building ------------------------------------------------------------------
    def segment(self, source, target, duration=None, *, name: str | None = None,
                actor: str | None = None, subtiming=None, behaviour=None,
                storyboard: Storyboard | None = None, payload=None,
                timing: str | None = None) -> Segment:
        """Add the segment ``source → target`` lasting ``duration`` seconds.

        ``duration`` 0 makes a dummy (a pure ordering constraint). ``subtiming``:
        control values of the Bézier time map, e.g. ``[0.0, 0.1, 0.6, 1.0]``.
        ``storyboard``: a nested storyboard played inside this segment (its total is
        the default duration). ``timing``: this segment's own timing mode
        (``"earliest"``, ``"latest"``, ``"fluid"`` or ``"average"``), overriding the
        storyboard's — scheduled at its earliest start, its latest end, or stretched
        between them. Durations and sub-timings are checked by :meth:`validate`, so
        that all mistakes are reported at once.
        """
        source = check_event_id(source, "source event")
        target = check_event_id(target, "target event")
        if name is not None and not isinstance(name, str):
            raise StoryboardError(f"segment {_arrow(source, target)}: name {name!r} is "
                                  "not a string")
        if actor is not None and not isinstance(actor, str):
            raise StoryboardError(f"segment {_arrow(source, target)}: actor {actor!r} is "
                                  "not a string (actors are named, e.g. \"luxo\")")
        if storyboard is not None and not isinstance(storyboard, Storyboard):
            raise StoryboardError(
                f"segment {_arrow(source, target)}: storyboard must be a Storyboard, got "
                f"{type(storyboard).__name__}")
        named = name is not None
        if not named:
            # Parallel arcs between the same events get distinct default names.
            base = name = f"{source}->{target}"
            k = 2
            while name in self._names:
                name = f"{base}#{k}"
                k += 1
        if timing is not None and timing not in MODES:
            raise StoryboardError(f"segment {_arrow(source, target)}: unknown timing {timing!r}; "
                                  "valid timings are " + ", ".join(MODES)
                                  + " (or none: the storyboard's mode)")
        seg = Segment(source, target, duration, name, actor, _frozen(subtiming),
                      behaviour, storyboard, payload, named, timing)
        self._segments.append(seg)
        self._names.add(name)
        return seg

    def actor(self, name: str, model=None) -> Storyboard:
        """Register the geometric model an actor's segments share (returns self)."""
        if not isinstance(name, str):
            raise StoryboardError(f"actor name {name!r} is not a string")
        self._actors[name] = model
        return self

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The segments in the order they were added."""
        return tuple(self._segments)

    @property
    def events(self) -> list:
        """Event ids in order of first appearance (source before target)."""
        seen: dict = {}
        for s in self._segments:
            seen.setdefault(s.source, None)
            seen.setdefault(s.target, None)
        return list(seen)

    @property
    def actors(self) -> dict:
        """Actor name → model (``None`` when no model was registered)."""
        found = {s.actor: None for s in self._segments if s.actor is not None}
        found.update(self._actors)
        return found

    def __len__(self) -> int:
        return len(self._segments)

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (f"<Storyboard{label} mode={self.mode!r} {len(self.events)} events "
                f"{len(self._segments)} segments>")

    # -- checking ------------------------------------------------------------------
    def validate(self) -> Storyboard:
        """Raise :class:`StoryboardError` naming every violation; return self if valid
        (scheduled in the storyboard's mode, so that segments' own timings that make
        an actor's segments overlap are found too)."""
        self.schedule()
        return self

    def _prepare(self):
        """Check everything; return what scheduling needs (arrays, inner timelines)."""
        if self._checking:
            label = f"storyboard {self.name!r}" if self.name else "a storyboard"
            raise StoryboardError(f"{label} is nested inside itself (through a "
                                  "segment's storyboard); nesting must end somewhere")
        self._checking = True
        try:
            return self._prepare_checked()
        finally:
            self._checking = False

    def _prepare_checked(self):
        problems: list[str] = []
        if self.mode not in MODES:
            problems.append(f"unknown timing mode {self.mode!r}; valid modes are "
                            + ", ".join(MODES))
        if not self._segments:
            problems.append("the storyboard has no segments; add at least one with "
                            "segment(source, target, duration)")
            self._raise(problems)
        durations, inners = self._check_segments(problems)
        events = self.events
        index = {e: k for k, e in enumerate(events)}
        self._check_ids(events, problems)
        source = np.array([index[s.source] for s in self._segments], np.int64)
        target = np.array([index[s.target] for s in self._segments], np.int64)
        shape = structure(source, target, len(events))
        self._check_structure(shape, events, source, target, problems)
        if not problems:
            self._check_actors(shape, source, target, problems)
        if not problems and not isfinite(sum(durations)):
            self._check_overflow(events, source, target, durations, shape, problems)
        self._raise(problems)
        return events, source, target, np.array(durations, float), inners, shape

    def _check_overflow(self, events, source, target, durations, shape, problems):
        """Name the path whose durations add up past the largest float, if any (the
        total of all durations overflowing does not mean that one path's does)."""
        try:
            critical_path_method(source, target, np.array(durations, float),
                                 len(events), shape)
        except DurationOverflow as exc:
            segs = [self._segments[e] for e in exc.segments]
            parts = " + ".join(f"{durations[e]:g}" for e in exc.segments)
            problems.append(
                "the durations of " + ", ".join(s.label for s in segs) + f" in series "
                f"({parts} s) overflow: their sum is more than the largest number, "
                f"{np.finfo(np.float64).max:.4g} s; use shorter durations")

    def _raise(self, problems: list[str]) -> None:
        if not problems:
            return
        label = f"storyboard {self.name!r}" if self.name else "the storyboard"
        if len(problems) == 1:
            raise StoryboardError(f"{label} is not valid: {problems[0]}")
        listed = "; ".join(f"({k}) {p}" for k, p in enumerate(problems, 1))
        raise StoryboardError(f"{label} has {len(problems)} problems: {listed}")

    def _check_segments(self, problems):
        durations: list[float] = []
        inners: list[Timeline | None] = []
        counts: dict[str, list[Segment]] = defaultdict(list)
        for seg in self._segments:
            # Default names ("0->1") count too: a user may choose one for another arc.
            counts[seg.name].append(seg)
            inner = None
            if seg.storyboard is not None:
                if seg.subtiming is not None:
                    problems.append(
                        f"{seg.label} has both a storyboard and a sub-timing; give the "
                        "sub-timing to the segments of its storyboard instead")
                try:
                    inner = seg.storyboard.schedule()
                except StoryboardError as exc:
                    problems.append(f"in the storyboard of {seg.label}: {exc.one_line()}")
            elif seg.subtiming is not None:
                try:
                    check_subtiming(seg.subtiming, seg.label)
                except StoryboardError as exc:
                    problems.append(str(exc))
            inners.append(inner)
            durations.append(self._duration_of(seg, inner, problems))
        for name, same in counts.items():
            if len(same) > 1:
                problems.append(
                    f"segment name {name!r} is used by {len(same)} segments ("
                    + ", ".join(_arrow(s.source, s.target) for s in same)
                    + "); segment names must be unique"
                    + "".join(f" ({_arrow(x.source, x.target)} has it by default: name "
                              "that segment too)" for x in same if not x.named))
        return durations, inners

    @staticmethod
    def _duration_of(seg: Segment, inner, problems) -> float:
        d = seg.duration
        if d is None:
            if seg.storyboard is not None:
                return inner.total if inner is not None else 0.0
            problems.append(f"{seg.label} has no duration; give duration = seconds ≥ 0 "
                            "(0 for a dummy segment)")
            return 0.0
        if isinstance(d, bool) or not isinstance(d, Real):
            problems.append(f"{seg.label} has duration {d!r}, which is not a number; "
                            "give seconds ≥ 0")
            return 0.0
        try:
            d = float(d)
        except OverflowError:  # an int beyond float range: 10**400
            d = float("inf")
        if not isfinite(d):
            problems.append(f"{seg.label} has duration {d!r}; give a finite number of "
                            "seconds ≥ 0")
            return 0.0
        if d < 0:
            problems.append(f"{seg.label} has negative duration {d:g}; durations are "
                            "seconds ≥ 0 (0 for a dummy segment)")
            return 0.0
        return d

    @staticmethod
    def _check_ids(events, problems):
        # JSON keys are strings: 0 and "0" would become the same key.
        by_text: dict[str, list] = defaultdict(list)
        for e in events:
            by_text[str(e)].append(e)
        for same in by_text.values():
            if len(same) > 1:
                problems.append(
                    "event ids " + " and ".join(repr(e) for e in same) + " read the "
                    "same as text; use either integers or strings for one event")

    def _check_structure(self, shape, events, source, target, problems):
        def names(indices):
            return ", ".join(repr(events[k]) for k in indices)

        if shape.sources.size == 0:
            problems.append("there is no source event (every event has an incoming "
                            "segment); a storyboard starts at exactly one event")
        elif shape.sources.size > 1:
            problems.append(f"there are {shape.sources.size} source events "
                            f"({names(shape.sources)}); a storyboard starts at exactly "
                            "one event: join them with dummy segments from one start")
        if shape.sinks.size == 0:
            problems.append("there is no sink event (every event has an outgoing "
                            "segment); a storyboard ends at exactly one event")
        elif shape.sinks.size > 1:
            problems.append(f"there are {shape.sinks.size} sink events "
                            f"({names(shape.sinks)}); a storyboard ends at exactly one "
                            "event: join them with dummy segments into one end")
        if shape.acyclic:
            # Acyclic with one source and one sink: every event lies on a path from
            # the source to the sink, so nothing can be unreachable.
            return
        cycle = _find_cycle(shape, source, target)
        problems.append("there is a cycle " + " → ".join(repr(events[k]) for k in cycle)
                        + "; segments must never lead back to an earlier event")
        self._check_reachable(shape, events, source, target, problems)

    def _check_reachable(self, shape, events, source, target, problems):
        """Name the segments off every source-to-sink path (only possible on a cycle)."""
        n = len(events)
        reached_from_source = np.zeros(n, bool)
        reaches_sink = np.zeros(n, bool)
        if shape.sources.size == 1:
            reached_from_source = _reach(int(shape.sources[0]), source, target, n)
        if shape.sinks.size == 1:
            reaches_sink = _reach(int(shape.sinks[0]), target, source, n)
        for e, seg in enumerate(self._segments):
            if shape.sources.size == 1 and not reached_from_source[source[e]]:
                problems.append(f"{seg.label} cannot be reached from the source event "
                                f"{events[shape.sources[0]]!r}")
            elif shape.sinks.size == 1 and not reaches_sink[target[e]]:
                problems.append(f"{seg.label} does not lead to the sink event "
                                f"{events[shape.sinks[0]]!r}")

    def _check_actors(self, shape, source, target, problems):
        """Each actor's segments must follow one another along a path (a chain)."""
        position = np.empty(shape.topological.size, np.int64)
        position[shape.topological] = np.arange(shape.topological.size)
        successors: dict[int, list[int]] = defaultdict(list)
        for s, t in zip(source.tolist(), target.tolist()):
            successors[s].append(t)
        by_actor: dict[str, list[int]] = defaultdict(list)
        for e, seg in enumerate(self._segments):
            if seg.actor is not None:
                by_actor[seg.actor].append(e)
        for actor, chain in by_actor.items():
            chain.sort(key=lambda e: (position[source[e]], position[target[e]]))
            for a, b in zip(chain, chain[1:]):
                if not _leads_to(int(target[a]), int(source[b]), successors, position):
                    first, second = self._segments[a], self._segments[b]
                    problems.append(
                        f"actor {actor!r} is not a chain: {second.label} does not come "
                        f"after {first.label} ends (no path from event "
                        f"{first.target!r} to event {second.source!r}), so the two "
                        "could overlap; an actor's segments must follow one another "
                        "along a path")

    # -- scheduling ----------------------------------------------------------------
    def schedule(self, mode: str | None = None) -> Timeline:
        """Validate, run the critical path method and place every segment.

        ``mode`` overrides the storyboard's own timing mode (nested storyboards keep
        theirs); a segment with its own ``timing`` keeps it. Times are seconds from
        the source event (t = 0). An actor whose consecutive segments overlap under
        these timings is an error naming both segments.
        """
        if mode is not None:
            check_mode(mode)
        events, source, target, duration, inners, shape = self._prepare()
        mode = mode or self.mode
        cp = critical_path_method(source, target, duration, len(events), shape)
        timings = [seg.timing or mode for seg in self._segments]
        start, end = intervals(cp, source, target, duration, timings)
        self._check_overlaps(start, end, cp.total, timings)
        scheduled = [
            ScheduledSegment(
                name=seg.name, source=seg.source, target=seg.target,
                duration=float(duration[e]), slack=float(cp.slack[e]),
                critical=bool(cp.critical[e]), start=float(start[e]), end=float(end[e]),
                time_map=seg.time_map, actor=seg.actor, behaviour=seg.behaviour,
                payload=seg.payload, inner=inners[e], timing=timings[e])
            for e, seg in enumerate(self._segments)]
        times = {event: EventTimes(float(cp.t[k]), float(cp.T[k]), float(cp.tm[k]))
                 for k, event in enumerate(events)}
        return Timeline(total=cp.total, mode=mode,
                        critical_path=[events[k] for k in cp.path.tolist()],
                        events=times, segments=scheduled, actors=self.actors)

    def _check_overlaps(self, start, end, total: float, timings: list) -> None:
        """An actor's segments, in order along its chain, must not overlap where a
        segment's own timing placed one of them: that choice can break the order the
        storyboard's mode keeps (one at its latest end, the next at its earliest
        start). The fluid mode itself stretches segments over their slack and may
        overlap them, as it always has; that is the mode's meaning, not an error."""
        tolerance = 1e-12 * max(1.0, abs(total))
        by_actor: dict[str, list[int]] = defaultdict(list)
        for e, seg in enumerate(self._segments):
            if seg.actor is not None and not (seg.duration == 0 and seg.storyboard is None):
                by_actor[seg.actor].append(e)
        problems = []
        for actor, chain in by_actor.items():
            chain.sort(key=lambda e: (start[e], end[e]))
            for a, b in zip(chain, chain[1:]):
                chosen = self._segments[a].timing is not None or self._segments[b].timing is not None
                if chosen and start[b] < end[a] - tolerance:
                    first, second = self._segments[a], self._segments[b]
                    problems.append(
                        f"actor {actor!r}: {second.label} (timing {timings[b]!r}, from "
                        f"{start[b]:g} s) overlaps {first.label} (timing {timings[a]!r}, "
                        f"until {end[a]:g} s); choose timings that keep the actor's "
                        "segments in sequence, e.g. the same for both")
        self._raise(problems)

    # -- files ---------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path_or_text) -> Storyboard:
        """Load a storyboard from a TOML file path or TOML text (see toml_io)."""
        return toml_io.read_toml(path_or_text, cls)

    def to_toml(self) -> str:
        """This storyboard as TOML text (behaviours are not written)."""
        return toml_io.dumps_toml(self)

    def save_toml(self, path) -> None:
        """Write :meth:`to_toml` to ``path``."""
        toml_io.save_toml(self, path)


def load_toml(path_or_text) -> Storyboard:
    """A :class:`Storyboard` from a TOML file (``Path`` or path string) or TOML text
    (the format is described in :mod:`kinegraph.storyboard.toml_io`)."""
    return Storyboard.from_toml(path_or_text)


def _frozen(subtiming):
    """Numeric control values as a tuple of floats (immutable); anything else as given,
    for :meth:`Storyboard.validate` to report."""
    if subtiming is None:
        return None
    try:
        array = np.asarray(subtiming)
    except (TypeError, ValueError, OverflowError):
        return subtiming
    if array.ndim == 1 and array.dtype.kind in "iuf":
        return tuple(float(v) for v in array)
    return subtiming


def _find_cycle(shape, source, target) -> list[int]:
    """Event indices of one cycle, in order, first event repeated at the end.

    Kahn's algorithm leaves unordered exactly the events with an unordered
    predecessor; walking backwards through unordered predecessors must repeat.
    """
    unordered = np.zeros(shape.topological.size, bool)
    unordered[shape.topological[shape.ordered:]] = True
    predecessor: dict[int, int] = {}
    for s, t in zip(source.tolist(), target.tolist()):
        if unordered[s] and unordered[t] and t not in predecessor:
            predecessor[t] = s
    k = int(shape.topological[shape.ordered])
    seen: dict[int, int] = {}
    walk: list[int] = []
    while k not in seen:
        seen[k] = len(walk)
        walk.append(k)
        k = predecessor[k]
    cycle = walk[seen[k]:][::-1]  # walked backwards: reverse into segment order
    first = cycle.index(min(cycle))  # start at the event the user wrote first
    cycle = cycle[first:] + cycle[:first]
    return cycle + [cycle[0]]


def _reach(start: int, frm, to, n: int) -> np.ndarray:
    """Events reachable from ``start`` along arcs frm[e] → to[e] (breadth first)."""
    adjacency: dict[int, list[int]] = defaultdict(list)
    for a, b in zip(frm.tolist(), to.tolist()):
        adjacency[a].append(b)
    reached = np.zeros(n, bool)
    reached[start] = True
    queue = deque([start])
    while queue:
        k = queue.popleft()
        for j in adjacency[k]:
            if not reached[j]:
                reached[j] = True
                queue.append(j)
    return reached


def _leads_to(start: int, goal: int, successors, position) -> bool:
    """Is there a path start ⇝ goal? (Searches only events not after the goal.)"""
    if start == goal:
        return True
    limit = position[goal]
    seen = {start}
    stack = [start]
    while stack:
        k = stack.pop()
        for j in successors[k]:
            if j == goal:
                return True
            if j not in seen and position[j] < limit:
                seen.add(j)
                stack.append(j)
    return False
