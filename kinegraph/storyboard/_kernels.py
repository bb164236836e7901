"""Compiled (numba) loops of the critical path method, on CSR arrays.

Imported only when a storyboard is scheduled, so that ``import kinegraph`` and
``kinegraph --help`` never load numba. Every kernel takes the graph as

* ``indptr`` (n_events + 1): the segments leaving event ``k`` are
  ``order[indptr[k]:indptr[k + 1]]``;
* ``order`` (n_segments): segment indices grouped by source event;
* ``target``, ``duration`` (n_segments): per segment.

``cache=True`` keeps the machine code on disk, so a second process (the command line)
loads it instead of compiling again.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def csr_by_source(source, n_events):
    """Group segment indices by source event (a counting sort, O(n + m))."""
    m = source.shape[0]
    indptr = np.zeros(n_events + 1, np.int64)
    for e in range(m):
        indptr[source[e] + 1] += 1
    for k in range(n_events):
        indptr[k + 1] += indptr[k]
    fill = indptr[:-1].copy()
    order = np.empty(m, np.int64)
    for e in range(m):
        k = source[e]
        order[fill[k]] = e
        fill[k] += 1
    return indptr, order


@njit(cache=True)
def kahn_order(indptr, order, target, n_events):
    """Topological order by Kahn's algorithm.

    Returns ``(topo, count)``: when ``count < n_events`` the events ``topo[count:]``
    were never freed, i.e. they lie on or after a cycle (their order is unspecified).
    """
    m = target.shape[0]
    indegree = np.zeros(n_events, np.int64)
    for e in range(m):
        indegree[target[e]] += 1
    topo = np.empty(n_events, np.int64)
    head = 0
    tail = 0
    for k in range(n_events):
        if indegree[k] == 0:
            topo[tail] = k
            tail += 1
    while head < tail:
        k = topo[head]
        head += 1
        for p in range(indptr[k], indptr[k + 1]):
            j = target[order[p]]
            indegree[j] -= 1
            if indegree[j] == 0:
                topo[tail] = j
                tail += 1
    count = tail
    # Append the unfreed events so that topo is still a permutation.
    if count < n_events:
        for k in range(n_events):
            if indegree[k] > 0:
                topo[tail] = k
                tail += 1
    return topo, count


@njit(cache=True)
def forward_pass(topo, indptr, order, target, duration, n_events):
    """Earliest event times: t_source = 0, t_k = max over arcs (i, k) of t_i + T_ik.

    Also returns ``via[k]``, the incoming segment that gave t_k its value (−1 for the
    source): following it back from the sink retraces a longest path exactly.
    """
    t = np.zeros(n_events)
    via = np.full(n_events, -1, np.int64)
    for q in range(n_events):
        i = topo[q]
        ti = t[i]
        for p in range(indptr[i], indptr[i + 1]):
            e = order[p]
            j = target[e]
            candidate = ti + duration[e]
            if candidate > t[j] or via[j] < 0:
                t[j] = candidate
                via[j] = e
    return t, via


@njit(cache=True)
def backward_pass(topo, indptr, order, target, duration, t):
    """Latest event times: T_sink = t_sink, T_k = min over arcs (k, j) of T_j − T_kj."""
    n_events = t.shape[0]
    T = np.empty(n_events)
    for q in range(n_events - 1, -1, -1):
        k = topo[q]
        if indptr[k] == indptr[k + 1]:
            T[k] = t[k]  # the sink (the only event without successors)
            continue
        best = np.inf
        for p in range(indptr[k], indptr[k + 1]):
            e = order[p]
            candidate = T[target[e]] - duration[e]
            if candidate < best:
                best = candidate
        T[k] = best
    return T


@njit(cache=True)
def trace_back(sink, via, source):
    """Segment indices of the longest path ending at ``sink``, from source to sink."""
    edges = np.empty(via.shape[0], np.int64)
    length = 0
    k = sink
    while via[k] >= 0:
        e = via[k]
        edges[length] = e
        length += 1
        k = source[e]
    return edges[:length][::-1].copy()
