"""Problem files never run code: hostile expressions are refused, through the CLI
(one line, exit code 2, naming the file, the key and the token) and the API."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from kinegraph.conjugate.problem import load_problem
from kinegraph.errors import ConjugateError

ROOT = Path(__file__).resolve().parents[1]

# (expression with {m} for the marker path, token the message must quote)
HOSTILE = {
    "import": ("__import__('os').system('touch {m}') + t", "'__import__'"),
    "attribute": ("t.__class__.__base__.__subclasses__()", "'t.__class__'"),
    "lambda": ("(lambda: __import__('os').system('touch {m}'))()", "lambda"),
    "comprehension": ("[__import__('os').system('touch {m}') for x in (1,)]", "comprehensions"),
    "subscript": ("t[__import__('os').system('touch {m}')]", "subscripts"),
    "dunder": ("__builtins__", "'__builtins__'"),
    "keyword": ("log(t, base=__import__('os').system('touch {m}'))", "'base='"),
    "string": ("'{m}'", "strings"),
    "long": ("+".join(["t"] * 600), "at most 1000"),
    "deep": ("(" * 300 + "t" + ")" * 300, "deep"),
    "sympy name": ("Piecewise((t, t < 1), (1, True))", "'Piecewise'"),
}

# Where an expression may stand in a problem file, and the key the error must name.
PLACES = {
    "motion": ("[motion.cutter] a", lambda e: _file(motion=f"a = {e}")),
    "blank": ("[motion.blank] psi", lambda e: _file(motion='a = "20*t"', blank=f"psi = {e}")),
    "surface": ("[cutter] y", lambda e: _file(y=e)),
}


def _file(motion='a = "t"', blank="", y='"v"'):
    return (f'[cutter]\ntype = "surface"\nx = "u"\ny = {y}\nz = "0"\nu = [0.0, 1.0]\n'
            f'v = [0.0, 1.0]\n[motion.cutter]\n{motion}\n'
            + (f"[motion.blank]\n{blank}\n" if blank else "")
            + "[time]\nstart = 0.0\nend = 1.0\n")


def _write(tmp_path, name, place):
    marker = tmp_path / "marker"
    text, token = HOSTILE[name]
    key, build = PLACES[place]
    path = tmp_path / f"{name.replace(' ', '_')}.toml"
    # A JSON string is a valid TOML basic string (the same escapes).
    path.write_text(build(json.dumps(text.format(m=marker))), encoding="utf-8")
    return path, marker, key, token


@pytest.mark.parametrize("place", sorted(PLACES))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_problem_files_are_refused_by_the_api(tmp_path, name, place):
    path, marker, key, token = _write(tmp_path, name, place)
    with pytest.raises(ConjugateError) as err:
        load_problem(path)
    msg = err.value.one_line()
    assert str(path) in msg and key in msg and token in msg
    assert not marker.exists()


@pytest.mark.parametrize("name,place", [("import", "motion"), ("attribute", "surface"),
                                        ("lambda", "blank"), ("deep", "motion"),
                                        ("keyword", "surface")])
def test_hostile_problem_files_are_refused_by_the_cli(tmp_path, name, place):
    path, marker, key, token = _write(tmp_path, name, place)
    out = tmp_path / "out.stl"
    proc = subprocess.run([sys.executable, "-m", "kinegraph", "conjugate", str(path), "-o",
                           str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinegraph: error: ")
    assert str(path) in lines[0] and key in lines[0] and token in lines[0]
    assert not marker.exists() and not out.exists()


def test_a_valid_file_with_power_written_caret_solves(tmp_path):
    path = tmp_path / "caret.toml"
    path.write_text(_file(motion='a = "20*t"\nb = "2*t^2"'), encoding="utf-8")
    problem = load_problem(path)
    assert str(problem.motion.cutter.b) == "2*t**2"


@pytest.mark.parametrize("name", ["import", "lambda", "comprehension", "keyword", "subscript"])
def test_hostile_strings_are_refused_by_the_python_api(tmp_path, name):
    from kinegraph.conjugate.cams import LiftLaw
    from kinegraph.conjugate.symbolic import Motion, Surface

    marker = tmp_path / "marker"
    text = HOSTILE[name][0].format(m=marker)
    calls = {"motion.blank.psi": lambda: Motion.of(blank={"psi": text}),
             "surface 'hostile' x": lambda: Surface.from_expressions(text, "v", "0",
                                                                    name="hostile"),
             "lift law": lambda: LiftLaw.smooth(text)}
    for where, call in calls.items():
        with pytest.raises(ConjugateError, match=f"^{where}: "):
            call()
    assert not marker.exists()
