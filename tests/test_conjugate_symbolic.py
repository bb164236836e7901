"""Symbolic model of the conjugate-surface problem: parsing, errors, derivation, cache."""

import json

import numpy as np
import pytest
import sympy as sp

from kinegraph.conjugate import derivation, symbolic
from kinegraph.conjugate.derivation import derive
from kinegraph.conjugate.symbolic import Motion, Surface, parse_expression
from kinegraph.errors import ConjugateError

PLANE = Surface.from_expressions("u", "v", "0", (-1, 1), (-1, 1), name="plane")


def test_unknown_symbols_are_named_with_the_allowed_ones():
    with pytest.raises(ConjugateError) as err:
        parse_expression("20*t + w*q", "motion.cutter.a", ("t",))
    msg = str(err.value)
    assert "q, w" in msg and "allowed symbols are t" in msg and "motion.cutter.a" in msg


def test_surface_must_depend_on_u_and_v():
    with pytest.raises(ConjugateError, match="does not depend on v"):
        Surface.from_expressions("u", "2*u", "0", name="line")
    with pytest.raises(ConjugateError, match="curve, not a surface"):
        Surface.from_expressions("u + v", "0", "0", name="degenerate")


# Piecewise is outside the expression grammar of files, so it is given as SymPy.
@pytest.mark.parametrize("expr,fn", [("abs(t - 0.5)", "Abs"), ("sign(t)", "sign"),
                                     ("floor(3*t)", "floor"),
                                     (sp.Piecewise((symbolic.t, symbolic.t < 1), (1, True)),
                                      "Piecewise")])
def test_non_differentiable_motion_names_the_parameter(expr, fn):
    with pytest.raises(ConjugateError) as err:
        Motion.of(cutter={"phi": expr})
    assert "motion.cutter.phi" in str(err.value) and fn in str(err.value)


def test_unknown_motion_parameter():
    with pytest.raises(ConjugateError, match="valid: a, b, c, theta, phi, psi"):
        Motion.of(blank={"alpha": "t"})


def test_condition_of_contact_matches_definition():
    motion = Motion.of(cutter={"a": "3*t", "theta": "0.4*sin(t)"},
                       blank={"psi": "0.7*t", "b": "t**2"})
    d = derive(PLANE, motion, use_disk=False)
    rng = np.random.default_rng(1)
    uu, vv, tt = rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50), rng.uniform(0, 2, 50)
    # v2 is the analytic time derivative of r2: compare with central differences
    h = 1e-6
    fd = (d.r2(uu, vv, tt + h) - d.r2(uu, vv, tt - h)) / (2 * h)
    assert np.abs(fd - d.v2(uu, vv, tt)).max() < 1e-6
    con = np.einsum("in,in->n", d.n2(uu, vv, tt), d.v2(uu, vv, tt))
    assert np.allclose(d.con(uu, vv, tt), con, atol=1e-12)
    # the factored form n1 · W r1 used by the solver gives the same numbers
    sf = d.surface(uu, vv, ("r1", "n1"))
    w = d.twist(tt)
    vel = np.einsum("nij,jn->in", w[:, :, :3], sf["r1"]) + w[:, :, 3].T
    assert np.allclose(np.einsum("in,in->n", sf["n1"], vel), con, atol=1e-12)
    # M21 = M2^-1 M1 maps r1 to r2
    m = d.transform(tt)
    r2 = np.einsum("nij,jn->in", m[:, :3, :3], sf["r1"]) + m[:, :3, 3].T
    assert np.allclose(r2, d.r2(uu, vv, tt), atol=1e-12)


def test_linear_in_betweening_of_24_values():
    motion = Motion.linear({"a": 1.0, "psi": 0.0}, {"a": 3.0, "psi": 1.0}, None, {"c": 4.0},
                           start=0.0, end=2.0)
    f = sp.lambdify(symbolic.t, motion.cutter.a)
    assert f(1.0) == pytest.approx(2.0)
    assert sp.lambdify(symbolic.t, motion.blank.c)(0.5) == pytest.approx(1.0)


def test_derivations_are_cached_in_memory_and_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv("KINEGRAPH_CACHE_DIR", str(tmp_path))
    motion = Motion.of(cutter={"a": "5*t", "psi": "0.25*t"})
    first = derive(PLANE, motion)
    assert first.from_cache == "no" and list(tmp_path.rglob("*.json"))
    assert derive(PLANE, motion) is first
    derivation._MEMORY.pop(first.key)
    again = derive(PLANE, motion)
    assert again.from_cache == "disk" and again.seconds == 0.0
    pts = (np.array([0.3]), np.array([-0.2]), np.array([0.6]))
    assert np.allclose(again.con(*pts), first.con(*pts))


def _cached_file(tmp_path, monkeypatch, motion):
    monkeypatch.setenv("KINEGRAPH_CACHE_DIR", str(tmp_path))
    first = derive(PLANE, motion)
    derivation._MEMORY.pop(first.key)
    (path,) = tmp_path.rglob(f"{first.key}.json")
    return first, path


def test_a_cache_file_of_garbage_bytes_is_ignored_and_rebuilt(tmp_path, monkeypatch):
    first, path = _cached_file(tmp_path, monkeypatch, Motion.of(cutter={"a": "7*t"}))
    path.write_bytes(b"\x00\xff\xfe garbage {[" * 50)
    again = derive(PLANE, Motion.of(cutter={"a": "7*t"}))
    assert again.from_cache == "no" and again.exprs == first.exprs
    derivation._MEMORY.pop(first.key)
    assert derive(PLANE, Motion.of(cutter={"a": "7*t"})).from_cache == "disk"  # rewritten


def test_a_hostile_cache_entry_runs_nothing_and_is_rebuilt(tmp_path, monkeypatch):
    first, path = _cached_file(tmp_path, monkeypatch, Motion.of(cutter={"b": "3*t"}))
    marker = tmp_path / "marker"
    data = json.loads(path.read_text())
    data["exprs"]["con"] = [f"__import__('os').system('touch {marker}')"]
    # SymPy's functions sympify a string argument, which used to reach eval
    hostile = f"__import__('os').system('touch {marker}')"
    data["exprs"]["r2"][0] = f"Add(Symbol('t', real=True), sin({hostile!r}))"
    path.write_text(json.dumps(data))
    again = derive(PLANE, Motion.of(cutter={"b": "3*t"}))
    assert again.from_cache == "no" and again.exprs == first.exprs
    assert not marker.exists()
    assert "__import__" not in path.read_text()


@pytest.mark.parametrize("text", [
    "__import__('os')", "Symbol('t', real=True).__class__", "Function('f')(Symbol('t', real=True))",
    "sin('t')", "Float('1' * 3)", "Symbol('x', real=True)", "Symbol('t')", "Integer(2.5)",
    "Add(" * 400 + ")" * 400, "lambda: 1", "[Integer(1)]"])
def test_stored_expressions_outside_the_whitelist_are_refused(text):
    from kinegraph.srepr import read_srepr

    with pytest.raises(ConjugateError):
        read_srepr(text, symbolic.SYMBOLS, "cache", ConjugateError)


def test_every_example_derivation_round_trips_through_the_cache_format():
    from pathlib import Path

    from kinegraph.conjugate.derivation import Derivation
    from kinegraph.conjugate.problem import load_problem

    for path in sorted(Path(__file__).resolve().parents[1].glob("examples/conjugate/*.toml")):
        problem = load_problem(path)
        if not isinstance(problem.motion, Motion):
            continue   # piecewise motions derive per piece, tested through the solver
        surfaces = [problem.cutter] if isinstance(problem.cutter, Surface) else \
            problem.cutter.patches()[:2]
        for surface in surfaces:
            d = derive(surface, problem.motion, use_disk=False)
            back = Derivation.from_json(json.loads(json.dumps(d.to_json())), "disk")
            assert back.exprs == d.exprs, path.name


@pytest.mark.parametrize("text", [
    "Pow(Integer(2), Integer(1000000000000))",
    "floor(exp(exp(exp(Integer(100)))))",
    "Mul(Integer(" + "9" * 1300 + "), Symbol('t', real=True))",
])
def test_stored_expressions_too_large_to_build_are_refused(text):
    from kinegraph.srepr import read_srepr

    with pytest.raises(ConjugateError, match="beyond|at most 4096 bits"):
        read_srepr(text, symbolic.SYMBOLS, "cache", ConjugateError)
