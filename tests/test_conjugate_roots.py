"""Root finding shared by the envelope scan and the fold finder, and the
conjugate package's import graph."""

import ast
import math
import pathlib

import numpy as np

from kinegraph.conjugate.roots import circle_roots, double_root, regula_falsi, trig_coefficients, trig_model_holds


def test_regula_falsi_refines_every_bracket_at_once():
    # cos(x) − c on brackets around its roots, one c per bracket, some exact at an end
    c = np.array([0.0, 0.3, -0.7, 0.99, 1.0])
    a = np.array([1.0, 1.0, 1.5, 0.0, 0.0])
    b = np.array([2.0, 1.5, 2.5, 0.5, 1.0])
    f = lambda idx, x: np.cos(x) - c[idx]          # noqa: E731
    fa, fb = f(np.arange(5), a), f(np.arange(5), b)
    roots, iters = regula_falsi(f, a, b, fa, fb, xtol=1e-14)
    assert np.allclose(roots, np.arccos(c), atol=1e-12, rtol=0)
    assert 1 <= iters < 100


def _con(A, B, C):
    return lambda g, v, ti: A[ti] * np.cos(v) + B[ti] * np.sin(v) + C[ti]


def test_the_closed_forms_on_a_circle_are_the_roots():
    rng = np.random.default_rng(3)
    A, B = rng.normal(size=50), rng.normal(size=50)
    R = np.hypot(A, B)
    C = rng.uniform(-0.95, 0.95, 50) * R
    ti = np.arange(50)
    con = _con(A, B, C)
    assert trig_model_holds(con, np.zeros(50), ti)
    A2, B2, C2 = trig_coefficients(con, np.zeros(50), ti)
    assert np.allclose([A2, B2, C2], [A, B, C], atol=1e-14)
    rising, falling = circle_roots(A, B, C)
    assert np.allclose(con(0, rising, ti), 0, atol=1e-12)
    assert np.allclose(con(0, falling, ti), 0, atol=1e-12)
    h = 1e-6      # con rises through the first root and falls through the second
    assert np.all(con(0, rising + h, ti) > con(0, rising - h, ti))
    assert np.all(con(0, falling + h, ti) < con(0, falling - h, ti))
    # where the roots merge (R = |C|) the double root is the touching extremum
    for sign in (1.0, -1.0):
        v = double_root(A, B, sign * R)
        assert np.all((v >= 0) & (v < 2 * math.pi))
        assert np.allclose(con(0, v, ti) - C + sign * R, 0, atol=1e-12)
    # a non-trigonometric condition is recognised as such
    assert not trig_model_holds(lambda g, v, ti: np.cos(2 * v), np.zeros(4), np.arange(4))


def _module_imports(root: pathlib.Path):
    names = {}
    for f in (root / "kinegraph" / "conjugate").rglob("*.py"):
        parts = f.relative_to(root).with_suffix("").parts
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    graph = {}
    for name, f in names.items():
        deps = set()
        for node in ast.parse(f.read_text(encoding="utf-8")).body:    # module level only
            if isinstance(node, ast.ImportFrom) and node.module in names:
                deps.add(node.module)
                deps |= {f"{node.module}.{a.name}" for a in node.names} & names.keys()
        graph[name] = deps - {name, "kinegraph.conjugate"}
    return graph


def test_the_conjugate_modules_import_without_a_cycle():
    graph = _module_imports(pathlib.Path(__file__).resolve().parents[1])
    assert "kinegraph.conjugate.envelope.driver" in graph
    state = {}

    def visit(m, path):
        if state.get(m) == "open":
            raise AssertionError("import cycle: " + " → ".join(path[path.index(m):] + [m]))
        if state.get(m) is None:
            state[m] = "open"
            for d in sorted(graph.get(m, ())):
                visit(d, path + [m])
            state[m] = "done"

    for m in sorted(graph):
        visit(m, [])
