"""Arithmetic expressions read from files and clients, parsed without running code.

An expression such as ``"40 + 10*(1 - cos(t))"`` becomes a SymPy expression built
here, node by node, from the tree Python's own parser gives (``ast.parse`` in
``"eval"`` mode): nothing of the text is ever evaluated, compiled or imported. The
grammar is

- numbers (``2``, ``0.5``, ``1e-3``) and the variables allowed at that place
  (``u``, ``v``, ``t``, ...);
- ``+ - * /``, power written ``^`` or ``**``, unary minus and plus, parentheses;
- the functions in :data:`FUNCTIONS` (``sin``, ``sqrt``, ``atan2``, ``min``, ...)
  and the constants ``pi`` and ``e``.

Anything else (names, attributes, strings, subscripts, lambdas, comprehensions,
keyword arguments, comparisons) is refused with an :class:`ExpressionError` (or the
error class the caller names) whose one-line message names the place, the offending
token and what is valid. The input is bounded: :data:`MAX_LENGTH` characters,
:data:`MAX_DEPTH` levels of parentheses, and constants no larger than
:data:`MAX_MAGNITUDE` (SymPy would otherwise spend unbounded time on, e.g.,
``floor(exp(exp(exp(100))))``).

``^`` means power, as in ordinary mathematical notation (Python's exclusive or has
no meaning for real numbers); ``-t^2`` is ``-(t^2)`` and ``2^3^2`` is ``2^9``.
"""

from __future__ import annotations

import ast
import math
import warnings
from collections.abc import Callable, Iterable, Mapping

import sympy as sp

from kinegraph.errors import ExpressionError, KinegraphError

MAX_LENGTH = 1000        # characters of one expression
MAX_DEPTH = 32           # levels of nested parentheses
MAX_TREE_DEPTH = 100     # levels of the parsed tree (operators chain without parentheses)
MAX_EXPONENT = 64        # magnitude of an exponent, also of powers that nest: (t^8)^16
MAX_MAGNITUDE = 1e100    # magnitude of any constant (sub)expression
MAX_BITS = 2048          # bits of the numerator or denominator of an exact rational

# name: (SymPy function, least and most number of arguments; None = any number)
FUNCTIONS: dict[str, tuple[Callable, int, int | None]] = {
    "sin": (sp.sin, 1, 1), "cos": (sp.cos, 1, 1), "tan": (sp.tan, 1, 1),
    "asin": (sp.asin, 1, 1), "acos": (sp.acos, 1, 1), "atan": (sp.atan, 1, 1),
    "atan2": (sp.atan2, 2, 2),
    "sinh": (sp.sinh, 1, 1), "cosh": (sp.cosh, 1, 1), "tanh": (sp.tanh, 1, 1),
    "sqrt": (sp.sqrt, 1, 1), "exp": (sp.exp, 1, 1),
    "log": (sp.log, 1, 2),           # log(x) natural, log(x, b) to the base b
    "abs": (sp.Abs, 1, 1), "min": (sp.Min, 1, None), "max": (sp.Max, 1, None),
    "floor": (sp.floor, 1, 1), "ceil": (sp.ceiling, 1, 1), "sign": (sp.sign, 1, 1),
}
CONSTANTS: dict[str, sp.Expr] = {"pi": sp.pi, "e": sp.E}

_BINARY = {ast.Add: ("+", lambda a, b: a + b), ast.Sub: ("-", lambda a, b: a - b),
           ast.Mult: ("*", lambda a, b: a * b), ast.Div: ("/", lambda a, b: a / b),
           ast.Pow: ("^", lambda a, b: a ** b)}
_UNARY = {ast.USub: lambda a: -a, ast.UAdd: lambda a: a}
# What a refused node is, in words, for the message (the token is quoted beside it).
_NODE_WORDS = {ast.Attribute: "attribute access", ast.Subscript: "subscripts",
               ast.Lambda: "lambdas", ast.ListComp: "comprehensions",
               ast.SetComp: "comprehensions", ast.DictComp: "comprehensions",
               ast.GeneratorExp: "comprehensions", ast.Compare: "comparisons",
               ast.BoolOp: "logical operators", ast.IfExp: "conditional expressions",
               ast.Tuple: "tuples", ast.List: "lists", ast.Dict: "dicts", ast.Set: "sets",
               ast.JoinedStr: "strings", ast.FormattedValue: "strings",
               ast.NamedExpr: "assignments",
               ast.Starred: "unpacking", ast.Await: "await", ast.Yield: "yield",
               ast.YieldFrom: "yield"}
_NUMBER_CHARS = set("0123456789.eE+-")
_UNKNOWN = "unknown symbol"   # the problem of a name that is neither variable nor constant


def parse_expression(text: str, variables: Mapping[str, sp.Symbol] | Iterable[str],
                     where: str = "expression",
                     error: type[KinegraphError] = ExpressionError) -> sp.Expr:
    """The SymPy expression that ``text`` writes, using only ``variables``.

    ``variables`` maps each name allowed here to its SymPy symbol (or is a list of
    names, which become plain symbols). ``where`` (a file and key, say) starts every
    error message; ``error`` is the class raised, a :class:`KinegraphError`
    subclass (the caller's own, e.g. ``ConjugateError``).
    """
    symbols = _symbols(variables)
    return _Builder(text, symbols, where, error).build()


def number_too_large(x: sp.Number) -> bool:
    """Whether a SymPy number is beyond the bounds: an exact rational with more than
    MAX_BITS bits above or below the line, a finite float beyond MAX_MAGNITUDE."""
    if x.is_Rational:
        return max(int(x.p).bit_length(), int(x.q).bit_length()) > MAX_BITS
    return bool(x.is_Float and x.is_finite and abs(x) > MAX_MAGNITUDE)


def constant_too_large(value: sp.Expr) -> bool:
    """Whether a constant expression (no free symbols) is larger than MAX_MAGNITUDE.

    Cheap when its parts were checked already (the evaluation stays small); compared
    as SymPy numbers, since Python floats overflow to inf and would hide the size.
    Infinities and nan (1/0 is SymPy's zoo) pass: singletons cannot grow further."""
    try:
        approx = value if value.is_Number else value.evalf(15)
        if approx.has(sp.nan, sp.zoo, sp.oo):
            return False
        parts = approx.as_real_imag()
    except (OverflowError, ArithmeticError, ValueError, TypeError):
        return True
    return any(not part.is_Number or abs(part) > MAX_MAGNITUDE for part in parts)


def describe_grammar(variables: Iterable[str]) -> str:
    """One line saying what an expression may hold (for error messages)."""
    names = ", ".join(variables) or "none"
    return (f"numbers, the variables {names}, + - * / ^ ( ), the constants pi and e and "
            f"the functions {', '.join(FUNCTIONS)}")


def _symbols(variables) -> dict[str, sp.Symbol]:
    if isinstance(variables, Mapping):
        symbols = dict(variables)
    else:
        symbols = {name: sp.Symbol(name) for name in variables}
    clash = sorted(set(symbols) & (set(FUNCTIONS) | set(CONSTANTS)))
    if clash:  # a programming error, not a user's
        raise ValueError(f"variable name(s) {', '.join(clash)} clash with a function or "
                         "constant of the expression grammar")
    return symbols


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


def decimal_in_range(text: str) -> bool:
    """Whether SymPy can take the decimal literal ``text`` cheaply: its exponent (as
    written, digits included) stays within what MAX_MAGNITUDE allows. SymPy builds
    10**exponent exactly, so a literal such as 1e-4000000 would take minutes; Python's
    float would make it 0.0 and hide it."""
    mantissa, _, exponent = text.lower().replace("_", "").partition("e")
    digits = len(mantissa.split(".")[0].lstrip("0"))
    try:
        power = int(exponent or "0")
    except ValueError:
        return False
    limit = math.log10(MAX_MAGNITUDE)
    return -limit - 20 <= power and power + digits <= limit + 1   # 1e-120 … 1e100 and their digits


class _Builder:
    """One parse: checks the raw text, parses it, and builds the SymPy tree."""

    def __init__(self, text, symbols: dict[str, sp.Symbol], where: str, error):
        self.raw = text
        self.symbols = symbols
        self.where = where
        self.error = error
        self.hint = describe_grammar(symbols)

    # ------------------------------------------------------------------ errors
    def fail(self, problem: str, hint: bool = True, tail: str | None = None):
        quoted = repr(_short(self.raw)) if isinstance(self.raw, str) else ""
        if tail is None:
            tail = f"an expression holds {self.hint}" if hint else ""
        return self.error(f"{self.where}: {problem} in the expression {quoted}"
                          + (f"; {tail}" if tail else ""))

    def segment(self, node: ast.AST) -> str:
        """The text of ``node`` as the user wrote it (``^`` where they wrote it)."""
        try:
            start, end = self.origin[node.col_offset], self.origin[node.end_col_offset - 1] + 1
        except (AttributeError, IndexError, TypeError):
            return type(node).__name__
        return self.text_in[start:end]

    def token(self, node: ast.AST) -> str:
        return _short(self.segment(node), 40)

    # ------------------------------------------------------------------- steps
    def build(self) -> sp.Expr:
        if not isinstance(self.raw, str):
            raise self.error(f"{self.where}: {self.raw!r} is a {type(self.raw).__name__}, "
                             "not an expression string")
        if len(self.raw) > MAX_LENGTH:
            raise self.error(f"{self.where}: the expression {_short(self.raw)!r} is "
                             f"{len(self.raw)} characters long; at most {MAX_LENGTH} are read")
        # Whitespace (tabs, newlines of a multi-line TOML string) separates tokens and
        # means nothing else; one line keeps the parser's columns simple.
        self.text_in = " ".join(self.raw.split())
        if not self.text_in:
            raise self.error(f"{self.where}: the expression is empty; write a number or an "
                             f"expression of {', '.join(self.symbols) or 'numbers'}")
        for ch in self.text_in:
            # Non-ASCII would be folded by Python's parser (a math-italic t reads as t);
            # '#' starts a comment and '\' joins lines: neither belongs in arithmetic.
            if not (" " <= ch <= "~") or ch in "#\\":
                raise self.fail(f"the character {ch!r} is not allowed")
        self._check_depth()
        source = self._power_as_python()
        try:
            with warnings.catch_warnings():   # "invalid decimal literal" and the like
                warnings.simplefilter("ignore", SyntaxWarning)
                tree = ast.parse(source, mode="eval")
        except SyntaxError as exc:
            raise self.fail(f"a syntax error near {self._near(exc)!r} ({exc.msg})") from None
        except (RecursionError, MemoryError, ValueError):
            raise self.fail("the expression is too complex to read", hint=False) from None
        self._check_tree_depth(tree)
        self._check_grammar(tree)
        try:
            expr = self.node(tree.body)
        except RecursionError:
            raise self.fail("the expression is nested too deeply", hint=False) from None
        if not isinstance(expr, sp.Expr):
            raise self.fail("the result is not a number")
        return expr

    def _check_depth(self) -> None:
        """Count nesting before Python's parser sees it (deep nesting overflows it)."""
        depth = 0
        for ch in self.text_in:
            if ch in "([{":
                depth += 1
                if depth > MAX_DEPTH:
                    raise self.error(f"{self.where}: the expression {_short(self.raw)!r} nests "
                                     f"parentheses more than {MAX_DEPTH} deep")
            elif ch in ")]}":
                depth -= 1

    def _power_as_python(self) -> str:
        """The text with each ``^`` written ``**`` (Python's spelling of power), and
        ``self.origin[i]``: where character i of that text came from."""
        out, origin = [], []
        for i, ch in enumerate(self.text_in):
            if ch == "^":
                out.append("**")
                origin += [i, i]
            else:
                out.append(ch)
                origin.append(i)
        self.origin = origin
        return "".join(out)

    def _near(self, exc: SyntaxError) -> str:
        col = (exc.offset or 1) - 1
        if exc.lineno not in (None, 1) or not 0 <= col < len(self.origin):
            return self.text_in[-10:]
        start = self.origin[col]
        rest = self.text_in[start:]
        word = ""
        for ch in rest:
            if not (ch.isalnum() or ch in "_."):
                break
            word += ch
        return word or rest[:1] or self.text_in[-10:]

    def _check_tree_depth(self, tree: ast.AST) -> None:
        stack = [(tree, 0)]
        while stack:  # iterative: the point is not to recurse on hostile depth
            node, depth = stack.pop()
            if depth > MAX_TREE_DEPTH:
                raise self.error(f"{self.where}: the expression {_short(self.raw)!r} chains "
                                 f"more than {MAX_TREE_DEPTH} operations inside each other")
            stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))

    # -------------------------------------------------------------- validation
    def _check_grammar(self, tree: ast.Expression) -> None:
        """Refuse the tree if any node is outside the grammar, naming the first one
        in reading order (the innermost where several start at one column, so that
        ``__import__('os').system(...)`` is refused for ``__import__``), and unknown
        symbols only when nothing else is wrong."""
        found = []
        stack = [(tree.body, None, 0)]
        while stack:
            node, parent, depth = stack.pop()
            problem = self._problem(node, parent)
            if problem is not None:
                found.append((getattr(node, "col_offset", 0), -depth, problem,
                              getattr(node, "id", "")))
            children = [c for c in ast.iter_child_nodes(node) if isinstance(c, ast.expr)]
            if isinstance(node, ast.Call):
                children += [k.value for k in node.keywords]
            stack.extend((c, node, depth + 1) for c in children)
        if not found:
            return
        # What breaks the grammar is named before a merely unknown symbol (in
        # "t.__class__" at a place without t, the attribute is the offence).
        first = min(found, key=lambda f: (f[2] is _UNKNOWN, f[0], f[1]))
        if first[2] is _UNKNOWN:   # name every unknown symbol at once, with the valid ones
            names = sorted({f[3] for f in found if f[2] is _UNKNOWN})
            raise self.fail(f"unknown symbol(s) {', '.join(names)}",
                            tail=f"the allowed symbols are {', '.join(self.symbols) or 'none'}")
        raise self.fail(first[2])

    def _problem(self, n: ast.expr, parent: ast.expr | None) -> str | None:
        """Why ``n`` is not in the grammar, or None when it is."""
        if isinstance(n, ast.BinOp):
            return None if type(n.op) in _BINARY else \
                f"the operator {self._operator(n)!r} is not allowed"
        if isinstance(n, ast.UnaryOp):
            if type(n.op) in _UNARY:
                return None
            return f"the operator {'not' if isinstance(n.op, ast.Not) else '~'!r} is not allowed"
        if isinstance(n, ast.Constant):
            text = _short(self.segment(n), 40)
            if isinstance(n.value, str):
                return f"{text!r} is not allowed (strings)"
            if isinstance(n.value, bool) or not isinstance(n.value, (int, float)) \
                    or not set(self.segment(n)) <= _NUMBER_CHARS:
                return f"{text!r} is not a number (write decimal numbers such as 2, 0.5 or 1e-3)"
            return None
        if isinstance(n, ast.Name):
            if not isinstance(n.ctx, ast.Load):
                return None   # the target of := or of a comprehension: refused there
            if n.id in self.symbols or n.id in CONSTANTS:
                return None
            if n.id in FUNCTIONS:
                if isinstance(parent, ast.Call) and parent.func is n:
                    return None
                return f"the function {n.id!r} is used without arguments; write {n.id}(...)"
            if n.id.startswith("__"):
                return f"the name {n.id!r} is not allowed"
            if isinstance(parent, ast.Call) and parent.func is n:
                return f"unknown function {n.id!r}"
            return _UNKNOWN
        if isinstance(n, ast.Call):
            if not isinstance(n.func, ast.Name):
                return (f"{self.token(n.func)!r} is not a function name; only "
                        f"{', '.join(FUNCTIONS)} may be called")
            if n.keywords:
                k = n.keywords[0]
                shown = self.token(k) if k.arg is None else f"{k.arg}="
                return f"{shown!r} is not allowed (keyword arguments)"
            if n.func.id not in FUNCTIONS:
                return None   # reported at the name
            _, least, most = FUNCTIONS[n.func.id]
            if not least <= len(n.args) <= (len(n.args) if most is None else most):
                count = str(least) if least == most else f"{least} to {most}" if most else \
                    f"at least {least}"
                return f"{n.func.id} takes {count} argument(s), not {len(n.args)}"
            return None
        words = _NODE_WORDS.get(type(n))
        return f"{self.token(n)!r} is not allowed" + (f" ({words})" if words else "")

    def _operator(self, n: ast.BinOp) -> str:
        try:
            between = self.text_in[self.origin[n.left.end_col_offset]:
                                   self.origin[n.right.col_offset]]
        except IndexError:
            between = ""
        return between.strip("() ") or type(n.op).__name__

    # ------------------------------------------------------------------ building
    def node(self, n: ast.expr) -> sp.Expr:
        """The SymPy expression of a node that :meth:`_check_grammar` accepted."""
        if isinstance(n, ast.BinOp):
            a, b = self.node(n.left), self.node(n.right)
            sign, op = _BINARY[type(n.op)]
            if sign == "^":
                self._check_power(n, b)
            return self.sympy(n, op, a, b)
        if isinstance(n, ast.UnaryOp):
            return self.sympy(n, _UNARY[type(n.op)], self.node(n.operand))
        if isinstance(n, ast.Constant):
            # As SymPy's own parser does: an integer is exact, a decimal a Float of the
            # digits as written (not of the nearest binary double).
            if isinstance(n.value, float) and not decimal_in_range(self.segment(n)):
                # checked on Python's float first: SymPy would build 10**exponent
                # exactly for a literal such as 1e4000000, which takes minutes
                raise self.fail(f"the number {self.token(n)!r} is out of range: its exponent must "
                                f"keep it within ±{MAX_MAGNITUDE:g} (and not below 1e-120)",
                                hint=False)
            num = sp.Integer(n.value) if isinstance(n.value, int) else sp.Float(self.segment(n))
            self.check_size(n, num)
            return num
        if isinstance(n, ast.Name):
            return self.symbols[n.id] if n.id in self.symbols else CONSTANTS[n.id]
        assert isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
        args = [self.node(a) for a in n.args]
        return self.sympy(n, FUNCTIONS[n.func.id][0], *args)

    # ------------------------------------------------------------------- sizes
    def _check_power(self, n: ast.BinOp, exponent: sp.Expr) -> None:
        # A large constant exponent makes SymPy compute huge exact integers
        # ((2*t)^(10^9) expands its coefficient) before any other check can run.
        if exponent.is_Number and exponent.is_finite and abs(exponent) > MAX_EXPONENT:
            raise self.fail(f"the exponent {self.token(n.right)!r} is larger than "
                            f"{MAX_EXPONENT}", hint=False)

    def sympy(self, n: ast.AST, fn: Callable, *args) -> sp.Expr:
        """``fn(*args)`` from SymPy, its own errors turned into ours, size-checked."""
        try:
            value = fn(*args)
        except RecursionError:
            raise
        except Exception as exc:  # SymPy's many error types: the boundary with SymPy
            raise self.fail(f"{self.token(n)!r} has no value ({type(exc).__name__})",
                            hint=False) from None
        self.check_size(n, value)
        return value

    def check_size(self, n: ast.AST, value) -> None:
        """Refuse a value whose numbers would make SymPy's automatic simplification
        (which evaluates constant subexpressions numerically) expensive."""
        if not isinstance(value, sp.Basic):
            return
        if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo) or value.has(sp.AccumBounds):
            # 1/0, log(0), 0^-1: no finite value anywhere, which a motion or surface needs
            raise self.fail(f"{self.token(n)!r} has no finite value (a division by zero or a "
                            "pole)", hint=False)
        if any(number_too_large(x) for x in value.atoms(sp.Number)) or (
                isinstance(value, sp.Expr) and not value.free_symbols
                and constant_too_large(value)):
            raise self._too_large(n)
        # SymPy folds (t^8)^16 into t^128: a derivation would then differentiate and
        # simplify polynomials of that degree (seconds to minutes), so the combined
        # exponent is bounded, not only the one written
        for power in value.atoms(sp.Pow):
            e = power.exp
            if power.base.free_symbols and e.is_Number and abs(e) > MAX_EXPONENT:
                raise self.fail(f"{self.token(n)!r} raises to the power {e}; at most "
                                f"{MAX_EXPONENT}", hint=False)

    def _too_large(self, n: ast.AST):
        return self.fail(f"{self.token(n)!r} is larger than {MAX_MAGNITUDE:g}", hint=False)
