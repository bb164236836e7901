"""PLaSM's polymorphic arithmetic, vectors and matrices.

The four arithmetic operators act on whatever they are given, as in pyplasm:

* ``SUM``/``ADD`` — numbers add, vectors add componentwise, matrices entrywise,
  polyhedral complexes unite (``UNION``), functions add pointwise;
* ``DIFF`` — a number negates, numbers subtract from the first, vectors and matrices
  likewise, complexes are cut (``DIFFERENCE``);
* ``PROD`` — numbers multiply, two vectors give their inner product, complexes
  give their Cartesian product (``POWER``);
* ``POWER([a, b])`` — a to the power b for numbers, the product a × b for complexes.

Vectors are lists of numbers and matrices lists of rows; results are lists of
floats. ``VECTPROD`` is the 3D cross product.
"""

from __future__ import annotations

from functools import reduce

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm import primitives
from kinegraph.plasm.booleans import DIFFERENCE, UNION
from kinegraph.plasm.fl import SEL, Fun, _seq, operator
from kinegraph.plasm.predicates import ISNUM, ISPOL

__all__ = [
    "ADD", "CURVE2MAPVECT", "DIFF", "DIRPROJECT", "DIV", "IDNT", "INNERPROD", "INV", "MATDOTPROD",
    "MATHOM", "MEANPOINT", "MIXEDPROD", "ORTHO", "ORTHOPROJECT", "POWER", "PROD",
    "SCALARMATPROD", "SCALARVECTPROD", "SKEW", "SQR", "SUM", "TRACE", "UNITVECT", "VECT2DTOANGLE",
    "VECT2MAT", "VECTDIFF", "VECTNORM", "VECTPROD", "VECTSUM",
]


def _vector(v, op: str) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError):
        raise PlasmError(f"{op}: {v!r:.60} is not a vector (a list of numbers)") from None
    return a


def _items(args, op: str) -> list:
    items = _seq(args, op)
    if not items:
        raise PlasmError(f"{op}: the list is empty; give the values to combine")
    return items


def _is_vector(x) -> bool:
    return isinstance(x, (list, tuple)) and bool(x) and all(ISNUM(v) for v in x)


@operator
def VECTSUM(vectors) -> list:
    """Componentwise sum of vectors."""
    return [float(x) for x in sum(_vector(v, "VECTSUM") for v in _items(vectors, "VECTSUM"))]


@operator
def VECTDIFF(vectors) -> list:
    """The first vector minus the others, componentwise."""
    vs = [_vector(v, "VECTDIFF") for v in _items(vectors, "VECTDIFF")]
    return [float(x) for x in vs[0] - sum(vs[1:], np.zeros_like(vs[0]))]


@operator
def MEANPOINT(points) -> list:
    """The centroid of a list of points."""
    return [float(x) for x in _vector(_items(points, "MEANPOINT"), "MEANPOINT").mean(axis=0)]


def _entrywise(op, items):
    return np.asarray(reduce(op, [np.asarray(x, dtype=np.float64) for x in items])).tolist()


@operator
def SUM(args):
    """Polymorphic sum (see the module docstring)."""
    items = _items(args, "SUM")
    first = items[0]
    if ISPOL(first):
        return UNION(items)
    if all(callable(x) for x in items):
        return reduce(lambda f, g: f + g if isinstance(f, Fun) else Fun(f) + g, items)
    if ISNUM(first) or isinstance(first, np.ndarray):
        return reduce(np.add, items)
    if isinstance(first, (list, tuple)):
        return _entrywise(np.add, items)
    raise PlasmError(f"SUM: cannot add {first!r:.60}; give numbers, vectors, matrices, functions "
                     "or polyhedral complexes")


ADD = Fun(SUM.fn, "ADD")
ADD.__doc__ = SUM.__doc__


@operator
def DIFF(args):
    """Polymorphic difference (see the module docstring)."""
    if ISNUM(args):
        return -args
    items = _items(args, "DIFF")
    first = items[0]
    if ISPOL(first):
        return DIFFERENCE(items)
    if all(callable(x) for x in items):
        return reduce(lambda f, g: f - g if isinstance(f, Fun) else Fun(f) - g, items)
    if ISNUM(first) or isinstance(first, np.ndarray):
        return reduce(np.subtract, items)
    if isinstance(first, (list, tuple)):
        return _entrywise(np.subtract, items)
    raise PlasmError(f"DIFF: cannot subtract {first!r:.60}; give numbers, vectors, matrices, "
                     "functions or polyhedral complexes")


@operator
def PROD(args):
    """Polymorphic product (see the module docstring)."""
    if not isinstance(args, (list, tuple)) or not args or ISPOL(args[0]):
        return primitives.PROD(args)
    if all(ISNUM(x) for x in args):
        return reduce(lambda a, b: a * b, args)
    if len(args) == 2 and _is_vector(args[0]) and _is_vector(args[1]):
        return INNERPROD(args)
    if all(callable(x) for x in args):
        return reduce(lambda f, g: f * g if isinstance(f, Fun) else Fun(f) * g, args)
    raise PlasmError(f"PROD: cannot multiply {list(args)!r:.80}; give numbers, two vectors or "
                     "polyhedral complexes")


@operator
def POWER(args):
    """``POWER([a, b])``: a ** b for numbers, the Cartesian product for complexes."""
    items = _seq(args, "POWER")
    if len(items) != 2:
        raise PlasmError(f"POWER: expected a list of 2 arguments, got {len(items)}")
    a, b = items
    if ISNUM(a) and ISNUM(b):
        return float(np.power(float(a), float(b)))
    return primitives.PROD([a, b])


@operator
def DIV(args):
    """``DIV([a, b, …]) = a / b / …`` (float division)."""
    items = _items(args, "DIV")
    return reduce(lambda a, b: np.divide(a, b if isinstance(b, np.ndarray) else float(b)), items)


@operator
def SQR(x):
    """x · x (the inner product for a vector)."""
    if callable(x):
        return Fun(lambda *p: SQR(x(*p)), "SQR")
    return PROD([x, x])


@operator
def INNERPROD(pair) -> float:
    """``INNERPROD([u, v])``: the dot product."""
    u, v = (_vector(x, "INNERPROD") for x in _seq(pair, "INNERPROD"))
    return float(np.dot(u, v))


@operator
def VECTPROD(pair) -> list:
    """``VECTPROD([u, v])``: the cross product of two 3D vectors."""
    u, v = (_vector(x, "VECTPROD") for x in _seq(pair, "VECTPROD"))
    return [float(x) for x in np.cross(u, v)]


@operator
def VECTNORM(u) -> float:
    """The Euclidean length of a vector."""
    return float(np.linalg.norm(_vector(u, "VECTNORM")))


@operator
def UNITVECT(u) -> list:
    """The vector scaled to length 1."""
    a = _vector(u, "UNITVECT")
    n = np.linalg.norm(a)
    if n == 0:
        raise PlasmError(f"UNITVECT: {list(u)!r} has length 0 and no direction")
    return [float(x) for x in a / n]


@operator
def SCALARVECTPROD(pair) -> list:
    """``SCALARVECTPROD([s, v])`` (or ``[v, s]``): v scaled by s."""
    s, v = _seq(pair, "SCALARVECTPROD")
    if not isinstance(v, (list, tuple, np.ndarray)):
        s, v = v, s
    return [float(s * x) for x in v]


@operator
def MIXEDPROD(triple) -> float:
    """``MIXEDPROD([a, b, c]) = (a × b) · c``."""
    a, b, c = _seq(triple, "MIXEDPROD")
    return INNERPROD([VECTPROD([a, b]), c])


@operator
def DIRPROJECT(e):
    """``DIRPROJECT(e)(v)``: the projection of v on the direction of e."""
    unit = UNITVECT(e)
    return Fun(lambda v: SCALARVECTPROD([INNERPROD([unit, v]), unit]), "DIRPROJECT")


@operator
def ORTHOPROJECT(e):
    """``ORTHOPROJECT(e)(v)``: the component of v orthogonal to e."""
    along = DIRPROJECT(e)
    return Fun(lambda v: VECTDIFF([v, along(v)]), "ORTHOPROJECT")


# ------------------------------------------------------------------ matrices
def _matrix(m, op: str) -> np.ndarray:
    a = _vector(m, op)
    if a.ndim != 2:
        raise PlasmError(f"{op}: {m!r:.60} is not a matrix (a list of rows of equal length)")
    return a


@operator
def IDNT(n) -> list:
    """The n × n identity matrix."""
    return [[1 if r == c else 0 for c in range(int(n))] for r in range(int(n))]


@operator
def MATHOM(m) -> list:
    """The homogeneous matrix of m: a leading row and column of the identity
    (pyplasm's homogeneous coordinate comes first)."""
    rows = _seq(m, "MATHOM")
    return [[1] + [0] * len(rows)] + [[0] + list(r) for r in rows]


@operator
def INV(m) -> list:
    """The inverse of a square matrix."""
    a = _matrix(m, "INV")
    try:
        return np.linalg.inv(a).tolist()
    except np.linalg.LinAlgError:
        raise PlasmError(f"INV: the matrix {a.tolist()!r:.80} is singular and has no inverse") from None


@operator
def TRACE(m) -> float:
    """The sum of the diagonal."""
    return float(np.trace(_matrix(m, "TRACE")))


@operator
def SCALARMATPROD(pair) -> list:
    """``SCALARMATPROD([s, m])``: m with every entry times s."""
    s, m = _seq(pair, "SCALARMATPROD")
    return (float(s) * _matrix(m, "SCALARMATPROD")).tolist()


@operator
def MATDOTPROD(pair) -> float:
    """``MATDOTPROD([a, b])``: Σ a_ij b_ij."""
    a, b = (_matrix(x, "MATDOTPROD") for x in _seq(pair, "MATDOTPROD"))
    return float((a * b).sum())


@operator
def ORTHO(m) -> list:
    """The symmetric part (m + mᵀ) / 2."""
    a = _matrix(m, "ORTHO")
    return (0.5 * (a + a.T)).tolist()


@operator
def SKEW(m) -> list:
    """The skew-symmetric part (m − mᵀ) / 2."""
    a = _matrix(m, "SKEW")
    return (0.5 * (a - a.T)).tolist()


@operator
def VECT2MAT(v) -> list:
    """The diagonal matrix of a vector."""
    return np.diag(_vector(v, "VECT2MAT")).tolist()


@operator
def VECT2DTOANGLE(v) -> float:
    """The angle of a 2D vector from the x axis, in (−π, π] radians."""
    x, y = UNITVECT(v)
    return float(np.arccos(np.clip(x, -1, 1)) * (1 if y >= 0 else -1))


@operator
def CURVE2MAPVECT(curve) -> list:
    """The coordinate functions of a curve: ``[S1 ~ curve, S2 ~ curve, …]``."""
    d = len(curve([0.0]))
    return [SEL(i) @ curve for i in range(1, d + 1)]

