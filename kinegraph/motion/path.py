"""Path following: move an object along a curve, optionally facing along it.

Puppet Theater sweeps an object along a cubic B-spline and lets the control points set
its pace: with ``speed="parametric"`` the curve's own parameter advances evenly in
time, so the object slows down where control points crowd. ``speed="arc_length"``
moves it at constant speed instead. Either can be reshaped by a time map (an easing
function or a :class:`~kinegraph.motion.timemap.BezierTimeMap`).
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params, flag
from kinegraph.motion.arclength import ArcLength
from kinegraph.motion.bspline import BSpline
from kinegraph.motion.curves import Curve
from kinegraph.motion.quaternion import quat_from_matrix, quat_to_matrix
from kinegraph.vectors import unit_rows


def _direction(vector, what: str) -> np.ndarray:
    """A user's direction as a unit 3-vector; a MotionError names a bad one."""
    try:
        v = np.array(vector, dtype=np.float64).ravel()
    except (TypeError, ValueError, OverflowError):
        v = np.zeros(0)  # not numbers: refused below
    unit = unit_rows(v[None])[0] if v.shape == (3,) and np.all(np.isfinite(v)) else None
    if unit is None or not np.any(unit):
        raise MotionError(f"FollowPath {what} {vector!r} must be a non-zero 3-vector")
    return unit


class FollowPath:
    """Motion along ``curve`` over normalized time u ∈ [0, 1].

    Parameters
    ----------
    curve : a 3-D (or 2-D, lifted to z = 0) :class:`Curve`, or an (n, 3) array of
        control points for a clamped cubic :class:`BSpline`.
    speed : ``"parametric"`` (u maps linearly onto the curve's domain) or
        ``"arc_length"`` (equal steps of u cover equal distances).
    orient : when True the rotation turns ``forward`` onto the tangent and keeps
        ``up`` as close to the given ``up`` as the tangent allows; otherwise identity.
    time_map : optional callable [0, 1] → [0, 1] applied to u first (ease in/out).

    ``evaluate(u)`` → dict ``translation`` (K, 3), ``rotation`` (K, 4) (w, x, y, z);
    ``matrices(u)`` → (K, 4, 4).
    """

    def __init__(self, curve, speed: str = "parametric", orient: bool = False,
                 up=(0.0, 0.0, 1.0), forward=(1.0, 0.0, 0.0), time_map=None):
        if not isinstance(curve, Curve):
            curve = BSpline(curve, degree=3)
        if curve.dim not in (2, 3):
            raise MotionError(f"FollowPath: the curve is {curve.dim}-dimensional; a path "
                              "needs a 3-D curve (or a 2-D one, placed in the z = 0 plane)")
        if not isinstance(speed, str) or speed not in ("parametric", "arc_length"):
            raise MotionError(f"FollowPath speed {speed!r} is unknown; use 'parametric' (the "
                              "curve's own pace) or 'arc_length' (constant speed)")
        if time_map is not None and not callable(time_map):
            raise MotionError(f"FollowPath time_map {time_map!r} is not callable; give an "
                              "easing function, a BezierTimeMap or None")
        self.curve = curve
        self.speed = speed
        self.orient = flag(orient, "FollowPath orient")
        self.up = _direction(up, "up")
        self.forward = _direction(forward, "forward")
        if abs(self.up @ self.forward) > 1 - 1e-9:
            raise MotionError(f"FollowPath: forward {tuple(forward)} and up {tuple(up)} are "
                              "parallel; they must span a plane")
        self.time_map = time_map
        self._path: Curve = (ArcLength(curve, normalized=True) if speed == "arc_length"
                             else curve)
        # the object's own frame: forward, side, up (orthonormal, right-handed)
        up_perp = self.up - (self.up @ self.forward) * self.forward
        up_perp /= np.linalg.norm(up_perp)
        self._body = np.column_stack([self.forward, np.cross(up_perp, self.forward),
                                      up_perp])

    def _parameters(self, u) -> tuple[np.ndarray, tuple]:
        flat, shape = as_params(u)
        if not np.all(np.isfinite(flat)):
            raise MotionError("FollowPath.evaluate: u must be finite numbers in [0, 1]")
        flat = np.clip(flat, 0.0, 1.0)
        if self.time_map is not None:
            flat = np.clip(np.asarray(self.time_map(flat), dtype=np.float64).reshape(-1),
                           0.0, 1.0)
        d0, d1 = self._path.domain
        return d0 + (d1 - d0) * flat, shape

    def _lift(self, points: np.ndarray) -> np.ndarray:
        if points.shape[1] == 3:
            return points
        return np.column_stack([points, np.zeros(points.shape[0])])

    def evaluate(self, u) -> dict:
        """Translation (K, 3) and rotation (K, 4) at normalized time(s) u ∈ [0, 1]."""
        p, shape = self._parameters(u)
        translation = self._lift(self._path(p))
        if self.orient:
            rotation = self._orientation(p)
        else:
            rotation = np.tile([1.0, 0.0, 0.0, 0.0], (p.shape[0], 1))
        return {"translation": translation.reshape(shape + (3,)),
                "rotation": rotation.reshape(shape + (4,))}

    def tangent(self, u) -> np.ndarray:
        """Unit direction of travel (K, 3) at normalized time(s) u."""
        p, shape = self._parameters(u)
        return self._tangent(p).reshape(shape + (3,))

    def _tangent(self, p: np.ndarray) -> np.ndarray:
        d = self._lift(self._path.derivative(p))
        norm = np.linalg.norm(d, axis=1)
        still = norm < 1e-12
        if np.any(still):
            d[still] = self._direction_at_stop(p[still])
            norm[still] = np.linalg.norm(d[still], axis=1)
        still = norm < 1e-12
        d[still] = self.forward
        norm[still] = 1.0
        return d / norm[:, None]

    def _direction_at_stop(self, p: np.ndarray) -> np.ndarray:
        """Direction of travel (not unit) where the curve stops (e.g. doubled control
        points), at path parameters p.

        Near a stop at u₀, c(u) ≈ c(u₀) + ½ c''(u₀)(u − u₀)², so the object leaves along
        +c'' and arrives along −c'': at the end of the curve it is −c''. Asked of the
        curve itself, since an arc-length path has no derivatives left at a stop.
        """
        curve = self.curve
        if self.speed == "arc_length":
            u = self._path.parameter_at(p * self._path.length)
        else:
            u = p
        end = u >= curve.domain[1]
        d = self._lift(curve.derivative(u, 2))
        d[end] *= -1.0
        flat = np.linalg.norm(d, axis=1) < 1e-12
        if np.any(flat):
            # a higher-order stop (tripled points): a short chord gives the direction
            delta = 1e-3 * (curve.domain[1] - curve.domain[0])
            a = np.where(end[flat], u[flat] - delta, u[flat])
            d[flat] = self._lift(curve(a + delta)) - self._lift(curve(a))
        return d

    def _orientation(self, p: np.ndarray) -> np.ndarray:
        forward = self._tangent(p)
        up = np.broadcast_to(self.up, forward.shape)
        up = up - np.sum(up * forward, axis=1, keepdims=True) * forward
        norm = np.linalg.norm(up, axis=1)
        vertical = norm < 1e-9
        if np.any(vertical):
            # moving straight along the up vector: any roll is as good; keep the side
            # axis of the rest frame so that the choice is stable
            side_ref = self._body[:, 1]
            alt = np.cross(forward[vertical], side_ref)
            up[vertical] = alt
            norm[vertical] = np.linalg.norm(alt, axis=1)
        up = up / norm[:, None]
        side = np.cross(up, forward)
        world = np.stack([forward, side, up], axis=2)  # columns: forward, side, up
        rotation = world @ self._body.T
        return quat_from_matrix(rotation)

    def matrices(self, u) -> np.ndarray:
        """4×4 transforms (K, 4, 4): rotation then translation along the path."""
        pose = self.evaluate(np.asarray(u, dtype=np.float64).reshape(-1))
        count = pose["translation"].shape[0]
        m = np.zeros((count, 4, 4))
        m[:, :3, :3] = quat_to_matrix(pose["rotation"])
        m[:, :3, 3] = pose["translation"]
        m[:, 3, 3] = 1.0
        return m.reshape(np.shape(u) + (4, 4))
