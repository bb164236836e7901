"""kinegraph.plasm against pyplasm itself: the expressions of
tools/pyplasm_reference.py, evaluated here and compared with pyplasm's answers.

pyplasm's answers come from the committed fixture tests/fixtures/pyplasm_reference.json
(recorded with ``make pyplasm-reference``) and, where a Python 3.10 with pyplasm
exists (``.venv310``, made by ``make pyplasm-venv``, or ``KINEGRAPH_PYPLASM_PYTHON``),
from pyplasm run live in a separate process under ``xvfb-run``.

Compared: bounding boxes within 1e-6 (relative to the size for coordinates beyond
1: pyplasm keeps float32 vertices), cell counts where both libraries cut a value
into the same cells, measures (length, area, volume) within 1e-6 relative, and
plain values (numbers, sequences, truth values, strings) exactly or within 1e-6.
Each case says which of these apply (see CASES and DIFFERENCES in the tool).
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import unavailable

ROOT = Path(__file__).resolve().parent.parent
FIXTURE = ROOT / "tests" / "fixtures" / "pyplasm_reference.json"
TOOL = ROOT / "tools" / "pyplasm_reference.py"


def _tool():
    spec = importlib.util.spec_from_file_location("pyplasm_reference", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


reference = _tool()
MODES = dict(reference.CASES) | {"program " + name: mode for name, mode, _ in reference.PROGRAMS}


@pytest.fixture(scope="module")
def ours():
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # PRINT and PRINTPOL print
        return reference.evaluate("kinegraph")


def _close(a, b, tol=1e-6) -> bool:
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def _same_value(a, b) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if isinstance(a, float) and isinstance(b, float):
        return _close(a, b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_value(x, y) for x, y in zip(a, b))
    return a == b


def differences(expression: str, theirs: dict, mine: dict) -> list[str]:
    """What differs between pyplasm's summary and kinegraph's (empty when they agree)."""
    if mine["kind"] != theirs["kind"]:
        return [f"kind {mine['kind']} ({mine.get('error', '')}) != pyplasm's {theirs['kind']}"]
    if theirs["kind"] == "value":
        if MODES.get(expression) == "differs":
            return []
        return [] if _same_value(mine["value"], theirs["value"]) else [
            f"value {mine['value']!r} != pyplasm's {theirs['value']!r}"]
    if theirs["kind"] != "pol":
        return []
    mode = MODES.get(expression, "all")
    if mode == "differs":
        return []
    out = []
    for side in (0, 1):
        a, b = mine["bbox"][side], theirs["bbox"][side]
        if len(a) != len(b) or not all(_close(x, y) for x, y in zip(a, b)):
            out.append(f"bounding box {mine['bbox']} != pyplasm's {theirs['bbox']}")
            break
    if mode != "bbox" and not _close(mine["measure"], theirs["measure"]):
        out.append(f"measure {mine['measure']!r} != pyplasm's {theirs['measure']!r}")
    if mode == "all" and mine["cells"] != theirs["cells"]:
        out.append(f"{mine['cells']} cells != pyplasm's {theirs['cells']}")
    return out


def _compare(theirs: dict, ours: dict) -> list[str]:
    failures = []
    for expression in [e for e, _ in reference.CASES] + ["program " + n for n, _, _ in reference.PROGRAMS]:
        if expression not in theirs:
            failures.append(f"{expression}: not in pyplasm's results (re-record the fixture)")
            continue
        for d in differences(expression, theirs[expression], ours[expression]):
            failures.append(f"{expression}: {d}")
    return failures


def test_kinegraph_agrees_with_the_recorded_pyplasm_answers(ours):
    recorded = json.loads(FIXTURE.read_text())
    assert recorded["pyplasm"].startswith("3.")
    failures = _compare(recorded["results"], ours)
    assert not failures, "\n".join(failures)


def test_the_cases_cover_at_least_150_pyplasm_names():
    names = set(json.loads(FIXTURE.read_text())["names"])
    import re

    used = {w for expression, _ in reference.CASES for w in re.findall(r"[A-Z][A-Z0-9_]*", expression)}
    covered = used & names
    assert len(covered) >= 150, sorted(names - covered)


LIVE = "the live pyplasm comparison"   # what unavailable() names


def _pyplasm_python() -> str | None:
    candidate = os.environ.get("KINEGRAPH_PYPLASM_PYTHON") or str(ROOT / ".venv310" / "bin" / "python")
    return candidate if Path(candidate).exists() else None




def test_kinegraph_agrees_with_pyplasm_run_live(ours, tmp_path):
    python = _pyplasm_python()
    xvfb = shutil.which("xvfb-run")
    if python is None or xvfb is None:
        unavailable(LIVE, "no Python 3.10 with pyplasm (make pyplasm-venv) or no xvfb-run; the fixture test compares")
    out = tmp_path / "live.json"
    run = subprocess.run([xvfb, "-a", python, str(TOOL), "pyplasm", str(out)], capture_output=True,
                         text=True, timeout=120)
    if run.returncode != 0 and "No module named 'pyplasm'" in run.stderr:
        unavailable(LIVE, f"{python} has no pyplasm (make pyplasm-venv installs it)")
    assert run.returncode == 0, run.stderr[-2000:]
    failures = _compare(json.loads(out.read_text())["results"], ours)
    assert not failures, "\n".join(failures)


def test_comparison_notices_a_wrong_answer():
    # the comparison itself can fail: a box, a measure and a count off by a little
    theirs = {"kind": "pol", "bbox": [[0.0], [1.0]], "cells": 2, "measure": 1.0}
    assert MODES["QUOTE([1, -1, 2])"] == "all"
    assert differences("QUOTE([1, -1, 2])", theirs, {**theirs, "bbox": [[0.0], [1.00001]]})
    assert differences("QUOTE([1, -1, 2])", theirs, {**theirs, "measure": 1.00001})
    assert differences("QUOTE([1, -1, 2])", theirs, {**theirs, "cells": 3})
    assert not differences("QUOTE([1, -1, 2])", theirs, {**theirs, "measure": 1.0 + 1e-9})
    assert math.isfinite(theirs["measure"])
