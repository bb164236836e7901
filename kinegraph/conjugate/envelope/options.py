"""The envelope solver's options, checked once when they are made.

Lengths in scene units, angles in radians, time in seconds; tolerances are
relative (dimensionless).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kinegraph import budgets
from kinegraph.conjugate.cutter import SEGMENT_KINDS
from kinegraph.errors import ConjugateError


@dataclass(frozen=True)
class EnvelopeOptions:
    """How :func:`~kinegraph.conjugate.envelope.solve_envelope` samples, solves and
    meshes. Every field is validated (and normalized: tuples of ints, floats,
    bools) at construction; a bad value raises :class:`ConjugateError` naming the
    option and its valid range.

    grid : (n_g, n_t) samples of the grid parameter (spread over a generic
        cutter's segments by length) and of time; integers ≥ 2, n_g × n_t within the
        grid budget (:mod:`kinegraph.budgets`, 1,000,000 points by default).
    t_range : (start, end) in seconds, finite, start < end.
    solve : "v" or "u", the surface parameter con = 0 is solved for ("v" for a
        revolved cutter, whose v is the angle).
    scan : samples of the solved parameter when scanning for sign changes; ≥ 4.
    trim : add the trimming surfaces (closed cutters only).
    kinds : only these segment kinds of a generic cutter (a subset of bottom,
        corner, side, shank, top), or None for all.
    slide_tol : a parallel circle slides when |con| ≤ slide_tol · |n1||v2| all
        round it; finite, ≥ 0.
    singular_tol : a point is singular when |∂r2/∂g × ∂r2/∂t| ≤ singular_tol times
        the median of |∂r2/∂g| · |∂r2/∂t|; finite, ≥ 0.
    trim_samples : angle steps of a trimming arc (seams take half); ≥ 1.
    use_disk_cache : reuse derivations compiled by earlier runs.
    trim_ends : (start, end): which ends get a trimming surface when ``trim`` (a
        piecewise motion trims only its first piece's start and last piece's end).
    """

    grid: tuple[int, int] = (128, 128)
    t_range: tuple[float, float] = (0.0, 1.0)
    solve: str = "v"
    scan: int = 32
    trim: bool = True
    kinds: tuple[str, ...] | None = None
    slide_tol: float = 1e-9
    singular_tol: float = 1e-6
    trim_samples: int = 16
    use_disk_cache: bool = True
    trim_ends: tuple[bool, bool] = (True, True)

    def __post_init__(self):
        put = object.__setattr__              # frozen: normalize once, here
        put(self, "grid", _grid(self.grid))
        put(self, "t_range", _t_range(self.t_range))
        if self.solve not in ("u", "v"):
            raise ConjugateError(f"solve = {self.solve!r}: the contact condition is solved for "
                                 "'u' or 'v'")
        put(self, "scan", _integer(self.scan, "scan", 4, "scan the solved parameter with at "
                                   "least 4 samples", MAX_SCAN))
        put(self, "trim", _flag(self.trim, "trim"))
        put(self, "kinds", _kinds(self.kinds))
        put(self, "slide_tol", _tolerance(self.slide_tol, "slide_tol"))
        put(self, "singular_tol", _tolerance(self.singular_tol, "singular_tol"))
        put(self, "trim_samples", _integer(self.trim_samples, "trim_samples", 1,
                                           "a trimming arc needs at least 1 step", MAX_TRIM_SAMPLES))
        put(self, "use_disk_cache", _flag(self.use_disk_cache, "use_disk_cache"))
        try:
            start, end = self.trim_ends
        except (TypeError, ValueError):
            raise ConjugateError(f"trim_ends = {self.trim_ends!r} must be two booleans "
                                 "(trim the start, trim the end)") from None
        put(self, "trim_ends", (_flag(start, "trim_ends[0]"), _flag(end, "trim_ends[1]")))


def _grid(grid) -> tuple[int, int]:
    """(n_g, n_t) from ``grid``, checked: two integers, each at least 2."""
    try:
        ng, nt = grid
    except (TypeError, ValueError):
        ng = nt = None
    if not (_whole(ng) and _whole(nt)):
        raise ConjugateError(f"grid {grid!r} must be two integers (samples of the surface "
                             "parameter and of time)")
    ng, nt = int(ng), int(nt)
    if ng < 2 or nt < 2:
        raise ConjugateError(f"grid ({ng}, {nt}) is empty or too small: the envelope needs at "
                             "least 2 samples of the surface parameter and 2 of time")
    # before anything is sampled: the solver's arrays grow with ng × nt × scan
    budgets.check(budgets.GRID, ng * nt, f"grid {ng} × {nt}", ConjugateError)
    return ng, nt


def _t_range(t_range) -> tuple[float, float]:
    try:
        t0, t1 = (float(x) for x in t_range)
    except (TypeError, ValueError):
        raise ConjugateError(f"t_range {t_range!r} must be two numbers (start, end) in "
                             "seconds") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ConjugateError(f"time range [{t0}, {t1}] must be finite with start < end")
    return t0, t1


# Upper bounds: the solver's arrays grow with grid points × scan, and each trimming arc
# with trim_samples; past these a file would ask for gigabytes before any check.
MAX_SCAN = 1024
MAX_TRIM_SAMPLES = 100_000


def _whole(value) -> bool:
    """An integer, or a float that is one (64.0); never a boolean, nan or inf."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, (int, np.integer)):
        return True
    return isinstance(value, (float, np.floating)) and math.isfinite(value) and value == int(value)


def _integer(value, name: str, least: int, why: str, most: int) -> int:
    if not _whole(value):
        raise ConjugateError(f"{name} = {value!r} must be an integer ≥ {least}")
    n = int(value)
    if n < least:
        raise ConjugateError(f"{name} = {value}: {why}; valid: an integer ≥ {least}")
    if n > most:
        raise ConjugateError(f"{name} = {value}: at most {most} (the solver's memory grows with "
                             "it)")
    return n


def _flag(value, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ConjugateError(f"{name} = {value!r} must be true or false")
    return bool(value)


def _tolerance(value, name: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConjugateError(f"{name} = {value!r} must be a number ≥ 0 (relative)") from None
    if not (math.isfinite(x) and x >= 0.0):
        raise ConjugateError(f"{name} = {value!r}: valid: a finite relative tolerance ≥ 0")
    return x


def _kinds(kinds) -> tuple[str, ...] | None:
    if kinds is None:
        return None
    chosen = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    unknown = [k for k in chosen if k not in SEGMENT_KINDS]
    if unknown or not chosen:
        what = f"unknown segment kind(s) {unknown}" if unknown else "no segment kind"
        raise ConjugateError(f"kinds = {kinds!r}: {what}; valid: one or more of "
                             f"{', '.join(SEGMENT_KINDS)}, or None for all")
    return chosen
