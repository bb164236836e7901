"""More of PLaSM's affine operators and the constructions built on them: matrices
(MAT, in pyplasm's layout with the homogeneous coordinate first), rotation about an
axis (ROTN), shearing, mirrors, placements, sweeps, Minkowski sums, extrusions,
polar duals, Schlegel diagrams, and the xy-plane alignments (MXMY …).

Angles are in radians, lengths in scene units. ``TRANSLATE``, ``SCALE`` and
``ROTATE`` are pyplasm's long names of T, S and R.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.complexes import SPLITCELLS, UKPOLF
from kinegraph.plasm.fl import CONS, Fun, _seq, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.measure import MAX, MED, MIN
from kinegraph.plasm.polyhedra import MKVERSORK
from kinegraph.plasm.primitives import JOIN, MKPOL, QUOTE, UKPOL
from kinegraph.plasm.structure import STRUCT, Transform
from kinegraph.plasm.transforms import R, S, T
from kinegraph.plasm.values import as_hpc

__all__ = [
    "EAST", "EX", "EXTRUSION", "H", "LEX", "LOCATE", "LXMY", "MAT", "MINKOWSKI", "MIRROR", "MKVECTOR",
    "MXBY", "MXMY", "MXTY", "NORTH", "OFFSET", "POLAR", "ROTATE", "ROTN", "RXMY", "SCALE",
    "SCHLEGEL2D", "SCHLEGEL3D", "SEX", "SHEARING", "SOUTH", "SWEEP", "TRANSLATE", "WEST",
]

TRANSLATE, SCALE, ROTATE = T, S, R


@operator
def MAT(matrix):
    """``MAT(m)(pol)``: the affine map of the (n+1) × (n+1) homogeneous matrix m, whose
    first row and column are the homogeneous ones (``m[i][0]`` translates axis i)."""
    m = np.asarray(matrix, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or not 2 <= len(m) <= 4:
        raise PlasmError(f"MAT: {matrix!r:.80} must be a square matrix of 2–4 rows (n + 1 for n ≤ 3 axes)")
    n = len(m) - 1
    out = np.eye(4)
    out[:n, :n] = m[1:, 1:]
    out[:n, 3] = m[1:, 0]
    return Transform(out, n, "MAT")


@operator
def ROTN(args):
    """``ROTN([angle, axis])``: the rotation by angle about the 3D axis (right hand)."""
    angle, axis = _seq(args, "ROTN")
    n = np.asarray(axis, dtype=np.float64)
    length = np.linalg.norm(n)
    if length == 0 or (n[0] == 0 and n[1] == 0):
        return R([1, 2])(angle * (1 if length == 0 or n[2] > 0 else -1))
    x, y, z = n / length
    c, s = np.cos(angle), np.sin(angle)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)  # Rodrigues' formula
    return Transform(m, 3, "ROTN")


@operator
def SHEARING(i):
    """``SHEARING(i)([a…])(pol)``: every other axis j moves by a_j · x_i (the a's in
    axis order, skipping i)."""
    def with_values(values):
        v = [float(x) for x in (values if isinstance(values, (list, tuple)) else [values])]
        others = [j for j in range(1, len(v) + 2) if j != i]
        m = np.eye(4)
        for j, a in zip(others, v):
            if j > 3:
                raise PlasmError(f"SHEARING({i}): axis {j} is beyond kinegraph's 3")
            m[j - 1, i - 1] = a
        return Transform(m, max(others + [i]), f"H{i}")
    return Fun(with_values, f"SHEARING({i})")


H = SHEARING


@operator
def MIRROR(axis):
    """``MIRROR(d)(pol)``: pol together with its reflection in the plane x_d = 0."""
    return Fun(lambda pol: STRUCT([S(axis)(-1)(pol), pol]), f"MIRROR({axis})")


@operator
def LOCATE(args):
    """``LOCATE([pol, axes, [d1, d2, …]])``: copies of pol, each moved d_k further
    along the axes (the translations accumulate, as in a STRUCT)."""
    pol, axes, distances = _seq(args, "LOCATE")
    items = []
    for d in distances:
        items += [T(axes)(d), pol]
    return STRUCT(items)


# ------------------------------------------------------------------ sweeps
def _sheared_projection(hpc: Hpc, shifts: np.ndarray) -> Hpc:
    """hpc × [0, 1]^k, each new coordinate t_j moving the old ones by t_j · shifts[j],
    then projected back: the Minkowski sum with the segments."""
    out = hpc
    for v in shifts:
        prod = out * QUOTE([1.0])
        verts = prod.vertices[:, :-1] + prod.vertices[:, -1:] * v[None, :out.rn]
        _, cells, _ = UKPOL(prod)
        out = MKPOL([verts.tolist(), cells, [[1]]])
    return out


@operator
def SWEEP(vector):
    """``SWEEP(v)(pol)``: the region pol covers moving along the vector v."""
    def sweep(pol):
        hpc = as_hpc(pol, "SWEEP")
        v = np.zeros(max(hpc.rn, len(vector)))
        v[:len(vector)] = vector
        if hpc.rn < len(v):
            hpc = hpc.embedded(len(v) - hpc.rn)
        return _sheared_projection(hpc, v[None, :])
    return Fun(sweep, "SWEEP")


@operator
def MINKOWSKI(vectors):
    """``MINKOWSKI([v1, v2, …])(pol)``: pol swept along every vector (last first)."""
    def apply(pol):
        out = pol
        for v in reversed(list(vectors)):
            out = SWEEP(v)(out)
        return out
    return Fun(apply, "MINKOWSKI")


@operator
def OFFSET(deltas):
    """``OFFSET([dx, dy, …])(pol)``: pol swept by dx along x, dy along y, …"""
    def apply(pol):
        out = pol
        for i, d in enumerate(deltas):
            v = [0.0] * len(deltas)
            v[i] = float(d)
            out = SWEEP(v)(out)
        return out
    return Fun(apply, "OFFSET")


@operator
def EXTRUSION(angle):
    """``EXTRUSION(angle)(n)(pol)``: pol extruded n unit-height layers up a new axis,
    each layer turned by angle / n in the plane of pol's last two axes."""
    def with_height(height):
        n = int(height)

        def apply(pol):
            hpc = as_hpc(pol, "EXTRUSION")
            d = hpc.dim
            base = hpc.embedded(1) if hpc.rn == d else hpc
            step = T(d + 1)(1.0 / n)
            if angle != 0 and d >= 2:
                step = step @ R([d - 1, d])(angle / n)
            layers, current = [], base
            for _ in range(n):
                nxt = step(current)
                for c_now, c_next in zip(_cells(current), _cells(nxt)):
                    layers.append(JOIN([c_now, c_next]))
                current = nxt
            return Hpc.concatenate(layers, name="extrusion")
        return Fun(apply, f"EXTRUSION({angle})({n})")
    return Fun(with_height, f"EXTRUSION({angle})")


def _cells(hpc: Hpc):
    return SPLITCELLS(hpc)


@operator
def EX(bounds):
    """``EX([z1, z2])(pol)``: pol extruded from z1 to z2 along a new axis."""
    z1, z2 = (float(z) for z in _seq(bounds, "EX"))

    def apply(pol):
        d = as_hpc(pol, "EX").dim
        return T(d + 1)(z1)(S(d + 1)(z2 - z1)(EXTRUSION(0.0)(1)(pol)))
    return Fun(apply, f"EX([{z1:g}, {z2:g}])")


@operator
def LEX(bounds):
    """``LEX([z1, z2])(pol)``: a linear extrusion, sheared so the top is moved by
    z2 − z1 along the first axis."""
    z1, z2 = (float(z) for z in _seq(bounds, "LEX"))

    def apply(pol):
        d = as_hpc(pol, "LEX").dim
        out = EXTRUSION(0)(1)(pol)
        v = out.vertices.copy()
        v[:, 0] += (z2 - z1) * v[:, d]
        out = Hpc(v, out.groups, out.dim, "lex")
        return T(d + 1)(z1)(S(d + 1)(z2 - z1)(out))
    return Fun(apply, f"LEX([{z1:g}, {z2:g}])")


@operator
def SEX(bounds):
    """``SEX([a1, a2])(n)(pol)``: a screw extrusion of n layers turning from a1 to a2."""
    a1, a2 = (float(z) for z in _seq(bounds, "SEX"))

    def with_height(n):
        def apply(pol):
            d = as_hpc(pol, "SEX").dim
            out = S(d + 1)(a2 - a1)(EXTRUSION(a2 - a1)(n)(pol))
            return R([d, d - 1])(a1)(out)
        return Fun(apply, "SEX")
    return Fun(with_height, "SEX")


@operator
def POLAR(pol):
    """The polar dual: every facet plane h0 + h·x = 0 becomes the point h / −h0."""
    planes, cells, _ = UKPOLF(pol)
    points = []
    for p in planes:
        mod = -p[0] if abs(p[0]) >= 1e-6 else 1.0
        points.append([x / mod for x in p[1:]])
    return MKPOL([points, cells, [[1]]])


def _projected(name, project):
    def apply(pol):
        verts, cells, _ = UKPOL(pol)  # vertices moved, cells kept (and re-measured)
        return MKPOL([[project(v) for v in verts], cells, [[1]]])
    return Fun(apply, name)


@operator
def SCHLEGEL2D(d):
    """``SCHLEGEL2D(d)(pol)``: the central projection [d x / z, d y / z] of pol's vertices."""
    return _projected("SCHLEGEL2D", lambda p: [d * p[0] / p[2], d * p[1] / p[2]])


@operator
def SCHLEGEL3D(d):
    """``SCHLEGEL3D(d)(pol)``: the central projection [d x/w, d y/w, d z/w] of 4D vertices."""
    return _projected("SCHLEGEL3D", lambda p: [d * p[0] / p[3], d * p[1] / p[3], d * p[2] / p[3]])


# ------------------------------------------------------------------ xy alignments
NORTH = CONS([CONS([MAX(1), MAX(2)]), CONS([MIN(1), MIN(2)])])
SOUTH = CONS([CONS([MIN(1), MIN(2)]), CONS([MAX(1), MIN(2)])])
WEST = CONS([CONS([MIN(1), MAX(2)]), CONS([MIN(1), MIN(2)])])
EAST = CONS([CONS([MAX(1), MIN(2)]), CONS([MAX(1), MAX(2)])])


def _placing(name, fx, fy):
    def apply(pol):
        return STRUCT([T([1, 2])([-fx(1)(pol), -fy(2)(pol)]), pol])
    return Fun(apply, name)


MXMY = _placing("MXMY", MED, MED)
"""Move the middle of the xy bounding box to the origin."""
MXBY = _placing("MXBY", MED, MIN)
MXTY = _placing("MXTY", MED, MAX)
LXMY = _placing("LXMY", MIN, MED)
RXMY = _placing("RXMY", MAX, MED)


@operator
def MKVECTOR(p1):
    """``MKVECTOR(p1)(p2)``: an arrow (MKVERSORK) from p1 to p2."""
    def make(p2):
        a, b = np.asarray(p1, dtype=np.float64), np.asarray(p2, dtype=np.float64)
        u = b - a
        length = float(np.linalg.norm(u))
        if length == 0:
            raise PlasmError(f"MKVECTOR: the points {list(p1)} and {list(p2)} coincide; an arrow needs a length")
        alpha = float(np.arccos(np.clip(u[2] / length, -1, 1)))
        rotate = ROTN([alpha, np.cross([0, 0, 1], u).tolist()])
        return T([1, 2, 3])(a.tolist())(rotate(S([1, 2, 3])([length] * 3)(MKVERSORK)))
    return Fun(make, "MKVECTOR")
