"""PLaSM's curves, surfaces and solids as maps from parameters to points, for MAP.

A map takes a point of the domain — ``[u]`` for a curve, ``[u, v]`` for a surface,
``[u, v, w]`` for a solid — and returns the image point. Control data may be points
or maps themselves (a surface is then built from curves, as in PLaSM). The maps
work on one point and on columns of coordinates (arrays), which is how MAP
evaluates them on all vertices at once.

* Hermite, Bézier, rational Bézier, cubic uniform B-spline and cardinal segments;
* ruled, cylindrical, conical, profile-product, Coons and tensor-product surfaces
  (bilinear, biquadratic, Hermite, Bézier), Bézier solids (``BEZIERMANIFOLD``);
* non-uniform (rational) B-splines sampled on their knot range (``NUBSPLINE``,
  ``NURBSPLINE``) and their display with knots and control polygon;
* ``THINSOLID`` thickens a surface along its normal, ``PLANE`` makes a plane patch.

``TENSORPRODSOLID`` indexes its control points ``[i][j][k][coordinate]`` (pyplasm
reads ``[coordinate][i][j][k]`` while sizing the result by the other layout).
"""

from __future__ import annotations

import math

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.affine import ROTN
from kinegraph.plasm.curves import BEZIER, BSPLINE
from kinegraph.plasm.fl import S1, Fun, _seq, operator
from kinegraph.plasm.mapping import MAP
from kinegraph.plasm.polyhedra import MK, POLYLINE, POLYMARKER
from kinegraph.plasm.primitives import CUBOID, INTERVALS, QUOTE
from kinegraph.plasm.structure import STRUCT
from kinegraph.plasm.transforms import S, T

__all__ = [
    "BERNSTEINBASIS", "BEZIERCURVE", "BEZIERMANIFOLD", "BEZIERSTRIPE", "BEZIERSURFACE",
    "BILINEARSURFACE", "BIQUADRATICSURFACE", "CONICALSURFACE", "COONSPATCH", "CUBICCARDINAL",
    "CUBICHERMITE", "CUBICUBSPLINE", "CURVE_NORMAL", "CYLINDRICALSURFACE", "DERBEZIER",
    "DISPLAYNUBSPLINE", "DISPLAYNURBSPLINE", "ELLIPSE", "GMAP", "HERMITE", "HERMITESURFACE",
    "JOINTS", "NUBSPLINE", "NURBSPLINE", "PLANE", "PROFILEPRODSURFACE", "RATIONALBEZIER",
    "RATIONALBSPLINE", "RULEDSURFACE", "SPLINE", "TENSORPRODSOLID", "TENSORPRODSURFACE", "THINSOLID",
]


def _at(f, point):
    """Control data at a point: a map is evaluated, a fixed point is returned."""
    return f(point) if callable(f) else f


def _coord(point, k):
    return point[k] if len(point) > k else 0.0 * point[0]


def _mix(weights, controls) -> list:
    """Σ_i weights[i] · controls[i], coordinate by coordinate."""
    dim = len(controls[0])
    return [sum(w * c[m] for w, c in zip(weights, controls)) for m in range(dim)]


GMAP = Fun(MAP.fn, "GMAP")
GMAP.__doc__ = "pyplasm's MAP on cell graphs: here the same as MAP."


@operator
def BEZIERCURVE(controls):
    """The Bézier curve of the control points, in the parameter S1."""
    return BEZIER(S1)(controls)


@operator
def CUBICHERMITE(selector):
    """``CUBICHERMITE(sel)([p1, p2, t1, t2])``: the cubic from p1 to p2 with end tangents t1, t2."""
    def with_data(data):
        p1, p2, s1, s2 = _seq(data, "CUBICHERMITE")

        def curve(point):
            u = selector(point)
            u2, u3 = u * u, u * u * u
            w = [2 * u3 - 3 * u2 + 1, -2 * u3 + 3 * u2, u3 - 2 * u2 + u, u3 - u2]
            return _mix(w, [_at(f, point) for f in (p1, p2, s1, s2)])

        return Fun(curve, "CUBICHERMITE")
    return Fun(with_data, "CUBICHERMITE")


@operator
def HERMITE(data):
    """``HERMITE([p1, p2, t1, t2])``: CUBICHERMITE in S1."""
    return CUBICHERMITE(S1)(data)


@operator
def BERNSTEINBASIS(selector):
    """``BERNSTEINBASIS(sel)(n)``: the n + 1 Bernstein polynomials of degree n in sel."""
    def with_degree(n):
        def basis(i):
            c = math.comb(int(n), i)
            return Fun(lambda point: c * (1 - selector(point)) ** (n - i) * selector(point) ** i, f"B{n},{i}")
        return [basis(i) for i in range(int(n) + 1)]
    return Fun(with_degree, "BERNSTEINBASIS")


@operator
def RATIONALBEZIER(controls):
    """The rational Bézier curve of homogeneous control points [x…, w] (weights last)."""
    n = len(controls) - 1
    basis = BERNSTEINBASIS(S1)(n)

    def curve(point):
        ret = _mix([b(point) for b in basis], [_at(f, point) for f in controls])
        last = ret[-1]
        return [x / last for x in ret[:-1]]

    return Fun(curve, "RATIONALBEZIER")


@operator
def DERBEZIER(controls):
    """The derivative of the Bézier curve: n Σ (p_{i+1} − p_i) B_{i,n−1}."""
    n = len(controls) - 1

    def curve(point):
        pts = [np.asarray(_at(f, point), dtype=np.float64) if not callable(f) else _at(f, point) for f in controls]
        diffs = [[n * (b - a) for a, b in zip(pts[i], pts[i + 1])] for i in range(n)]
        basis = BERNSTEINBASIS(S1)(n - 1)
        return _mix([b(point) for b in basis], diffs)

    return Fun(curve, "DERBEZIER")


@operator
def CURVE_NORMAL(curve):
    """``CURVE_NORMAL(d)(point)``: the unit normal [−y', x'] of a 2D tangent map d."""
    def normal(point):
        xu, yu = curve(point)
        den = np.sqrt(xu * xu + yu * yu)
        return [-yu / den, xu / den]
    return Fun(normal, "CURVE_NORMAL")


@operator
def BEZIERSTRIPE(args):
    """``BEZIERSTRIPE([controls, width, n])``: a 2D stripe of the given width along a
    Bézier curve, n cells long."""
    controls, width, n = _seq(args, "BEZIERSTRIPE")
    bezier, normal = BEZIERCURVE(controls), CURVE_NORMAL(DERBEZIER(controls))

    def stripe(point):
        bx, by = bezier(point)
        nx, ny = normal(point)
        return [bx + point[1] * nx, by + point[1] * ny]

    domain = S(2)(width)(T(1)(0.00001)(INTERVALS(1)(n) * INTERVALS(1)(1)))
    return MAP(stripe)(domain)


# ------------------------------------------------------------------ surfaces
@operator
def RULEDSURFACE(pair):
    """``RULEDSURFACE([a, b])``: [u, v] ↦ a(u) + v · b(u)."""
    alpha, beta = _seq(pair, "RULEDSURFACE")

    def surface(point):
        a, b = _at(alpha, point), _at(beta, point)
        return [x + point[1] * y for x, y in zip(a, b)]

    return Fun(surface, "RULEDSURFACE")


@operator
def CYLINDRICALSURFACE(args):
    """``CYLINDRICALSURFACE([a, v])``: the curve a swept along the fixed vector v."""
    alpha, vector = _seq(args, "CYLINDRICALSURFACE")
    return RULEDSURFACE([alpha, list(vector)])


@operator
def CONICALSURFACE(args):
    """``CONICALSURFACE([apex, b])``: the lines from the apex to the curve b."""
    apex, beta = _seq(args, "CONICALSURFACE")
    return RULEDSURFACE([list(apex), Fun(lambda p: [x - a for x, a in zip(beta(p), apex)], "b-apex")])


@operator
def PROFILEPRODSURFACE(pair):
    """``PROFILEPRODSURFACE([profile, section])``: [p_x s_x, p_x s_y, p_z]."""
    profile, section = _seq(pair, "PROFILEPRODSURFACE")

    def surface(point):
        p, s = profile([point[0]]), section([point[1]])
        return [p[0] * s[0], p[0] * s[1], p[-1]]

    return Fun(surface, "PROFILEPRODSURFACE")


@operator
def COONSPATCH(curves):
    """``COONSPATCH([su0, su1, s0v, s1v])``: the surface blending four boundary maps
    (pyplasm's blend, term for term)."""
    su0, su1, s0v, s1v = _seq(curves, "COONSPATCH")

    def surface(point):
        u, v = point[0], point[1]
        a, b, c, d = (_at(f, point) for f in (su0, su1, s0v, s1v))
        return [(1 - u) * c[k] + u * d[k] + (1 - v) * a[k] + v * b[k] + (1 - u) * (1 - v) * c[k]
                + (1 - u) * v * c[k] + u * (1 - v) * d[k] + u * v * d[k] for k in range(len(a))]

    return Fun(surface, "COONSPATCH")


@operator
def TENSORPRODSURFACE(bases):
    """``TENSORPRODSURFACE([ubasis, vbasis])(controls)``: Σ_ij U_i(u) V_j(v) c_ij."""
    ubasis, vbasis = _seq(bases, "TENSORPRODSURFACE")

    def with_controls(controls):
        def surface(point):
            u, v = [point[0]], [point[1]]
            cs = [[_at(c, point) for c in row] for row in _at(controls, point)]
            U, V = [f(u) for f in ubasis], [f(v) for f in vbasis]
            dim = len(cs[0][0])
            return [sum(U[i] * V[j] * cs[i][j][m] for i in range(len(U)) for j in range(len(V)))
                    for m in range(dim)]
        return Fun(surface, "TENSORPRODSURFACE")
    return Fun(with_controls, "TENSORPRODSURFACE")


def _cubic_basis(*polys):
    return [Fun(lambda p, c=c: c(S1(p)), "h") for c in polys]


@operator
def BILINEARSURFACE(controls):
    """The bilinear patch of a 2 × 2 grid of points."""
    return TENSORPRODSURFACE([BERNSTEINBASIS(S1)(1), BERNSTEINBASIS(S1)(1)])(controls)


@operator
def BIQUADRATICSURFACE(controls):
    """The biquadratic Lagrange patch through a 3 × 3 grid (pyplasm's basis order)."""
    basis = _cubic_basis(lambda u: 2 * u * u - u, lambda u: 4 * u - 4 * u * u, lambda u: 2 * u * u - 3 * u + 1)
    return TENSORPRODSURFACE([basis, basis])(controls)


@operator
def HERMITESURFACE(controls):
    """The bicubic Hermite patch of a 4 × 4 array [p1, p2, t1, t2] × [p1, p2, t1, t2]."""
    basis = _cubic_basis(lambda u: 2 * u ** 3 - 3 * u ** 2 + 1, lambda u: 3 * u ** 2 - 2 * u ** 3,
                         lambda u: u ** 3 - 2 * u ** 2 + u, lambda u: u ** 3 - u ** 2)
    return TENSORPRODSURFACE([basis, basis])(controls)


@operator
def BEZIERSURFACE(controls):
    """The tensor-product Bézier patch of an (m+1) × (n+1) grid of points."""
    m, n = len(controls) - 1, len(controls[0]) - 1
    return TENSORPRODSURFACE([BERNSTEINBASIS(S1)(m), BERNSTEINBASIS(S1)(n)])(controls)


@operator
def TENSORPRODSOLID(bases):
    """``TENSORPRODSOLID([ub, vb, wb])(controls)``: Σ U_i V_j W_k c_ijk (see the module docstring)."""
    ub, vb, wb = _seq(bases, "TENSORPRODSOLID")

    def with_controls(controls):
        def solid(point):
            U = [f([point[0]]) for f in ub]
            V = [f([point[1]]) for f in vb]
            W = [f([_coord(point, 2)]) for f in wb]
            dim = len(controls[0][0][0])
            return [sum(U[i] * V[j] * W[k] * _at(controls[i][j][k], point)[m] for i in range(len(U))
                        for j in range(len(V)) for k in range(len(W))) for m in range(dim)]
        return Fun(solid, "TENSORPRODSOLID")
    return Fun(with_controls, "TENSORPRODSOLID")


@operator
def BEZIERMANIFOLD(degrees):
    """``BEZIERMANIFOLD([l, m, n])(controls)``: the Bézier solid of those degrees."""
    return TENSORPRODSOLID([BERNSTEINBASIS(S1)(d) for d in degrees])


@operator
def THINSOLID(surface, delta=1e-4):
    """``THINSOLID(s)``: [u, v, w] ↦ s(u, v) + w · n(u, v), n the unit normal
    (finite differences of step delta)."""
    def solid(point):
        u, v, w = point[0], point[1], _coord(point, 2)
        p0, px, py = surface([u, v, w]), surface([u + delta, v, w]), surface([u, v + delta, w])
        gx = [a - b for a, b in zip(px, p0)]
        gy = [a - b for a, b in zip(py, p0)]
        nx = gx[1] * gy[2] - gx[2] * gy[1]
        ny = gx[2] * gy[0] - gx[0] * gy[2]
        nz = gx[0] * gy[1] - gx[1] * gy[0]
        norm = np.sqrt(nx * nx + ny * ny + nz * nz)
        return [p0[0] + w * nx / norm, p0[1] + w * ny / norm, p0[2] + w * nz / norm]
    return Fun(solid, "THINSOLID")


# ------------------------------------------------------------------ splines
def _window_map(name, weights):
    def make(domain, *extra):
        def with_points(points):
            q = _seq(points, name)

            def curve(point):
                return _mix(weights(S1(point), *extra), [_at(f, point) for f in q])

            return MAP(curve)(domain)
        return Fun(with_points, name)
    return make


def _ubspline(u):
    u2, u3 = u * u, u * u * u
    return [(-u3 + 3 * u2 - 3 * u + 1) / 6, (3 * u3 - 6 * u2 + 4) / 6, (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, u3 / 6]


def _cardinal(u, h=1):
    u2, u3 = u * u, u * u * u
    return [-h * u3 + 2 * h * u2 - h * u, (2 - h) * u3 + (h - 3) * u2 + 1,
            (h - 2) * u3 + (3 - 2 * h) * u2 + h * u, h * u3 - h * u2]


CUBICUBSPLINE = operator(_window_map("CUBICUBSPLINE", _ubspline))
CUBICUBSPLINE.__doc__ = "``CUBICUBSPLINE(domain)([q1, q2, q3, q4])``: a uniform cubic B-spline segment, MAPped."


def CUBICCARDINAL(domain, h=1):
    """``CUBICCARDINAL(domain, h)([q1, q2, q3, q4])``: a cardinal spline segment of tension h, MAPped."""
    return _window_map("CUBICCARDINAL", _cardinal)(domain, h)


@operator
def SPLINE(curve):
    """``SPLINE(segment)(points)``: the segments of every window of 4 points, as a STRUCT."""
    return Fun(lambda points: STRUCT([curve(points[i:i + 4]) for i in range(len(points) - 3)]), "SPLINE")


@operator
def JOINTS(curve):
    """``JOINTS(segment)(points)``: markers at the joints between SPLINE's segments."""
    def make(points):
        joints = []
        for i in range(len(points) - 3):
            joints += [v for v in curve(MK([0.0]))(points[i:i + 4]).vertices.tolist()]
        return POLYMARKER(2)(joints)

    return Fun(make, "JOINTS")


@operator
def RATIONALBSPLINE(degree):
    """``RATIONALBSPLINE(d)(knots)(points)``: a B-spline of homogeneous points, weights last."""
    def with_knots(knots):
        def with_points(points):
            spline = BSPLINE(degree)(knots)(points)

            def curve(point):
                ret = spline(point)
                return [x / ret[-1] for x in ret[:-1]]

            return Fun(curve, "RATIONALBSPLINE")
        return Fun(with_points, "RATIONALBSPLINE")
    return Fun(with_knots, "RATIONALBSPLINE")


def _sampled(name, make_map):
    def spline(degree, totpoints=80):
        def with_knots(knots):
            def with_points(points):
                lo, hi = float(min(knots)), float(max(knots))
                domain = QUOTE([(hi - lo) / (totpoints - 1)] * (totpoints - 1))
                if lo != 0:
                    domain = T(1)(lo)(domain)
                return MAP(make_map(degree)(knots)(points))(domain)
            return Fun(with_points, name)
        return Fun(with_knots, name)
    spline.__name__ = name
    spline.__doc__ = (f"``{name}(degree, samples=80)(knots)(points)``: the spline MAPped on its "
                      "knot range in samples − 1 segments.")
    return spline


NUBSPLINE = _sampled("NUBSPLINE", BSPLINE)
NURBSPLINE = _sampled("NURBSPLINE", RATIONALBSPLINE)


def _display(name, spline):
    def display(args, marker_size=0.1):
        degree, knots, points = _seq(args, name)
        knot_points = spline(degree, len(knots))(knots)(points).used_vertices().tolist()
        shown = [p[:-1] for p in points] if spline is NURBSPLINE else points
        curve = spline(degree)(knots)(points) if degree > 0 else POLYMARKER(3, marker_size)(shown)
        return STRUCT([curve, POLYMARKER(2, marker_size)(knot_points), POLYLINE(shown),
                       POLYMARKER(1, marker_size)(shown)])
    display.__name__ = name
    display.__doc__ = f"``{name}([degree, knots, points])``: the spline, its knots and its control polygon."
    return display


DISPLAYNUBSPLINE = _display("DISPLAYNUBSPLINE", NUBSPLINE)
DISPLAYNURBSPLINE = _display("DISPLAYNURBSPLINE", NURBSPLINE)


@operator
def ELLIPSE(axes):
    """``ELLIPSE([a, b])(n)``: the ellipse of semi-axes a, b as four rational quarter
    arcs of n segments each."""
    a, b = (float(x) for x in _seq(axes, "ELLIPSE"))

    def make(n):
        c = 0.5 * math.sqrt(2)
        quarter = MAP(RATIONALBEZIER([[a, 0, 1], [a * c, b * c, c], [0, b, 1]]))(INTERVALS(1.0)(n))
        half = STRUCT([quarter, S(2)(-1)(quarter)])
        return STRUCT([half, S(1)(-1)(half)])

    return Fun(make, f"ELLIPSE([{a:g}, {b:g}])")


@operator
def PLANE(points) -> list:
    """``PLANE([p0, p1, p2])``: ``[normal, p0, patch]``, the patch a rectangle about p0
    in the plane of the three points."""
    p0, p1, p2 = (np.asarray(p, dtype=np.float64) for p in _seq(points, "PLANE"))
    v1, v2 = p1 - p0, p2 - p0
    s1, s2 = float(np.linalg.norm(v1)), float(np.linalg.norm(v2))
    normal = np.cross(v1, v2)
    if np.linalg.norm(normal) == 0:
        raise PlasmError("PLANE: the three points are on one line and span no plane")
    normal = normal / np.linalg.norm(normal)
    axis = np.cross([0, 0, 1], normal)
    angle = float(np.arccos(np.clip(normal[2], -1, 1)))
    patch = T([1, 2])([-s1, -s2])(CUBOID([2 * s1, 2 * s2]))
    geometry = T([1, 2, 3])(p0.tolist())(ROTN([angle, axis.tolist()])(patch))
    return [normal.tolist(), p0.tolist(), geometry]
