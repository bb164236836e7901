"""Infix operators on PLaSM values, and the PLaSM++ adapters of the standard library.

``+ - * / **`` on numbers are arithmetic; on functions (a number standing for the
constant function) they are lifted, ``(f + g):x = f:x + g:x``; on geometry ``+`` is
STRUCT, ``*`` the product PROD, ``-`` DIFFERENCE, ``&`` INTERSECTION and ``^`` XOR.
Integers stay exact until they pass 2¹⁰²³, then they become floats (or an error when
no float holds them), so ``2 ** 10 ** 10`` cannot run the machine out of memory.
"""

from __future__ import annotations

import math
import numbers
import operator

import numpy as np

from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm.fl import Fun
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.lang import stdlib
from kinegraph.plasm.lang.values import describe
from kinegraph.scene.node import Node

_ARITH = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv,
          "**": operator.pow}
_COMPARE = {"==": None, "!=": None, "<": operator.lt, "<=": operator.le, ">": operator.gt,
            ">=": operator.ge}
_GEOMETRY = {"+": "STRUCT", "*": "PROD", "-": "DIFFERENCE", "&": "INTERSECTION", "^": "XOR"}
_BIG = 2 ** 1023


def _numeric(x) -> bool:
    return (isinstance(x, numbers.Number) and not isinstance(x, complex)) or (
        isinstance(x, np.ndarray) and x.dtype.kind in "biuf")


def _geometric(x) -> bool:
    return isinstance(x, (Hpc, Mesh, Node))


def binary(interp, op, a, b, node, unit):
    if op in ("==", "!="):
        try:
            same = stdlib._equal(a, b)
        except (TypeError, RecursionError) as exc:
            raise interp.error(f"`{op}`: {exc}", node, unit) from None
        return same if op == "==" else not same
    fa, fb = stdlib.is_fun(a), stdlib.is_fun(b)
    if (fa or fb) and op in _ARITH and (fa or _numeric(a)) and (fb or _numeric(b)):
        return _lifted(interp, op, a, b, node, unit)
    if _numeric(a) and _numeric(b):
        if op in _COMPARE:
            return _compare(interp, op, a, b, node, unit)
        if op in _ARITH:
            return _arith(interp, op, a, b, node, unit)
    if _geometric(a) and _geometric(b) and op in _GEOMETRY:
        if op == "*":
            interp._check_product([a, b], node, unit)
        name = _GEOMETRY[op]
        if name not in interp.library:
            raise interp.error(f"`{op}` on geometry is {name}, which the vocabulary does not have",
                               node, unit)
        return interp.apply(interp.library[name], [a, b], node, unit)
    if op == "+" and isinstance(a, str) and isinstance(b, str):
        if len(a) + len(b) > interp.limits.max_items:
            raise interp.error("the string would be longer than max_items", node, unit)
        return a + b
    uses = {"+": "adds numbers, functions (lifted) or geometry (STRUCT)",
            "-": "subtracts numbers or functions, or takes geometry's DIFFERENCE",
            "*": "multiplies numbers or functions, or takes geometry's product",
            "/": "divides numbers or functions", "**": "raises numbers or functions to a power",
            "&": "intersects geometry", "^": "takes geometry's XOR"}
    what = uses.get(op, "compares numbers")
    raise interp.error(f"`{op}` cannot combine {describe(a)} and {describe(b)}; it {what}", node, unit)


def _arith(interp, op, a, b, node, unit):
    try:
        if (op == "**" and isinstance(a, numbers.Integral) and isinstance(b, numbers.Integral)
                and (b < 0 or (abs(a) > 1 and b * math.log2(abs(a)) > 1023))):
            a = float(a)  # exact powers stay small; a float overflows to a clear error
        if op == "/" and not isinstance(a, np.ndarray) and not isinstance(b, np.ndarray) and b == 0:
            raise interp.error("division by zero", node, unit)
        with np.errstate(all="ignore"):
            value = _ARITH[op](a, b)
    except ZeroDivisionError:
        raise interp.error("division by zero", node, unit) from None
    except OverflowError:
        raise interp.error(f"the number is too large (`{op}` overflows)", node, unit) from None
    except (TypeError, ValueError) as exc:
        raise interp.error(f"`{op}` cannot combine {describe(a)} and {describe(b)}: {exc}",
                           node, unit) from None
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _BIG:
        try:
            value = float(value)
        except OverflowError:
            raise interp.error("the number is too large for a float", node, unit) from None
    if isinstance(value, complex):
        raise interp.error(f"`{op}` gives a complex number ({a!r} {op} {b!r}); PLaSM numbers are "
                           "real", node, unit)
    return value


def _compare(interp, op, a, b, node, unit):
    with np.errstate(all="ignore"):
        value = _COMPARE[op](a, b)
    return bool(value) if not isinstance(value, np.ndarray) else value


def _lifted(interp, op, a, b, node, unit):
    def part(f, x):
        return interp.apply(f, x, node, unit) if stdlib.is_fun(f) else f

    def lifted(*x):
        arg = x[0] if len(x) == 1 else list(x)
        return binary(interp, op, part(a, arg), part(b, arg), node, unit)

    return Fun(lifted, f"({getattr(a, 'name', a)} {op} {getattr(b, 'name', b)})")
