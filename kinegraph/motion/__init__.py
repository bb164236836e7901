"""Motion: curves, rotations, time maps, keyframe channels, increments, path following.

Everything here is plain data plus pure evaluation on arrays of parameters:

* curves (any dimension; ``curve(u)`` with u (K,) → (K, dim)): :class:`Polyline`,
  :class:`Bezier`, :class:`BSpline`, :class:`CatmullRom`, :class:`KochanekBartels`,
  :class:`Hermite`, and :class:`ArcLength` for constant-speed reparametrization;
* rotations: :class:`Quaternion` and the (K, 4) array helpers ``quat_*``,
  :func:`slerp`, :func:`squad`, Euler-angle helpers and :func:`radians` (degrees
  to radians, like ``numpy.radians``);
* timing: easing functions and :class:`BezierTimeMap`;
* keyframes: :class:`Channel` of :class:`Key`;
* Puppet Theater motion: :class:`Increments` and :class:`FollowPath`.

Radians, seconds, Z-up, quaternions (w, x, y, z), column vectors throughout.
"""

from kinegraph.motion.arclength import ArcLength, arc_length_reparametrize
from kinegraph.motion.bspline import BSpline
from kinegraph.motion.channel import INTERPOLATIONS, Channel, ChannelBatch, Key
from kinegraph.motion.curves import Bezier, Curve, Polyline
from kinegraph.motion.easing import EASINGS, ease_in, ease_in_out, ease_out, easing, linear, smootherstep, smoothstep
from kinegraph.motion.euler import (
    euler_to_matrix,
    euler_to_quaternion,
    matrix_to_euler,
    quaternion_to_euler,
    radians,
    to_degrees,
)
from kinegraph.motion.euler import removed_name as _removed_name
from kinegraph.motion.hermite import CatmullRom, Hermite, KochanekBartels
from kinegraph.motion.increments import Increments, IncrementSequence
from kinegraph.motion.path import FollowPath
from kinegraph.motion.quaternion import (
    SquadSpline,
    align_hemisphere,
    quat_conjugate,
    quat_exp,
    quat_from_axis_angle,
    quat_from_matrix,
    quat_log,
    quat_multiply,
    quat_normalize,
    quat_rotate,
    quat_to_axis_angle,
    quat_to_matrix,
    slerp,
    squad,
    squad_controls,
)
from kinegraph.motion.rotation import Quaternion
from kinegraph.motion.timemap import BezierTimeMap

__all__ = [
    "ArcLength", "BSpline", "Bezier", "BezierTimeMap", "CatmullRom", "Channel", "ChannelBatch",
    "Curve",
    "EASINGS", "FollowPath", "Hermite", "INTERPOLATIONS", "IncrementSequence",
    "Increments", "Key", "KochanekBartels", "Polyline", "Quaternion", "SquadSpline",
    "align_hemisphere", "arc_length_reparametrize", "ease_in", "ease_in_out",
    "ease_out", "easing", "euler_to_matrix", "euler_to_quaternion", "linear", "matrix_to_euler",
    "quat_conjugate", "quat_exp", "quat_from_axis_angle",
    "quat_from_matrix", "quat_log", "quat_multiply", "quat_normalize", "quat_rotate",
    "quat_to_axis_angle", "quat_to_matrix", "quaternion_to_euler", "radians", "slerp",
    "smootherstep", "smoothstep", "squad", "squad_controls", "to_degrees",
]


def __getattr__(name: str):
    error = _removed_name(__name__, name)
    if error is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    raise error
