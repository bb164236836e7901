"""How kinegraph's modules import each other: no cycles, nothing heavy at start-up,
and every import inside a function says why it is there."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "kinegraph"
HEAVY = ("numba", "sympy", "av", "trimesh", "moderngl", "manifold3d")
# Packages whose imports are held to the stricter rules below: no cycles even through
# imports inside functions, and a reason beside each such import.
STRICT = ("animation", "conjugate", "geometry", "io", "motion", "plasm", "render", "scene", "storyboard",
          "studio", "validate", "vectors", "budgets", "expressions", "srepr")


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _imports(path: Path, top_level_only: bool):
    """(import node, kinegraph modules it names) for each import in the file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    for node in nodes:
        names = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in MODULES else node.module
                     for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        if names:
            yield node, {n for n in names if n in MODULES}


def _graph(top_level_only: bool, within=None) -> dict[str, set[str]]:
    graph = {}
    for name, path in MODULES.items():
        if within is not None and not name.startswith(within):
            continue
        deps = set().union(*(d for _, d in _imports(path, top_level_only)), set())
        # a package importing its own submodules (its __init__) is not a cycle
        graph[name] = {d for d in deps if d != name and not name.startswith(d + ".")}
    return graph


def _cycle(graph) -> list[str] | None:
    """One import cycle in ``graph`` (as a list of modules), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state and (found := visit(d)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_module_imports_one_that_imports_it_back_at_load_time():
    assert _cycle(_graph(top_level_only=True)) is None


@pytest.mark.parametrize("package", STRICT)
def test_no_cycles_even_through_imports_inside_functions(package):
    graph = _graph(top_level_only=False, within=f"kinegraph.{package}")
    assert _cycle(graph) is None


@pytest.mark.parametrize("package", STRICT)
def test_imports_inside_functions_say_why(package):
    unexplained = []
    for name, path in MODULES.items():
        if not name.startswith(f"kinegraph.{package}"):
            continue
        lines = path.read_text(encoding="utf-8").splitlines()
        for node, _ in _imports(path, top_level_only=False):
            if node.col_offset > 0 and "start-up" not in lines[node.lineno - 1]:
                unexplained.append(f"{path.name}:{node.lineno}: {lines[node.lineno - 1].strip()}")
    assert not unexplained, "imports inside functions without a reason:\n" + "\n".join(unexplained)


def test_the_command_line_and_the_light_packages_load_nothing_heavy():
    code = ("import sys, contextlib, io\n"
            "import kinegraph.geometry, kinegraph.plasm, kinegraph.render, kinegraph.scene\n"
            "import kinegraph.storyboard, kinegraph.validate\n"
            "from kinegraph.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
