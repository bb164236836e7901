"""More of PLaSM's functional core: lifting, repetition, filtering, sequence and
string helpers, and the scalar functions pyplasm takes from ``math``.

* ``RAISE(f)`` lifts a function of numbers to functions: ``RAISE(ADD)([f, g])`` is
  ``x ↦ f(x) + g(x)``, while ``RAISE(ADD)([1, 2])`` is 3;
* ``DIESIS(n)(x)`` (PLaSM's ``#``) repeats x n times, ``DOUBLE_DIESIS(n)(seq)``
  (``##``) repeats the items of a sequence;
* ``C(f)(a)(b) = f([a, b])`` curries a function of a pair.

Sequences are Python lists; indices count from 1 as everywhere in PLaSM.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from kinegraph import validate
from kinegraph.errors import PlasmError
from kinegraph.plasm.fl import COMP, CONS, Fun, _name, _seq, operator

__all__ = [
    "AC", "APPLY", "ARC", "AS", "ATAN2", "C", "CART", "CASE", "CEIL", "CHAR", "CHARSEQ",
    "CHOOSE", "COSH", "DIESIS", "DOUBLE_DIESIS", "FACT", "FILTER", "FLOOR", "LIFT", "MERGE",
    "MOD", "N", "NN", "ORD", "PASCALTRIANGLE", "PERMUTATIONS", "POWERSET", "PRINT",
    "PROGRESSIVESUM", "RAISE", "RANGE", "RTAIL", "SIGN", "SINH", "SPLIT_2PI", "STRING",
    "SUBSEQ", "TANH",
]


def _count(n, op: str) -> int:
    if isinstance(n, float) and n.is_integer():
        n = int(n)
    return validate.count(n, op, PlasmError)


# ------------------------------------------------------------------ higher order
@operator
def C(f):
    """Currying: ``C(f)(a)(b) = f([a, b])``."""
    return Fun(lambda a: Fun(lambda b: f([a, b]), f"C({_name(f)})({a!r:.20})"), f"C({_name(f)})")


@operator
def AS(f):
    """``AS(f)(args) = CONS(AA(f)(args))``: the functions f(a) for every a, constructed."""
    return Fun(lambda args: CONS([f(a) for a in _seq(args, "AS")]), f"AS({_name(f)})")


@operator
def AC(f):
    """``AC(f)(args) = COMP(AA(f)(args))``: the functions f(a) for every a, composed."""
    return Fun(lambda args: COMP([f(a) for a in _seq(args, "AC")]), f"AC({_name(f)})")


@operator
def APPLY(pair):
    """``APPLY([f, x]) = f(x)``."""
    f, x = _seq(pair, "APPLY")
    return f(x)


@operator
def FILTER(predicate):
    """``FILTER(p)(seq)``: the items of seq that satisfy p, in order."""
    return Fun(lambda seq: [x for x in _seq(seq, "FILTER") if predicate(x)], f"FILTER({_name(predicate)})")


@operator
def LIFT(f):
    """``LIFT(f)([g, h, …]) = f ~ [g, h, …]``: f applied to the values of the functions."""
    return Fun(lambda funs: COMP([f, CONS(_seq(funs, "LIFT"))]), f"LIFT({_name(f)})")


@operator
def RAISE(f):
    """``RAISE(f)(args)``: LIFT(f)(args) when args are all functions, else f(args)."""
    def apply(args):
        if isinstance(args, (list, tuple)) and args and all(callable(a) for a in args):
            return LIFT(f)(args)
        return f(args)

    return Fun(apply, f"RAISE({_name(f)})")


@operator
def CASE(pairs):
    """``CASE([[p1, f1], [p2, f2], …])(x)``: f_i(x) for the first p_i(x) that holds
    (None when none does, as in pyplasm)."""
    rules = [tuple(_seq(r, "CASE", "rule")) for r in _seq(pairs, "CASE")]

    def apply(x):
        for p, f in rules:
            if p(x):
                return f(x)
        return None

    return Fun(apply, "CASE")


@operator
def MERGE(f):
    """``MERGE(f)([a, b])``: merge two sorted sequences; ``f(x, y)`` true puts y first."""
    def merge(pair):
        a, b = (list(s) for s in _seq(pair, "MERGE"))
        out, i, j = [], 0, 0
        while i < len(a) and j < len(b):
            if f(a[i], b[j]):
                out.append(b[j])
                j += 1
            else:
                out.append(a[i])
                i += 1
        return out + a[i:] + b[j:]

    return Fun(merge, f"MERGE({_name(f)})")


# ------------------------------------------------------------------ repetition
def _repeat(name):
    def make(n):
        k = _count(n, name)
        return Fun(lambda x: [x] * k, f"{name}({k})")

    make.__name__ = name
    make.__doc__ = f"``{name}(n)(x) = [x, …, x]``: n copies of x (PLaSM's ``#``)."
    return operator(make)


def _repeat_items(name):
    def make(n):
        k = _count(n, name)
        return Fun(lambda seq: list(_seq(seq, name)) * k, f"{name}({k})")

    make.__name__ = name
    make.__doc__ = f"``{name}(n)(seq)``: the items of seq repeated n times (PLaSM's ``##``)."
    return operator(make)


DIESIS = _repeat("DIESIS")
N = _repeat("N")
DOUBLE_DIESIS = _repeat_items("DOUBLE_DIESIS")
NN = _repeat_items("NN")


# ------------------------------------------------------------------ sequences
RTAIL = Fun(lambda seq: list(_seq(seq, "RTAIL"))[:-1], "RTAIL")
"""All items but the last."""


@operator
def PROGRESSIVESUM(seq) -> list:
    """Running totals: ``PROGRESSIVESUM([1, 2, 3]) = [1, 3, 6]``."""
    return list(itertools.accumulate(_seq(seq, "PROGRESSIVESUM")))


@operator
def SUBSEQ(bounds):
    """``SUBSEQ([i, j])(seq)``: the items i … j (1-based, inclusive)."""
    i, j = _seq(bounds, "SUBSEQ")
    return Fun(lambda seq: list(_seq(seq, "SUBSEQ"))[int(i) - 1:int(j)], f"SUBSEQ([{i}, {j}])")


@operator
def RANGE(pair) -> list:
    """``RANGE([a, b])``: a, a±1, …, b, counting up or down."""
    a, b = _seq(pair, "RANGE")
    a, b = int(a), int(b)
    return list(range(a, b + 1)) if b >= a else list(range(a, b - 1, -1))


@operator
def PERMUTATIONS(seq) -> list:
    """Every ordering of the items, the first item varying slowest."""
    return [list(p) for p in itertools.permutations(_seq(seq, "PERMUTATIONS"))]


@operator
def CART(seqs) -> list:
    """Cartesian product of sequences: ``CART([[1, 2], [3]]) = [[1, 3], [2, 3]]``."""
    return [list(p) for p in itertools.product(*[_seq(s, "CART") for s in _seq(seqs, "CART")])]


@operator
def POWERSET(seq) -> list:
    """Every subset, largest first: ``POWERSET([1, 2]) = [[1, 2], [1], [2], []]``."""
    choices = [([x], []) for x in _seq(seq, "POWERSET")]
    return [[x for part in pick for x in part] for pick in itertools.product(*choices)]


@operator
def CHARSEQ(text) -> list:
    """The characters of a string."""
    return list(str(text))


@operator
def STRING(chars) -> str:
    """The string of a sequence of characters."""
    return "".join(_seq(chars, "STRING"))


CHAR = Fun(chr, "CHAR")
ORD = Fun(ord, "ORD")


@operator
def PRINT(value):
    """Print a value and return it (for tracing inside compositions)."""
    print(value)
    return value


# ------------------------------------------------------------------ numbers
SINH = Fun(np.sinh, "SINH")
COSH = Fun(np.cosh, "COSH")
TANH = Fun(np.tanh, "TANH")


def _rounding(fn, name):
    def apply(x):
        return int(fn(x)) if np.ndim(x) == 0 else fn(np.asarray(x, dtype=np.float64))
    return Fun(apply, name)


CEIL = _rounding(np.ceil, "CEIL")
FLOOR = _rounding(np.floor, "FLOOR")


@operator
def ATAN2(pair) -> float:
    """``ATAN2([x, y])``: the angle of the point (x, y) in radians (−π, π]."""
    x, y = _seq(pair, "ATAN2")
    return np.arctan2(y, x)


@operator
def MOD(pair) -> float:
    """``MOD([a, b])``: the remainder of a / b, as a float (sign of b)."""
    a, b = _seq(pair, "MOD")
    return float(a % b)


@operator
def SIGN(x) -> int:
    """+1 for x ≥ 0, −1 below."""
    return 1 if x >= 0 else -1


@operator
def FACT(n) -> int:
    """n! (1 for n ≤ 0)."""
    return math.factorial(int(n)) if n > 0 else 1


@operator
def CHOOSE(pair) -> float:
    """``CHOOSE([n, k])``: the binomial coefficient, as a float."""
    n, k = _seq(pair, "CHOOSE")
    return float(math.comb(int(n), int(k)))


@operator
def PASCALTRIANGLE(n) -> list:
    """Rows 0 … n of Pascal's triangle."""
    rows = [[1]]
    for _ in range(_count(n, "PASCALTRIANGLE") if n else 0):
        last = rows[-1]
        rows.append([1] + [last[i - 1] + last[i] for i in range(1, len(last))] + [1])
    return rows


@operator
def ARC(pair) -> float:
    """``ARC([degrees, cents])``: the angle in radians, π (degrees + cents) / 18000
    (pyplasm's formula)."""
    degrees, cents = _seq(pair, "ARC")
    return math.pi * (degrees + cents) / (100.0 * 180.0)


@operator
def SPLIT_2PI(n) -> list:
    """n equally spaced angles 0, 2π/n, … in [0, 2π)."""
    k = _count(n, "SPLIT_2PI")
    return [i * 2 * math.pi / k for i in range(k)]
