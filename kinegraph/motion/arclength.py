"""Arc-length reparametrization: any curve traversed at constant speed.

The length table (:func:`~kinegraph.motion.curves.length_table`) is built by
Gauss–Legendre quadrature of the speed |c'(u)| on sub-intervals that never straddle a
breakpoint (where the speed may jump). The inverse
map s → u starts from a cubic Hermite interpolation of the table (its slopes 1/speed
are known exactly) and is polished by a Newton step on the exact arc length, so the
speed of the result is constant to far better than the 0.5 % the animation needs.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params
from kinegraph.motion.curves import Curve, length_table, speed_integral
from kinegraph.motion.hermite import hermite_basis


class ArcLength(Curve):
    """``curve`` reparametrized by arc length.

    Parameters
    ----------
    curve : any :class:`Curve` (any dimension).
    normalized : False (default): the domain is (0, length) and the speed is 1;
        True: the domain is (0, 1) and the speed is ``length``.
    samples : sub-intervals per piece of the curve for the length table.

    Attributes: ``length`` (curve units), ``curve`` (the original).
    ``parameter_at(s)`` gives the original parameter at arc length s and
    ``arc_length_at(u)`` the arc length at original parameter u.
    """

    def __init__(self, curve: Curve, normalized: bool = False, samples: int = 64):
        if not isinstance(curve, Curve):
            raise MotionError(f"ArcLength: {curve!r} is not a kinegraph curve; give a "
                              "Polyline, Bezier, BSpline, CatmullRom, ... instance")
        self.curve = curve
        self.dim = curve.dim
        self.normalized = bool(normalized)
        self._u, pieces = length_table(curve, samples)
        self._s = np.concatenate([[0.0], np.cumsum(pieces)])
        self.length = float(self._s[-1])
        if not self.length > 0.0:
            raise MotionError("ArcLength: the curve has zero length (all its points "
                              "coincide); a constant-speed path needs a curve that moves")
        speed = np.linalg.norm(curve.derivative(self._u), axis=1)
        # where the curve stops (speed 0) the slope du/ds is unbounded: use the table's
        # secant there instead, which keeps the inverse monotone
        secant = np.diff(self._u) / np.maximum(pieces, 1e-300)
        fallback = np.append(secant, secant[-1])
        with np.errstate(divide="ignore"):
            self._slope = np.where(speed > 1e-9 * self.length, 1.0 / speed, fallback)
        self._slope = np.minimum(self._slope, 4.0 * fallback)
        self.domain = (0.0, 1.0) if self.normalized else (0.0, self.length)

    def arc_length_at(self, u) -> np.ndarray:
        """Arc length from the start to original parameter(s) u (curve units)."""
        flat, shape = as_params(u)
        flat = np.clip(flat, *self.curve.domain)
        j = np.clip(np.searchsorted(self._u, flat, side="right") - 1, 0, len(self._u) - 2)
        return (self._s[j] + speed_integral(self.curve, self._u[j], flat)).reshape(shape)

    def parameter_at(self, s) -> np.ndarray:
        """Original curve parameter at arc length(s) s (clamped to [0, length])."""
        flat, shape = as_params(s)
        flat = np.clip(flat, 0.0, self.length)
        j = np.clip(np.searchsorted(self._s, flat, side="right") - 1, 0, len(self._s) - 2)
        ds = self._s[j + 1] - self._s[j]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(ds > 0, (flat - self._s[j]) / ds, 0.0)
        h00, h10, h01, h11 = hermite_basis(x, 0)
        u = (h00 * self._u[j] + h10 * self._slope[j] * ds + h01 * self._u[j + 1]
             + h11 * self._slope[j + 1] * ds)
        lo, hi = self._u[j], self._u[j + 1]
        u = np.clip(u, lo, hi)
        # one Newton step on S(u) − s = 0 (S' = speed), kept inside the table interval:
        # the Hermite start is already close, so one step squares its small error
        error = self._s[j] + speed_integral(self.curve, lo, u) - flat
        speed = np.linalg.norm(self.curve.derivative(u), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(speed > 0, error / speed, 0.0)
        u = np.clip(u - step, lo, hi)
        return u.reshape(shape)

    def _evaluate(self, s, order):
        if self.normalized:
            s = s * self.length
        u = self.parameter_at(s)
        c = self.curve
        if order == 0:
            return c(u)
        d1 = c.derivative(u)
        speed = np.linalg.norm(d1, axis=1, keepdims=True)
        scale = self.length if self.normalized else 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            unit = np.where(speed > 0, d1 / speed, 0.0)
        if order == 1:
            return unit * scale
        # d²c/ds² = (c'' − (c''·T) T) / |c'|² : the curvature vector
        d2 = c.derivative(u, 2)
        along = np.sum(d2 * unit, axis=1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            normal = np.where(speed > 0, (d2 - along * unit) / speed ** 2, 0.0)
        return normal * scale ** 2


def arc_length_reparametrize(curve: Curve, normalized: bool = False,
                             samples: int = 64) -> ArcLength:
    """``curve`` traversed at constant speed; see :class:`ArcLength`."""
    return ArcLength(curve, normalized=normalized, samples=samples)
