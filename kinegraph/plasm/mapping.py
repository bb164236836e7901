"""MAP and the curved primitives PLaSM builds with it.

``MAP(f)(domain)`` splits the domain (usually a product of QUOTEs or INTERVALS) into
simplices and moves every vertex ``p`` to ``f(p)``; ``f`` takes a point ``[u, v, …]``
and returns its coordinates. ``f`` may be a list of coordinate functions (PLaSM's
``MAP:[f1, f2, f3]``, i.e. a CONS). It is first called once with the *coordinate
arrays* of all vertices (so FL functions, numpy expressions and BEZIER maps run
vectorized); a function that cannot take arrays is called vertex by vertex.

Angles are radians, lengths scene units. Surfaces are oriented so that their
normals point outwards (PLaSM leaves this to the domain's order; here the domain
order is chosen for it, and stated in each docstring).
"""

from __future__ import annotations

import numpy as np

from kinegraph import validate
from kinegraph.errors import KinegraphError, PlasmError
from kinegraph.plasm.cells import SIMPLEX, CellGroup
from kinegraph.plasm.fl import CONS, Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.primitives import INTERVALS, QUOTE
from kinegraph.plasm.values import as_hpc


def _as_coordinates(result, count: int):
    """A map's result on ``count`` vertices as a (count, m) array, or None."""
    if isinstance(result, np.ndarray) and result.ndim == 2 and result.shape[1] == count \
            and result.shape[0] != count:
        result = list(result)
    if not isinstance(result, (list, tuple)) or not len(result):
        return None
    columns = []
    for x in result:
        a = np.asarray(x, dtype=np.float64)
        if a.ndim == 0:
            a = np.full(count, float(a))
        if a.shape != (count,):
            return None
        columns.append(a)
    return np.stack(columns, axis=1)


def _evaluate(fn, vertices: np.ndarray) -> np.ndarray:
    count, d = vertices.shape
    columns = [vertices[:, j] for j in range(d)]
    try:
        with np.errstate(all="ignore"):
            coords = _as_coordinates(fn(columns), count)
    except Exception:  # noqa: BLE001 - not array-ready (or failing): go point by point,
        coords = None  # which works for scalar code and reports a failure with its point
    if coords is None:
        rows = []
        for k in range(count):
            point = [float(x) for x in vertices[k]]
            try:
                value = fn(point)
            except KinegraphError as exc:
                raise PlasmError(f"MAP: at the domain point {point}: {exc}") from None
            except Exception as exc:  # noqa: BLE001 - the user's function failed: say where
                raise PlasmError(f"MAP: the function failed at the domain point {point} "
                                 f"({type(exc).__name__}: {exc})") from None
            if isinstance(value, (int, float, np.number)):
                value = [value]
            try:
                rows.append(np.asarray(value, dtype=np.float64).reshape(-1))
            except (TypeError, ValueError):
                raise PlasmError(f"MAP: the function gave {value!r:.60} at the point {point}; "
                                 "it must return a list of coordinates") from None
        if len({len(r) for r in rows}) != 1:
            raise PlasmError("MAP: the function returns points of different dimensions at "
                             "different vertices; it must always return the same number of coordinates")
        coords = np.stack(rows)
    bad = np.flatnonzero(~np.isfinite(coords).all(axis=1))
    if bad.size:
        k = int(bad[0])
        raise PlasmError(f"MAP: the function gives {coords[k].tolist()} at the domain point "
                         f"{vertices[k].tolist()}, which is not finite; check it on the whole domain")
    if coords.shape[1] > 3:
        raise PlasmError(f"MAP: the function returns {coords.shape[1]} coordinates; kinegraph "
                         "geometry has at most 3")
    return coords


@operator
def MAP(fn) -> Fun:
    """``MAP(f)(domain)``: the domain's simplices with every vertex moved to ``f(p)``."""
    if isinstance(fn, (list, tuple)):
        fn = CONS(list(fn))
    if not callable(fn):
        raise PlasmError(f"MAP: {fn!r:.60} is not a function; give a function of a point or a "
                         "list of coordinate functions")

    def apply(domain):
        dom = as_hpc(domain, "MAP", "domain")
        if dom.cell_count == 0:
            raise PlasmError("MAP: the domain is empty (it has no cells); give a domain such as "
                             "INTERVALS(1)(10) * INTERVALS(1)(10)")
        simp = dom.simplicial()
        cells = simp.groups[0].cells
        coords = _evaluate(fn, simp.vertices)
        out = Hpc(coords, [CellGroup(SIMPLEX, cells)], dom.dim, "map")
        return out.welded().without_degenerate()

    return Fun(apply, f"MAP({getattr(fn, 'name', getattr(fn, '__name__', 'f'))})")


def _divisions(value, op: str, count: int) -> list[int]:
    items = [value] if isinstance(value, (int, np.integer)) and not isinstance(value, bool) else value
    if not isinstance(items, (list, tuple)) or not 1 <= len(items) <= count:
        raise PlasmError(f"{op}: the divisions {value!r} must be a whole number or a list of "
                         f"up to {count}")
    return [validate.count(n, f"{op}: division", PlasmError, low=1) for n in items]


def _positive(value, op: str, what: str) -> float:
    return validate.positive(value, f"{op}: the {what}", PlasmError, kind="length")


@operator
def CIRCLE(radius) -> Fun:
    """``CIRCLE(r)(n)`` or ``CIRCLE(r)([n, m])``: the disc of radius r (2D) as n
    sectors of m rings (angle first, then radius: counter-clockwise)."""
    r = _positive(radius, "CIRCLE", "radius")

    def make(divisions=32):
        n, *rest = _divisions(divisions, f"CIRCLE({r:g})", 2)
        m = rest[0] if rest else 1
        domain = INTERVALS(2 * np.pi)(n) * INTERVALS(r)(m)
        disc = MAP(lambda p: [p[1] * np.cos(p[0]), p[1] * np.sin(p[0])])(domain)
        return disc.renamed("circle")

    return Fun(make, f"CIRCLE({r:g})")


@operator
def CYLINDER(dims) -> Fun:
    """``CYLINDER([r, h])(n)``: the solid cylinder of radius r and height h standing
    on the xy plane, its base a disc of n sectors."""
    if not isinstance(dims, (list, tuple)) or len(dims) != 2:
        raise PlasmError(f"CYLINDER: expected [radius, height], got {dims!r:.60}")
    r = _positive(dims[0], "CYLINDER", "radius")
    h = _positive(dims[1], "CYLINDER", "height")

    def make(divisions=32):
        n = _divisions(divisions, "CYLINDER", 1)[0]
        return (CIRCLE(r)([n, 1]) * QUOTE([h])).renamed("cylinder")

    return Fun(make, f"CYLINDER([{r:g}, {h:g}])")


@operator
def SPHERE(radius) -> Fun:
    """``SPHERE(r)([n, m])``: the sphere surface of radius r about the origin, with n
    divisions of latitude and m of longitude (domain: longitude, then latitude)."""
    r = _positive(radius, "SPHERE", "radius")

    def make(divisions=(16, 32)):
        n, *rest = _divisions(divisions, f"SPHERE({r:g})", 2)
        m = rest[0] if rest else 2 * n
        longitude = INTERVALS(2 * np.pi)(m)
        latitude = QUOTE([np.pi / n] * n).transformed(_shift(-np.pi / 2), 1)
        surface = MAP(lambda p: [r * np.cos(p[1]) * np.cos(p[0]), r * np.cos(p[1]) * np.sin(p[0]),
                                 r * np.sin(p[1])])(longitude * latitude)
        return surface.renamed("sphere")

    return Fun(make, f"SPHERE({r:g})")


def _shift(dx: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 3] = dx
    return m


@operator
def TORUS(radii) -> Fun:
    """``TORUS([r1, r2])([n, m])``: the torus surface between inner radius r1 and outer
    radius r2 about the z axis (tube radius (r2 − r1)/2), n divisions of the tube and
    m around the axis."""
    if not isinstance(radii, (list, tuple)) or len(radii) != 2:
        raise PlasmError(f"TORUS: expected [inner radius, outer radius], got {radii!r:.60}")
    r1 = _positive(radii[0], "TORUS", "inner radius")
    r2 = _positive(radii[1], "TORUS", "outer radius")
    if r2 <= r1:
        raise PlasmError(f"TORUS([{r1:g}, {r2:g}]): the outer radius {r2:g} must exceed the "
                         f"inner radius {r1:g}; give [inner, outer], e.g. TORUS([{min(r1, r2):g}, "
                         f"{max(r1, r2) if r1 != r2 else 2 * r1:g}])")
    tube, centre = (r2 - r1) / 2, (r1 + r2) / 2

    def make(divisions=(12, 32)):
        n, *rest = _divisions(divisions, "TORUS", 2)
        m = rest[0] if rest else 2 * n
        domain = INTERVALS(2 * np.pi)(m) * INTERVALS(2 * np.pi)(n)
        surface = MAP(lambda p: [(centre + tube * np.cos(p[1])) * np.cos(p[0]),
                                 (centre + tube * np.cos(p[1])) * np.sin(p[0]),
                                 tube * np.sin(p[1])])(domain)
        return surface.renamed("torus")

    return Fun(make, f"TORUS([{r1:g}, {r2:g}])")


@operator
def TRUNCONE(dims) -> Fun:
    """``TRUNCONE([r1, r2, h])(n)``: the lateral surface of a truncated cone, radius r1
    at z = 0 and r2 at z = h, n sectors (the paper's TrunCone; domain: angle, then
    height, so the normals point outwards)."""
    if not isinstance(dims, (list, tuple)) or len(dims) != 3:
        raise PlasmError(f"TRUNCONE: expected [r1, r2, h], got {dims!r:.60}")
    try:
        r1, r2, h = (float(x) for x in dims)
    except (TypeError, ValueError):
        raise PlasmError(f"TRUNCONE: [r1, r2, h] = {dims!r} must be numbers") from None
    if r1 < 0 or r2 < 0 or (r1 == 0 and r2 == 0) or h == 0 or not np.isfinite([r1, r2, h]).all():
        raise PlasmError(f"TRUNCONE([{r1:g}, {r2:g}, {h:g}]): radii must be ≥ 0 (not both 0) and "
                         "the height non-zero")

    def make(divisions=32):
        n = _divisions(divisions, "TRUNCONE", 1)[0]
        domain = INTERVALS(2 * np.pi)(n) * QUOTE([1.0])

        def cone(p):
            radius = r1 + p[1] * (r2 - r1)
            return [radius * np.cos(p[0]), radius * np.sin(p[0]), p[1] * h]

        return MAP(cone)(domain).renamed("truncone")

    return Fun(make, f"TRUNCONE([{r1:g}, {r2:g}, {h:g}])")
