"""Quaternion: one rotation as an immutable value (w, x, y, z).

A thin object over the array helpers of :mod:`kinegraph.motion.quaternion` and the
Euler-angle conversions of :mod:`kinegraph.motion.euler`; it sits above both, so they
never need to import it.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_quats
from kinegraph.motion.euler import euler_to_quaternion, quaternion_to_euler
from kinegraph.motion.quaternion import (
    quat_conjugate,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
    quat_rotate,
    quat_to_axis_angle,
    quat_to_matrix,
    slerp,
)


class Quaternion:
    """A rotation as a unit quaternion (w, x, y, z); immutable.

    ``Quaternion(w, x, y, z)``, ``Quaternion([w, x, y, z])`` or ``Quaternion()`` (the
    identity). Values are kept as given; ``normalized()`` gives the unit quaternion
    and the rotation methods normalize on the fly. ``array`` is the (4,) numpy array.
    """

    __slots__ = ("array",)

    def __init__(self, w=1.0, x=0.0, y=0.0, z=0.0):
        if np.ndim(w) == 1:
            values = as_quats(w, "Quaternion")
        else:
            values = as_quats([w, x, y, z], "Quaternion")
        values = np.array(values, dtype=np.float64)
        values.setflags(write=False)
        object.__setattr__(self, "array", values)

    def __setattr__(self, name, value):
        raise AttributeError("Quaternion is immutable; build a new one instead")

    # constructors
    @classmethod
    def identity(cls) -> Quaternion:
        return cls(1.0, 0.0, 0.0, 0.0)

    @classmethod
    def from_axis_angle(cls, axis, angle: float) -> Quaternion:
        """Rotation by ``angle`` radians about ``axis`` (right-hand rule)."""
        return cls(quat_from_axis_angle(axis, float(angle)))

    @classmethod
    def from_euler(cls, angles, order: str = "xyz") -> Quaternion:
        """See :func:`kinegraph.motion.euler.euler_to_quaternion` (radians)."""
        return cls(euler_to_quaternion(angles, order))

    # components
    w = property(lambda self: float(self.array[0]))
    x = property(lambda self: float(self.array[1]))
    y = property(lambda self: float(self.array[2]))
    z = property(lambda self: float(self.array[3]))

    def __array__(self, dtype=None, copy=None):
        return self.array.astype(dtype) if dtype is not None else self.array.copy()

    def __iter__(self):
        return iter(self.array.tolist())

    def __repr__(self) -> str:
        w, x, y, z = self.array
        return f"Quaternion({w:.6g}, {x:.6g}, {y:.6g}, {z:.6g})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Quaternion) and bool(np.array_equal(self.array,
                                                                     other.array))

    def __hash__(self) -> int:
        return hash(tuple(self.array.tolist()))

    # algebra
    @property
    def norm(self) -> float:
        return float(np.linalg.norm(self.array))

    def normalized(self) -> Quaternion:
        return Quaternion(quat_normalize(self.array))

    def conjugate(self) -> Quaternion:
        return Quaternion(quat_conjugate(self.array))

    def inverse(self) -> Quaternion:
        n2 = float(self.array @ self.array)
        if n2 == 0.0:
            raise MotionError("Quaternion.inverse: the zero quaternion has no inverse")
        return Quaternion(quat_conjugate(self.array) / n2)

    def multiply(self, other) -> Quaternion:
        """self · other: apply ``other`` first, then ``self``."""
        return Quaternion(quat_multiply(self.array, np.asarray(other, dtype=np.float64)))

    __mul__ = multiply
    __matmul__ = multiply

    def dot(self, other) -> float:
        return float(self.array @ np.asarray(other, dtype=np.float64))

    # rotation
    def rotate(self, vectors) -> np.ndarray:
        """Vectors (3,) or (N, 3) rotated by this rotation."""
        return quat_rotate(self.array, vectors)

    def to_matrix(self) -> np.ndarray:
        """3×3 rotation matrix (column vectors: p' = R @ p)."""
        return quat_to_matrix(self.array)

    def to_matrix4(self) -> np.ndarray:
        """4×4 homogeneous rotation matrix."""
        m = np.eye(4)
        m[:3, :3] = self.to_matrix()
        return m

    def to_axis_angle(self) -> tuple[np.ndarray, float]:
        axis, angle = quat_to_axis_angle(self.array)
        return axis, float(angle)

    def to_euler(self, order: str = "xyz") -> np.ndarray:
        """Euler angles (3,) in radians; see :func:`kinegraph.motion.euler.quaternion_to_euler`."""
        return quaternion_to_euler(self.array, order)

    def slerp(self, other, t) -> np.ndarray:
        """Quaternions (..., 4) between self (t = 0) and other (t = 1)."""
        return slerp(self.array, np.asarray(other, dtype=np.float64), t)
