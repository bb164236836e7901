"""Row-vector helpers shared by geometry, motion, rendering and the exporters.

This module imports only numpy, so any part of kinegraph can use it without an import
cycle (and without loading anything else).
"""

from __future__ import annotations

import numpy as np


def unit_rows(v, fallback=None) -> np.ndarray:
    """The rows of ``v`` (N, dim) scaled to unit length → a new (N, dim) float64 array.

    A zero row (or one so short that its squared length underflows) has no
    direction: it becomes zero, or ``fallback`` (a (dim,) vector, e.g. +z for a
    normal) when one is given. Squares are summed column by column, which is as
    exact as ``numpy.linalg.norm`` and faster on few columns.
    """
    v = np.asarray(v, dtype=np.float64)
    squares = v[:, 0] * v[:, 0]
    for k in range(1, v.shape[1]):
        squares += v[:, k] * v[:, k]
    length = np.sqrt(squares)
    zero = length == 0.0
    out = v / np.where(zero, 1.0, length)[:, None]
    if np.any(zero):
        out[zero] = 0.0 if fallback is None else fallback
    return out
