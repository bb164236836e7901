"""B-spline curves of any degree (Cox–de Boor recursion, vectorized over parameters).

Puppet Theater sweeps its objects along cubic B-splines: where control points crowd,
the curve's own parametrization moves slowly, so the animator shapes acceleration and
deceleration by placing points. :class:`BSpline` keeps that parametrization.
"""

from __future__ import annotations

import numpy as np

from kinegraph import validate
from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params, as_points
from kinegraph.motion.curves import Curve


def make_knots(kind, count: int, degree: int) -> np.ndarray:
    """Knot vector (count + degree + 1,) for ``count`` control points.

    ``"clamped"``: the end knots repeat degree+1 times, so the curve starts and ends at
    the end control points; interior knots are uniform; domain (0, 1).
    ``"uniform"``: equally spaced knots, placed so that the domain [t_p, t_n] is (0, 1);
    the curve does not reach the end control points.
    An array: used as given (non-decreasing, count + degree + 1 values); the domain is
    (knots[degree], knots[count]).
    """
    size = count + degree + 1
    if isinstance(kind, str):
        if kind == "clamped":
            interior = np.linspace(0.0, 1.0, count - degree + 1)[1:-1]
            return np.concatenate([np.zeros(degree + 1), interior, np.ones(degree + 1)])
        if kind == "uniform":
            return (np.arange(size, dtype=np.float64) - degree) / (count - degree)
        raise MotionError(f"BSpline knots {kind!r} is unknown; use 'clamped', 'uniform' "
                          f"or an array of {size} non-decreasing knots")
    try:
        knots = np.array(kind, dtype=np.float64).ravel()
    except (TypeError, ValueError, OverflowError):
        raise MotionError(f"BSpline knots {kind!r} are not numbers; use 'clamped', "
                          f"'uniform' or an array of {size} non-decreasing knots") from None
    if knots.shape[0] != size:
        raise MotionError(f"BSpline knots: {knots.shape[0]} knots given for {count} control "
                          f"points of degree {degree}; need count + degree + 1 = {size}")
    if not np.all(np.isfinite(knots)):
        raise MotionError(f"BSpline knots {knots.tolist()} contain a non-finite value")
    if np.any(np.diff(knots) < 0):
        i = int(np.flatnonzero(np.diff(knots) < 0)[0])
        raise MotionError(f"BSpline knots: knot {i + 1} ({knots[i + 1]:g}) is smaller than "
                          f"knot {i} ({knots[i]:g}); knots must be non-decreasing")
    if knots[count] <= knots[degree]:
        raise MotionError(f"BSpline knots: the domain [knots[{degree}], knots[{count}]] = "
                          f"[{knots[degree]:g}, {knots[count]:g}] is empty; spread the knots")
    return knots


def nonzero_basis(knots: np.ndarray, degree: int, span: np.ndarray,
                  u: np.ndarray) -> np.ndarray:
    """The degree+1 basis functions that are non-zero on each span → (K, degree+1).

    Column j is N_{span-degree+j, degree}(u). This is the Cox–de Boor recursion in its
    triangular form, run on all K parameters at once; 0/0 terms (repeated knots) are 0.
    """
    k = u.shape[0]
    values = np.zeros((k, degree + 1))
    values[:, 0] = 1.0
    left = np.zeros((k, degree + 1))
    right = np.zeros((k, degree + 1))
    for j in range(1, degree + 1):
        left[:, j] = u - knots[span + 1 - j]
        right[:, j] = knots[span + j] - u
        saved = np.zeros(k)
        for r in range(j):
            denom = right[:, r + 1] + left[:, j - r]
            with np.errstate(divide="ignore", invalid="ignore"):
                temp = np.where(denom != 0.0, values[:, r] / denom, 0.0)
            values[:, r] = saved + right[:, r + 1] * temp
            saved = left[:, j - r] * temp
        values[:, j] = saved
    return values


class BSpline(Curve):
    """A B-spline curve of any degree in any dimension.

    Parameters
    ----------
    control_points : (n, dim) array (a flat list gives a 1-D curve), n ≥ degree + 1.
    degree : polynomial degree (3, cubic, by default).
    knots : ``"clamped"`` (default; interpolates the end points), ``"uniform"`` or an
        explicit non-decreasing array of n + degree + 1 knots; see :func:`make_knots`.
        The domain is (0, 1) for the named kinds, (knots[degree], knots[n]) otherwise.
    """

    def __init__(self, control_points, degree: int = 3, knots="clamped"):
        self.control_points = as_points(control_points, "BSpline control points")
        count, self.dim = self.control_points.shape
        degree = validate.count(degree, "BSpline degree", MotionError, low=0)
        self.degree = int(degree)
        if count < self.degree + 1:
            raise MotionError(f"BSpline: {count} control point(s) for degree {self.degree}; "
                              f"a degree-{self.degree} B-spline needs at least "
                              f"{self.degree + 1} (or lower the degree)")
        self.knots = make_knots(knots, count, self.degree)
        self.knots.setflags(write=False)
        self.domain = (float(self.knots[self.degree]), float(self.knots[count]))
        # Spans with a non-empty interval; the parameter u1 belongs to the last one.
        inside = np.arange(self.degree, count)
        self._spans = inside[self.knots[inside] < self.knots[inside + 1]]
        self._derived: dict[int, BSpline | None] = {}

    @property
    def breakpoints(self) -> np.ndarray:
        k = self.knots
        return np.unique(k[(k >= self.domain[0]) & (k <= self.domain[1])])

    def _span(self, u: np.ndarray) -> np.ndarray:
        starts = self.knots[self._spans]
        index = np.clip(np.searchsorted(starts, u, side="right") - 1, 0, len(starts) - 1)
        return self._spans[index]

    def basis(self, u) -> np.ndarray:
        """All basis functions at parameters u → (K, n_control); rows sum to one."""
        flat, _ = as_params(u)
        flat = np.clip(flat, *self.domain)
        span = self._span(flat)
        local = nonzero_basis(self.knots, self.degree, span, flat)
        dense = np.zeros((flat.shape[0], self.control_points.shape[0]))
        columns = span[:, None] - self.degree + np.arange(self.degree + 1)
        np.put_along_axis(dense, columns, local, axis=1)
        return dense

    def derivative_curve(self) -> BSpline | None:
        """The first derivative as a B-spline of one degree less (None for degree 0).

        Q_i = p (P_{i+1} − P_i) / (t_{i+p+1} − t_{i+1}) on the knots without their
        first and last entries; coincident knots give a zero difference quotient.
        """
        if 1 not in self._derived:
            p = self.degree
            if p == 0:
                self._derived[1] = None
            else:
                t = self.knots
                ctrl = self.control_points
                count = ctrl.shape[0]
                gaps = t[p + 1:p + count] - t[1:count]
                with np.errstate(divide="ignore", invalid="ignore"):
                    factor = np.where(gaps > 0, p / gaps, 0.0)
                q = factor[:, None] * np.diff(ctrl, axis=0)
                self._derived[1] = BSpline(q, p - 1, t[1:-1])
        return self._derived[1]

    def _evaluate(self, u, order):
        curve: BSpline | None = self
        for _ in range(order):
            curve = curve.derivative_curve() if curve is not None else None
        if curve is None:
            return np.zeros((u.shape[0], self.dim))
        span = curve._span(u)
        local = curve.nonzero(u, span)
        rows = span[:, None] - curve.degree + np.arange(curve.degree + 1)
        return np.einsum("kj,kjd->kd", local, curve.control_points[rows])

    def nonzero(self, u: np.ndarray, span: np.ndarray) -> np.ndarray:
        """The non-zero basis values (K, degree+1) for flat u on the given spans."""
        return nonzero_basis(self.knots, self.degree, span, u)
