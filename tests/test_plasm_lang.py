"""The PLaSM language: syntax, evaluation, errors with line and column, the sandbox."""

import numpy as np
import pytest

from kinegraph.errors import KinegraphError
from kinegraph.plasm import BEZIER, Hpc
from kinegraph.plasm.lang import LimitError, PlasmError, format_value, parse, run, session


def error_of(source, **kw) -> PlasmError:
    with pytest.raises(PlasmError) as info:
        run(source, **kw)
    return info.value


# ------------------------------------------------------------------ syntax and values
@pytest.mark.parametrize("source, value", [
    ("1 + 2 * 3", 7),
    ("(1 + 2) * 3", 9),
    ("2 ** 3 ** 2", 512),
    ("-2 ** 2", -4),
    ("10 - 4 - 3", 3),
    ("<1, 2, 3>", [1, 2, 3]),
    ("<>", []),
    ("0..3", [0, 1, 2, 3]),
    ("#:3:7", [7, 7, 7]),
    ("##:2:<1, 2>", [1, 2, 1, 2]),
    ("LEN:<1, 2, 3>", 3),
    ("(FIRST ~ REVERSE):<1, 2, 3>", 3),
    ("[FIRST, LAST]:<4, 5, 6>", [4, 6]),
    ("AA:(K:1 + ID):<1, 2>", [2, 3]),
    ("(K:2 + ID * K:3):4", 14),
    ("AA:/:<<1, 2>, <3, 4>>", [0.5, 0.75]),
    ("*:<2, 3, 4>", 24),
    ("(- ~ [K:1, ID]):0.25", 0.75),
    ("1 < 2 AND 2 < 3", True),
    ("1 > 2 OR 2 == 2", True),
    ("<1, 2> == <1, 2>", True),
    ("'ab' + 'c'", "abc"),
    ("cuboid:<1,2,3> == CUBOID:<1,2,3>", False),  # two complexes, not one value
    ("DEF a = 2; % a comment % a * a", 4),
    ("DEF f (a, b::IsReal; c::IsSeq) = a + b + LEN:c; f:<1, 2, <3, 4>>", 5),
    ("DEF add (a::IsReal) (b::IsReal) = a + b; add:1:2", 3),
    ("DEF f (x::IsReal) = y * x WHERE y = z + 1, z = 2 END; f:2", 6),
    # recursion through IF (arguments are evaluated first, so the branches are functions)
    ("DEF fact (n::IsInt) = IF:<LE:1, K:1, ID * (fact ~ - ~ [ID, K:1])>:n; fact:5", 120),
    ("DEF later = earlier + 1; DEF earlier = 1; later", 2),
    ("DEF Len = LEN:<1, 2>; Len", 2),   # a definition naming itself means the library's
])
def test_values(source, value):
    assert run(source) == value


def test_names_are_case_insensitive_and_infix_names_apply_to_pairs():
    s = session()
    s.run("DEF Rod = CUBOID:<1, 1, 2>;")
    top = s.run("rod TOP rod")
    bounds = s.run("(MAX:3):(ROD Top Rod)")
    assert bounds == pytest.approx(4.0)
    assert top is not None


def test_geometry_operators():
    prod = run("QUOTE:<1, 1> * QUOTE:<2>")
    assert isinstance(prod, Hpc) and prod.dim == 2
    assert run("(SIZE:1):(QUOTE:<1, 1> * QUOTE:<2>)") == pytest.approx(2.0)
    assert run("(MAX:1):(CUBOID:<1,1,1> + T:1:3:(CUBOID:<1,1,1>))") == pytest.approx(4.0)


def test_printing_as_plasm_writes():
    assert format_value([0, 3.0, 13]) == "<0, 3, 13>"
    assert format_value([[1, 0.5], "a"]) == "<<1, 0.5>, 'a'>"
    assert format_value(run("CUBOID:<1, 1, 1>")).startswith("<polyhedral complex: dim 3")


# ------------------------------------------------------------------ errors
def test_unknown_name_suggests_and_places_a_caret():
    e = error_of("DEF a = 1;\nDEF b = Cubid:<1, 2>;", file="prog.psm")
    assert e.message == "unknown name `Cubid` (did you mean `CUBOID`?)"
    assert (e.file, e.line, e.column) == ("prog.psm", 2, 9)
    assert str(e).splitlines()[-1] == "    " + " " * 8 + "^^^^^"
    assert e.one_line() == "prog.psm:2:9: unknown name `Cubid` (did you mean `CUBOID`?)"
    assert isinstance(e, KinegraphError)


def test_typed_parameter_failure_names_the_parameter():
    e = error_of("DEF DOF (alpha::IsReal) = T:2:-18 ~ R:<1,2>:(PI/180 * alpha);\n\nDOF:<1, 2>")
    assert "`DOF` expects IsReal for `alpha`, got a sequence" in e.message
    assert (e.line, e.column) == (3, 1)
    e = error_of("DEF f (s::IsSeqOf:IsInt) = s; f:<1, 2.5>")
    assert "expects IsSeqOf:IsInt for `s`" in e.message
    e = error_of("DEF f (a, b::IsReal) = a; f:<1>")
    assert "`f` expects 2 arguments <a, b>" in e.message


@pytest.mark.parametrize("source, text, column", [
    ("DEF a = <1, 2;", "unbalanced `<`", 9),
    ("DEF a = (1 + 2;", "unbalanced `(`", 9),
    ("DEF a = [ID, ID;", "unbalanced `[`", 9),
    ("DEF a = 1 + 2);", "unbalanced `)`", 14),
    ("1 + % oops", "unterminated comment", 5),
    ("'abc", "unterminated string", 1),
    ("1 + $", "unexpected character `$`", 5),
    ("DEF = 3", "unexpected `=`", 5),
])
def test_syntax_errors(source, text, column):
    e = error_of(source)
    assert text in e.message
    assert (e.line, e.column) == (1, column)


def test_library_errors_are_reported_at_the_application():
    e = error_of("DEF a = 1;\nDEF b = 2;\n   CUBOID:<1, <2>>")
    assert (e.line, e.column) == (3, 4)
    assert "CUBOID" in e.message
    e = error_of("AA:3:<1, 2>")      # a Python TypeError inside AA, in the language's words
    assert e.line == 1 and "AA" in e.message
    assert "not a function" in error_of("3:4").message
    assert "division by zero" in error_of("1 / 0").message


def test_errors_inside_user_functions_point_into_the_body():
    e = error_of("DEF f (x::IsReal) =\n  x + Nope;\nf:1")
    assert (e.line, e.column) == (2, 7) and "unknown name `Nope`" in e.message


def test_a_value_defined_by_itself_is_an_error():
    assert "defined in terms of itself" in error_of("DEF a = b; DEF b = a; a").message


# ------------------------------------------------------------------ sandbox
@pytest.mark.parametrize("source, text", [
    ("#:1e12:1", "max_items"),
    ("0..1e12", "max_items"),
    ("0..1000000000000", "max_items"),
    ("##:100000:(#:100000:0)", "max_items"),
    ("CIRCLE:1:1000000000", "max_items"),
    ("SPHERE:1:<100000, 100000>", "max_cells"),
    ("CUBOID:(#:40:1)", "max_dim"),
    ("DEF f (n::IsInt) = f:(n + 1); f:0", "max_depth"),
    ("DEF f (n::IsInt) = IF:<K:(n > 0), K:1, K:1>:(f:n); f:0", "max_depth"),
])
def test_limits_refuse_before_allocating(source, text):
    e = error_of(source)
    assert isinstance(e, LimitError)
    assert text in e.message


def test_step_and_time_budgets():
    loop = "DEF f (n::IsInt) = IF:<K:(n > 0), K:0, K:0>:(LEN:(AA:ID:(0..300))); AA:f:(0..100000)"
    e = error_of(loop, max_steps=50_000)
    assert isinstance(e, LimitError) and "max_steps" in e.message
    e = error_of(loop, timeout=0.2)
    assert isinstance(e, LimitError) and "timeout" in e.message


def test_huge_numbers_do_not_run_away():
    assert isinstance(run("2 ** 1000"), int)
    assert "too large" in error_of("2 ** 10 ** 10").message


def test_no_file_or_python_access():
    lib = session().interpreter.library
    for name in ("TEXTURE", "EVAL", "EXEC", "IMPORT", "OPEN", "__IMPORT__", "GETATTR"):
        assert name not in lib
    assert "unknown name" in error_of("__import__:'os'").message
    with pytest.raises(PlasmError):
        parse("a.b")


# ------------------------------------------------------------------ the paper's programs
@pytest.fixture(scope="module")
def toolbox():
    return session(libraries=("geometry", "bezier", "motion"))


def test_bezier_of_the_paper_equals_BEZIER(toolbox):
    points = [[0, 0, 0], [1, 2, 0], [3, -1, 2], [4, 4, 4], [5, 0, 1.5], [6, 1, 0]]
    curve = toolbox.run("Bezier:" + format_value(points))
    reference = BEZIER(points)
    for u in np.linspace(0.0, 1.0, 100):
        assert np.allclose(np.asarray(curve([u]), float),
                           np.asarray(reference([u]), float).reshape(-1), rtol=0, atol=1e-12)


def test_geometry_and_motion_toolboxes(toolbox):
    assert toolbox.run("<Fact:0, Fact:5, BinCoeff:<4, 2>>") == [1, 120, 6]
    assert toolbox.run("<RMAX:<3, 9, 2, 7>, RMIN:<3, 9, 2, 7>>") == [9, 2]
    assert toolbox.run("Sampling:2") == [[0.0], [0.5], [1.0]]
    assert toolbox.run("ButLast:<1, 2, 3>") == [1, 2]
    cone = toolbox.run("TrunCone:<1, 2, 3>:12")
    assert np.allclose(cone.bounds[:, 2], [0, 3]) and np.isclose(cone.bounds[1, 0], 2)
    disc = toolbox.run("circle:(2*PI):2:24")
    assert disc.dim == 2 and np.isclose(disc.bounds[1, 0], 2)
    rows = toolbox.run("behaviour:<0, 10>:(AA:(Bezier:<<0, 0>, <1, 2>>)):2")
    assert rows == [[0.0, 0.0, 0.0], [5.0, 0.5, 1.0], [10.0, 1.0, 2.0]]


@pytest.mark.parametrize("source", [
    "CAT:(#:100000:(#:100000:0))",
    "DEF dbl = CAT ~ [ID, ID]; (dbl~dbl~dbl~dbl~dbl~dbl~dbl~dbl~dbl~dbl~dbl~dbl):(#:100:0)",
    "BEZIER:(#:10000:(#:10000:0))",
])
def test_shared_sequences_cannot_blow_up(source):
    e = error_of(source, max_items=20_000, max_cells=100_000)
    assert isinstance(e, LimitError)


def test_huge_shared_values_print_and_compare_in_bounded_time():
    big = run("#:100000:(#:100000:0)")
    assert len(format_value(big)) < 100_000
    assert "too large to compare" in error_of("(#:100:(#:100000:0)) == (#:100:(#:100000:0))").message


def test_a_parameter_check_failing_inside_a_library_call_is_placed_at_that_call():
    e = error_of("DEF DOF (alpha::IsReal) = alpha;\n  AA:DOF:<<1, 2>>")
    assert (e.line, e.column) == (2, 3) and "`DOF` expects IsReal for `alpha`" in e.message
