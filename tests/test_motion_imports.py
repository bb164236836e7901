"""The motion modules import each other in one direction only (no cycles), and only
at module level."""

import ast
from pathlib import Path

import kinegraph.motion

MOTION = Path(kinegraph.motion.__file__).parent


def _imports(path: Path) -> tuple[set[str], list[int]]:
    """(motion modules imported at module level, lines of imports inside functions)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top, nested = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("kinegraph"):
            if node in tree.body:
                top.add(node.module)
            else:
                nested.append(node.lineno)
    return {m.rsplit(".", 1)[-1] for m in top if m.startswith("kinegraph.motion.")}, nested


def test_motion_modules_have_no_import_cycle_and_no_function_level_imports():
    graph = {}
    for path in MOTION.glob("*.py"):
        if path.name == "__init__.py":
            continue
        top, nested = _imports(path)
        assert not nested, f"{path.name} imports inside a function at lines {nested}"
        graph[path.stem] = top & {p.stem for p in MOTION.glob("*.py")}

    done, active = set(), []

    def visit(name):
        assert name not in active, f"import cycle: {' -> '.join(active + [name])}"
        if name in done:
            return
        active.append(name)
        for other in sorted(graph[name]):
            visit(other)
        active.pop()
        done.add(name)

    for name in sorted(graph):
        visit(name)
    assert {"curves", "arclength", "hermite", "euler", "quaternion"} <= done
