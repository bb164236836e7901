"""Quaternions (w, x, y, z) as arrays: conversions, slerp, squad.

The helpers work on (..., 4) arrays and broadcast, so thousands of rotations are
combined, interpolated or turned into matrices in one call; the one-rotation value
class :class:`~kinegraph.motion.rotation.Quaternion` is built on them. Rotation
matrices act on column vectors (p' = R @ p); q and −q are the same rotation.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_quats, as_times

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def quat_normalize(q) -> np.ndarray:
    """Unit quaternions (..., 4); a zero quaternion is an error."""
    q = as_quats(q, "quat_normalize")
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise MotionError("quat_normalize: a zero quaternion (0, 0, 0, 0) has no "
                          "direction; a rotation needs a non-zero quaternion")
    return q / norm


def quat_multiply(a, b) -> np.ndarray:
    """Hamilton product a·b (..., 4): the rotation b followed by a."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def quat_conjugate(q) -> np.ndarray:
    """(w, −x, −y, −z): the inverse rotation of a unit quaternion."""
    q = np.asarray(q, dtype=np.float64)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_from_axis_angle(axis, angle) -> np.ndarray:
    """Rotation by ``angle`` radians about ``axis`` (right-hand rule) → (..., 4).

    ``axis`` is (3,) or (K, 3) (normalized here), ``angle`` scalar or (K,).
    """
    axis = np.asarray(axis, dtype=np.float64)
    angle = np.asarray(angle, dtype=np.float64)
    if axis.shape[-1:] != (3,):
        raise MotionError(f"quat_from_axis_angle: axis shape {axis.shape}; give (3,) or "
                          "(K, 3) axis vectors")
    norm = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise MotionError("quat_from_axis_angle: the axis (0, 0, 0) has no direction; "
                          "give a non-zero axis vector")
    half = angle[..., None] / 2.0
    vector = np.sin(half) * axis / norm
    scalar = np.broadcast_to(np.cos(half), vector.shape[:-1] + (1,))
    return np.concatenate([scalar, vector], axis=-1)


def quat_to_axis_angle(q) -> tuple[np.ndarray, np.ndarray]:
    """(axis (..., 3) unit, angle (...) radians in [0, π]) of quaternions (normalized
    first). The identity has no axis of its own: it gets +z (the up axis, and VRML's
    and Open Inventor's default rotation axis) with angle 0."""
    q = quat_normalize(q)
    q = np.where(q[..., :1] < 0, -q, q)
    s = np.linalg.norm(q[..., 1:], axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        axis = np.where(s[..., None] > 1e-15, q[..., 1:] / s[..., None], [0.0, 0.0, 1.0])
    return axis, angle


def quat_to_matrix(q) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) (normalized first)."""
    w, x, y, z = np.moveaxis(quat_normalize(q), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)


def quat_from_matrix(m) -> np.ndarray:
    """Unit quaternions (..., 4) (w ≥ 0) of rotation matrices (..., 3, 3).

    Uses the largest of the four diagonal combinations as pivot (Shepperd's method),
    so the result is accurate for every rotation, including half turns.
    """
    m = np.asarray(m, dtype=np.float64)
    if m.shape[-2:] != (3, 3):
        raise MotionError(f"quat_from_matrix: shape {m.shape}; give (3, 3) or (K, 3, 3)")
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    candidates = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22,
                           1 - m00 + m11 - m22, 1 - m00 - m11 + m22], axis=-1)
    pivot = np.argmax(candidates, axis=-1)
    r = np.sqrt(np.maximum(np.take_along_axis(candidates, pivot[..., None], -1)[..., 0],
                           1e-300))
    d21, d02, d10 = m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], \
        m[..., 1, 0] - m[..., 0, 1]
    s21, s02, s10 = m[..., 2, 1] + m[..., 1, 2], m[..., 0, 2] + m[..., 2, 0], \
        m[..., 1, 0] + m[..., 0, 1]
    options = np.stack([
        np.stack([r * r, d21, d02, d10], -1),
        np.stack([d21, r * r, s10, s02], -1),
        np.stack([d02, s10, r * r, s21], -1),
        np.stack([d10, s02, s21, r * r], -1),
    ], axis=-2) / (2.0 * r[..., None, None])
    q = np.take_along_axis(options, pivot[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def quat_rotate(q, vectors) -> np.ndarray:
    """Vectors (..., 3) rotated by quaternions (..., 4) (broadcast)."""
    q = quat_normalize(q)
    v = np.asarray(vectors, dtype=np.float64)
    u = q[..., 1:]
    w = q[..., :1]
    # v' = v + 2 u × (u × v + w v): the sandwich product without building matrices
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_log(q) -> np.ndarray:
    """Logarithm of unit quaternions: (0, θ/2 · axis) → (..., 4)."""
    q = np.asarray(q, dtype=np.float64)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    half = np.arctan2(s, q[..., :1])
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(s > 1e-15, half / s, 1.0)
    return np.concatenate([np.zeros_like(half), v * factor], axis=-1)


def quat_exp(q) -> np.ndarray:
    """Exponential of pure quaternions (0, v) → unit quaternions (..., 4)."""
    v = np.asarray(q, dtype=np.float64)[..., 1:]
    a = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(a > 1e-15, np.sin(a) / a, 1.0)
    return np.concatenate([np.cos(a), v * factor], axis=-1)


def align_hemisphere(quats) -> np.ndarray:
    """A sequence (K, 4) with signs flipped so consecutive entries have dot ≥ 0.

    q and −q are the same rotation; interpolating between neighbours of opposite sign
    would take the long way round.
    """
    q = np.array(as_quats(quats, "align_hemisphere"), dtype=np.float64)
    if q.ndim != 2:
        raise MotionError(f"align_hemisphere: shape {q.shape}; give a (K, 4) sequence")
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate([[1.0], np.cumprod(np.where(dots < 0, -1.0, 1.0))])
    return q * flips[:, None]


def slerp(q0, q1, t) -> np.ndarray:
    """Spherical linear interpolation from q0 (t = 0) to q1 (t = 1).

    ``q0``, ``q1`` are (4,) or (K, 4) (normalized here); ``t`` scalar or (K,). Takes the
    shortest path (q1 is negated when q0·q1 < 0), returns unit quaternions (..., 4),
    exactly q0 at t = 0 and ±q1 at t = 1 (the sign of the shortest path).
    """
    a = quat_normalize(q0)
    b = quat_normalize(q1)
    t = np.asarray(t, dtype=np.float64)[..., None]
    dot = np.sum(a * b, axis=-1, keepdims=True)
    b = np.where(dot < 0, -b, b)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin_theta = np.sin(theta)
    close = sin_theta < 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        wa = np.where(close, 1.0 - t, np.sin((1.0 - t) * theta) / sin_theta)
        wb = np.where(close, t, np.sin(t * theta) / sin_theta)
    out = wa * a + wb * b
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def squad_controls(quats) -> np.ndarray:
    """Inner control quaternions s_i for a squad spline through ``quats`` (K, 4).

    s_i = q_i · exp(−(log(q_i⁻¹ q_{i+1}) + log(q_i⁻¹ q_{i−1})) / 4), with the end keys
    their own controls. The sequence is aligned to one hemisphere first.
    """
    q = align_hemisphere(quat_normalize(quats))
    prev = np.vstack([q[:1], q[:-1]])
    nxt = np.vstack([q[1:], q[-1:]])
    inv = quat_conjugate(q)
    tangent = quat_log(quat_multiply(inv, nxt)) + quat_log(quat_multiply(inv, prev))
    return quat_multiply(q, quat_exp(-tangent / 4.0))


def squad(q0, q1, s0, s1, t) -> np.ndarray:
    """Spherical quadrangle interpolation between q0 and q1 with controls s0, s1.

    squad = slerp(slerp(q0, q1, t), slerp(s0, s1, t), 2t(1 − t)). With the controls of
    :func:`squad_controls`, consecutive segments join with continuous angular velocity.
    The inner slerps do not flip signs (the classic formulation), so give q0, q1 on
    the same hemisphere (see :func:`align_hemisphere`).
    """
    t = np.asarray(t, dtype=np.float64)
    outer = _slerp_no_flip(q0, q1, t)
    inner = _slerp_no_flip(s0, s1, t)
    return _slerp_no_flip(outer, inner, 2.0 * t * (1.0 - t))


def _slerp_no_flip(q0, q1, t) -> np.ndarray:
    a = quat_normalize(q0)
    b = quat_normalize(q1)
    t = np.asarray(t, dtype=np.float64)[..., None]
    dot = np.clip(np.sum(a * b, axis=-1, keepdims=True), -1.0, 1.0)
    theta = np.arccos(dot)
    sin_theta = np.sin(theta)
    close = np.abs(sin_theta) < 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        wa = np.where(close, 1.0 - t, np.sin((1.0 - t) * theta) / sin_theta)
        wb = np.where(close, t, np.sin(t * theta) / sin_theta)
    out = wa * a + wb * b
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


class SquadSpline:
    """A smooth rotation curve through key quaternions (K, 4) using squad.

    Keys sit at parameters 0..K−1 or at strictly increasing ``times``;
    ``spline(u)`` → (..., 4) unit quaternions, clamped to the domain.
    """

    def __init__(self, quats, times=None):
        self.keys = align_hemisphere(quat_normalize(as_quats(quats, "SquadSpline keys")))
        if self.keys.ndim != 2 or self.keys.shape[0] < 2:
            raise MotionError("SquadSpline: give at least two key quaternions as (K, 4)")
        n = self.keys.shape[0]
        self.times = (np.arange(n, dtype=np.float64) if times is None
                      else as_times(times, n, "SquadSpline times"))
        self.controls = squad_controls(self.keys)
        self.domain = (float(self.times[0]), float(self.times[-1]))
        self.dim = 4

    def __call__(self, u) -> np.ndarray:
        u = np.clip(np.asarray(u, dtype=np.float64), *self.domain)
        i = np.clip(np.searchsorted(self.times, u, side="right") - 1, 0,
                    len(self.times) - 2)
        s = (u - self.times[i]) / (self.times[i + 1] - self.times[i])
        return squad(self.keys[i], self.keys[i + 1], self.controls[i],
                     self.controls[i + 1], s)
