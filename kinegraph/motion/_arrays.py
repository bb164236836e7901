"""Input checking shared by the motion modules.

Every public motion object takes plain sequences or numpy arrays; these helpers turn
them into float64 arrays of the expected shape and raise a :class:`MotionError` that
names the offending argument when they cannot.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError

#: The largest coordinate or time the curves accept: far beyond any scene, yet small
#: enough that differences and squared lengths (about 1e200) stay within float64
#: (largest about 1.8e308), where 1e308 − (−1e308) would overflow to inf.
MAX_VALUE = 1e100


def flag(value, what: str) -> bool:
    """A yes/no argument (``rotation``, ``orient``): a bool, or 0 or 1; else a
    MotionError naming it."""
    if isinstance(value, (bool, np.bool_)) or (isinstance(value, (int, np.integer))
                                               and value in (0, 1)):
        return bool(value)
    raise MotionError(f"{what} = {value!r}: expected True or False")


def as_points(points, what: str, *, min_count: int = 1) -> np.ndarray:
    """Return ``points`` as a (n, dim) float64 array (a flat sequence means dim 1)."""
    try:
        array = np.array(points, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise MotionError(f"{what}: cannot read {points!r} as numbers ({exc}); give a "
                          "sequence of numbers or of equal-length coordinate rows") from None
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2 or array.shape[1] == 0:
        raise MotionError(f"{what}: shape {array.shape} is not a list of points; give an "
                          "(n, dim) array or a flat list of numbers")
    if array.shape[0] < min_count:
        raise MotionError(f"{what}: {array.shape[0]} point(s) given, at least {min_count} "
                          "needed")
    if not np.all(np.isfinite(array)):
        bad = int(np.flatnonzero(~np.isfinite(array).all(axis=1))[0])
        raise MotionError(f"{what}: point {bad} is {array[bad].tolist()}; every coordinate "
                          "must be a finite number")
    far = np.flatnonzero(np.abs(array).max(axis=1) > MAX_VALUE)
    if len(far):
        raise MotionError(f"{what}: point {int(far[0])} is {array[far[0]].tolist()}; every "
                          f"coordinate must lie within ±{MAX_VALUE:g}")
    return array


def as_times(times, count: int, what: str) -> np.ndarray:
    """Return strictly increasing parameter values (one per point) as a (count,) array."""
    try:
        t = np.array(times, dtype=np.float64).ravel()
    except (TypeError, ValueError, OverflowError):
        raise MotionError(f"{what}: {times!r} are not numbers; give one time per point, "
                          "strictly increasing") from None
    if t.shape[0] != count:
        raise MotionError(f"{what}: {t.shape[0]} time(s) for {count} point(s); give one "
                          "time per point")
    if not np.all(np.isfinite(t)):
        bad = int(np.flatnonzero(~np.isfinite(t))[0])
        raise MotionError(f"{what}: time {bad} is {t[bad]}; times must be finite numbers")
    if np.any(np.abs(t) > MAX_VALUE):
        bad = int(np.flatnonzero(np.abs(t) > MAX_VALUE)[0])
        raise MotionError(f"{what}: time {bad} is {t[bad]:g}; times must lie within "
                          f"±{MAX_VALUE:g}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0])
        relation = "equals" if steps[i] == 0 else "is before"
        raise MotionError(f"{what}: time {i + 1} ({t[i + 1]:g}) {relation} time {i} "
                          f"({t[i]:g}); times must be strictly increasing")
    return t


def as_quats(q, what: str) -> np.ndarray:
    """Return ``q`` as a float64 (..., 4) array of finite (w, x, y, z) quaternions."""
    array = np.asarray(q, dtype=np.float64)
    if array.shape[-1:] != (4,):
        raise MotionError(f"{what}: shape {array.shape} is not a quaternion array; give "
                          "(w, x, y, z) values, shape (4,) or (K, 4)")
    if not np.all(np.isfinite(array)):
        raise MotionError(f"{what}: contains a non-finite number; quaternions must be finite")
    return array


def as_params(u):
    """Flatten parameters: return (flat float64 array, original shape)."""
    array = np.asarray(u, dtype=np.float64)
    return array.reshape(-1), array.shape


def per_key(value, count: int, what: str) -> np.ndarray:
    """Broadcast a scalar or a per-key sequence to a (count,) float64 array."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise MotionError(f"{what}: {value!r} is not a number; give one number for all "
                          "keys or one per key") from None
    if array.ndim == 0:
        return np.full(count, float(array))
    array = array.ravel()
    if array.shape[0] != count:
        raise MotionError(f"{what}: {array.shape[0]} value(s) for {count} key(s); give one "
                          "number for all keys or one per key")
    if not np.all(np.isfinite(array)):
        raise MotionError(f"{what}: {array.tolist()} contains a non-finite number")
    return array
