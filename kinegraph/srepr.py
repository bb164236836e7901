"""SymPy expressions stored as ``srepr`` text, read back without running code.

``sympy.srepr`` writes an expression as nested constructor calls,
``Add(Mul(Integer(2), Symbol('t', real=True)), sin(Symbol('u', real=True)))``.
:func:`read_srepr` parses that text with ``ast.parse`` and builds the expression
itself, calling only the SymPy classes in :data:`CLASSES` (arithmetic, numbers, the
elementary functions and the few others a derivation produces) with arguments it
built: strings appear only as the name of a symbol (one of those the caller allows)
and as the digits of a Float, so nothing in the text can reach Python's ``eval`` or
SymPy's string parser. Anything else is refused with an :class:`ExpressionError`.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping

import sympy as sp
from sympy.functions.elementary.piecewise import ExprCondPair

from kinegraph.errors import KinegraphError
from kinegraph.expressions import MAX_EXPONENT, ExpressionError, constant_too_large, decimal_in_range, number_too_large

# The classes a stored expression may call. Each takes SymPy expressions only
# (Integer, Rational, Float and Symbol, which take literals, are handled apart).
_NAMES = (
    "Add", "Mul", "Pow", "Tuple",
    "sin", "cos", "tan", "cot", "sec", "csc", "asin", "acos", "atan", "acot", "asec",
    "acsc", "atan2", "sinh", "cosh", "tanh", "coth", "sech", "csch", "asinh", "acosh",
    "atanh", "acoth", "exp", "log", "Abs", "sign", "floor", "ceiling", "frac", "Min",
    "Max", "Heaviside", "DiracDelta", "re", "im", "arg", "conjugate", "Mod",
    "Derivative", "Subs", "Piecewise", "And", "Or", "Not",
    "StrictLessThan", "LessThan", "StrictGreaterThan", "GreaterThan", "Equality",
    "Unequality",
)
CLASSES: dict[str, type] = {name: getattr(sp, name) for name in _NAMES}
CLASSES["ExprCondPair"] = ExprCondPair   # not exported at SymPy's top level
# Names srepr writes bare (SymPy's singletons).
SINGLETONS = {"pi": sp.pi, "E": sp.E, "I": sp.I, "oo": sp.oo, "zoo": sp.zoo, "nan": sp.nan,
              "true": sp.true, "false": sp.false, "EulerGamma": sp.EulerGamma}
MAX_CHARS = 10_000_000   # one stored expression
MAX_FLOAT_PRECISION = 10_000   # bits


def read_srepr(text: str, symbols: Mapping[str, sp.Symbol], where: str = "stored expression",
               error: type[KinegraphError] = ExpressionError) -> sp.Basic:
    """The expression ``sympy.srepr`` wrote as ``text``; its symbols must be among
    ``symbols`` (name → symbol, assumptions included)."""
    if not isinstance(text, str) or len(text) > MAX_CHARS:
        raise error(f"{where}: not an srepr text of at most {MAX_CHARS} characters")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        raise error(f"{where}: not srepr text ({type(exc).__name__})") from None
    try:
        return _Reader(symbols, where, error).node(tree.body)
    except RecursionError:
        raise error(f"{where}: nested too deeply") from None


class _Reader:
    def __init__(self, symbols, where, error):
        self.symbols = dict(symbols)
        self.where = where
        self.error = error

    def fail(self, node: ast.AST, what: str):
        return self.error(f"{self.where}: {what} (at column {getattr(node, 'col_offset', 0)})")

    def node(self, n: ast.AST) -> sp.Basic:
        return self.checked(n)[0]

    def checked(self, n: ast.AST) -> tuple[sp.Basic, bool]:
        """(expression, whether it is constant), its numbers within the bounds of
        :mod:`kinegraph.expressions`: a hostile text could otherwise make SymPy
        compute for ever (``Pow(Integer(2), Integer(10**12))``)."""
        value, constant = self.build(n)
        if any(x.is_Number and number_too_large(x) for x in (value, *value.args)) or (
                constant and isinstance(value, sp.Expr) and not value.is_Number
                and constant_too_large(value)):
            raise self.fail(n, "a number beyond the bounds of an expression")
        return value, constant

    def build(self, n: ast.AST) -> tuple[sp.Basic, bool]:
        if isinstance(n, ast.Name):
            if n.id in SINGLETONS:
                return SINGLETONS[n.id], True
            raise self.fail(n, f"unknown name {n.id[:40]!r}")
        if not isinstance(n, ast.Call) or not isinstance(n.func, ast.Name):
            raise self.fail(n, f"{type(n).__name__} is not a SymPy constructor call")
        name = n.func.id
        if name == "Symbol":
            return self.symbol(n), False
        if name in ("Integer", "Rational"):
            if n.keywords or len(n.args) != (1 if name == "Integer" else 2):
                raise self.fail(n, f"{name} takes {'one' if name == 'Integer' else 'two'} "
                                "integer literal(s)")
            return getattr(sp, name)(*(self.integer(a) for a in n.args)), True
        if name == "Float":
            return self.float(n), True
        if name not in CLASSES:
            raise self.fail(n, f"{name[:40]!r} is not one of the SymPy classes a stored "
                               "expression may use")
        if n.keywords:
            raise self.fail(n, f"{name} is called with keyword arguments")
        built = [self.checked(a) for a in n.args]
        args = [a for a, _ in built]
        if name == "Pow" and len(args) == 2 and args[1].is_Number and args[1].is_finite \
                and abs(args[1]) > MAX_EXPONENT:
            raise self.fail(n, f"an exponent beyond {MAX_EXPONENT}")
        try:
            return CLASSES[name](*args), all(c for _, c in built)
        except RecursionError:
            raise
        except Exception as exc:  # SymPy refusing the arguments: a damaged text
            raise self.fail(n, f"{name} refuses its arguments ({type(exc).__name__})") from None

    def integer(self, n: ast.AST) -> int:
        sign = 1
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.USub):
            sign, n = -1, n.operand
        if not (isinstance(n, ast.Constant) and type(n.value) is int
                and n.value.bit_length() <= 4096):
            raise self.fail(n, "expected an integer literal of at most 4096 bits")
        return sign * n.value

    def symbol(self, n: ast.Call) -> sp.Symbol:
        if len(n.args) != 1 or not (isinstance(n.args[0], ast.Constant)
                                    and isinstance(n.args[0].value, str)):
            raise self.fail(n, "Symbol takes one name")
        assumptions = {}
        for k in n.keywords:
            if k.arg is None or not (isinstance(k.value, ast.Constant)
                                     and isinstance(k.value.value, bool)):
                raise self.fail(n, "Symbol assumptions must be name=True or name=False")
            assumptions[k.arg] = k.value.value
        name = n.args[0].value
        wanted = self.symbols.get(name)
        if wanted is None:
            raise self.fail(n, f"unknown symbol {name[:40]!r}; valid: "
                               f"{', '.join(self.symbols)}")
        try:  # a name and booleans only: Symbol stores the name, it parses nothing
            found = sp.Symbol(name, **assumptions)
        except Exception:
            raise self.fail(n, f"symbol {name!r} with unknown assumptions") from None
        if found != wanted:   # equal symbols share the name and the assumptions
            raise self.fail(n, f"symbol {name!r} with other assumptions than expected")
        return wanted

    def float(self, n: ast.Call) -> sp.Float:
        if len(n.args) != 1 or not (isinstance(n.args[0], ast.Constant)
                                    and isinstance(n.args[0].value, str)):
            raise self.fail(n, "Float takes its digits as a string")
        digits = n.args[0].value
        try:
            float(digits)   # only a decimal number passes (mpmath parses it, nothing else)
        except ValueError:
            raise self.fail(n, f"Float({digits[:40]!r}) is not a decimal number") from None
        if len(digits) > 4 * MAX_FLOAT_PRECISION or "_" in digits:
            raise self.fail(n, "Float digits too long or not plain")
        if not decimal_in_range(digits):   # SymPy would build 10**exponent exactly: minutes
            raise self.fail(n, f"Float({digits[:40]!r}) is out of range")
        precision = None
        for k in n.keywords:
            if k.arg != "precision" or not (isinstance(k.value, ast.Constant)
                                            and type(k.value.value) is int
                                            and 1 <= k.value.value <= MAX_FLOAT_PRECISION):
                raise self.fail(n, f"Float takes only precision=1..{MAX_FLOAT_PRECISION}")
            precision = k.value.value
        return sp.Float(digits, precision=precision)

