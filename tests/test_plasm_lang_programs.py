"""PLaSM programs: the paper's storyboard times, examples/arm.psm against
examples/arm_plasm.py, the command line and the studio's build_mesh."""

import json
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kinegraph.cli.main import main
from kinegraph.plasm.lang import PlasmError, build_mesh, session

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def test_storyboard_times_of_section_7_are_the_critical_path_numbers(capsys):
    s = session(libraries=("bezier", "motion"))
    tm = s.load(EXAMPLES / "luxo_storyboard.psm")
    assert main(["storyboard", str(EXAMPLES / "luxo_storyboard.toml"), "--json"]) == 0
    events = json.loads(capsys.readouterr().out)["events"]
    for k in range(9):
        assert tm[k] == pytest.approx(events[str(k)]["tm"], abs=1e-12)
        assert s.value(f"t{k}") == pytest.approx(events[str(k)]["t"], abs=1e-12)
        assert s.value(f"tt{k}") == pytest.approx(events[str(k)]["T"], abs=1e-12)


def test_arm_psm_has_the_figures_of_arm_plasm_py():
    from kinegraph.plasm.lang import run
    program = (EXAMPLES / "arm.psm").read_text()
    ours = run(program, file="arm.psm")
    theirs = runpy.run_path(str(EXAMPLES / "arm_plasm.py"))["animation"]
    assert ours.duration == pytest.approx(theirs.duration)
    for t in np.linspace(0.0, theirs.duration, 10):
        assert np.allclose(ours.evaluate(t).bounds(), theirs.evaluate(t).bounds(), atol=1e-9)


def test_the_static_animation_of_section_5_1_as_printed():
    """(STRUCT ~ AA:arm ~ AA:CSpath):(Sampling:18), with the paper's Bezier and Sampling."""
    from kinegraph.plasm.values import bounds3
    s = session(libraries=("bezier", "motion"))
    ours = s.run("""
        DEF rod = T:<1,2>:<-1,-18>:(CUBOID:<2,18,1>);
        DEF DOF (alpha::IsReal) = T:2:-18 ~ R:<1,2>:(PI/180 * alpha);
        DEF arm (a1,a2,a3::IsReal) = STRUCT:< rod, DOF:a1, rod, DOF:a2, rod, DOF:a3, rod >;
        DEF CSpath = Bezier:<<0,0,0>, <150,-120,90>, <-90,160,-150>, <60,45,135>>;
        (STRUCT ~ AA:arm ~ AA:CSpath):(Sampling:18)""")
    theirs = runpy.run_path(str(EXAMPLES / "arm_plasm.py"))["superimposition"]
    assert np.allclose(bounds3(ours, "test"), bounds3(theirs, "test"), atol=1e-9)


def test_luxo_psm_has_the_figures_of_luxo_py():
    from kinegraph.plasm.lang import run
    ours = run((EXAMPLES / "luxo.psm").read_text(), file="luxo.psm")
    theirs = runpy.run_path(str(EXAMPLES / "luxo.py"))["animation"]
    assert ours.duration == pytest.approx(theirs.duration)
    assert ours.key_times() == pytest.approx(theirs.key_times())
    assert ours.background == theirs.background
    for t in np.linspace(0.0, theirs.duration, 10):
        assert np.allclose(ours.evaluate(t).bounds(), theirs.evaluate(t).bounds(), atol=1e-9)


def test_plasm_command(tmp_path, capsys):
    assert main(["plasm", "-c", "<0, 3, 13>"]) == 0
    assert capsys.readouterr().out == "<0, 3, 13>\n"
    program = tmp_path / "p.psm"
    program.write_text("DEF sq (x::IsReal) = x * x;\nAA:sq:<1, 2, 3>\n")
    assert main(["plasm", str(program)]) == 0
    assert capsys.readouterr().out == "<1, 4, 9>\n"
    assert main(["plasm", "-c", "Cubid:<1, 2>"]) == 2
    err = capsys.readouterr().err
    assert "<-c>:1:1: unknown name `Cubid` (did you mean `CUBOID`?)" in err and "^^^^^" in err


def test_repl_keeps_definitions():
    code = "DEF a = 3;\na * 2\n(CUBOID:<1,\n 1, 1>)\nnope\n"
    out = subprocess.run([sys.executable, "-m", "kinegraph", "plasm"], input=code,
                         capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert out.returncode == 0
    lines = out.stdout.splitlines()
    assert lines[0] == "6"
    assert lines[1].startswith("<polyhedral complex: dim 3")
    assert "unknown name `nope`" in out.stdout


def test_psm_scripts_load_for_render_and_info(tmp_path, capsys):
    assert main(["info", str(EXAMPLES / "arm.psm")]) == 0
    assert "20 s" in capsys.readouterr().out
    still = tmp_path / "cube.psm"
    still.write_text("CUBOID:<1, 2, 3>")
    assert main(["info", str(still)]) == 0
    bad = tmp_path / "bad.psm"
    bad.write_text("DEF a = 1;\nCUBOID:<a, Nope>")
    assert main(["info", str(bad)]) == 2
    assert "bad.psm:2:12: unknown name `Nope`" in capsys.readouterr().err


def test_build_mesh_for_the_studio():
    mesh = build_mesh("DEF c = CUBOID:<1, 2, 3>; c + T:1:5:c", budget_s=5.0)
    assert np.allclose(mesh.bounds, [[0, 0, 0], [6, 2, 3]])
    with pytest.raises(PlasmError) as info:
        build_mesh("DEF a = 1;\n  Cuboid:<1, 1>:2", budget_s=5.0, file="node.psm")
    assert (info.value.line, info.value.column) == (2, 3)
    with pytest.raises(PlasmError) as info:
        build_mesh("DEF f (n::IsInt) = LEN:(AA:ID:(0..1000)); AA:f:(0..100000)", budget_s=0.2)
    assert "timeout" in info.value.message
