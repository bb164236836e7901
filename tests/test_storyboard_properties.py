"""Property-based tests of the critical path method on random storyboards (hypothesis)."""

from __future__ import annotations

from collections import defaultdict
from math import comb

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinegraph.storyboard import MODES, Storyboard

TOL = 1e-9
DURATIONS = st.one_of(st.just(0.0), st.sampled_from([1.0, 2.0, 5.0]),
                      st.floats(0.0, 100.0, allow_nan=False, allow_infinity=False))


@st.composite
def storyboards(draw):
    """(arcs, n_events): a random DAG with one source (0) and one sink (n − 1).

    Events are numbered in topological order, then relabelled by a random permutation
    so that the solver cannot rely on the numbering. Parallel arcs are allowed.
    """
    n = draw(st.integers(2, 14))
    arcs = []
    for k in range(1, n):  # every event after the source has an earlier predecessor
        arcs.append((draw(st.integers(0, k - 1)), k, draw(DURATIONS)))
    for k in range(0, n - 1):  # every event before the sink has a later successor
        arcs.append((k, draw(st.integers(k + 1, n - 1)), draw(DURATIONS)))
    for _ in range(draw(st.integers(0, 3 * n))):
        i = draw(st.integers(0, n - 2))
        arcs.append((i, draw(st.integers(i + 1, n - 1)), draw(DURATIONS)))
    order = draw(st.permutations(range(n)))
    relabel = {k: order[k] for k in range(n)}
    arcs = [(relabel[i], relabel[j], d) for i, j, d in arcs]
    arcs = draw(st.permutations(arcs))
    return arcs, n


def build(arcs, mode="average", ids=lambda k: k):
    board = Storyboard(mode=mode)
    for i, j, d in arcs:
        board.segment(ids(i), ids(j), d)
    return board


def longest_path_length(arcs) -> float:
    """networkx's longest path (parallel arcs reduced to the longest one)."""
    graph = nx.DiGraph()
    for i, j, d in arcs:
        if not graph.has_edge(i, j) or graph[i][j]["weight"] < d:
            graph.add_edge(i, j, weight=d)
    path = nx.dag_longest_path(graph, weight="weight")
    return sum(graph[u][v]["weight"] for u, v in zip(path, path[1:]))


def reference_times(arcs, n):
    """Plain-Python forward and backward passes (Bellman over a topological order)."""
    graph = nx.MultiDiGraph()
    graph.add_nodes_from(range(n))
    graph.add_weighted_edges_from(arcs)
    order = list(nx.topological_sort(graph))
    t = {k: 0.0 for k in order}
    for k in order:
        for _, j, d in graph.out_edges(k, data="weight"):
            t[j] = max(t[j], t[k] + d)
    T = {k: t[order[-1]] for k in order}
    for k in reversed(order):
        for _, j, d in graph.out_edges(k, data="weight"):
            T[k] = min(T[k], T[j] - d)
    return t, T


common = settings(max_examples=150, deadline=None)


@common
@given(storyboards())
def test_t_never_exceeds_T_and_matches_a_plain_implementation(board_arcs):
    arcs, n = board_arcs
    timeline = build(arcs).schedule()
    t, T = reference_times(arcs, n)
    scale = max(1.0, timeline.total)
    for event, times in timeline.events.items():
        assert times.t <= times.T
        assert times.t == pytest.approx(t[event], abs=TOL * scale)
        assert pytest.approx(T[event], abs=TOL * scale) == times.T
        assert times.tm == pytest.approx(0.5 * (times.t + times.T))
    assert all(s.slack >= 0 for s in timeline.segments)


@common
@given(storyboards())
def test_critical_path_length_is_the_longest_path(board_arcs):
    arcs, _ = board_arcs
    timeline = build(arcs).schedule()
    assert timeline.total == pytest.approx(longest_path_length(arcs), rel=1e-12, abs=1e-12)
    path = timeline.critical_path
    sources = {i for i, _, _ in arcs} - {j for _, j, _ in arcs}
    sinks = {j for _, j, _ in arcs} - {i for i, _, _ in arcs}
    assert {path[0]} == sources and {path[-1]} == sinks
    # consecutive events on the path are joined by critical segments summing to total
    length = 0.0
    for a, b in zip(path, path[1:]):
        joining = [s for s in timeline.segments if (s.source, s.target) == (a, b)
                   and s.critical]
        assert joining, (a, b)
        length += max(s.duration for s in joining)  # parallel arcs: the longest
        assert timeline.events[a].t == timeline.events[a].T
    assert length == pytest.approx(timeline.total, rel=1e-12, abs=1e-12)


@common
@given(storyboards())
def test_average_timing_never_overlaps_consecutive_segments(board_arcs):
    arcs, _ = board_arcs
    timeline = build(arcs, mode="average").schedule()
    ends_into = defaultdict(list)
    starts_out = defaultdict(list)
    for s in timeline.segments:
        assert s.start <= s.end
        assert s.end - s.start >= s.duration - TOL * max(1.0, timeline.total)
        ends_into[s.target].append(s.end)
        starts_out[s.source].append(s.start)
    for event in set(ends_into) & set(starts_out):
        assert max(ends_into[event]) <= min(starts_out[event])


@common
@given(storyboards())
def test_earliest_and_latest_agree_on_critical_segments_and_fluid_equals_earliest(
        board_arcs):
    arcs, _ = board_arcs
    board = build(arcs)
    timelines = {mode: board.schedule(mode) for mode in MODES}
    critical = [k for k, s in enumerate(timelines["earliest"].segments) if s.critical]
    assert critical  # there is always a critical path
    for k in critical:
        earliest = timelines["earliest"].segments[k]
        for mode in ("latest", "fluid", "average"):
            other = timelines[mode].segments[k]
            assert (other.start, other.end) == (earliest.start, earliest.end), mode
        # the solver snaps event times that rounding alone separates (relative tolerance)
        slack_free = TOL * max(1.0, timelines["earliest"].total)
        assert earliest.end - earliest.start == pytest.approx(earliest.duration, abs=slack_free)


@common
@given(storyboards())
def test_earliest_and_latest_keep_the_order_of_events(board_arcs):
    arcs, _ = board_arcs
    board = build(arcs)
    for mode in ("earliest", "latest"):
        timeline = board.schedule(mode)
        slack_free = TOL * max(1.0, timeline.total)
        for s in timeline.segments:
            assert s.end - s.start == pytest.approx(s.duration, abs=slack_free)
            assert -slack_free <= s.start and s.end <= timeline.total + slack_free
        ends = defaultdict(list)
        for s in timeline.segments:
            ends[s.target].append(s.end)
        for s in timeline.segments:
            assert max(ends[s.source], default=0.0) <= s.start + slack_free


@common
@given(storyboards())
def test_event_names_do_not_change_the_schedule(board_arcs):
    arcs, _ = board_arcs
    numbers = build(arcs).schedule()
    names = build(arcs, ids=lambda k: f"e{k}").schedule()
    assert names.total == numbers.total
    assert names.critical_path == [f"e{k}" for k in numbers.critical_path]
    assert [s.slack for s in names.segments] == [s.slack for s in numbers.segments]


@common
@given(storyboards())
def test_toml_round_trip_keeps_the_schedule(board_arcs):
    arcs, _ = board_arcs
    board = build(arcs, mode="fluid")
    again = Storyboard.from_toml(board.to_toml())
    assert again.schedule().to_dict() == board.schedule().to_dict()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=0, max_size=5),
       st.lists(st.floats(0.0, 1.0), min_size=2, max_size=50))
def test_any_monotone_subtiming_gives_a_monotone_local_time(inner, samples):
    controls = [0.0, *sorted(inner), 1.0]
    board = Storyboard()
    board.segment(0, 1, 2.0, subtiming=controls)
    seg = board.schedule().segments[0]
    t = np.sort(np.asarray(samples)) * 3.0 - 0.5  # also before the start, after the end
    u = seg.local_time(t)
    assert np.all((u >= 0) & (u <= 1))
    assert np.all(np.diff(u) >= -1e-12)
    assert np.all(u[t <= 0] == 0) and np.all(u[t >= 2] == 1)
    # the Bézier ordinates at equally spaced times: B(s) = Σ c_k C(n,k) s^k (1−s)^(n−k)
    s = np.clip(t / 2.0, 0, 1)
    n = len(controls) - 1
    expected = sum(c * comb(n, k) * s**k * (1 - s) ** (n - k) for k, c in enumerate(controls))
    assert np.allclose(u, expected, atol=1e-12)
