"""Parametric curves: the common interface, polylines and Bézier curves.

Every curve is a callable on parameters. ``curve(u)`` with ``u`` of shape (K,) returns
(K, dim) float64 points, a scalar ``u`` returns a (dim,) point (any other shape S gives
S + (dim,)). ``curve.derivative(u, order)`` (order 1 or 2) has the same shapes and is
the derivative with respect to ``u``. ``curve.domain`` is the (u0, u1) parameter
interval; parameters outside it are clamped onto it, so a curve holds its end points
(and its end derivatives) beyond its ends. Curves work in any dimension: 1-D degree of
freedom curves, 3-D paths, d-dimensional configuration spaces.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from math import comb

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params, as_points, as_times


class Curve(ABC):
    """Base class of the motion curves.

    Subclasses set ``dim`` and ``domain`` and implement ``_evaluate(u, order)`` for a
    flat array of parameters already clamped to the domain, returning (K, dim).
    """

    dim: int
    domain: tuple[float, float]

    # -- the public interface -------------------------------------------------------
    def __call__(self, u) -> np.ndarray:
        return self._apply(u, 0)

    def derivative(self, u, order: int = 1) -> np.ndarray:
        """The ``order``-th derivative (1 or 2) with respect to the parameter."""
        if order not in (1, 2):
            raise MotionError(f"{type(self).__name__}.derivative: order {order!r} is not "
                              "supported; use order=1 (velocity) or order=2 (acceleration)")
        return self._apply(u, order)

    @property
    def breakpoints(self) -> np.ndarray:
        """Parameters where the curve's pieces join (at least the two domain ends).

        Numerical integration (arc length) splits its intervals here, because the
        speed may jump where pieces join.
        """
        return np.array(self.domain, dtype=np.float64)

    def sample(self, count: int) -> np.ndarray:
        """``count`` points at equally spaced parameters over the whole domain."""
        if int(count) < 2:
            raise MotionError(f"sample: count {count!r} is too small; give at least 2")
        return self(np.linspace(self.domain[0], self.domain[1], int(count)))

    def length(self, samples: int = 64) -> float:
        """Length of the whole curve (same units as its points), by quadrature of the
        speed over ``samples`` sub-intervals per piece (as :class:`ArcLength` does)."""
        _, pieces = length_table(self, samples)
        # summed in order, like ArcLength's cumulative table, so both give one number
        return float(np.cumsum(pieces)[-1])

    # -- helpers for subclasses ------------------------------------------------------
    def _apply(self, u, order: int) -> np.ndarray:
        flat, shape = as_params(u)
        if not np.all(np.isfinite(flat)):
            raise MotionError(f"{type(self).__name__}: parameter values must be finite "
                              f"numbers, got {np.asarray(u).tolist()!r}")
        flat = np.clip(flat, self.domain[0], self.domain[1])
        out = self._evaluate(flat, order)
        return out.reshape(shape + (self.dim,))

    @abstractmethod
    def _evaluate(self, u: np.ndarray, order: int) -> np.ndarray:
        """Points (order 0) or derivatives for clamped flat parameters u → (K, dim)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(dim={self.dim}, domain={self.domain})"


# 8-point Gauss–Legendre nodes and weights on [0, 1]
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(8)
_NODES = (_NODES + 1.0) / 2.0
_WEIGHTS = _WEIGHTS / 2.0


def speed_integral(curve: Curve, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """∫_a^b |c'(u)| du for arrays of interval ends (K,), each interval inside one
    piece of the curve (8-point Gauss–Legendre; curve units)."""
    u = a[:, None] + (b - a)[:, None] * _NODES
    speed = np.linalg.norm(curve.derivative(u.ravel()), axis=1).reshape(u.shape)
    return (b - a) * (speed @ _WEIGHTS)


def length_table(curve: Curve, samples: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """(parameters (M+1,), lengths (M,)): the curve's domain cut into ``samples``
    (at least 4) equal sub-intervals per piece, never straddling a breakpoint (where
    the speed may jump), and the length of each sub-interval."""
    breaks = np.asarray(curve.breakpoints, dtype=np.float64)
    m = max(int(samples), 4)
    steps = np.linspace(0.0, 1.0, m + 1)[:-1]
    starts = (breaks[:-1, None] + np.diff(breaks)[:, None] * steps).ravel()
    u = np.append(starts, breaks[-1])
    return u, speed_integral(curve, u[:-1], u[1:])


def segment_index(knots: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Index i of the piece [knots[i], knots[i+1]] holding each u (last piece closed)."""
    i = np.searchsorted(knots, u, side="right") - 1
    return np.clip(i, 0, len(knots) - 2)


class Polyline(Curve):
    """Straight segments through ``points`` ((n, dim), n ≥ 2).

    The domain is (0, n-1) with point i at parameter i, or the given strictly
    increasing ``times`` (one per point). The first derivative is constant on each
    segment (at a joint it is the next segment's); the second derivative is zero.
    """

    def __init__(self, points, times=None):
        self.points = as_points(points, "Polyline points", min_count=2)
        n, self.dim = self.points.shape
        self.times = (np.arange(n, dtype=np.float64) if times is None
                      else as_times(times, n, "Polyline times"))
        self.domain = (float(self.times[0]), float(self.times[-1]))

    @property
    def breakpoints(self) -> np.ndarray:
        return self.times.copy()

    def _evaluate(self, u, order):
        i = segment_index(self.times, u)
        h = self.times[i + 1] - self.times[i]
        delta = self.points[i + 1] - self.points[i]
        if order == 0:
            s = (u - self.times[i]) / h
            return self.points[i] + s[:, None] * delta
        if order == 1:
            return delta / h[:, None]
        return np.zeros((u.shape[0], self.dim))


def bernstein_basis(degree: int, u: np.ndarray) -> np.ndarray:
    """Bernstein polynomials B_{i,n}(u) for all i → (K, degree+1).

    Each value C(n, i) u^i (1−u)^(n−i) is a product of non-negative factors, so this
    direct form has no cancellation; it lets evaluation run as one matrix product.
    """
    i = np.arange(degree + 1, dtype=np.float64)
    binomial = np.array([comb(degree, k) for k in range(degree + 1)], dtype=np.float64)
    powers_u = u[:, None] ** i
    powers_v = (1.0 - u)[:, None] ** i[::-1]
    return binomial * powers_u * powers_v


def de_casteljau(control: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Bézier points for control points (n+1, dim) at parameters u (K,) → (K, dim).

    Repeated linear interpolation (de Casteljau) on all K parameters at once: it is
    numerically stable at any degree, unlike the expanded Bernstein polynomials.
    """
    work = np.broadcast_to(control, (u.shape[0],) + control.shape).copy()
    s = u[:, None, None]
    for _ in range(control.shape[0] - 1):
        work = work[:, :-1] + s * (work[:, 1:] - work[:, :-1])
    return work[:, 0]


_BERNSTEIN_MAX_DEGREE = 500


class Bezier(Curve):
    """A Bézier curve of any degree (degree = number of control points − 1).

    ``control_points`` is (n+1, dim) (a flat list gives a 1-D curve); the domain is
    (0, 1); the curve passes through its first and last control points.
    """

    def __init__(self, control_points):
        self.control_points = as_points(control_points, "Bezier control points")
        self.dim = self.control_points.shape[1]
        self.degree = self.control_points.shape[0] - 1
        self.domain = (0.0, 1.0)

    def _hodograph(self, order: int) -> np.ndarray:
        """Control points of the ``order``-th derivative curve."""
        ctrl = self.control_points
        for _ in range(order):
            degree = ctrl.shape[0] - 1
            if degree == 0:
                return np.zeros((1, self.dim))
            ctrl = degree * np.diff(ctrl, axis=0)
        return ctrl

    def _evaluate(self, u, order):
        ctrl = self._hodograph(order)
        degree = ctrl.shape[0] - 1
        if degree > _BERNSTEIN_MAX_DEGREE:
            return de_casteljau(ctrl, u)  # binomials would overflow: stay with de Casteljau
        return bernstein_basis(degree, u) @ ctrl

    def basis(self, u) -> np.ndarray:
        """Bernstein basis values (K, degree+1) at parameters u; rows sum to one."""
        flat, _ = as_params(u)
        flat = np.clip(flat, 0.0, 1.0)
        if self.degree > _BERNSTEIN_MAX_DEGREE:
            return de_casteljau(np.eye(self.degree + 1), flat)
        return bernstein_basis(self.degree, flat)

    def split(self, u: float) -> tuple[Bezier, Bezier]:
        """The two Bézier curves covering [0, u] and [u, 1] (each on domain (0, 1))."""
        u = float(u)
        if not 0.0 < u < 1.0:
            raise MotionError(f"Bezier.split: u = {u} must lie strictly between 0 and 1")
        left, right = [], []
        work = self.control_points.copy()
        while True:
            left.append(work[0])
            right.append(work[-1])
            if work.shape[0] == 1:
                break
            work = work[:-1] + u * (work[1:] - work[:-1])
        return Bezier(np.array(left)), Bezier(np.array(right[::-1]))
