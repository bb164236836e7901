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
from collections.abc import Hashable
from dataclasses import dataclass
from math import isfinite
from numbers import Integral
from typing import Any

import numpy as np

from kinegraph.errors import StoryboardError
from kinegraph.storyboard import checks, toml_io
from kinegraph.storyboard.cpm import (
    MODES,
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
            return f"segment {self.name!r} ({checks.arrow(self.source, self.target)})"
        return f"segment {checks.arrow(self.source, self.target)}"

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
        arc = checks.arrow(source, target)
        if name is not None and not isinstance(name, str):
            raise StoryboardError(f"segment {arc}: name {name!r} is not a string")
        if actor is not None and not isinstance(actor, str):
            raise StoryboardError(f"segment {arc}: actor {actor!r} is "
                                  "not a string (actors are named, e.g. \"luxo\")")
        if storyboard is not None and not isinstance(storyboard, Storyboard):
            raise StoryboardError(
                f"segment {arc}: storyboard must be a Storyboard, got "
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
            raise StoryboardError(f"segment {arc}: unknown timing {timing!r}; "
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
        durations, inners = checks.check_segments(self._segments, problems)
        events = self.events
        index = {e: k for k, e in enumerate(events)}
        checks.check_ids(events, problems)
        source = np.array([index[s.source] for s in self._segments], np.int64)
        target = np.array([index[s.target] for s in self._segments], np.int64)
        shape = structure(source, target, len(events))
        checks.check_structure(self._segments, shape, events, source, target, problems)
        if not problems:
            checks.check_actors(self._segments, shape, source, target, problems)
        if not problems and not isfinite(sum(durations)):
            checks.check_overflow(self._segments, events, source, target, durations, shape,
                                  problems)
        self._raise(problems)
        return events, source, target, np.array(durations, float), inners, shape

    def _raise(self, problems: list[str]) -> None:
        if not problems:
            return
        label = f"storyboard {self.name!r}" if self.name else "the storyboard"
        if len(problems) == 1:
            raise StoryboardError(f"{label} is not valid: {problems[0]}")
        listed = "; ".join(f"({k}) {p}" for k, p in enumerate(problems, 1))
        raise StoryboardError(f"{label} has {len(problems)} problems: {listed}")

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
        self._raise(checks.overlap_problems(self._segments, start, end, cp.total, timings))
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
