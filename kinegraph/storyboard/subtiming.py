"""Sub-timing: a monotone Bézier time map that reshapes time inside one segment.

A monotone Bézier map [0, 1] → [0, 1] (docs/algorithms.md#sub-timing) reshapes time inside a
segment (ease-in/out). The map is :class:`kinegraph.motion.BezierTimeMap`: its
control values are the ordinates at equally spaced abscissae, here fractions of the
segment's interval, e.g. ``[0.0, 0.1, 0.6, 1.0]`` for Luxo's segment 7→8. When a
fraction ``s`` of the segment's interval has elapsed, its behaviour is at parameter
``u = B(s)``; with ``[0.0, 0.1, 0.6, 1.0]`` the segment starts slowly (B'(0) = 0.3)
and finishes fast (B'(1) = 1.2), "decelerating the first part and accelerating the
second part", as the PLaSM++ paper says. ``[0, 1]`` is the linear map.

This module only turns the motion package's errors into storyboard errors that name
the segment.
"""

from __future__ import annotations

from kinegraph.errors import MotionError, StoryboardError
from kinegraph.motion import BezierTimeMap


def check_subtiming(values, where: str) -> BezierTimeMap:
    """The :class:`BezierTimeMap` of a segment's sub-timing control values.

    ``where`` names the segment in the error. Valid: at least two finite numbers,
    first 0.0, last 1.0, giving a map that never decreases (non-decreasing control
    values always do); anything else raises :class:`StoryboardError` saying where.
    """
    if isinstance(values, (str, bytes, dict)):
        raise StoryboardError(
            f"{where}: sub-timing {values!r} is not a list of numbers; give control "
            "values in [0, 1] such as [0.0, 0.1, 0.6, 1.0]")
    try:
        return BezierTimeMap(values, name=f"{where}: sub-timing")
    except MotionError as exc:
        raise StoryboardError(str(exc)) from None
    except (TypeError, ValueError, OverflowError):
        raise StoryboardError(
            f"{where}: sub-timing {values!r} is not a list of numbers; give control "
            "values in [0, 1] such as [0.0, 0.1, 0.6, 1.0]") from None
