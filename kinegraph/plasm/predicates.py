"""PLaSM's predicates, comparisons and logic: the ``Is…`` type tests that typed
parameters use (``DEF f (a::IsReal) = …``), curried comparisons and Boolean folds.

Conventions follow pyplasm:

* the type tests take one value and answer True or False (never raise);
* ``LT(a)(b)`` asks ``b < a`` (the bound comes first, as in ``FILTER(LT(0))``),
  and ``ISLT([a, b])`` is ``LT(a)(b)``, so it too asks ``b < a``;
* ``AND``/``OR`` fold a sequence, ``NOT`` negates every item of one.

Numbers are Python or NumPy numbers, never ``bool``; sequences are lists or tuples.
``ISREAL`` accepts whole numbers too (PLaSM's reals include them; pyplasm tests
for ``float`` only, so ``ISREAL(1)`` is False there), and ``ISEVEN`` tests evenness
(pyplasm's answers True for odd numbers).
"""

from __future__ import annotations

from numbers import Complex, Integral, Real

import numpy as np

from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.scene.node import Node

__all__ = [
    "AND", "BIGGER", "BIGGEST", "EQ", "FALSE", "GE", "GT", "ISBOOL", "ISCHAR", "ISCOMPLEX",
    "ISEVEN", "ISFUN", "ISFUNVECT", "ISGE", "ISGT", "ISINT", "ISINTNEG", "ISINTPOS", "ISLE",
    "ISLONG", "ISLT", "ISMAT", "ISMATOF", "ISNAT", "ISNULL", "ISNUM", "ISNUMNEG", "ISNUMPOS",
    "ISODD", "ISPAIR", "ISPOINT", "ISPOINTSEQ", "ISPOL", "ISPOLDIM", "ISREAL", "ISREALNEG",
    "ISREALPOS", "ISREALVECT", "ISSEQ", "ISSEQOF", "ISSEQ_NOT_VOID", "ISSQRMAT", "ISSTRING",
    "ISVECT", "ISZERO", "IS_PLASM_POINT_2D", "LE", "LT", "NEQ", "NOT",
    "NUMBER_FROM_ZERO_TO_ONE_P", "OR", "SMALLER", "SMALLEST", "TRUE", "TT",
]

TRUE = True
FALSE = False


def _number(x) -> bool:
    return isinstance(x, Complex) and not isinstance(x, (bool, np.bool_))


def _real(x) -> bool:
    return isinstance(x, Real) and not isinstance(x, (bool, np.bool_))


def _int(x) -> bool:
    return isinstance(x, Integral) and not isinstance(x, (bool, np.bool_))


def _seq(x) -> bool:
    return isinstance(x, (list, tuple))


ISNUM = Fun(_number, "ISNUM")
ISNUMPOS = Fun(lambda x: _real(x) and x > 0, "ISNUMPOS")
ISNUMNEG = Fun(lambda x: _real(x) and x < 0, "ISNUMNEG")
NUMBER_FROM_ZERO_TO_ONE_P = Fun(lambda x: _real(x) and 0 <= x <= 1, "NUMBER_FROM_ZERO_TO_ONE_P")
ISREAL = Fun(_real, "ISREAL")
ISREALPOS = Fun(lambda x: _real(x) and x > 0, "ISREALPOS")
ISREALNEG = Fun(lambda x: _real(x) and x < 0, "ISREALNEG")
ISINT = Fun(_int, "ISINT")
ISLONG = Fun(_int, "ISLONG")
ISINTPOS = Fun(lambda x: _int(x) and x > 0, "ISINTPOS")
ISINTNEG = Fun(lambda x: _int(x) and x < 0, "ISINTNEG")
ISNAT = Fun(lambda x: _int(x) and x >= 0, "ISNAT")
ISEVEN = Fun(lambda x: _int(x) and x % 2 == 0, "ISEVEN")
ISODD = Fun(lambda x: _int(x) and x % 2 == 1, "ISODD")
ISZERO = Fun(lambda x: _number(x) and x == 0, "ISZERO")
ISCOMPLEX = Fun(lambda x: isinstance(x, complex), "ISCOMPLEX")
ISBOOL = Fun(lambda x: isinstance(x, (bool, np.bool_)), "ISBOOL")
ISFUN = Fun(callable, "ISFUN")
ISSEQ = Fun(_seq, "ISSEQ")
ISSEQ_NOT_VOID = Fun(lambda x: _seq(x) and len(x) >= 1, "ISSEQ_NOT_VOID")
ISNULL = Fun(lambda x: _seq(x) and len(x) == 0, "ISNULL")
ISPAIR = Fun(lambda x: _seq(x) and len(x) == 2, "ISPAIR")
IS_PLASM_POINT_2D = Fun(lambda x: _seq(x) and len(x) == 2, "IS_PLASM_POINT_2D")
ISCHAR = Fun(lambda x: isinstance(x, str) and len(x) == 1, "ISCHAR")
ISSTRING = Fun(lambda x: isinstance(x, str), "ISSTRING")
TT = Fun(lambda *_: True, "TT")
"""The predicate that always holds (PLaSM's ``TT``, a type that accepts anything)."""


@operator
def ISSEQOF(test):
    """``ISSEQOF(p)(x)``: x is a sequence whose every item satisfies p."""
    return Fun(lambda x: _seq(x) and all(test(item) for item in x), f"ISSEQOF({getattr(test, 'name', 'p')})")


def _is_pol(x) -> bool:
    return isinstance(x, (Hpc, Mesh, Node))


ISPOL = Fun(_is_pol, "ISPOL")
"""A geometric value: a polyhedral complex, a Mesh (boolean results) or a STRUCT."""


@operator
def ISPOLDIM(dims):
    """``ISPOLDIM([d, n])(pol)``: pol is a complex of dimension d in n coordinates."""
    d, n = dims

    def test(x):
        return isinstance(x, Hpc) and x.dim == d and x.rn == n

    return Fun(test, f"ISPOLDIM({list(dims)})")


def _real_vect(x) -> bool:
    return _seq(x) and all(_real(v) for v in x)


def _fun_vect(x) -> bool:
    return _seq(x) and all(callable(v) for v in x)


ISREALVECT = Fun(_real_vect, "ISREALVECT")
ISFUNVECT = Fun(_fun_vect, "ISFUNVECT")
ISVECT = Fun(lambda x: _real_vect(x) or _fun_vect(x), "ISVECT")
ISPOINT = Fun(lambda x: _real_vect(x) or _fun_vect(x), "ISPOINT")
ISPOINTSEQ = Fun(lambda x: _seq(x) and all(ISPOINT(p) for p in x) and len({len(p) for p in x}) <= 1,
                 "ISPOINTSEQ")


def _is_mat(x) -> bool:
    if not _seq(x) or not x:
        return False
    rows_ok = all(_real_vect(r) for r in x) or all(_fun_vect(r) for r in x)
    return rows_ok and len({len(r) for r in x}) == 1


ISMAT = Fun(_is_mat, "ISMAT")
ISSQRMAT = Fun(lambda x: _is_mat(x) and len(x) == len(x[0]), "ISSQRMAT")


@operator
def ISMATOF(test):
    """``ISMATOF(p)(m)``: m is a matrix whose every entry satisfies p."""
    return Fun(lambda m: _seq(m) and bool(m) and all(_seq(r) for r in m)
               and len({len(r) for r in m}) == 1 and all(test(v) for r in m for v in r), "ISMATOF")


# ------------------------------------------------------------------ comparisons
@operator
def EQ(values) -> bool:
    """``EQ([a, b, …])``: all items equal the first."""
    items = list(values)
    return all(_equal(x, items[0]) for x in items)


def _equal(a, b) -> bool:
    try:
        return bool(np.all(np.asarray(a) == np.asarray(b))) if not _seq(a) else a == b
    except (TypeError, ValueError):
        return a is b


@operator
def NEQ(values) -> bool:
    """``NEQ([a, b, …])``: not all items are equal."""
    return not EQ(values)


def _curried(name, test):
    def make(a):
        return Fun(lambda b: bool(test(b, a)), f"{name}({a!r})")

    make.__name__ = name
    make.__doc__ = f"``{name}(a)(b)`` tests ``b {name.lower()} a`` (the bound comes first)."
    return operator(make)


LT = _curried("LT", lambda b, a: b < a)
LE = _curried("LE", lambda b, a: b <= a)
GT = _curried("GT", lambda b, a: b > a)
GE = _curried("GE", lambda b, a: b >= a)
# pyplasm's ISLT([a, b]) is LT(a)(b): it asks b < a
ISLT = Fun(lambda ab: bool(ab[1] < ab[0]), "ISLT")
ISLE = Fun(lambda ab: bool(ab[1] <= ab[0]), "ISLE")
ISGT = Fun(lambda ab: bool(ab[1] > ab[0]), "ISGT")
ISGE = Fun(lambda ab: bool(ab[1] >= ab[0]), "ISGE")
BIGGER = Fun(lambda ab: ab[0] if ab[0] >= ab[1] else ab[1], "BIGGER")
SMALLER = Fun(lambda ab: ab[0] if ab[0] <= ab[1] else ab[1], "SMALLER")
BIGGEST = Fun(lambda seq: max(seq), "BIGGEST")
SMALLEST = Fun(lambda seq: min(seq), "SMALLEST")

# ------------------------------------------------------------------ logic
AND = Fun(lambda seq: all(seq), "AND")
"""``AND([p, q, …])``: every item is true."""
OR = Fun(lambda seq: any(seq), "OR")
"""``OR([p, q, …])``: some item is true."""
NOT = Fun(lambda seq: [not x for x in seq], "NOT")
"""``NOT([p, q, …]) = [not p, not q, …]`` (pyplasm's NOT maps over a sequence)."""
