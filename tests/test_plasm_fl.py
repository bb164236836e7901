"""FL combinators of kinegraph.plasm: PLaSM semantics, composition, lifted arithmetic."""

import numpy as np
import pytest

from kinegraph.errors import PlasmError
from kinegraph.plasm import (
    AA,
    AL,
    AR,
    CAT,
    COMP,
    CONS,
    COS,
    DISTL,
    DISTR,
    DIV,
    FIRST,
    FROMTO,
    ID,
    IF,
    INSL,
    INSR,
    INTSTO,
    LAST,
    LEN,
    LIST,
    REPEAT,
    REVERSE,
    S1,
    S2,
    S3,
    S10,
    SEL,
    SIN,
    SUB,
    TAIL,
    TRANS,
    TREE,
    XCAT,
    K,
    Sampling,
)


def test_comp_applies_right_to_left_and_at_operator_matches():
    def inc(x):
        return x + 1

    def dbl(x):
        return 2 * x

    assert COMP([inc, dbl])(5) == 11
    assert (AA(inc) @ AA(dbl))([1, 2]) == [3, 5]
    assert (REVERSE @ TAIL @ REVERSE)([1, 2, 3, 4]) == [1, 2, 3]  # the paper's ButLast


def test_aa_cons_k_id():
    assert AA(lambda x: x * x)([1, 2, 3]) == [1, 4, 9]
    assert CONS([S1, S2, K(7)])([4, 5]) == [4, 5, 7]
    assert K(3)("anything") == 3
    assert ID([1, 2]) == [1, 2]


def test_distl_distr_trans_cat_xcat():
    assert DISTL([0, [1, 2, 3]]) == [[0, 1], [0, 2], [0, 3]]
    assert DISTR([[1, 2, 3], 0]) == [[1, 0], [2, 0], [3, 0]]
    assert TRANS([[1, 2, 3], [4, 5, 6]]) == [[1, 4], [2, 5], [3, 6]]
    assert CAT([[1], [2, 3], []]) == [1, 2, 3]
    assert XCAT([0, [1, 2], 3]) == [0, 1, 2, 3]
    assert AL([0, [1, 2]]) == [0, 1, 2] and AR([[1, 2], 3]) == [1, 2, 3]


def test_insr_insl_tree_fold_in_their_own_order():
    def pair(p):
        return f"({p[0]}{p[1]})"

    assert INSR(pair)(["a", "b", "c"]) == "(a(bc))"
    assert INSL(pair)(["a", "b", "c"]) == "((ab)c)"
    assert TREE(pair)(["a", "b", "c", "d"]) == "((ab)(cd))"
    assert INSR(SUB)([10, 4, 1]) == 10 - (4 - 1)
    assert INSL(SUB)([10, 4, 1]) == (10 - 4) - 1
    rmax = TREE(lambda p: p[0] if p[0] > p[1] else p[1])  # the paper's RMAX
    assert rmax([3, 9, 2, 7, 5]) == 9


def test_sequence_helpers():
    assert LEN([1, 2, 3]) == 3
    assert REVERSE([1, 2, 3]) == [3, 2, 1]
    assert TAIL([1, 2, 3]) == [2, 3]
    assert FIRST([1, 2, 3]) == 1 and LAST([1, 2, 3]) == 3
    assert S3([5, 6, 7]) == 7 and SEL(2)([5, 6, 7]) == 6
    assert S10(list(range(1, 11))) == 10
    assert LIST(4) == [4]
    assert INTSTO(4) == [1, 2, 3, 4]
    assert FROMTO([0, 3]) == [0, 1, 2, 3]
    assert REPEAT(3)(0.5) == [0.5, 0.5, 0.5]


def test_if_chooses_by_predicate():
    sign = IF([lambda x: x >= 0, K("+"), K("-")])
    assert sign(2) == "+" and sign(-1) == "-"


def test_lifted_arithmetic_builds_functions_like_the_papers_truncone():
    r1, r2 = 1.0, 3.0
    x = K(r1) + S1 * (K(r2) - K(r1))
    assert x([0.5, 0.0]) == pytest.approx(2.0)
    f = x * (COS @ S2)  # parentheses: in Python @ binds like *, in PLaSM ~ binds tighter
    assert f([0.5, np.pi]) == pytest.approx(-2.0)
    # on coordinate arrays (how MAP evaluates it)
    u = np.array([0.0, 1.0])
    assert np.allclose((2 * S1 + 1)([u]), [1.0, 3.0])
    assert np.allclose(CONS([COS, SIN])(np.array([0.0])), [[1.0], [0.0]])


def test_the_papers_sampling_written_with_fl_matches_sampling():
    n = 18
    fl_sampling = (AA(LIST) @ AA(DIV) @ DISTR)([FROMTO([0, n]), n])
    assert [s[0] for s in fl_sampling] == pytest.approx(Sampling(n))
    assert len(fl_sampling) == n + 1


@pytest.mark.parametrize("call, words", [
    (lambda: S3([1, 2]), ["S3", "2 element"]),
    (lambda: TRANS([[1, 2], [3]]), ["TRANS", "equal length"]),
    (lambda: DISTL([1, 2, 3]), ["DISTL", "pair"]),
    (lambda: INSR(SUB)([]), ["INSR", "empty"]),
    (lambda: AA(ID)(5), ["AA", "sequence"]),
    (lambda: SEL(0), ["SEL", "from 1"]),
    (lambda: IF([ID, ID]), ["IF", "predicate"]),
])
def test_errors_name_the_operator(call, words):
    with pytest.raises(PlasmError) as info:
        call()
    for w in words:
        assert w in str(info.value)
