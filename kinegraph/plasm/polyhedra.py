"""PLaSM's ready-made shapes: regular polyhedra, polygons, cones, prisms, extrusions,
point sets, polylines, triangle strips and grids.

Each returns a polyhedral complex (or a STRUCT where pyplasm gives one, such as
POLYMARKER and RIF). Sizes are in scene units, angles in radians. The Platonic
solids are pyplasm's: HEXAHEDRON is the cube [−1/√3, 1/√3]³, TETRAHEDRON, the
DODECAHEDRON and the ICOSAHEDRON are inscribed in spheres about the origin; they
are one convex cell each here. OCTAHEDRON is the 3D cross-polytope (pyplasm's
OCTAHEDRON is ``CROSSPOLYTOPE(2)``, a square).
"""

from __future__ import annotations

import itertools
import math
from functools import reduce

import numpy as np

from kinegraph import validate
from kinegraph.errors import PlasmError
from kinegraph.plasm.attributes import COLOR
from kinegraph.plasm.fl import Fun, _seq, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.mapping import CYLINDER, MAP
from kinegraph.plasm.measure import TOP
from kinegraph.plasm.primitives import CUBOID, INTERVALS, JOIN, MKPOL, QUOTE
from kinegraph.plasm.structure import STRUCT
from kinegraph.plasm.transforms import T
from kinegraph.plasm.values import as_hpc, points_of

__all__ = [
    "CIRCLE_POINTS", "CIRCUMFERENCE", "CONE", "CONVEXHULL", "CROSSPOLYTOPE", "CUBE", "DODECAHEDRON",
    "EXTRUDE", "FINITECONE", "FRACTALSIMPLEX", "GRID", "HEXAHEDRON", "ICOSAHEDRON", "MESH", "MK",
    "MKVERSORK", "MULTEXTRUDE", "MY_CYLINDER", "NGON", "NU_GRID", "OCTAHEDRON", "PERMUTAHEDRON",
    "POLYLINE", "POLYMARKER", "POLYPOINT", "PRISM", "PYRAMID", "RIF", "RING", "SEGMENT",
    "SIMPLEXGRID", "STAR", "TETRAHEDRON", "TRIANGLEFAN", "TRIANGLESTRIPE", "TUBE",
]


def _points(points, op: str) -> list:
    pts = _seq(points, op, "list of points")
    if not pts:
        raise PlasmError(f"{op}: the list of points is empty")
    return [list(map(float, p)) for p in pts]


def _convex(points) -> Hpc:
    """One convex cell with the given vertices (no hull computed)."""
    return MKPOL([points, [list(range(1, len(points) + 1))], [[1]]])


@operator
def MK(point) -> Hpc:
    """The point as a 0-dimensional complex."""
    return MKPOL([[list(point)], [[1]], [[1]]])


@operator
def CONVEXHULL(points) -> Hpc:
    """The convex hull of the points: one convex cell."""
    return _convex(_points(points, "CONVEXHULL"))


@operator
def POLYPOINT(points) -> Hpc:
    """The points as a complex of 0-cells."""
    pts = _points(points, "POLYPOINT")
    return MKPOL([pts, [[k + 1] for k in range(len(pts))], [[1]]])


@operator
def POLYLINE(points) -> Hpc:
    """Consecutive segments through the points."""
    pts = _points(points, "POLYLINE")
    return MKPOL([pts, [[k + 1, k + 2] for k in range(len(pts) - 1)], [[1]]])


@operator
def TRIANGLESTRIPE(points) -> Hpc:
    """A strip of triangles on consecutive triples, alternately oriented."""
    pts = _points(points, "TRIANGLESTRIPE")
    cells = [[i + 1, i + 2, i + 3] if i % 2 == 0 else [i + 2, i + 1, i + 3] for i in range(len(pts) - 2)]
    return MKPOL([pts, cells, [[1]]])


@operator
def TRIANGLEFAN(points) -> Hpc:
    """A fan of triangles from the first point."""
    pts = _points(points, "TRIANGLEFAN")
    return MKPOL([pts, [[1, i, i + 1] for i in range(2, len(pts))], [[1]]])


GRID = Fun(QUOTE.fn, "GRID")
GRID.__doc__ = "pyplasm's name for QUOTE: consecutive segments, negative numbers are gaps."


@operator
def MESH(sizes) -> Hpc:
    """``MESH([[a1, a2, …], [b1, …], …])``: the product of the QUOTEs of each list."""
    return reduce(lambda a, b: a * b, [QUOTE(s) for s in _seq(sizes, "MESH")])


@operator
def NU_GRID(data) -> Hpc:
    """The product of the polylines through each list of points (a non-uniform grid)."""
    return reduce(lambda a, b: a * b, [POLYLINE(p) for p in _seq(data, "NU_GRID")])


@operator
def SIMPLEXGRID(size):
    """``SIMPLEXGRID([a, b, …])([n, m, …])``: the box a × b × … cut into n × m × …
    cubes, each split into simplices."""
    lengths = [float(x) for x in _seq(size, "SIMPLEXGRID")]

    def make(shape):
        steps = [validate.count(n, "SIMPLEXGRID: steps", PlasmError, low=1) for n in _seq(shape, "SIMPLEXGRID")]
        if len(steps) != len(lengths):
            raise PlasmError(f"SIMPLEXGRID({lengths}): {len(steps)} step counts for {len(lengths)} sizes")
        grid = reduce(lambda a, b: a * b, [QUOTE([a / n] * n) for a, n in zip(lengths, steps)])
        return grid.simplicial().renamed("simplexgrid")

    return Fun(make, f"SIMPLEXGRID({lengths})")


# ------------------------------------------------------------------ polygons
def CIRCLE_POINTS(radius, n) -> list:
    """n points on the circle of the radius, from angle 0 counter-clockwise."""
    return [[radius * math.cos(i * 2 * math.pi / n), radius * math.sin(i * 2 * math.pi / n)]
            for i in range(int(n))]


@operator
def CIRCUMFERENCE(radius):
    """``CIRCUMFERENCE(r)(n)``: the circle of radius r as a closed polyline of n segments."""
    def make(n):
        return MAP(lambda p: [radius * np.cos(p[0]), radius * np.sin(p[0])])(INTERVALS(2 * math.pi)(n))
    return Fun(make, f"CIRCUMFERENCE({radius})")


@operator
def NGON(n) -> Hpc:
    """The boundary of the regular n-gon inscribed in the unit circle."""
    return CIRCUMFERENCE(1)(n)


@operator
def RING(radii):
    """``RING([r1, r2])([n, m])``: the annulus between radii r1 < r2, n sectors of m rings."""
    r1, r2 = (float(r) for r in _seq(radii, "RING"))

    def make(divisions):
        n, m = _seq(divisions, f"RING([{r1:g}, {r2:g}])", "divisions [n, m]")
        domain = T(2)(r1)(INTERVALS(2 * math.pi)(n) * INTERVALS(r2 - r1)(m))
        return MAP(lambda p: [p[1] * np.cos(p[0]), p[1] * np.sin(p[0])])(domain).renamed("ring")

    return Fun(make, f"RING([{r1:g}, {r2:g}])")


@operator
def TUBE(dims):
    """``TUBE([r1, r2, h])(n)``: a pipe of inner radius r1, outer r2 and height h."""
    r1, r2, h = (float(x) for x in _seq(dims, "TUBE"))
    return Fun(lambda n: (RING([r1, r2])([n, 1]) * QUOTE([h])).renamed("tube"), "TUBE")


@operator
def MY_CYLINDER(dims):
    """``MY_CYLINDER([r, h])(n)``: the prism on a regular n-gon of radius r, height h
    (one cell; CYLINDER is the same solid cut into sectors)."""
    r, h = (float(x) for x in _seq(dims, "MY_CYLINDER"))
    return Fun(lambda n: (_convex(CIRCLE_POINTS(r, n)) * QUOTE([h])).renamed("cylinder"), "MY_CYLINDER")


@operator
def STAR(n) -> Hpc:
    """A star of n points: a fan of triangles between radii 1 and 2.5."""
    inner = [[math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)] for k in range(1, n + 1)]
    outer = [[2.5 * math.cos(2 * math.pi * k / n + math.pi / n), 2.5 * math.sin(2 * math.pi * k / n + math.pi / n)]
             for k in range(1, n + 1)]
    return TRIANGLEFAN([p for pair in zip(inner, outer) for p in pair])


# ------------------------------------------------------------------ cones, prisms
@operator
def CONE(dims):
    """``CONE([r, h])(n)``: the solid cone on a disc of radius r (n sectors), apex at z = h."""
    r, h = (float(x) for x in _seq(dims, "CONE"))

    def make(n):
        base = [p + [0.0] for p in CIRCLE_POINTS(r, validate.count(n, "CONE: sectors", PlasmError, low=3))]
        return _convex(base + [[0.0, 0.0, h]]).renamed("cone")  # JOIN's hull, known in advance

    return Fun(make, f"CONE([{r:g}, {h:g}])")


@operator
def FINITECONE(pol) -> Hpc:
    """The cone of a complex from the origin: JOIN with the origin."""
    hpc = as_hpc(pol, "FINITECONE")
    return JOIN([hpc, MK([0.0] * hpc.rn)])


@operator
def PYRAMID(height):
    """``PYRAMID(h)(pol)``: JOIN of pol with the point above its vertices' centroid at height h."""
    def make(pol):
        centre = points_of(pol, "PYRAMID").mean(axis=0).tolist()
        return JOIN([MK(centre + [float(height)]), pol])
    return Fun(make, f"PYRAMID({height})")


@operator
def PRISM(height):
    """``PRISM(h)(pol)``: pol × [0, h]."""
    return Fun(lambda pol: as_hpc(pol, "PRISM") * QUOTE([height]), f"PRISM({height})")


@operator
def EXTRUDE(args) -> Hpc:
    """``EXTRUDE([n, pol, h])``: pol × [0, h] (n is ignored, as in pyplasm)."""
    _, pol, h = _seq(args, "EXTRUDE")
    return as_hpc(pol, "EXTRUDE") * QUOTE([h])


@operator
def MULTEXTRUDE(pol):
    """``MULTEXTRUDE(pol)(h)``: pol × [0, h]."""
    return Fun(lambda h: as_hpc(pol, "MULTEXTRUDE") * QUOTE([h]), "MULTEXTRUDE")


# ------------------------------------------------------------------ polytopes
@operator
def CUBE(side) -> Hpc:
    """The cube [0, side]³."""
    return CUBOID([side, side, side])


@operator
def CROSSPOLYTOPE(d) -> Hpc:
    """The convex hull of ±e_i, i = 1 … d."""
    d = validate.count(d, "CROSSPOLYTOPE: dimension", PlasmError, low=1)
    points = []
    for i in range(d):
        for sign in (1.0, -1.0):
            p = [0.0] * d
            p[i] = sign
            points.append(p)
    return _convex(points)


@operator
def PERMUTAHEDRON(d) -> Hpc:
    """The d-dimensional permutahedron: the hull of the permutations of 1 … d+1,
    centred, turned into the first d coordinates and projected there."""
    d = validate.count(d, "PERMUTAHEDRON: dimension", PlasmError, low=1)
    if d > 3:
        raise PlasmError(f"PERMUTAHEDRON({d}): kinegraph geometry has at most 3 dimensions")
    v = np.array(list(itertools.permutations(range(1, d + 2))), dtype=np.float64)
    v -= v.mean(axis=0)
    for i in range(d):  # R([i+1, d+1])(π/4), axis i towards axis d+1
        c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
        xi, xd = v[:, i].copy(), v[:, d].copy()
        v[:, i], v[:, d] = c * xi - s * xd, s * xi + c * xd
    return _convex(v[:, :d].tolist())


def _tetrahedron() -> Hpc:
    base = [[math.cos(2 * math.pi * k / 3), math.sin(2 * math.pi * k / 3), -1.0 / 3.0] for k in range(3)]
    return _convex(base + [[0.0, 0.0, 1.0]])


def _dodecahedron() -> Hpc:
    g = 0.5 * (math.sqrt(5.0) - 1)  # 1/φ; the cube's corners and three golden ridges
    a = 1.0 / math.sqrt(3.0)
    points = [[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            points += [[0, s1 * g, s2 * (1 + g)], [s1 * g, s2 * (1 + g), 0], [s2 * (1 + g), 0, s1 * g]]
    return _convex((np.array(points, dtype=np.float64) * a).tolist())


def _icosahedron() -> Hpc:
    g = 0.5 * (math.sqrt(5) - 1)  # three golden rectangles, scaled as pyplasm does
    b = 2.0 / math.sqrt(5 * math.sqrt(5))
    points = []
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            points += [[s1 * g, s2, 0], [0, s1 * g, s2], [s2, 0, s1 * g]]
    return _convex((np.array(points, dtype=np.float64) * b).tolist())


HEXAHEDRON = T([1, 2, 3])([-1 / math.sqrt(3)] * 3)(CUBE(2 / math.sqrt(3))).renamed("hexahedron")
TETRAHEDRON = _tetrahedron().renamed("tetrahedron")
OCTAHEDRON = CROSSPOLYTOPE(3).renamed("octahedron")
DODECAHEDRON = _dodecahedron().renamed("dodecahedron")
ICOSAHEDRON = _icosahedron().renamed("icosahedron")


@operator
def FRACTALSIMPLEX(d):
    """``FRACTALSIMPLEX(d)(n)``: the d-simplex split n times into the d+1 half-size
    simplices at its corners (a Sierpiński simplex), as one complex."""
    d = validate.count(d, "FRACTALSIMPLEX: dimension", PlasmError, low=1)

    def make(n):
        simplices = [np.vstack([np.zeros(d), np.eye(d)])]
        for _ in range(validate.count(n, "FRACTALSIMPLEX: levels", PlasmError)):
            simplices = [0.5 * (s + s[i]) for s in simplices for i in range(d + 1)]
        points = np.concatenate(simplices).tolist()
        cells = [list(range(k * (d + 1) + 1, (k + 1) * (d + 1) + 1)) for k in range(len(simplices))]
        return MKPOL([points, cells, [[1]]])

    return Fun(make, f"FRACTALSIMPLEX({d})")


# ------------------------------------------------------------------ markers
@operator
def SEGMENT(fraction):
    """``SEGMENT(s)([a, b])``: the segment from a to a + s (b − a)."""
    def make(pair):
        a, b = (np.asarray(p, dtype=np.float64) for p in _seq(pair, "SEGMENT"))
        return POLYLINE([a.tolist(), (a + (b - a) * fraction).tolist()])
    return Fun(make, f"SEGMENT({fraction})")


def _marker(kind: int, size: float):
    a, b = size, -size
    diamond = MKPOL([[[a, 0], [0, a], [b, 0], [0, b]], [[1, 2], [2, 3], [3, 4], [4, 1]], [[1]]])
    cross = MKPOL([[[a, a], [b, a], [b, b], [a, b]], [[1, 3], [2, 4]], [[1]]])
    square = MKPOL([[[a, a], [b, a], [b, b], [a, b]], [[1, 2], [2, 3], [3, 4], [4, 1]], [[1]]])
    return [diamond, cross, square, STRUCT([diamond, cross]), STRUCT([diamond, square]),
            STRUCT([cross, square])][kind % 6]


def POLYMARKER(kind, marker_size=0.1):
    """``POLYMARKER(kind)(points)``: a small 2D marker (0 diamond, 1 cross, 2 square,
    3–5 their pairs) of half-size ``marker_size`` at every point."""
    marker = _marker(int(kind), float(marker_size))

    def make(points):
        pts = _points(points, "POLYMARKER")
        axes = list(range(1, len(pts[0]) + 1))
        return STRUCT([T(axes)(p)(marker) for p in pts])

    return Fun(make, f"POLYMARKER({kind})")


@operator
def RIF(size):
    """A reference frame: thin red, green and blue bars of the given length along x, y, z."""
    thin = 0.01 * size
    return STRUCT([COLOR([1, 0, 0])(CUBOID([size, thin, thin])),
                   COLOR([0, 1, 0])(CUBOID([thin, size, thin])),
                   COLOR([0, 0, 1])(CUBOID([thin, thin, size]))])


MKVERSORK = TOP([CYLINDER([1.0 / 100.0, 7.0 / 8.0])(6), CONE([1.0 / 16.0, 1.0 / 8])(8)])
"""A unit arrow along z: a thin cylinder topped by a cone (used by MKVECTOR)."""
