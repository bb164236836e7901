"""Euler angles and degrees: explicit helpers at the edge of a radians-only API.

``radians(90)`` converts degrees to radians and ``to_degrees`` back, as
``numpy.radians`` and ``numpy.degrees`` do.

Convention: ``order`` names the fixed (extrinsic) axes in the order the rotations are
applied, and ``angles[k]`` is the angle about axis ``order[k]``. For the default
``"xyz"`` that is R = Rz(angles[2]) · Ry(angles[1]) · Rx(angles[0]) — the same product
as Blender's "XYZ Euler" mode. The six Tait–Bryan orders
("xyz", "xzy", "yxz", "yzx", "zxy", "zyx") are accepted.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion.quaternion import quat_multiply, quat_to_matrix

ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_AXIS = {"x": 0, "y": 1, "z": 2}


def radians(value) -> np.ndarray | float:
    """Convert an angle given in degrees to radians (the unit kinegraph uses), like
    ``numpy.radians``: ``radians(90)`` is π/2. A number gives a float, a sequence an
    array."""
    result = np.radians(np.asarray(value, dtype=np.float64))
    return float(result) if result.ndim == 0 else result


def to_degrees(value) -> np.ndarray | float:
    """Convert radians to degrees (for display or for formats that use degrees)."""
    result = np.degrees(np.asarray(value, dtype=np.float64))
    return float(result) if result.ndim == 0 else result


def _check_order(order: str) -> tuple[int, int, int]:
    key = str(order).lower()
    if key not in ORDERS:
        raise MotionError(f"Euler order {order!r} is unknown; use one of "
                          f"{', '.join(ORDERS)}")
    return tuple(_AXIS[c] for c in key)


def _axis_quat(axis: int, angle: np.ndarray) -> np.ndarray:
    q = np.zeros(angle.shape + (4,))
    q[..., 0] = np.cos(angle / 2)
    q[..., 1 + axis] = np.sin(angle / 2)
    return q


def euler_to_quaternion(angles, order: str = "xyz") -> np.ndarray:
    """Unit quaternions (..., 4) of Euler angles (..., 3) in radians.

    ``angles[..., k]`` turns about axis ``order[k]``; rotations apply in that order
    about the fixed axes (see the module docstring).
    """
    axes = _check_order(order)
    a = np.asarray(angles, dtype=np.float64)
    if a.shape[-1:] != (3,):
        raise MotionError(f"euler_to_quaternion: angles have shape {a.shape}; give three "
                          "angles (radians) per rotation, shape (3,) or (K, 3)")
    q = _axis_quat(axes[0], a[..., 0])
    for k in (1, 2):
        q = quat_multiply(_axis_quat(axes[k], a[..., k]), q)
    return q


def quaternion_to_euler(q, order: str = "xyz") -> np.ndarray:
    """Euler angles (..., 3) in radians of quaternions (..., 4); inverse of
    :func:`euler_to_quaternion`. The middle angle is in [−π/2, π/2]; at gimbal lock
    (middle angle ±π/2) the last angle is set to 0.
    """
    return matrix_to_euler(quat_to_matrix(q), order)


def matrix_to_euler(m, order: str = "xyz") -> np.ndarray:
    """Euler angles (..., 3) of rotation matrices (..., 3, 3); see :func:`quaternion_to_euler`."""
    i, j, k = _check_order(order)
    m = np.asarray(m, dtype=np.float64)
    # +1 for an even (cyclic) permutation of (x, y, z), −1 for an odd one
    sign = 1.0 if (j - i) % 3 == 1 else -1.0
    b = np.arcsin(np.clip(-sign * m[..., k, i], -1.0, 1.0))
    a = np.arctan2(sign * m[..., k, j], m[..., k, k])
    c = np.arctan2(sign * m[..., j, i], m[..., i, i])
    locked = np.abs(m[..., k, i]) > 1.0 - 1e-12
    if np.any(locked):
        # R = R_k(c) R_j(b) R_i(a) with c := 0, so R_i(a) = R_j(b)ᵀ R
        rj = quat_to_matrix(_axis_quat(j, b))
        rest = np.swapaxes(rj, -1, -2) @ m
        p, r = (i + 1) % 3, (i + 2) % 3
        a_locked = np.arctan2(rest[..., r, p], rest[..., p, p])
        a = np.where(locked, a_locked, a)
        c = np.where(locked, 0.0, c)
    return np.stack([a, b, c], axis=-1)


def euler_to_matrix(angles, order: str = "xyz") -> np.ndarray:
    """Rotation matrices (..., 3, 3) of Euler angles (..., 3) in radians."""
    return quat_to_matrix(euler_to_quaternion(angles, order))


class RemovedNameError(MotionError, AttributeError):
    """A name kinegraph no longer has; the message says what replaces it."""


# removed name -> what replaces it. kg.degrees converted degrees to radians, the
# opposite of numpy.degrees: an old call fails loudly instead of silently changing
REMOVED = {"degrees": "kg.radians(...)", "from_degrees": "kg.radians(...)"}


def removed_name(module: str, name: str) -> RemovedNameError | None:
    """The error for a removed ``name`` of ``module``, or None if it was never there."""
    if name not in REMOVED:
        return None
    return RemovedNameError(f"{module}.{name} was removed (it converted degrees to radians, "
                            f"the opposite of numpy.degrees); use {REMOVED[name]}, which "
                            "converts degrees to radians like numpy.radians")


def __getattr__(name: str):
    error = removed_name(__name__, name)
    if error is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    raise error
