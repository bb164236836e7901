"""Affine transforms as 4×4 matrices for column vectors (p' = M @ p).

Batch helpers work on stacks: translations (K, 3), unit quaternions (K, 4) in
(w, x, y, z) order, scales (K, 3) → matrices (K, 4, 4), composed as T · R · S (scale
first, then rotate, then translate — the convention of glTF, three.js and Blender).
"""

from __future__ import annotations

import numpy as np

IDENTITY = np.eye(4)
IDENTITY.setflags(write=False)


def quaternion_matrices(q: np.ndarray) -> np.ndarray:
    """(K, 4) quaternions (w, x, y, z) → (K, 3, 3) rotation matrices.

    The quaternions are normalized first, so a slightly drifted key still gives a
    pure rotation.
    """
    q = np.asarray(q, dtype=np.float64).reshape(-1, 4)
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    q = np.divide(q, norm, out=np.tile([1.0, 0, 0, 0], (len(q), 1)), where=norm > 0)
    w, x, y, z = q.T
    m = np.empty((len(q), 3, 3))
    m[:, 0, 0] = 1 - 2 * (y * y + z * z)
    m[:, 0, 1] = 2 * (x * y - w * z)
    m[:, 0, 2] = 2 * (x * z + w * y)
    m[:, 1, 0] = 2 * (x * y + w * z)
    m[:, 1, 1] = 1 - 2 * (x * x + z * z)
    m[:, 1, 2] = 2 * (y * z - w * x)
    m[:, 2, 0] = 2 * (x * z - w * y)
    m[:, 2, 1] = 2 * (y * z + w * x)
    m[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def compose(translation, rotation, scale) -> np.ndarray:
    """Stacks of T, R (quaternions wxyz), S → (K, 4, 4) matrices T · R · S."""
    t = np.asarray(translation, dtype=np.float64).reshape(-1, 3)
    s = np.asarray(scale, dtype=np.float64).reshape(-1, 3)
    r = quaternion_matrices(rotation)
    k = max(len(t), len(r), len(s))
    out = np.zeros((k, 4, 4))
    out[:, :3, :3] = r * s[:, None, :]
    out[:, :3, 3] = t
    out[:, 3, 3] = 1.0
    return out


def trs_matrix(translation=(0, 0, 0), rotation=(1, 0, 0, 0), scale=(1, 1, 1)) -> np.ndarray:
    """One 4×4 matrix T · R · S."""
    return compose(translation, rotation, scale)[0]


def decompose(matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 4×4 affine matrix without shear → (translation, quaternion wxyz, scale)."""
    m = np.asarray(matrix, dtype=np.float64)
    t = m[:3, 3].copy()
    linear = m[:3, :3]
    s = np.linalg.norm(linear, axis=0)
    if np.linalg.det(linear) < 0:
        s[0] = -s[0]
    r = linear / np.where(s == 0, 1.0, s)
    return t, matrix_to_quaternion(r), s


def matrix_to_quaternion(r) -> np.ndarray:
    """A 3×3 rotation matrix → unit quaternion (w, x, y, z) with w ≥ 0."""
    r = np.asarray(r, dtype=np.float64)
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def axis_angle_quaternion(axis, angle: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation by ``angle`` radians about ``axis``."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    half = 0.5 * float(angle)
    return np.concatenate([[np.cos(half)], np.sin(half) * a])


def look_at_matrix(eye, target, up=(0, 0, 1)) -> np.ndarray:
    """World matrix of an object at ``eye`` whose −z axis points at ``target``
    and whose +y axis leans towards ``up`` (the camera convention of OpenGL/glTF)."""
    eye = np.asarray(eye, dtype=np.float64)
    forward = np.asarray(target, dtype=np.float64) - eye
    n = np.linalg.norm(forward)
    if n == 0:
        raise ValueError("look_at: eye and target coincide")
    back = -forward / n
    up = np.asarray(up, dtype=np.float64)
    right = np.cross(up, back)
    if np.linalg.norm(right) < 1e-12:  # looking along up: pick any perpendicular
        right = np.cross([0.0, 1.0, 0.0] if abs(back[1]) < 0.9 else [1.0, 0, 0], back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, true_up, back, eye
    return m
