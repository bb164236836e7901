"""Checks of the numbers users give: finite reals, vectors, colours, image sizes, frame rates.

Every check takes ``what``, the name of the thing checked as the user would know it
(``"fps"``, ``"material 'steel' color"``, ``"cuboid: size"``), and ``error``, the
:class:`~kinegraph.errors.KinegraphError` subclass of the calling module, so that
each message reads the same everywhere: ``WHAT = VALUE: expected DESCRIPTION``. A
non-finite value is shown as ``nan`` or ``inf``, so the message names it as such.

Each check returns the value in its canonical form (a ``float``, a tuple of floats, a
``(width, height)`` pair of ints) so that callers store what was checked.

This module imports only numpy and :mod:`kinegraph.errors`: every layer may use it.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from kinegraph.errors import KinegraphError

#: The highest frame rate kinegraph accepts, in frames per second. Video containers
#: store rates as small fractions; beyond a thousand frames a second no player shows
#: the difference and a typo (24000 for 24) is far likelier than intent.
FPS_MAX = 1000.0

#: Colour names accepted wherever a colour is (the PLaSM arm is red/green/blue/white).
#: RGB components in [0, 1].
COLORS = {
    "red": (1.0, 0.0, 0.0), "green": (0.0, 1.0, 0.0), "blue": (0.0, 0.0, 1.0),
    "white": (1.0, 1.0, 1.0), "black": (0.0, 0.0, 0.0), "yellow": (1.0, 1.0, 0.0),
    "cyan": (0.0, 1.0, 1.0), "magenta": (1.0, 0.0, 1.0), "gray": (0.5, 0.5, 0.5),
    "orange": (1.0, 0.5, 0.0), "brown": (0.6, 0.4, 0.2), "purple": (0.5, 0.0, 0.5),
}


def _shown(value) -> str:
    """``value`` as a message shows it: plain ``nan``/``inf`` rather than numpy reprs."""
    if isinstance(value, Real) and not isinstance(value, bool):
        return repr(float(value)) if isinstance(value, np.floating) else repr(value)
    if isinstance(value, np.ndarray):
        return repr(value.tolist())
    return repr(value)


def _interval(low, high, low_open: bool, high_open: bool) -> str:
    """`` in (0, 1000]``, `` > 0``, `` ≤ 1`` or nothing: the bounds as a phrase."""
    if low is not None and high is not None:
        return f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low is not None:
        return f" {'>' if low_open else '≥'} {low:g}"
    if high is not None:
        return f" {'<' if high_open else '≤'} {high:g}"
    return ""


def _float(value) -> float | None:
    """``value`` as a float, or None when it is not a real number (booleans are not)."""
    if isinstance(value, (bool, np.bool_)):
        return None
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError):
        return None


def number(value, what: str, error: type[KinegraphError] = KinegraphError, *,
           low: float | None = None, high: float | None = None,
           low_open: bool = False, high_open: bool = False, kind: str = "number") -> float:
    """``value`` as a finite float within the bounds given (closed unless ``*_open``).

    ``kind`` completes the message, e.g. ``"length in scene units"`` reads
    ``cuboid: size = -1: expected a finite length in scene units > 0``. Text that
    ``float`` parses (``"2.5"``) is accepted, as on the command line; booleans are not.
    """
    v = _float(value)
    ok = (v is not None and math.isfinite(v)
          and (low is None or (v > low if low_open else v >= low))
          and (high is None or (v < high if high_open else v <= high)))
    if not ok:
        expected = f"a finite {kind}{_interval(low, high, low_open, high_open)}"
        if v is None:
            raise error(f"{what} = {_shown(value)} is not a number; expected {expected}")
        raise error(f"{what} = {_shown(value)}: expected {expected}")
    return v


def positive(value, what: str, error: type[KinegraphError] = KinegraphError, *,
             kind: str = "number") -> float:
    """``value`` as a finite float > 0 (a length, a duration, a scale)."""
    return number(value, what, error, low=0.0, low_open=True, kind=kind)


def fraction(value, what: str, error: type[KinegraphError] = KinegraphError, *,
             kind: str = "number") -> float:
    """``value`` as a finite float in [0, 1] (a weight, an opacity, a mix amount)."""
    return number(value, what, error, low=0.0, high=1.0, kind=kind)


def count(value, what: str, error: type[KinegraphError] = KinegraphError, *, low: int = 0,
          kind: str = "whole number") -> int:
    """``value`` as an int ≥ ``low`` (segments, divisions, frames). Integers of any
    kind are accepted, and floats that are whole (``24.0``, from arithmetic on frame
    rates); booleans and text are not."""
    ok = (not isinstance(value, (bool, np.bool_))
          and (isinstance(value, (int, np.integer))
               or (isinstance(value, (float, np.floating)) and math.isfinite(value) and value == int(value)))
          and value >= low)
    if not ok:
        raise error(f"{what} = {_shown(value)}: expected a {kind} ≥ {low}")
    return int(value)


def fps(value, what: str = "fps", error: type[KinegraphError] = KinegraphError) -> float:
    """A frame rate in frames per second: finite, in (0, :data:`FPS_MAX`]."""
    return number(value, what, error, low=0.0, high=FPS_MAX, low_open=True,
                  kind="number of frames per second")


def vector(value, what: str, error: type[KinegraphError] = KinegraphError, *,
           length: int = 3, nonzero: bool = False, unit: bool = False) -> tuple[float, ...]:
    """``value`` as a tuple of ``length`` finite floats (scene units unless the caller
    says otherwise). ``nonzero`` rejects the zero vector (a direction); ``unit`` also
    scales the result to length 1."""
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        a = np.zeros(0)
    if a.shape != (length,) or not np.all(np.isfinite(a)):
        raise error(f"{what} = {_shown(value)}: expected {length} finite numbers")
    if nonzero or unit:
        n = float(np.linalg.norm(a))
        if not n > 0:
            raise error(f"{what} = {_shown(value)}: expected a non-zero direction, "
                        f"{length} finite numbers not all 0")
        if unit:
            a = a / n
    return tuple(float(x) for x in a)


def points(value, what: str, error: type[KinegraphError] = KinegraphError, *,
           dim: int = 3) -> np.ndarray:
    """``value`` as an (N, ``dim``) float64 array of finite coordinates (N ≥ 0); the
    message names the first bad point."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what}: expected an (N, {dim}) array of numbers") from None
    if a.ndim != 2 or a.shape[1] != dim:
        if a.size == 0:
            return np.zeros((0, dim))
        raise error(f"{what} has shape {a.shape}: expected (N, {dim}) coordinates")
    bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
    if len(bad):
        k = int(bad[0])
        raise error(f"{what}: point {k} = {a[k].tolist()} is not finite; expected {dim} "
                    "finite coordinates")
    return a


_COLOR_RULE = ("an RGB colour, three numbers in [0, 1], or a colour name ("
               + ", ".join(sorted(COLORS)) + ")")


def color(value, what: str, error: type[KinegraphError] = KinegraphError) -> tuple[float, float, float]:
    """An RGB colour: three finite numbers in [0, 1], or a name from :data:`COLORS`
    (any case)."""
    if isinstance(value, str):
        rgb = COLORS.get(value.strip().lower())
        if rgb is None:
            raise error(f"{what} = {value!r} is not a colour name; expected {_COLOR_RULE}")
        return rgb
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        a = np.zeros(0)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or a.min() < 0 or a.max() > 1:
        raise error(f"{what} = {_shown(value)}: expected {_COLOR_RULE}")
    return (float(a[0]), float(a[1]), float(a[2]))


def colors(value, what: str, count: int, error: type[KinegraphError] = KinegraphError,
           item: str = "face") -> np.ndarray:
    """One colour for each of ``count`` items (faces, vertices), as a (count, 3) float64
    array: either a single colour (see :func:`color`) for all, or a sequence of
    ``count`` colours, each three numbers or a name. The message names the first bad
    item."""
    if isinstance(value, str):
        return np.tile(color(value, what, error), (count, 1))
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        a = None  # names among the colours, or ragged rows: check them one by one
    if a is not None and a.shape == (3,):
        return np.tile(color(value, what, error), (count, 1))
    if a is None:
        try:
            rows = list(value)
        except TypeError:
            rows = None
        if rows is not None and len(rows) == count:
            return np.array([color(c, f"{what}: {item} {k} colour", error)
                             for k, c in enumerate(rows)], dtype=np.float64).reshape(count, 3)
        given = repr(value) if rows is None else f"{len(rows)} colours"
    elif a.shape == (count, 3):
        for k in np.flatnonzero(~(np.isfinite(a) & (a >= 0) & (a <= 1)).all(axis=1))[:1]:
            color(a[k], f"{what}: {item} {k} colour", error)
        return a
    else:
        given = f"shape {a.shape}"
    raise error(f"{what}: {given} for {count} {item}s; expected one colour for all, or one "
                f"per {item} (shape ({count}, 3)), each {_COLOR_RULE}")


def size(value, what: str = "size", error: type[KinegraphError] = KinegraphError, *,
         max_pixels: int | None = None) -> tuple[int, int]:
    """An image size ``(width, height)`` in whole pixels, both > 0 (and at most
    ``max_pixels`` in all)."""
    try:
        w, h = value
        wf, hf = _float(w), _float(h)
        if wf is None or hf is None or not (math.isfinite(wf) and math.isfinite(hf)):
            raise ValueError
        if int(wf) != wf or int(hf) != hf:
            raise ValueError
        w, h = int(wf), int(hf)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what} = {_shown(value)}: expected (width, height) in whole pixels, "
                    "e.g. (640, 480)") from None
    if w <= 0 or h <= 0:
        raise error(f"{what} = {_shown(value)}: width and height must be positive pixels, "
                    "e.g. (640, 480)")
    if max_pixels is not None and w * h > max_pixels:
        raise error(f"{what} = {_shown(value)}: {w * h} pixels is more than the "
                    f"{max_pixels:,} the renderer accepts")
    return w, h
