"""The critical path method (CPM / deterministic PERT) on arrays.

Events are numbered ``0 … n_events − 1``; segment ``e`` goes from
``source[e]`` to ``target[e]`` and lasts ``duration[e]`` seconds. The work is done by
compiled loops (:mod:`kinegraph.storyboard._kernels`) on a CSR grouping of the
segments by source event: Kahn's algorithm for a topological order, then

* forward pass:  t_source = 0,      t_k = max over (i, k) of t_i + T_ik  (earliest)
* backward pass: T_sink = t_sink,   T_k = min over (k, j) of T_j − T_kj  (latest)
* slack S_ij = T_j − t_i − T_ij; the critical segments have S_ij = 0.

Timing modes give each segment (i, j) its interval on the global time line:
*earliest* (t_i, t_i + T_ij), *latest* (T_j − T_ij, T_j), *fluid* (t_i, T_j) and
*average* (tm_i, tm_j) with tm = (t + T) / 2.

The critical path reported is the one the forward pass found (each event remembers
the incoming segment that set its t), so its durations add up to the total exactly.

Floating point: the two passes add and subtract the same durations in different
orders, so on a critical event T may differ from t by a rounding error. Differences
below ``1e-11 × total`` seconds are snapped to zero (and the reported path is set
critical outright), which makes t = T exactly on critical events and the slack
exactly 0 on critical segments.

Overflow: durations are finite, but a path's sum may not be (two segments of 1e308 s
in series). The forward pass notices the first event whose earliest time is not a
float and raises :class:`DurationOverflow` naming the segments of that path; every
later sum (slack, average times, intervals) stays within the total, so none
overflows after that check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph.errors import StoryboardError

MODES = ("earliest", "latest", "fluid", "average")

# Relative tolerance (× total) under which a slack or T − t counts as rounding noise:
# each pass adds one rounding (≈ 1e-16 relative) per segment along a path.
SNAP = 1e-11


def check_mode(mode: str) -> str:
    """Return ``mode`` if it is a timing mode, else raise naming the valid ones."""
    if mode not in MODES:
        raise StoryboardError(
            f"unknown timing mode {mode!r}; valid modes are " + ", ".join(MODES))
    return mode


class DurationOverflow(StoryboardError):
    """The durations along one path add up past the largest float (about 1.8e308 s).

    ``segments`` holds the indices of that path's segments, in order, so that the
    :class:`~kinegraph.storyboard.Storyboard` can name them.
    """

    def __init__(self, message: str, segments):
        super().__init__(message)
        self.segments = [int(e) for e in segments]


@dataclass(frozen=True)
class CriticalPath:
    """Result of :func:`critical_path_method` (all times in seconds).

    ``t``, ``T``, ``tm`` are per event; ``slack`` and ``critical`` per segment;
    ``path`` holds the event indices of one critical path from source to sink and
    ``path_segments`` the segment indices along it;
    ``topological`` is a topological order of the events.
    """

    t: np.ndarray
    T: np.ndarray
    tm: np.ndarray
    slack: np.ndarray
    critical: np.ndarray
    path: np.ndarray
    path_segments: np.ndarray
    topological: np.ndarray
    source: int
    sink: int
    total: float


@dataclass(frozen=True)
class Structure:
    """The shape of a segment graph, before any timing: what validation reports."""

    sources: np.ndarray  # events without incoming segments
    sinks: np.ndarray  # events without outgoing segments
    topological: np.ndarray  # a permutation of the events; the first ``ordered`` sorted
    ordered: int  # events that Kahn's algorithm could order; < n_events on a cycle
    indptr: np.ndarray
    order: np.ndarray

    @property
    def acyclic(self) -> bool:
        """True when every event got a place in the topological order."""
        return self.ordered == self.topological.size


def as_graph_arrays(source, target, duration, n_events: int):
    """Check and convert the arrays of a segment graph (int64, int64, float64)."""
    source = np.ascontiguousarray(source, dtype=np.int64)
    target = np.ascontiguousarray(target, dtype=np.int64)
    duration = np.ascontiguousarray(duration, dtype=np.float64)
    n_events = int(n_events)
    if not (source.ndim == target.ndim == duration.ndim == 1
            and source.size == target.size == duration.size):
        raise StoryboardError(
            "source, target and duration must be 1-D arrays of one length (one entry "
            f"per segment), got shapes {source.shape}, {target.shape}, {duration.shape}")
    if source.size == 0:
        raise StoryboardError("the storyboard has no segments; add at least one")
    for name, ends in (("source", source), ("target", target)):
        bad = np.flatnonzero((ends < 0) | (ends >= n_events))
        if bad.size:
            raise StoryboardError(
                f"segment {int(bad[0])} has {name} event {int(ends[bad[0]])}, outside "
                f"0 … {n_events - 1}")
    bad = np.flatnonzero(~np.isfinite(duration) | (duration < 0))
    if bad.size:
        raise StoryboardError(
            f"segment {int(bad[0])} has duration {float(duration[bad[0]])!r}; durations must "
            "be finite numbers of seconds ≥ 0")
    return source, target, duration, n_events


def structure(source, target, n_events: int) -> Structure:
    """Sources, sinks and a topological order (Kahn's algorithm) of a segment graph."""
    from kinegraph.storyboard import _kernels  # numba, compiled on first use: start-up speed

    indegree = np.bincount(target, minlength=n_events)
    outdegree = np.bincount(source, minlength=n_events)
    indptr, order = _kernels.csr_by_source(source, n_events)
    topological, ordered = _kernels.kahn_order(indptr, order, target, n_events)
    return Structure(np.flatnonzero(indegree == 0), np.flatnonzero(outdegree == 0),
                     topological, int(ordered), indptr, order)


def critical_path_method(source, target, duration, n_events: int,
                         shape: Structure | None = None) -> CriticalPath:
    """Forward and backward passes, slack and a critical path of a segment graph.

    ``source``, ``target``: event indices (0 … n_events − 1) per segment;
    ``duration``: seconds per segment (0 for a dummy). The graph must be acyclic with
    one source and one sink, otherwise :class:`StoryboardError` is raised (the
    :class:`~kinegraph.storyboard.Storyboard` reports such errors with event names).
    ``shape`` reuses a :func:`structure` already computed for these arrays.
    """
    from kinegraph.storyboard import _kernels  # numba, compiled on first use: start-up speed

    source, target, duration, n_events = as_graph_arrays(source, target, duration, n_events)
    if shape is None:
        shape = structure(source, target, n_events)
    if shape.sources.size != 1 or shape.sinks.size != 1:
        raise StoryboardError(
            f"a storyboard needs exactly one source and one sink event, got sources "
            f"{shape.sources[:10].tolist()} and sinks {shape.sinks[:10].tolist()}")
    if not shape.acyclic:
        raise StoryboardError(
            f"the storyboard has a cycle through event {int(shape.topological[-1])}; "
            "segments must not lead back to an earlier event")
    topo, indptr, order = shape.topological, shape.indptr, shape.order
    t, via = _kernels.forward_pass(topo, indptr, order, target, duration, n_events)
    _check_overflow(t, via, topo, source, duration)
    T = _kernels.backward_pass(topo, indptr, order, target, duration, t)
    first, sink = int(shape.sources[0]), int(shape.sinks[0])
    total = float(t[sink])
    path_segments = _kernels.trace_back(sink, via, source)
    path = np.concatenate([[first], target[path_segments]]).astype(np.int64)
    tolerance = SNAP * total
    T[path] = t[path]  # a longest path is critical: only rounding says otherwise
    T = np.where(T - t <= tolerance, t, T)  # rounding noise on other critical events
    slack = T[target] - t[source] - duration
    slack[np.abs(slack) <= tolerance] = 0.0
    slack[path_segments] = 0.0
    critical = slack == 0.0
    # 0.5 (t + T) as the timing modes define it; where t + T overflows (durations near
    # the float limit) 0.5 t + 0.5 T instead, which differs only for subnormal halves
    with np.errstate(over="ignore"):
        both = t + T
    tm = np.where(np.isfinite(both), 0.5 * both, 0.5 * t + 0.5 * T)
    return CriticalPath(t=t, T=T, tm=tm, slack=slack, critical=critical,
                        path=path, path_segments=path_segments, topological=topo,
                        source=first, sink=sink, total=total)


def _check_overflow(t, via, topo, source, duration) -> None:
    """Raise :class:`DurationOverflow` when an earliest time is not finite; durations
    are finite, so only a sum past the largest float can make one so."""
    finite = np.isfinite(t)
    if finite.all():
        return
    from kinegraph.storyboard import _kernels  # numba, compiled on first use: start-up speed

    first = int(topo[np.flatnonzero(~finite[topo])[0]])  # first in topological order
    path = _kernels.trace_back(first, via, source)
    parts = " + ".join(f"{float(duration[e]):g}" for e in path)
    raise DurationOverflow(
        f"the durations of segments {', '.join(str(int(e)) for e in path)} in series "
        f"({parts} s) overflow: their sum is more than the largest number, "
        f"{np.finfo(np.float64).max:.4g} s; use shorter durations", path)


def intervals(cp: CriticalPath, source, target, duration, mode):
    """Start and end times (seconds) of every segment under a timing mode.

    ``mode`` is one timing mode for all segments, or a sequence of one per segment
    (a segment's own choice overriding the storyboard's).

    A critical segment has t_i = T_i and t_j = T_j = t_i + T_ij, so every mode gives it
    the same interval (t_i, t_j); it is set so exactly, free of rounding.
    """
    source = np.asarray(source, dtype=np.int64)
    target = np.asarray(target, dtype=np.int64)
    duration = np.asarray(duration, dtype=np.float64)
    modes = [mode] * source.size if isinstance(mode, str) else list(mode)
    if len(modes) != source.size:
        raise StoryboardError(f"{len(modes)} timing modes for {source.size} segments")
    for m in set(modes):
        check_mode(m)
    chosen = np.array([MODES.index(m) for m in modes], dtype=np.int64)
    by_mode = {
        "earliest": (cp.t[source], cp.t[source] + duration),
        "latest": (cp.T[target] - duration, cp.T[target]),
        "fluid": (cp.t[source], cp.T[target]),
        "average": (cp.tm[source], cp.tm[target]),
    }
    start = np.empty(source.size)
    end = np.empty(source.size)
    for k, m in enumerate(MODES):
        where = chosen == k
        if where.any():
            start[where] = by_mode[m][0][where]
            end[where] = by_mode[m][1][where]
    start = np.where(cp.critical, cp.t[source], start)
    end = np.where(cp.critical, cp.t[target], end)
    return start, end
