"""PLaSM's parametric maps: BEZIER, BSPLINE and ROTATIONALSURFACE.

They return *functions of a point*, to be given to ``MAP`` with a domain, or applied
to one parameter. ``BEZIER(S1)(controls)`` is a Bézier map of any degree (degree =
number of control points − 1) whose parameter is the first coordinate of the point;
``BEZIER(S2)([c0, c1, …])`` with control points that are themselves maps (e.g.
``BEZIER(S1)`` curves) is a tensor-product surface, as PLaSM builds them. The paper's
``Bezier(points)`` (no selector) is ``BEZIER(points)``, parameter S1.

A point may be a list of numbers ``[u, v]``, a bare number ``u``, or a list of
coordinate arrays (how MAP evaluates all vertices at once); the result is a list of
coordinates of the same kind.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import KinegraphError, PlasmError
from kinegraph.motion.bspline import BSpline
from kinegraph.motion.curves import Bezier
from kinegraph.plasm.fl import S1, Fun, operator


def _parameter(point, selector):
    """The curve parameter of a point: a number, or an array of them."""
    if isinstance(point, (list, tuple)):
        return np.asarray(selector(point), dtype=np.float64)
    return np.asarray(point, dtype=np.float64)


def _controls(points, op: str):
    if callable(points) or not isinstance(points, (list, tuple, np.ndarray)) or not len(points):
        raise PlasmError(f"{op}: expected a non-empty list of control points, got {points!r:.60}")
    fixed_dims = set()
    for k, c in enumerate(points):
        if callable(c):
            continue
        try:
            a = np.asarray(c, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise PlasmError(f"{op}: control point {k + 1} {c!r:.60} is neither a point (list of "
                             "numbers) nor a function of the point") from None
        if not np.all(np.isfinite(a)):
            raise PlasmError(f"{op}: control point {k + 1} {c!r} has a non-finite coordinate")
        fixed_dims.add(len(a))
    if len(fixed_dims) > 1:
        raise PlasmError(f"{op}: the control points have different dimensions {sorted(fixed_dims)}; "
                         "give them all the same number of coordinates")
    return list(points)


def _combine(basis: np.ndarray, controls, point, u) -> list:
    """Σ_i basis[..., i] · control_i (controls evaluated at the point if callable)."""
    values = []
    for c in controls:
        if callable(c):
            values.append([np.asarray(x, dtype=np.float64) for x in c(point)])
        else:
            values.append([np.float64(x) for x in np.asarray(c, dtype=np.float64).reshape(-1)])
    dims = {len(v) for v in values}
    if len(dims) != 1:
        raise PlasmError(f"the control points give points of different dimensions {sorted(dims)}")
    out = []
    for j in range(dims.pop()):
        total = 0.0
        for i, v in enumerate(values):
            total = total + basis[..., i] * v[j]
        out.append(float(total) if np.ndim(u) == 0 and np.ndim(total) == 0 else total)
    return out


def _bezier_map(selector, points, op: str = "BEZIER") -> Fun:
    controls = _controls(points, op)
    # the Bernstein basis of the motion package's Bézier (de Casteljau, stable)
    bernstein = Bezier(np.eye(len(controls)))

    def evaluate(point):
        u = _parameter(point, selector)
        basis = bernstein.basis(u).reshape(np.shape(u) + (len(controls),))
        return _combine(basis, controls, point, u)

    return Fun(evaluate, f"BEZIER[{len(controls) - 1}]")


@operator
def BEZIER(selector):
    """``BEZIER(sel)(controls)``: a Bézier map of any degree in the coordinate ``sel``
    of the point (``S1`` for curves; ``S2`` over curves for surfaces).
    ``BEZIER(controls)`` is the paper's form, with parameter ``S1``."""
    if callable(selector):
        return Fun(lambda points: _bezier_map(selector, points), "BEZIER")
    return _bezier_map(S1, selector)


@operator
def BSPLINE(degree: int) -> Fun:
    """``BSPLINE(degree)(knots)(controls)``: a B-spline map in the first coordinate
    of the point, defined for ``knots[degree] ≤ u ≤ knots[n]`` (n control points;
    n + degree + 1 knots)."""
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)) or degree < 0:
        raise PlasmError(f"BSPLINE: degree {degree!r} must be a whole number ≥ 0")

    def with_knots(knots):
        try:
            k = np.asarray(knots, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise PlasmError(f"BSPLINE({degree}): the knots {knots!r:.60} are not numbers") from None

        def with_controls(points):
            controls = _controls(points, f"BSPLINE({degree})")
            if len(k) != len(controls) + degree + 1:
                raise PlasmError(f"BSPLINE({degree}): {len(k)} knots for {len(controls)} control "
                                 f"points; a degree-{degree} B-spline needs "
                                 f"{len(controls) + degree + 1} (controls + degree + 1)")
            try:
                spline = BSpline(np.eye(len(controls)), degree=degree, knots=k)
            except KinegraphError as exc:
                raise PlasmError(f"BSPLINE({degree}): {exc}") from None

            def evaluate(point):
                u = _parameter(point, S1)
                basis = spline.basis(u).reshape(np.shape(u) + (len(controls),))
                return _combine(basis, controls, point, u)

            return Fun(evaluate, f"BSPLINE[{degree}]")

        return Fun(with_controls, f"BSPLINE({degree})")

    return Fun(with_knots, f"BSPLINE({degree})")


@operator
def ROTATIONALSURFACE(profile) -> Fun:
    """The surface swept by a profile curve turning about the z axis.

    ``profile`` maps a parameter ``u`` to a point whose first coordinate is the
    radius and whose last is the height; the result maps ``[u, v]`` (v the angle in
    radians) to ``[r cos v, r sin v, z]`` — MAP it over e.g.
    ``INTERVALS(1)(16) * INTERVALS(2 * PI)(32)``.
    """
    if not callable(profile):
        raise PlasmError(f"ROTATIONALSURFACE: the profile {profile!r:.60} must be a function of "
                         "a parameter, e.g. BEZIER(S1)([[1, 0], [2, 1], [1, 2]])")

    def surface(point):
        if not isinstance(point, (list, tuple)) or len(point) < 2:
            raise PlasmError(f"ROTATIONALSURFACE: the point {point!r:.60} must be [u, v]")
        u, v = point[0], point[1]
        c = profile([u])
        if not isinstance(c, (list, tuple)) or len(c) < 2:
            raise PlasmError("ROTATIONALSURFACE: the profile must give at least two "
                             "coordinates (radius, …, height)")
        r, z = c[0], c[-1]
        return [r * np.cos(v), r * np.sin(v), z + 0.0 * np.asarray(v)]

    return Fun(surface, "ROTATIONALSURFACE")
