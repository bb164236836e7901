"""Critical path method: kinegraph against networkx, side by side in one run.

For random storyboards (DAGs with one source and one sink) of 10k, 100k and 1M
segments, times

* kinegraph: ``critical_path_method`` (CSR grouping, Kahn's topological order,
  forward and backward passes, slack, one critical path) plus the *average* intervals;
* networkx: ``dag_longest_path`` on a ``DiGraph`` already built (building it is timed
  separately and not counted);

checks that both give the same total length, and prints the times and the ratio.
numba's first call (compile, or loading its on-disk cache) is timed apart: each size is
warmed up before it is measured. For 10k and 100k the full ``Storyboard.schedule``
(Python objects per segment) is also timed.

Run:  .venv/bin/python benchmarks/storyboard_bench.py [--sizes 10000 100000 1000000]
"""

from __future__ import annotations

import argparse
import platform
import time

import networkx as nx
import numpy as np

from kinegraph.storyboard import Storyboard, critical_path_method, intervals


def random_storyboard(n_segments: int, seed: int = 0):
    """A random DAG with one source and one sink: (source, target, duration, n_events).

    Events are numbered in a hidden topological order and then shuffled. Every event
    but the first gets an arc from an earlier one and every event but the last an arc
    to a later one (so there is one source and one sink); the rest are random arcs
    from an earlier to a later event, without repeats (networkx's DiGraph keeps one
    arc per pair). One segment in ten is a dummy (duration 0).
    """
    rng = np.random.default_rng(seed)
    n = max(2, n_segments // 5)
    k = np.arange(1, n)
    into = (rng.random(n - 1) * k).astype(np.int64), k  # earlier -> k
    k = np.arange(0, n - 1)
    out = k, k + 1 + (rng.random(n - 1) * (n - 1 - k)).astype(np.int64)  # k -> later
    extra = n_segments - 2 * (n - 1)
    a = rng.integers(0, n, size=int(extra * 1.2) + 16)
    b = rng.integers(0, n, size=a.size)
    keep = a != b
    a, b = np.minimum(a[keep], b[keep]), np.maximum(a[keep], b[keep])
    src = np.concatenate([into[0], out[0], a])
    dst = np.concatenate([into[1], out[1], b])
    _, first = np.unique(src * n + dst, return_index=True)
    first.sort()  # structural arcs come first, so they are always kept
    src, dst = src[first][:n_segments], dst[first][:n_segments]
    if src.size < n_segments:
        raise RuntimeError("not enough distinct random arcs; raise the oversampling")
    duration = rng.uniform(0.0, 10.0, src.size)
    duration[rng.random(src.size) < 0.1] = 0.0
    label = rng.permutation(n)
    return label[src], label[dst], duration, n


def time_best(function, repeats: int) -> tuple[float, object]:
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def kinegraph_cpm(src, dst, dur, n):
    cp = critical_path_method(src, dst, dur, n)
    intervals(cp, src, dst, dur, "average")
    return cp


def networkx_graph(src, dst, dur):
    graph = nx.DiGraph()
    graph.add_weighted_edges_from(zip(src.tolist(), dst.tolist(), dur.tolist()))
    return graph


def networkx_longest(graph):
    path = nx.dag_longest_path(graph, weight="weight")
    return sum(graph[u][v]["weight"] for u, v in zip(path, path[1:]))


def first_call(src, dst, dur, n) -> tuple[float, str]:
    """Time numba's first call and say whether it compiled or loaded the cache."""
    from kinegraph.storyboard import _kernels

    start = time.perf_counter()
    kinegraph_cpm(src, dst, dur, n)
    elapsed = time.perf_counter() - start
    kernels = [_kernels.csr_by_source, _kernels.kahn_order, _kernels.forward_pass,
               _kernels.backward_pass, _kernels.trace_back]
    misses = sum(sum(k.stats.cache_misses.values()) for k in kernels)
    return elapsed, "compiled" if misses else "loaded from numba's cache"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"networkx {nx.__version__}, {platform.machine()}")
    src, dst, dur, n = random_storyboard(1000, seed=1)
    elapsed, how = first_call(src, dst, dur, n)
    print(f"numba first call (1k segments): {elapsed:.3f} s ({how})")
    header = (f"{'segments':>10} {'events':>8} {'kinegraph s':>12} {'networkx s':>11} "
              f"{'ratio':>7} {'nx build s':>11} {'schedule s':>11}  total")
    print(header)
    for size in args.sizes:
        src, dst, dur, n = random_storyboard(size, seed=size)
        kinegraph_cpm(src, dst, dur, n)  # warm up (caches, page faults)
        ours, cp = time_best(lambda: kinegraph_cpm(src, dst, dur, n), args.repeats)
        start = time.perf_counter()
        graph = networkx_graph(src, dst, dur)
        build = time.perf_counter() - start
        theirs, length = time_best(lambda: networkx_longest(graph),
                                   1 if size >= 1_000_000 else args.repeats)
        if not np.isclose(cp.total, length, rtol=1e-9, atol=1e-9):
            raise SystemExit(f"disagreement at {size}: kinegraph {cp.total!r}, "
                             f"networkx {length!r}")
        full = "-"
        if size <= 100_000:
            board = Storyboard(mode="average")
            for s, t, d in zip(src.tolist(), dst.tolist(), dur.tolist()):
                board.segment(s, t, d)
            full_time, timeline = time_best(board.schedule, 1)
            assert np.isclose(timeline.total, cp.total)
            full = f"{full_time:.3f}"
        graph = None  # free the networkx graph before the next size
        print(f"{size:>10} {n:>8} {ours:>12.4f} {theirs:>11.3f} {theirs / ours:>6.1f}x "
              f"{build:>11.3f} {full:>11}  {cp.total:.6g}")


if __name__ == "__main__":
    main()
