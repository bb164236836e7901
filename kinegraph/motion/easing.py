"""Easing functions: maps of normalized time [0, 1] → [0, 1] on whole arrays.

Every function takes an array (or a scalar) of t, clamps it to [0, 1] and returns the
eased values, 0 at t = 0 and 1 at t = 1. Families (``kind=``): quad, cubic, quart,
quint, sine, expo, circ and back. ``back`` overshoots (its values leave [0, 1] briefly,
on purpose — a wind-up or an overshoot); every other family stays inside [0, 1] and
is monotone. Named variants such as ``ease_in_out_cubic`` are in :data:`EASINGS`.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError

BACK_OVERSHOOT = 1.70158  # the customary "back" constant: a 10 % overshoot


def _in_quad(t):
    return t * t


def _in_cubic(t):
    return t * t * t


def _in_quart(t):
    return t ** 4


def _in_quint(t):
    return t ** 5


def _in_sine(t):
    return 1.0 - np.cos(t * np.pi / 2.0)


def _in_expo(t):
    # 2^(10(t−1)) misses 0 at t = 0 by 2^-10; rescale so that both ends are exact
    floor = 2.0 ** -10
    return (np.exp2(10.0 * (t - 1.0)) - floor) / (1.0 - floor)


def _in_circ(t):
    return 1.0 - np.sqrt(np.maximum(1.0 - t * t, 0.0))


def _in_back(t):
    c = BACK_OVERSHOOT
    return t * t * ((c + 1.0) * t - c)


_EASE_IN = {"quad": _in_quad, "cubic": _in_cubic, "quart": _in_quart,
            "quint": _in_quint, "sine": _in_sine, "expo": _in_expo, "circ": _in_circ,
            "back": _in_back}
KINDS = tuple(_EASE_IN)


def _prepare(t) -> np.ndarray:
    t = np.asarray(t, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise MotionError("easing: times must be finite numbers in [0, 1]")
    return np.clip(t, 0.0, 1.0)


def _family(kind: str):
    try:
        return _EASE_IN[kind]
    except (KeyError, TypeError):
        raise MotionError(f"easing kind {kind!r} is unknown; use one of "
                          f"{', '.join(KINDS)}") from None


def _result(value: np.ndarray):
    return float(value) if value.ndim == 0 else value


def linear(t):
    """The identity map (constant speed)."""
    return _result(_prepare(t))


def ease_in(t, kind: str = "cubic"):
    """Starts slowly, ends at full speed."""
    return _result(_family(kind)(_prepare(t)))


def ease_out(t, kind: str = "cubic"):
    """Starts at full speed, ends slowly (the mirror image of :func:`ease_in`)."""
    return _result(1.0 - _family(kind)(1.0 - _prepare(t)))


def ease_in_out(t, kind: str = "cubic"):
    """Slow at both ends: ease in over the first half, ease out over the second."""
    f = _family(kind)
    t = _prepare(t)
    first = f(2.0 * t) / 2.0
    second = 1.0 - f(2.0 - 2.0 * t) / 2.0
    return _result(np.where(t < 0.5, first, second))


def smoothstep(t):
    """3t² − 2t³: zero slope at both ends."""
    t = _prepare(t)
    return _result(t * t * (3.0 - 2.0 * t))


def smootherstep(t):
    """6t⁵ − 15t⁴ + 10t³: zero slope and zero acceleration at both ends."""
    t = _prepare(t)
    return _result(t ** 3 * (t * (6.0 * t - 15.0) + 10.0))


def _named(function, kind):
    def eased(t):
        return function(t, kind)

    eased.__name__ = f"{function.__name__}_{kind}"
    eased.__doc__ = f"{function.__name__} with the {kind} family."
    return eased


EASINGS = {"linear": linear, "smoothstep": smoothstep, "smootherstep": smootherstep}
for _kind in KINDS:
    for _function in (ease_in, ease_out, ease_in_out):
        EASINGS[f"{_function.__name__}_{_kind}"] = _named(_function, _kind)
EASINGS.update({"ease_in": ease_in, "ease_out": ease_out, "ease_in_out": ease_in_out})


def easing(name: str):
    """The easing function called ``name`` (e.g. ``"ease_in_out_sine"``)."""
    try:
        return EASINGS[name]
    except (KeyError, TypeError):
        raise MotionError(f"easing {name!r} is unknown; use one of "
                          f"{', '.join(sorted(EASINGS))}") from None
