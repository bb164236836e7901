"""FL combinators: PLaSM's functional core (Backus's FL) as Python functions.

PLaSM programs are functions built from other functions. Here every combinator
returns a :class:`Fun`, a small wrapper around a Python callable that adds

* composition: PLaSM's ``f ~ g`` is written ``f @ g`` (``@`` reads as ∘: apply ``g``
  first, then ``f``); ``COMP([f, g, h])`` is ``f @ g @ h``. Python gives ``@`` the
  precedence of ``*`` while PLaSM's ``~`` binds tighter, so PLaSM's ``x * cos~s2``
  is ``x * (COS @ S2)``;
* PLaSM's lifted arithmetic: ``(f + g)(x) = f(x) + g(x)``, numbers standing for
  constant functions, so ``K(r1) + S1 * (K(r2) - K(r1))`` is a function, as in the
  paper's ``TrunCone``.

Sequences are Python lists (or tuples); PLaSM's selectors are 1-based, ``S1`` is the
first element. ``#`` of the paper's ``(Q ~ #:n):(a/n)`` is :func:`REPEAT` (n copies),
and PLaSM's ``0..n`` is :func:`FROMTO`. Functions applied to *points* work both on a
point (a list of numbers) and on a list of coordinate arrays, which is how ``MAP``
evaluates them on every vertex at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import reduce

import numpy as np

from kinegraph import validate
from kinegraph.errors import PlasmError


class Fun:
    """A PLaSM function value: callable, composable with ``@``, with lifted arithmetic."""

    def __init__(self, fn: Callable, name: str | None = None):
        if not callable(fn):
            raise PlasmError(f"Fun: {fn!r} is not a function; expected something callable")
        self.fn = fn
        self.name = name or getattr(fn, "__name__", "fun")

    def __call__(self, *args, **kwargs):
        return self.fn(*args, **kwargs)

    def __repr__(self) -> str:
        return f"<PLaSM function {self.name}>"

    # composition: (f @ g)(x) = f(g(x)), PLaSM's f ~ g
    def __matmul__(self, other):
        if not callable(other):
            return NotImplemented
        return COMP([self, other])

    def __rmatmul__(self, other):
        if not callable(other):
            return NotImplemented
        return COMP([other, self])

    # lifted arithmetic: numbers are constant functions
    def _lift(self, other, op, symbol, reverse=False):
        if isinstance(other, (int, float, np.number)):
            other = K(other)
        elif not callable(other) or isinstance(other, type):
            return NotImplemented
        f, g = (other, self) if reverse else (self, other)
        return Fun(lambda *x: op(f(*x), g(*x)), f"({_name(f)} {symbol} {_name(g)})")

    def __add__(self, other):
        return self._lift(other, np.add, "+")

    def __radd__(self, other):
        return self._lift(other, np.add, "+", True)

    def __sub__(self, other):
        return self._lift(other, np.subtract, "-")

    def __rsub__(self, other):
        return self._lift(other, np.subtract, "-", True)

    def __mul__(self, other):
        return self._lift(other, np.multiply, "*")

    def __rmul__(self, other):
        return self._lift(other, np.multiply, "*", True)

    def __truediv__(self, other):
        return self._lift(other, np.divide, "/")

    def __rtruediv__(self, other):
        return self._lift(other, np.divide, "/", True)

    def __pow__(self, other):
        return self._lift(other, np.power, "**")

    def __neg__(self):
        return Fun(lambda *x: np.negative(self(*x)), f"-{self.name}")


def operator(fn: Callable) -> Fun:
    """Decorator: a PLaSM operator as a :class:`Fun` (composable with ``@``) that
    keeps the function's name and docstring."""
    f = Fun(fn, fn.__name__)
    f.__doc__ = fn.__doc__
    f.__wrapped__ = fn
    return f


def _name(f) -> str:
    return getattr(f, "name", getattr(f, "__name__", repr(f)))


def _seq(value, op: str, what: str = "argument") -> list:
    """``value`` as a list, or a PlasmError naming the operator."""
    if isinstance(value, np.ndarray):
        return list(value)
    if not isinstance(value, (list, tuple)):
        raise PlasmError(f"{op}: the {what} is {value!r}, a {type(value).__name__}; "
                         "expected a sequence (a list)")
    return list(value)


def _pair(value, op: str) -> tuple:
    items = _seq(value, op)
    if len(items) != 2:
        raise PlasmError(f"{op}: expected a pair [a, b], got {len(items)} element(s): {value!r}")
    return items[0], items[1]


def _fun(f, op: str) -> Callable:
    if not callable(f):
        raise PlasmError(f"{op}: {f!r} is not a function; expected a callable")
    return f


# ------------------------------------------------------------------ combinators
def COMP(functions: Sequence[Callable]) -> Fun:
    """Composition: ``COMP([f, g, h])(x) = f(g(h(x)))`` (PLaSM's ``f ~ g ~ h``)."""
    fs = [_fun(f, "COMP") for f in _seq(functions, "COMP", "list of functions")]
    if not fs:
        raise PlasmError("COMP: the list of functions is empty; give at least one")
    if len(fs) > 1 and all(hasattr(f, "matrix") and isinstance(f, Fun) for f in fs):
        return reduce(lambda f, g: f @ g, fs)  # transforms compose into one transform

    def composed(*x):
        value = fs[-1](*x)
        for f in reversed(fs[:-1]):
            value = f(value)
        return value

    return Fun(composed, " ~ ".join(_name(f) for f in fs))


def AA(f: Callable) -> Fun:
    """Apply to all: ``AA(f)([x1, …, xn]) = [f(x1), …, f(xn)]``."""
    _fun(f, "AA")
    return Fun(lambda seq: [f(x) for x in _seq(seq, "AA")], f"AA({_name(f)})")


def CONS(functions: Sequence[Callable]) -> Fun:
    """Construction: ``CONS([f, g])(x) = [f(x), g(x)]`` (PLaSM's ``[f, g]``)."""
    fs = [_fun(f, "CONS") for f in _seq(functions, "CONS", "list of functions")]
    return Fun(lambda *x: [f(*x) for f in fs], "[" + ", ".join(_name(f) for f in fs) + "]")


def K(value) -> Fun:
    """The constant function: ``K(c)(x) = c`` for every x."""
    return Fun(lambda *_: value, f"K({value!r})")


ID = Fun(lambda x: x, "ID")
"""The identity function."""


def _distl(arg):
    x, seq = _pair(arg, "DISTL")
    return [[x, s] for s in _seq(seq, "DISTL", "second element")]


def _distr(arg):
    seq, x = _pair(arg, "DISTR")
    return [[s, x] for s in _seq(seq, "DISTR", "first element")]


DISTL = Fun(_distl, "DISTL")
"""Distribute from the left: ``DISTL([x, [a, b]]) = [[x, a], [x, b]]``."""
DISTR = Fun(_distr, "DISTR")
"""Distribute from the right: ``DISTR([[a, b], x]) = [[a, x], [b, x]]``."""


def _trans(arg):
    rows = [_seq(r, "TRANS", f"row {k + 1}") for k, r in enumerate(_seq(arg, "TRANS"))]
    if not rows:
        return []
    lengths = {len(r) for r in rows}
    if len(lengths) != 1:
        raise PlasmError(f"TRANS: the sequences have different lengths {[len(r) for r in rows]}; "
                         "transposition needs sequences of equal length")
    return [list(col) for col in zip(*rows)]


TRANS = Fun(_trans, "TRANS")
"""Transpose: ``TRANS([[1, 2], [3, 4]]) = [[1, 3], [2, 4]]``."""


def _cat(arg):
    out: list = []
    for k, s in enumerate(_seq(arg, "CAT")):
        out.extend(_seq(s, "CAT", f"element {k + 1}"))
    return out


CAT = Fun(_cat, "CAT")
"""Concatenate: ``CAT([[1, 2], [3]]) = [1, 2, 3]``."""


def _xcat(arg):
    out: list = []
    for s in _seq(arg, "XCAT"):
        out.extend(list(s) if isinstance(s, (list, tuple, np.ndarray)) else [s])
    return out


XCAT = Fun(_xcat, "XCAT")
"""The paper's ``XCAT = CAT ~ AA:(IF:<IsSeq, ID, LIST>)``: concatenate, numbers
counting as one-element sequences: ``XCAT([0, [1, 2]]) = [0, 1, 2]``."""


def _nonempty(seq, op):
    items = _seq(seq, op)
    if not items:
        raise PlasmError(f"{op}: the sequence is empty; it needs at least one element")
    return items


def INSR(f: Callable) -> Fun:
    """Insert right: ``INSR(f)([a, b, c]) = f([a, f([b, c])])``."""
    _fun(f, "INSR")

    def insr(seq):
        items = _nonempty(seq, "INSR")
        return reduce(lambda acc, x: f([x, acc]), reversed(items[:-1]), items[-1])

    return Fun(insr, f"INSR({_name(f)})")


def INSL(f: Callable) -> Fun:
    """Insert left: ``INSL(f)([a, b, c]) = f([f([a, b]), c])``."""
    _fun(f, "INSL")
    return Fun(lambda seq: reduce(lambda acc, x: f([acc, x]), _nonempty(seq, "INSL")),
               f"INSL({_name(f)})")


def TREE(f: Callable) -> Fun:
    """Balanced insertion: ``TREE(f)([a, b, c, d]) = f([f([a, b]), f([c, d])])``
    (the paper's ``RMAX = TREE:greater``)."""
    _fun(f, "TREE")

    def tree(seq):
        items = _nonempty(seq, "TREE")
        while len(items) > 1:
            paired = [f([items[k], items[k + 1]]) for k in range(0, len(items) - 1, 2)]
            items = paired + ([items[-1]] if len(items) % 2 else [])
        return items[0]

    return Fun(tree, f"TREE({_name(f)})")


LEN = Fun(lambda seq: len(_seq(seq, "LEN")), "LEN")
"""Number of elements of a sequence."""
REVERSE = Fun(lambda seq: _seq(seq, "REVERSE")[::-1], "REVERSE")
"""The sequence in reverse order."""
TAIL = Fun(lambda seq: _nonempty(seq, "TAIL")[1:], "TAIL")
"""All but the first element."""
FIRST = Fun(lambda seq: _nonempty(seq, "FIRST")[0], "FIRST")
"""The first element."""
LAST = Fun(lambda seq: _nonempty(seq, "LAST")[-1], "LAST")
"""The last element."""
LIST = Fun(lambda x: [x], "LIST")
"""``LIST(x) = [x]``."""


def _al(arg):
    x, seq = _pair(arg, "AL")
    return [x] + _seq(seq, "AL", "second element")


def _ar(arg):
    seq, x = _pair(arg, "AR")
    return _seq(seq, "AR", "first element") + [x]


AL = Fun(_al, "AL")
"""Append left: ``AL([x, [a, b]]) = [x, a, b]``."""
AR = Fun(_ar, "AR")
"""Append right: ``AR([[a, b], x]) = [a, b, x]``."""


def SEL(i: int) -> Fun:
    """Selector: ``SEL(i)(seq)`` is the i-th element, counting from 1."""
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or i < 1:
        raise PlasmError(f"SEL: index {i!r} is not valid; selectors count from 1 (S1 is the first)")
    i = int(i)

    def select(seq):
        if isinstance(seq, (list, tuple, np.ndarray)):
            if len(seq) < i:
                raise PlasmError(f"S{i}: the argument has only {len(seq)} element(s); "
                                 f"S{i} needs at least {i}")
            return seq[i - 1]
        raise PlasmError(f"S{i}: the argument {seq!r} is not a sequence; selectors pick "
                         "elements of a list (a point [u, v, …])")

    return Fun(select, f"S{i}")


S1, S2, S3, S4, S5, S6, S7, S8, S9, S10 = (SEL(i) for i in range(1, 11))


def IF(triple) -> Fun:
    """Conditional: ``IF([p, f, g])(x)`` is ``f(x)`` when ``p(x)`` holds, else ``g(x)``."""
    parts = _seq(triple, "IF", "argument")
    if len(parts) != 3:
        raise PlasmError(f"IF: expected [predicate, then, else], got {len(parts)} element(s)")
    p, f, g = (_fun(h, "IF") for h in parts)
    return Fun(lambda *x: f(*x) if p(*x) else g(*x), f"IF({_name(p)})")


def _count(n, op: str) -> int:
    return validate.count(n, op, PlasmError)


def INTSTO(n: int) -> list:
    """``INTSTO(n) = [1, 2, …, n]``."""
    return list(range(1, _count(n, "INTSTO") + 1))


def FROMTO(pair) -> list:
    """PLaSM's ``a..b``: ``FROMTO([a, b]) = [a, a+1, …, b]``."""
    a, b = _pair(pair, "FROMTO")
    for x in (a, b):
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
            raise PlasmError(f"FROMTO: {x!r} is not a whole number; give [a, b] with integers")
    return list(range(int(a), int(b) + 1))


def REPEAT(n: int) -> Fun:
    """PLaSM's ``#``: ``REPEAT(n)(x) = [x, …, x]`` (n copies)."""
    n = _count(n, "REPEAT")
    return Fun(lambda x: [x] * n, f"REPEAT({n})")


# -------------------------------------------------- arithmetic on pairs/sequences
def _fold(op, name):
    def apply(seq):
        items = _nonempty(seq, name)
        return reduce(op, items)
    return Fun(apply, name)


ADD = _fold(np.add, "ADD")
"""``ADD([a, b, …]) = a + b + …`` (PLaSM's ``+`` applied to a sequence)."""
SUB = _fold(np.subtract, "SUB")
"""``SUB([a, b]) = a − b``."""
MUL = _fold(np.multiply, "MUL")
"""``MUL([a, b, …]) = a · b · …``."""
DIV = _fold(np.divide, "DIV")
"""``DIV([a, b]) = a / b`` (the paper's ``AA:/`` in ``Sampling``)."""

# math functions lifted to Fun, vectorized (they accept arrays of coordinates)
SIN = Fun(np.sin, "SIN")
COS = Fun(np.cos, "COS")
TAN = Fun(np.tan, "TAN")
ASIN = Fun(np.arcsin, "ASIN")
ACOS = Fun(np.arccos, "ACOS")
ATAN = Fun(np.arctan, "ATAN")
SQRT = Fun(np.sqrt, "SQRT")
EXP = Fun(np.exp, "EXP")
LN = Fun(np.log, "LN")
ABS = Fun(np.abs, "ABS")
PI = float(np.pi)
