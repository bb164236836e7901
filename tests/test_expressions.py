"""The restricted expression grammar (kinegraph.expressions): what it reads, what it
refuses without running anything, and that it means what SymPy's parser meant."""

import cmath
import contextlib
import tomllib
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from kinegraph.errors import ConjugateError, KinegraphError
from kinegraph.expressions import FUNCTIONS, MAX_DEPTH, MAX_LENGTH, ExpressionError, parse_expression

ROOT = Path(__file__).resolve().parents[1]
u, v, t = sp.symbols("u v t", real=True)
VARS = {"u": u, "v": v, "t": t}


def parse(text, variables=VARS):
    return parse_expression(text, variables, "f.toml [motion.cutter] a")


def reference(text):
    """What SymPy's own parser (the one problem files used before) makes of trusted
    text, with the grammar's names mapped onto SymPy's."""
    from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations

    local = dict(VARS, e=sp.E, pi=sp.pi, abs=sp.Abs, min=sp.Min, max=sp.Max, ceil=sp.ceiling)
    return parse_expr(text, local_dict=local,
                      transformations=standard_transformations + (convert_xor,))


# ----------------------------------------------------------------- accepted
@pytest.mark.parametrize("text,expected", [
    ("t^2", t**2), ("t**2", t**2), ("-t^2", -t**2), ("2^3^2", sp.Integer(512)),
    ("2*t^2 + 1", 2 * t**2 + 1), ("2^-t", 2**-t), ("(u + v) / 2", (u + v) / 2),
    ("+t", t), ("--t", t), ("1/2", sp.Rational(1, 2)), ("0.5", sp.Float("0.5")),
    ("1e-3*t", sp.Float("1e-3") * t), ("pi*e", sp.pi * sp.E), ("log(t, 2)", sp.log(t, 2)),
    ("atan2(v, u)", sp.atan2(v, u)), ("min(u, v, 1)", sp.Min(u, v, 1)),
    ("ceil(t) + floor(t)", sp.ceiling(t) + sp.floor(t)), ("abs(t)", sp.Abs(t)),
    ("40 + 10*(1 -\n cos(t))", 40 + 10 * (1 - sp.cos(t))),
])
def test_the_grammar_reads(text, expected):
    assert parse(text) == expected


def test_every_function_of_the_list_is_read():
    for name, (fn, least, _) in FUNCTIONS.items():
        args = ["t", "u", "v"][:max(least, 1)] if least <= 2 else ["t"]
        assert parse(f"{name}({', '.join(args)})") == fn(*(VARS[a] for a in args)), name


def test_variables_are_those_of_the_place():
    assert parse("t", ["t"]) == sp.Symbol("t")
    with pytest.raises(ExpressionError,
                       match=r"unknown symbol\(s\) u in .*; the allowed symbols are t$"):
        parse("u + t", {"t": t})


def test_the_callers_error_class_is_raised():
    with pytest.raises(ConjugateError, match="here: unknown function 'Piecewise'"):
        parse_expression("Piecewise(t)", VARS, "here", ConjugateError)


# ------------------------------------------------------------------ refused
HOSTILE = {
    "import": ("__import__('os').system('touch {m}')", "'__import__'"),
    "import in a sum": ("__import__('os').system('touch {m}') + t", "'__import__'"),
    "attribute": ("t.__class__.__mro__", "'t.__class__'"),
    "builtins": ("__builtins__", "'__builtins__'"),
    "dunder": ("__class__", "'__class__'"),
    "lambda": ("(lambda: __import__('os').system('touch {m}'))()", "lambda"),
    "comprehension": ("[__import__('os').system('touch {m}') for x in (1,)]", "comprehensions"),
    "generator": ("sum(open('{m}', 'w') for x in t)", "'sum'"),
    "subscript": ("t[__import__('os').system('touch {m}')]", "subscripts"),
    "keyword": ("log(t, base=__import__('os').system('touch {m}'))", "'base='"),
    "unpacking": ("sin(**{{'x': 1}})", "**"),
    "string": ("'{m}'", "strings"),
    "f-string": ("f'{{__import__(\"os\").system(\"touch {m}\")}}'", "strings"),
    "open": ("open('{m}', 'w')", "'open'"),
    "call of a call": ("sin(t)(t)", "'sin(t)' is not a function name"),
    "walrus": ("(x := 3) + t", "'x := 3'"),
    "comparison": ("t < 1", "comparisons"),
    "conditional": ("t if t else u", "conditional"),
    "tuple": ("(t, u)", "tuples"),
    "modulo": ("t % 2", "'%'"),
    "bitwise": ("t | u", "'|'"),
    "not": ("not t", "'not'"),
    "hex": ("0x10", "'0x10'"),
    "complex": ("2j", "'2j'"),
    "bool": ("True", "'True'"),
    "comment": ("t # {m}", "'#'"),
    "non-ascii": ("ｔ + 1", "'ｔ'"),
    "implicit product": ("2t", "'2t'"),
    "unclosed": ("sin(t", "'('"),
    "long": ("+".join(["t"] * (MAX_LENGTH // 2 + 1)), f"at most {MAX_LENGTH}"),
    "deep": ("(" * 400 + "t" + ")" * 400, f"more than {MAX_DEPTH} deep"),
    "deep brackets": ("[" * 900, f"more than {MAX_DEPTH} deep"),
    "chained": ("-" * 900 + "t", "chains more than"),
    "tower": ("t^" * 200 + "t", "chains more than"),
    "exponent": ("(2*t)^(10^9)", "'10^9' is larger than 64"),
    "magnitude": ("floor(exp(exp(exp(100))))", "'exp(exp(100))' is larger than"),
    "empty": ("  ", "empty"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_expressions_are_refused_and_run_nothing(name, tmp_path):
    marker = tmp_path / "marker"
    text, token = HOSTILE[name]
    text = text.format(m=marker)
    with pytest.raises(ExpressionError) as err:
        parse(text)
    msg = str(err.value)
    assert msg.startswith("f.toml [motion.cutter] a: ") and token in msg
    assert "\n" not in err.value.one_line() and isinstance(err.value, KinegraphError)
    assert not marker.exists()


def test_the_first_offending_token_is_named():
    with pytest.raises(ExpressionError, match="the name '__import__' is not allowed"):
        parse("t + sin(t) * __import__('os').getcwd()")


def test_a_non_string_is_refused():
    with pytest.raises(ExpressionError, match="is a list"):
        parse(["t"])


# ---------------------------------------------------------- same as before
def _example_expressions():
    """Every expression string of the example problem files, with its variables."""
    found = []
    for path in sorted(ROOT.glob("examples/conjugate/*.toml")):
        data = tomllib.loads(path.read_text())
        cutter = data.get("cutter", {})
        for key in ("x", "y", "z"):
            if isinstance(cutter.get(key), str):
                found.append((path.name, cutter[key]))
        for frame in data.get("motion", {}).values():
            for value in frame.values():
                if isinstance(value, str):
                    found.append((path.name, value))
    return found


EXAMPLES = _example_expressions()


def test_the_examples_hold_expressions():
    assert len(EXAMPLES) >= 8


@pytest.mark.parametrize("name,text", EXAMPLES)
def test_example_expressions_mean_what_sympy_parsed(name, text):
    assert parse(text) == reference(text)


@pytest.mark.parametrize("text", [
    "40 + 10*(1 - cos(t))", "-t", "0.1*(u**2 - v**2)", "-1 + 2*t", "6.283185307179586*t",
    "0.1 + 0.2", "1/3*t", "2**-t", "-t**2", "sqrt(t)", "exp(-t^2/2)", "atan2(t, 1)",
    "log(t, 2)", "t/u/v", "u - v - t", "2^t^u", "-2^2", "min(t, u) + max(1, v)",
    "sinh(t) * cosh(u) - tanh(v)", "asin(t/2) + acos(t/3) + atan(t)",
])
def test_expressions_mean_what_sympy_parsed(text):
    assert parse(text) == reference(text)


# ------------------------------------------------------------------ fuzzing
@settings(max_examples=300, deadline=None)
@given(st.text(max_size=80))
def test_arbitrary_text_gives_an_expression_or_our_error(text):
    with contextlib.suppress(ExpressionError):
        assert isinstance(parse(text), sp.Expr)


_TOKENS = st.sampled_from(
    ["t", "u", "v", "w", "pi", "e", "x", "__import__", "__class__", "os", "sin", "cos", "log",
     "atan2", "min", "sqrt", "floor", "exp", "abs", "lambda", "for", "in", "if", "else", "not",
     "0", "1", "2", "0.5", "1e-3", "1e400", "10", "1000", "(", ")", "(", ")", ",", "+", "-", "*",
     "/", "^", "**", "%", "//", ".", "[", "]", "{", "}", ":", "=", "'", '"', "<", "@", "~", "#",
     "\\", " ", "\n", "j", "_", "!", "&", "|", ";"])


@settings(max_examples=400, deadline=None)
@given(st.lists(_TOKENS, max_size=40))
def test_grammar_shaped_text_gives_an_expression_or_our_error(tokens):
    with contextlib.suppress(ExpressionError):
        assert isinstance(parse("".join(tokens)), sp.Expr)


def _valid_expressions_strategy():
    leaf = st.one_of(st.sampled_from(["t", "u", "v", "pi", "e"]),
                     st.integers(0, 20).map(str),
                     st.floats(0.01, 50, allow_nan=False).map(lambda x: f"{x:.4g}"))
    one_arg = sorted(n for n, (_, least, most) in FUNCTIONS.items() if least == most == 1)

    def extend(inner):
        return st.one_of(
            st.tuples(inner, st.sampled_from(["+", "-", "*", "/"]), inner)
            .map(lambda p: f"{p[0]} {p[1]} {p[2]}"),
            st.tuples(inner, st.integers(-3, 3)).map(lambda p: f"({p[0]})^{p[1]}"),
            inner.map(lambda a: f"-({a})"),
            st.tuples(st.sampled_from(one_arg), inner).map(lambda p: f"{p[0]}({p[1]})"),
            st.tuples(st.sampled_from(["atan2", "min", "max", "log"]), inner, inner)
            .map(lambda p: f"{p[0]}({p[1]}, {p[2]})"))

    return st.recursive(leaf, extend, max_leaves=8)


VALID = _valid_expressions_strategy()


POINTS = [(0.3, -0.7, 0.45), (1.7, 0.2, 2.5), (-0.4, 1.3, 0.9)]


@settings(max_examples=150, deadline=None, derandomize=True)   # the same cases in every run
@given(VALID)
def test_valid_expressions_evaluate_as_the_sympy_reference(text):
    try:
        ref = reference(text)
    except Exception:   # SymPy itself has no value for it, e.g. min(t, acos(pi))
        with pytest.raises(ExpressionError, match="has no value"):
            parse(text)
        return
    if ref.has(sp.zoo, sp.nan, sp.oo, -sp.oo) or ref.has(sp.AccumBounds):
        with pytest.raises(ExpressionError, match="no finite value"):   # e.g. atan(1/0)
            parse(text)
        return
    try:
        ours = parse(text)
    except ExpressionError as exc:
        # stricter than SymPy on purpose, by the grammar's documented bounds: a part
        # without a finite value (log(t, 1)^0), a constant beyond 1e100 (sinh(sinh(7))),
        # a power above 64
        assert any(rule in str(exc) for rule in ("no finite value", "larger than", "power")), exc
        return
    assert ours == ref
    f = sp.lambdify((u, v, t), ours, modules="math")
    g = sp.lambdify((u, v, t), ref, modules="math")
    for point in POINTS:
        a, b = _value(f, point), _value(g, point)
        assert a == b or (isinstance(a, complex) and isinstance(b, complex)
                          and cmath.isnan(a) and cmath.isnan(b))


def _value(fn, point):
    try:
        return complex(fn(*point))
    except (ValueError, ZeroDivisionError, OverflowError, TypeError) as exc:
        return type(exc).__name__


def test_numbers_keep_the_digits_as_written():
    # as SymPy's parser: a Float of the decimal digits, not of the nearest double
    assert parse("6.283185307179586") == sp.Float("6.283185307179586")
    assert np.float64(parse("0.1")) == 0.1


@pytest.mark.parametrize("text", ["10001e4001000", "1e-4000000", "1e400", "t + 2.5e-999999"])
def test_numbers_with_huge_exponents_are_refused_at_once(text):
    """SymPy would build 10**exponent exactly (minutes for these); they are refused
    from the literal's text before SymPy sees them."""
    with pytest.raises(ExpressionError, match="out of range|larger than"):
        parse(text)


@pytest.mark.parametrize("digits", ["1e4000000", "1e-4000000"])
def test_a_cached_float_with_a_huge_exponent_is_refused_at_once(digits):
    """The derivation cache's reader refuses what SymPy would take minutes to build."""
    from kinegraph.srepr import read_srepr

    t = sp.Symbol("t", real=True)
    with pytest.raises(ExpressionError, match="out of range"):
        read_srepr(f"Float('{digits}')", {"t": t}, "cache", ExpressionError)


@pytest.mark.parametrize("text", ["((t+1)^64)^64", "(t^8)^16", "exp(t)^100 * t"])
def test_powers_that_combine_beyond_the_bound_are_refused(text):
    """(t+1)^4096 would make the derivation expand and simplify for minutes."""
    with pytest.raises(ExpressionError, match="power|larger than"):
        parse(text)


def test_powers_within_the_bound_still_parse():
    power = parse("(t+1)^64")
    assert power.is_Pow and power.exp == 64


@pytest.mark.parametrize("text", ["1/0", "t/0", "log(0)", "atan(-((0)^-1))", "0^-1 + t"])
def test_expressions_without_a_finite_value_are_refused(text):
    with pytest.raises(ExpressionError, match="no finite value"):
        parse(text)
