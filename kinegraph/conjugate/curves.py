"""Motions given by kinegraph motion curves (spline in-betweening,
docs/algorithms.md#spline-in-betweening).

A kinegraph curve (``Bezier``, ``BSpline``, ``Hermite``, ``CatmullRom``, …) is a
polynomial between its breakpoints. On each such piece its value is recovered
exactly as a SymPy polynomial of t (interpolated at Chebyshev nodes, then checked
at other points), so the symbolic contact condition and its analytic time
derivative stay exact. :class:`PiecewiseMotion` holds one smooth :class:`Motion`
per time interval between the breakpoints of all the curves it uses; the solver
treats each interval as its own problem and joins the results. Time in seconds;
a curve's parameter domain is stretched linearly over the motion's time range.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from kinegraph.conjugate.symbolic import MOTION_PARAMETERS, Motion, t
from kinegraph.errors import ConjugateError
from kinegraph.motion.curves import Curve


def _is_curve(value) -> bool:
    """True for a kinegraph motion curve (a :class:`~kinegraph.motion.curves.Curve`)."""
    return isinstance(value, Curve)


def _source(value, what: str):
    """(curve, component) for a curve source, None for a plain value."""
    if isinstance(value, tuple) and len(value) == 2 and _is_curve(value[0]):
        curve, comp = value
    elif _is_curve(value):
        curve, comp = value, 0
    else:
        return None
    if not 0 <= int(comp) < int(getattr(curve, "dim", 1)):
        raise ConjugateError(f"{what}: component {comp} of a {getattr(curve, 'dim', 1)}-D "
                             f"{type(curve).__name__}; valid: 0..{getattr(curve, 'dim', 1) - 1}")
    return curve, int(comp)


def _to_time(curve, t_range):
    u0, u1 = (float(x) for x in curve.domain)
    t0, t1 = t_range
    return lambda uu: t0 + (np.asarray(uu, float) - u0) * (t1 - t0) / (u1 - u0), \
        lambda tt: u0 + (np.asarray(tt, float) - t0) * (u1 - u0) / (t1 - t0)


def polynomial_piece(curve, comp: int, ta: float, tb: float, t_range, what: str,
                     max_degree: int = 9) -> sp.Expr:
    """The curve's component on [ta, tb] (a span without breakpoints) as an exact
    SymPy polynomial of t."""
    _, to_u = _to_time(curve, t_range)
    check = ta + (tb - ta) * np.array([0.03, 0.21, 0.38, 0.57, 0.74, 0.93])
    want = np.asarray(curve(to_u(check)))[:, comp]
    scale = max(float(np.max(np.abs(want))), 1e-300)
    for degree in range(1, max_degree + 1):
        k = np.arange(degree + 1)
        nodes = 0.5 * (ta + tb) + 0.5 * (tb - ta) * np.cos((2 * k + 1) * np.pi / (2 * degree + 2))
        values = np.asarray(curve(to_u(nodes)))[:, comp]
        s_nodes = (nodes - ta) / (tb - ta)
        coef = np.polynomial.polynomial.polyfit(s_nodes, values, degree)
        got = np.polynomial.polynomial.polyval((check - ta) / (tb - ta), coef)
        if np.max(np.abs(got - want)) <= 1e-10 * scale + 1e-13:
            s = (t - sp.Float(ta)) / sp.Float(tb - ta)
            return sum((sp.Float(c) * s ** i for i, c in enumerate(coef) if c != 0.0),
                       sp.Integer(0))
    raise ConjugateError(
        f"{what}: the {type(curve).__name__} is not a polynomial of degree ≤ {max_degree} "
        f"between its breakpoints (on t ∈ [{ta:g}, {tb:g}]); use a Bézier, B-spline, Hermite "
        "or Catmull-Rom curve, or an expression of t")


@dataclass(frozen=True)
class PiecewiseMotion:
    """Smooth motions on consecutive time intervals: ``pieces`` = [(t0, t1, Motion)]."""

    pieces: tuple

    @property
    def t_range(self) -> tuple[float, float]:
        return float(self.pieces[0][0]), float(self.pieces[-1][1])

    @classmethod
    def from_sources(cls, cutter: Mapping | None = None, blank: Mapping | None = None,
                     t_range=(0.0, 1.0), max_degree: int = 9) -> PiecewiseMotion:
        """Motion parameters as numbers, expressions of t, or kinegraph curves (a 1-D
        curve, or ``(curve, component)`` for one coordinate of a path)."""
        t0, t1 = (float(x) for x in t_range)
        if not t1 > t0:
            raise ConjugateError(f"curve motion: time range [{t0}, {t1}] must have start < end")
        frames = {"cutter": dict(cutter or {}), "blank": dict(blank or {})}
        cuts = {t0, t1}
        sources = {}
        for frame, values in frames.items():
            for name, value in values.items():
                if name not in MOTION_PARAMETERS:
                    raise ConjugateError(f"motion.{frame}: unknown parameter {name!r}; valid: "
                                         f"{', '.join(MOTION_PARAMETERS)}")
                src = _source(value, f"motion.{frame}.{name}")
                if src is not None:
                    to_t, _ = _to_time(src[0], (t0, t1))
                    cuts.update(float(x) for x in to_t(np.asarray(src[0].breakpoints)))
                    sources[(frame, name)] = src
        bounds = sorted(c for c in cuts if t0 <= c <= t1)
        bounds = [b for i, b in enumerate(bounds) if i == 0 or b - bounds[i - 1] > 1e-12 * (t1 - t0)]
        pieces = []
        for ta, tb in zip(bounds[:-1], bounds[1:]):
            spec = {}
            for frame, values in frames.items():
                spec[frame] = {}
                for name, value in values.items():
                    src = sources.get((frame, name))
                    spec[frame][name] = value if src is None else polynomial_piece(
                        src[0], src[1], ta, tb, (t0, t1), f"motion.{frame}.{name}", max_degree)
            pieces.append((ta, tb, Motion.of(spec["cutter"], spec["blank"])))
        motion = cls(tuple(pieces))
        motion._check_velocity_continuity(sources)
        return motion

    def _check_velocity_continuity(self, sources) -> None:
        """The contact curves of two pieces meet only if the velocity is continuous
        where they join (a C¹ curve); a kink needs its own trimming surfaces."""
        for (_, tb, m1), (_, _, m2) in zip(self.pieces[:-1], self.pieces[1:]):
            for frame in ("cutter", "blank"):
                for name in MOTION_PARAMETERS:
                    e1 = getattr(getattr(m1, frame), name)
                    e2 = getattr(getattr(m2, frame), name)
                    d1 = float(sp.diff(e1, t).subs(t, tb))
                    d2 = float(sp.diff(e2, t).subs(t, tb))
                    if abs(d1 - d2) > 1e-7 * max(1.0, abs(d1), abs(d2)):
                        raise ConjugateError(
                            f"motion.{frame}.{name}: the velocity jumps from {d1:.6g} to "
                            f"{d2:.6g} at t = {tb:g}, where two pieces of its curve meet; the "
                            "generated surface needs a C¹ motion (a B-spline of degree ≥ 2, or a "
                            "Hermite curve with shared tangents), or solve each piece separately")
