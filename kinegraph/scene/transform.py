"""Affine transforms as 4×4 matrices for column vectors (p' = M @ p).

Batch helpers work on stacks: translations (K, 3), unit quaternions (K, 4) in
(w, x, y, z) order, scales (K, 3) → matrices (K, 4, 4), composed as T · R · S (scale
first, then rotate, then translate — the convention of glTF, three.js and Blender).
"""

from __future__ import annotations

import numpy as np

from kinegraph.motion.quaternion import quat_from_matrix, quat_to_matrix

IDENTITY = np.eye(4)
IDENTITY.setflags(write=False)


def compose(translation, rotation, scale) -> np.ndarray:
    """Stacks of T, R (quaternions wxyz), S → (K, 4, 4) matrices T · R · S."""
    t = np.asarray(translation, dtype=np.float64).reshape(-1, 3)
    s = np.asarray(scale, dtype=np.float64).reshape(-1, 3)
    r = quat_to_matrix(np.asarray(rotation, dtype=np.float64).reshape(-1, 4))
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
    """Affine matrices without shear → (translation, quaternion wxyz with w ≥ 0, scale).

    ``matrix`` is one 4×4 matrix (giving (3,), (4,), (3,)) or a (K, 4, 4) stack
    (giving (K, 3), (K, 4), (K, 3)). A mirror goes into a negative x scale; a zero
    scale leaves no rotation to read, so the identity is returned there.
    """
    m = np.asarray(matrix, dtype=np.float64)
    single = m.ndim == 2
    m = m.reshape(-1, 4, 4)
    t = m[:, :3, 3].copy()
    lin = m[:, :3, :3]
    s = np.linalg.norm(lin, axis=1)               # column norms
    s[np.linalg.det(lin) < 0, 0] *= -1.0
    zero = np.abs(s) < 1e-300
    rot = lin / np.where(zero, 1.0, s)[:, None, :]
    rot[zero.any(axis=1)] = np.eye(3)
    q = quat_from_matrix(rot)                     # w ≥ 0
    return (t[0], q[0], s[0]) if single else (t, q, s)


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
