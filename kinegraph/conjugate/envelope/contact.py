"""The compiled contact condition and the cutter's placement at scattered points.

The solver evaluates the derivation at many points (g, s) at once, each at its
own time sample ti. Per-time matrices (the twist W, its rate, the placement M21)
are laid out (rows, cols, n_t) so that one entry for every point is a contiguous
1-D gather (:func:`layout`, :func:`apply`). Lengths in scene units, time in
seconds; con = n1 · v2 is unnormalized (length² per second for a unit-free n1
of length |r1_u × r1_v|).
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.derivation import Derivation


def apply(mats: np.ndarray, ti: np.ndarray, vec: np.ndarray, affine: bool = False) -> np.ndarray:
    """out[i, n] = Σ_j mats[i, j, ti[n]] · vec[j, n] (+ mats[i, 3, ti[n]] if affine).

    ``mats`` holds one small matrix per time sample, laid out (rows, cols, n_t) so
    that gathering an entry for every point is a contiguous 1-D take — far faster
    than gathering (n, 3, 4) blocks and a batched einsum."""
    rows = mats.shape[0]
    out = np.empty((rows, vec.shape[1]))
    for i in range(rows):
        acc = mats[i, 0].take(ti) * vec[0]
        for j in range(1, 3):
            acc += mats[i, j].take(ti) * vec[j]
        if affine:
            acc += mats[i, 3].take(ti)
        out[i] = acc
    return out


def layout(mats: np.ndarray) -> np.ndarray:
    """(n_t, r, c) → contiguous (r, c, n_t) for :func:`apply`."""
    return np.ascontiguousarray(np.moveaxis(mats, 0, -1))


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Column-wise dot product of two (3, n) arrays."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def con_at(d: Derivation, solve: str, g, s, twt, ti) -> np.ndarray:
    """con at grid values g and solved values s (the parameter ``solve`` is "u" or
    "v"), each at time sample ti, given the laid-out twists ``twt``."""
    uu, vv = (g, s) if solve == "v" else (s, g)
    sf = d.surface(uu, vv, ("r1", "n1"))
    return dot(sf["n1"], apply(twt, ti, sf["r1"], affine=True))


def circle_con(p):
    """``con_at(g, v, ti)`` on the parallel circles of patch ``p`` (a
    :class:`~kinegraph.conjugate.envelope.patch.PatchSolution` solved for v), the
    callback the closed-form root and fold finders take."""
    d = p.derivation
    twt = layout(d.twist(p.times))
    return lambda g, v, ti: con_at(d, "v", g, v, twt, ti)
