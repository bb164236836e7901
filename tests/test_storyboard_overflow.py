"""Storyboard durations whose sum along a path overflows, and strict ``--json`` output.

Every duration may be finite while a path's sum is not (1e308 + 1e308): that is an
error naming the segments and the overflow, never ``inf`` (or ``Infinity`` in JSON)
in the output, and never a numpy warning on stderr.
"""

import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from kinegraph.cli.common import json_text
from kinegraph.errors import FormatError, KinegraphError, StoryboardError
from kinegraph.storyboard import Storyboard

ROOT = Path(__file__).resolve().parent.parent
BIG = 1e308


def strict_loads(text: str):
    """JSON as RFC 8259 has it: NaN and Infinity fail the test."""
    return json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "kinegraph", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)


def segments_toml(*durations, names=True) -> str:
    out = []
    for k, d in enumerate(durations):
        out += ["[[segment]]", f"from = {k}", f"to = {k + 1}", f"duration = {d}"]
        if names:
            out.append(f'name = "s{k}"')
    return "\n".join(out) + "\n"


def one_line_error(result, *words):
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr  # no RuntimeWarning or traceback before it
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def test_cli_overflowing_series_is_one_line_error_naming_file_and_segments(tmp_path):
    board = tmp_path / "huge.toml"
    board.write_text(segments_toml("1e308", "1e308"))
    for extra in (["--json"], []):
        line = one_line_error(run_cli("storyboard", board, *extra),
                              "huge.toml", "'s0' (0→1)", "'s1' (1→2)", "overflow",
                              "1e+308 + 1e+308")
        assert "inf" not in line.replace("1.798e+308", "")


@pytest.mark.parametrize("value, shown", [("nan", "nan"), ("inf", "inf"), ("-inf", "-inf")])
def test_cli_non_finite_duration_is_named(tmp_path, value, shown):
    board = tmp_path / "bad.toml"
    board.write_text(segments_toml("1.0", value))
    one_line_error(run_cli("storyboard", board, "--json"), "bad.toml", "'s1'",
                   f"duration {shown}", "finite")


def test_cli_json_is_strict_for_the_example():
    result = run_cli("storyboard", ROOT / "examples" / "luxo_storyboard.toml", "--json")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    timeline = strict_loads(result.stdout)
    assert timeline["total"] > 0 and timeline["segments"]


def test_overflow_found_by_validate_too():
    sb = Storyboard()
    sb.segment(0, 1, BIG, name="a")
    sb.segment(1, 2, BIG, name="b")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(StoryboardError, match=r"'a' \(0→1\), segment 'b' \(1→2\).*overflow"):
            sb.validate()
        with pytest.raises(StoryboardError, match="overflow"):
            sb.schedule()


def test_large_durations_in_parallel_do_not_overflow():
    # the sum of all durations overflows, but no path's does: a valid storyboard
    sb = Storyboard(mode="average")
    sb.segment(0, 1, BIG, name="a")
    sb.segment(0, 1, 1.5e308, name="b")
    sb.segment(1, 2, 1.7e308, name="c")
    sb.segment(0, 2, 1.0, name="d")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warnings from the average times
        with pytest.raises(StoryboardError, match="'b' \\(0→1\\), segment 'c'"):
            sb.schedule()
    sb2 = Storyboard(mode="average")
    sb2.segment(0, 1, 1.7e308, name="a")
    sb2.segment(0, 1, 0.5, name="b")
    sb2.segment(1, 2, 1.0, name="c")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        timeline = sb2.schedule()
    strict_loads(json_text(timeline.to_dict(), "timeline"))
    # tm of event 1 is (t + T) / 2 with t = T = 1.7e308: t + T alone would overflow
    assert timeline.events[1].tm == 1.7e308


def test_overflow_through_a_nested_storyboard():
    inner = Storyboard(name="inner")
    inner.segment(0, 1, BIG, name="x")
    outer = Storyboard(name="outer")
    outer.segment(0, 1, name="shot", storyboard=inner)
    outer.segment(1, 2, BIG, name="after")
    with pytest.raises(StoryboardError, match="'shot'.*'after'.*overflow"):
        outer.schedule()


def test_flatten_of_a_tiny_inner_storyboard_in_a_huge_span_is_finite():
    inner = Storyboard()
    inner.segment(0, 1, 1e-300, name="x")
    outer = Storyboard()
    outer.segment(0, 1, 1e300, name="shot", storyboard=inner)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        leaves = outer.schedule().flatten()
    assert [(s.start, s.end) for s in leaves] == [(0.0, 1e300)]


@pytest.mark.parametrize("duration", [10 ** 400, float("nan"), float("inf"), -1.0, "3", [1.0]])
def test_bad_python_durations_are_storyboard_errors(duration):
    sb = Storyboard()
    sb.segment(0, 1, duration, name="a")
    with pytest.raises(StoryboardError, match="'a'"):
        sb.schedule()


def test_toml_overflow_through_from_toml_then_schedule():
    board = Storyboard.from_toml(segments_toml("1.5e308", "1.5e308", names=False))
    with pytest.raises(StoryboardError, match=r"segment 0→1, segment 1→2 in series"):
        board.schedule()
    with pytest.raises(FormatError):
        Storyboard.from_toml("[[segment]]\nfrom = 0\n")


# -- the strict JSON helper --------------------------------------------------------
def test_json_text_refuses_non_finite_naming_where():
    with pytest.raises(KinegraphError, match=r"board: events\.2\.t = inf"):
        json_text({"events": {2: {"t": float("inf")}}}, "board")
    with pytest.raises(KinegraphError, match=r"x: a\[1\] = nan"):
        json_text({"a": [1.0, float("nan")]}, "x")


def test_json_text_null_for_non_finite_and_numpy_values():
    import numpy as np

    text = json_text({"r": (-np.inf, np.float64(2.0)), "n": np.int64(3), "ok": np.bool_(True),
                      "a": np.array([1.0, np.nan]), 4: None},
                     "info", null_for_nonfinite=True)
    assert strict_loads(text) == {"r": [None, 2.0], "n": 3, "ok": True, "a": [1.0, None],
                                  "4": None}


def test_info_json_of_unbounded_dof_is_strict(tmp_path):
    # a DOF without a range is unbounded (-inf, inf): written as null, not -Infinity
    script = tmp_path / "free.py"
    script.write_text(
        "import kinegraph as kg\n"
        "def build(x=0.0):\n"
        "    return kg.Node('box', mesh=kg.cuboid((1, 1, 1)), translation=(x, 0, 0))\n"
        "model = kg.Model('free', build)\n"
        "animation = kg.Animation(model, duration=1.0, fps=4)\n")
    result = run_cli("info", script, "--json")
    assert result.returncode == 0, result.stderr
    info = strict_loads(result.stdout)
    assert info["dofs"]["free.x"]["range"] == [None, None]
