"""Monotone Bézier time maps [0, 1] → [0, 1] (the PLaSM storyboard's sub-timing).

A time map reshapes time inside a segment: ease-in, ease-out, a pause. Its control
values sit at equally spaced abscissae 0, 1/n, …, 1, and because equally spaced
abscissae make the Bézier's x coordinate equal to its parameter, the map is simply
the 1-D Bézier polynomial y(t) of those values. It must not turn back (time never runs
backwards), which is checked on construction.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params
from kinegraph.motion.curves import de_casteljau

_SCAN = 4097  # derivative samples used to find where a map turns back


class BezierTimeMap:
    """A monotone (non-decreasing) Bézier map [0, 1] → [0, 1].

    ``control_values``: n+1 ≥ 2 numbers, first 0 and last 1, the Bézier ordinates at
    abscissae i/n. ``BezierTimeMap([0, 0, 1, 1])`` is a smooth ease-in/ease-out.
    Calling the map on t (array or scalar, clamped to [0, 1]) gives the mapped times.
    A map whose derivative becomes negative anywhere raises a MotionError that gives
    the parameter t (and the value) where it turns back.
    """

    domain = (0.0, 1.0)
    dim = 1

    def __init__(self, control_values, name: str = "time map"):
        self.name = name
        try:
            values = np.array(control_values, dtype=np.float64).ravel()
        except (TypeError, ValueError, OverflowError):
            raise MotionError(f"{name}: control values {control_values!r} is not a list of "
                              "numbers; give ordinates in [0, 1] such as [0, 0, 1, 1]") from None
        if values.shape[0] < 2:
            raise MotionError(f"{name}: {values.shape[0]} control value(s); a Bézier time "
                              "map needs at least two (first 0, last 1)")
        if not np.all(np.isfinite(values)):
            raise MotionError(f"{name}: control values {values.tolist()} must be finite")
        if abs(values[0]) > 1e-12 or abs(values[-1] - 1.0) > 1e-12:
            raise MotionError(f"{name}: control values run from {values[0]:g} to "
                              f"{values[-1]:g}; a time map must start at 0 and end at 1 "
                              "(use BezierTimeMap.from_times for times inside an interval)")
        self.control_values = values
        self.degree = values.shape[0] - 1
        self._d1 = (self.degree * np.diff(values))[:, None]
        where = self.turning_point()
        if where is not None:
            t, y = where
            raise MotionError(f"{name}: the map {values.tolist()} turns back at t = {t:.4g} "
                              f"(time {y:.4g}): it decreases after that; make the control "
                              "values non-decreasing")

    @classmethod
    def from_times(cls, times, start: float, end: float, name: str = "time map"):
        """A map from control *times* inside [start, end] (first start, last end)."""
        start, end = float(start), float(end)
        if not end > start:
            raise MotionError(f"{name}: interval [{start:g}, {end:g}] is empty; the end must "
                              "come after the start")
        times = np.array(times, dtype=np.float64).ravel()
        return cls((times - start) / (end - start), name=name)

    def turning_point(self) -> tuple[float, float] | None:
        """(t, value) where the map first starts to decrease, or None if monotone."""
        if np.all(self._d1 >= 0):
            return None  # non-negative hodograph ⇒ non-decreasing Bernstein polynomial
        grid = np.linspace(0.0, 1.0, _SCAN)
        slope = de_casteljau(self._d1, grid)[:, 0]
        tolerance = 1e-12 * np.abs(self._d1).max()
        negative = np.flatnonzero(slope < -tolerance)
        if negative.size == 0:
            return None
        k = int(negative[0])
        if k == 0:
            return 0.0, 0.0
        # bisection for the sign change of the slope inside (grid[k-1], grid[k])
        lo, hi = grid[k - 1], grid[k]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if de_casteljau(self._d1, np.array([mid]))[0, 0] < -tolerance:
                hi = mid
            else:
                lo = mid
        return float(lo), float(self(lo))

    def __call__(self, t):
        flat, shape = as_params(t)
        if not np.all(np.isfinite(flat)):
            raise MotionError(f"{self.name}: times must be finite numbers in [0, 1]")
        y = de_casteljau(self.control_values[:, None], np.clip(flat, 0.0, 1.0))[:, 0]
        return float(y[0]) if shape == () else y.reshape(shape)

    def derivative(self, t):
        """dy/dt at t (array or scalar)."""
        flat, shape = as_params(t)
        y = de_casteljau(self._d1, np.clip(flat, 0.0, 1.0))[:, 0]
        return float(y[0]) if shape == () else y.reshape(shape)

    def inverse(self, y):
        """The t with map(t) = y (bisection on all y at once; flat parts give their start)."""
        flat, shape = as_params(y)
        target = np.clip(flat, 0.0, 1.0)
        lo = np.zeros_like(target)
        hi = np.ones_like(target)
        for _ in range(55):
            mid = 0.5 * (lo + hi)
            below = de_casteljau(self.control_values[:, None], mid)[:, 0] < target
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
        result = hi
        return float(result[0]) if shape == () else result.reshape(shape)

    def to_dict(self) -> dict:
        return {"type": "BezierTimeMap", "control_values": self.control_values.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> BezierTimeMap:
        try:
            return cls(data["control_values"])
        except (KeyError, TypeError):
            raise MotionError(f"BezierTimeMap.from_dict: {data!r} lacks 'control_values'; "
                              "give {'control_values': [0, ..., 1]}") from None

    def __repr__(self) -> str:
        return f"BezierTimeMap({self.control_values.tolist()})"
