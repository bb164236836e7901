"""The checks a storyboard must pass before it is scheduled.

Each check appends one-line problems (naming the segments or events at fault and
what would be valid) to a list, so that :class:`~kinegraph.storyboard.graph.Storyboard`
reports every violation at once. Events are given as a list, segments as the
storyboard's :class:`~kinegraph.storyboard.graph.Segment` tuple, and the graph as
arrays of event indices ``source[e] → target[e]`` with its
:func:`~kinegraph.storyboard.cpm.structure`.
"""

from __future__ import annotations

from collections import defaultdict, deque
from math import isfinite
from numbers import Real

import numpy as np

from kinegraph.errors import StoryboardError
from kinegraph.storyboard.cpm import DurationOverflow, critical_path_method
from kinegraph.storyboard.subtiming import check_subtiming


def arrow(source, target) -> str:
    """``source→target``: how messages name an arc."""
    return f"{source}→{target}"


def check_overflow(segments, events, source, target, durations, shape, problems):
    """Name the path whose durations add up past the largest float, if any (the
    total of all durations overflowing does not mean that one path's does)."""
    try:
        critical_path_method(source, target, np.array(durations, float),
                             len(events), shape)
    except DurationOverflow as exc:
        segs = [segments[e] for e in exc.segments]
        parts = " + ".join(f"{durations[e]:g}" for e in exc.segments)
        problems.append(
            "the durations of " + ", ".join(s.label for s in segs) + f" in series "
            f"({parts} s) overflow: their sum is more than the largest number, "
            f"{np.finfo(np.float64).max:.4g} s; use shorter durations")


def check_segments(segments, problems):
    """Each segment's duration (seconds; its inner storyboard's total where it has one)
    and inner timeline, with what is wrong with them added to ``problems``."""
    durations: list[float] = []
    inners: list = []
    counts: dict[str, list] = defaultdict(list)
    for seg in segments:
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
        durations.append(duration_of(seg, inner, problems))
    for name, same in counts.items():
        if len(same) > 1:
            problems.append(
                f"segment name {name!r} is used by {len(same)} segments ("
                + ", ".join(arrow(s.source, s.target) for s in same)
                + "); segment names must be unique"
                + "".join(f" ({arrow(x.source, x.target)} has it by default: name "
                          "that segment too)" for x in same if not x.named))
    return durations, inners


def duration_of(seg, inner, problems) -> float:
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


def check_ids(events, problems):
    # JSON keys are strings: 0 and "0" would become the same key.
    by_text: dict[str, list] = defaultdict(list)
    for e in events:
        by_text[str(e)].append(e)
    for same in by_text.values():
        if len(same) > 1:
            problems.append(
                "event ids " + " and ".join(repr(e) for e in same) + " read the "
                "same as text; use either integers or strings for one event")


def check_structure(segments, shape, events, source, target, problems):
    """One source, one sink, no cycle (naming one), every segment on a path."""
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
    cycle = find_cycle(shape, source, target)
    problems.append("there is a cycle " + " → ".join(repr(events[k]) for k in cycle)
                    + "; segments must never lead back to an earlier event")
    check_reachable(segments, shape, events, source, target, problems)


def check_reachable(segments, shape, events, source, target, problems):
    """Name the segments off every source-to-sink path (only possible on a cycle)."""
    n = len(events)
    reached_from_source = np.zeros(n, bool)
    reaches_sink = np.zeros(n, bool)
    if shape.sources.size == 1:
        reached_from_source = reach(int(shape.sources[0]), source, target, n)
    if shape.sinks.size == 1:
        reaches_sink = reach(int(shape.sinks[0]), target, source, n)
    for e, seg in enumerate(segments):
        if shape.sources.size == 1 and not reached_from_source[source[e]]:
            problems.append(f"{seg.label} cannot be reached from the source event "
                            f"{events[shape.sources[0]]!r}")
        elif shape.sinks.size == 1 and not reaches_sink[target[e]]:
            problems.append(f"{seg.label} does not lead to the sink event "
                            f"{events[shape.sinks[0]]!r}")


def check_actors(segments, shape, source, target, problems):
    """Each actor's segments must follow one another along a path (a chain)."""
    position = np.empty(shape.topological.size, np.int64)
    position[shape.topological] = np.arange(shape.topological.size)
    successors: dict[int, list[int]] = defaultdict(list)
    for s, t in zip(source.tolist(), target.tolist()):
        successors[s].append(t)
    by_actor: dict[str, list[int]] = defaultdict(list)
    for e, seg in enumerate(segments):
        if seg.actor is not None:
            by_actor[seg.actor].append(e)
    for actor, chain in by_actor.items():
        chain.sort(key=lambda e: (position[source[e]], position[target[e]]))
        for a, b in zip(chain, chain[1:]):
            if not leads_to(int(target[a]), int(source[b]), successors, position):
                first, second = segments[a], segments[b]
                problems.append(
                    f"actor {actor!r} is not a chain: {second.label} does not come "
                    f"after {first.label} ends (no path from event "
                    f"{first.target!r} to event {second.source!r}), so the two "
                    "could overlap; an actor's segments must follow one another "
                    "along a path")


def overlap_problems(segments, start, end, total: float, timings: list) -> list[str]:
    """An actor's segments, in order along its chain, must not overlap where a
    segment's own timing placed one of them: that choice can break the order the
    storyboard's mode keeps (one at its latest end, the next at its earliest
    start). The fluid mode itself stretches segments over their slack and may
    overlap them, as it always has; that is the mode's meaning, not an error."""
    tolerance = 1e-12 * max(1.0, abs(total))
    by_actor: dict[str, list[int]] = defaultdict(list)
    for e, seg in enumerate(segments):
        if seg.actor is not None and not (seg.duration == 0 and seg.storyboard is None):
            by_actor[seg.actor].append(e)
    problems = []
    for actor, chain in by_actor.items():
        chain.sort(key=lambda e: (start[e], end[e]))
        for a, b in zip(chain, chain[1:]):
            chosen = segments[a].timing is not None or segments[b].timing is not None
            if chosen and start[b] < end[a] - tolerance:
                first, second = segments[a], segments[b]
                problems.append(
                    f"actor {actor!r}: {second.label} (timing {timings[b]!r}, from "
                    f"{start[b]:g} s) overlaps {first.label} (timing {timings[a]!r}, "
                    f"until {end[a]:g} s); choose timings that keep the actor's "
                    "segments in sequence, e.g. the same for both")
    return problems


def find_cycle(shape, source, target) -> list[int]:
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


def reach(start: int, frm, to, n: int) -> np.ndarray:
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


def leads_to(start: int, goal: int, successors, position) -> bool:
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
