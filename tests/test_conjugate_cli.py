"""`kinegraph conjugate` through a real subprocess."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

ROOT = Path(__file__).resolve().parents[1]
EXE = Path(sys.executable).with_name("kinegraph")


def _run(*args, cwd=ROOT):
    return subprocess.run([str(EXE), "conjugate", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_groove_problem_json_and_stl(tmp_path):
    out = tmp_path / "groove.stl"
    proc = _run(ROOT / "examples/conjugate/bullnose_groove.toml", "-o", out, "--grid", 48, 16,
                "--json")
    assert proc.returncode == 0, proc.stderr
    diag = json.loads(proc.stdout)
    assert diag["watertight"] and diag["roots_found"] > 0 and diag["max_residual"] < 1e-9
    assert diag["sliding_regions"] and diag["singular_points"] == 0
    mesh = trimesh.load(out)
    assert len(mesh.faces) == diag["triangles"] and mesh.is_watertight


def test_disc_cam_problem_and_no_trim(tmp_path):
    out = tmp_path / "cam.ply"
    proc = _run(ROOT / "examples/conjugate/disc_cam.toml", "-o", out, "--json", "--no-trim")
    assert proc.returncode == 0, proc.stderr
    v = np.asarray(trimesh.load(out).vertices)
    # the file stores float32 coordinates: about 7 significant digits
    assert np.abs(np.hypot(v[:, 0] + 10, v[:, 1]) - 50).max() < 1e-4


def test_missing_key_and_unknown_symbol_give_one_line_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[cutter]\ntype = "generic"\nr = 2.0\nh = 10.0\n[motion.cutter]\na = "t"\n'
                   '[time]\nstart = 0.0\nend = 1.0\n')
    proc = _run(bad)
    assert proc.returncode == 2
    assert "the key 'd' is missing" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    bad.write_text('[cutter]\ntype = "bull-nose"\nd = 10.0\nr = 2.0\nh = 10.0\n'
                   '[motion.cutter]\na = "20*s"\n[time]\nstart = 0.0\nend = 1.0\n')
    proc = _run(bad)
    assert proc.returncode == 2 and "unknown symbol(s) s" in proc.stderr
    bad.write_text('[cutter]\ntype = "bull-nose"\nd = 10.0\nr = 2.0\nh = 10.0\n'
                   '[motion.cutter]\na = "20*t"\n')
    proc = _run(bad)
    assert proc.returncode == 2 and "[time] is missing" in proc.stderr


def test_examples_run(tmp_path):
    for name in ("cutter_path", "general_surface", "spline_path"):
        proc = _run(ROOT / f"examples/conjugate/{name}.toml", "--grid", 32, 16, "--json")
        assert proc.returncode == 0, proc.stderr
        assert json.loads(proc.stdout)["roots_found"] > 0


def test_problem_tables_reject_misspelt_keys_and_wrong_types():
    from kinegraph.conjugate.problem import Problem
    from kinegraph.errors import ConjugateError

    def problem(**tables):
        data = {"cutter": {"type": "ball", "d": 10.0, "h": 20.0},
                "motion": {"cutter": {"a": "20*t"}}, "time": {"start": 0.0, "end": 1.0}}
        data.update(tables)
        return Problem.from_dict(data, "p.toml")

    assert problem(grid={"u": 8, "t": 8}, solver={"trim": False}).grid == (8, 8)
    cases = [
        (dict(grid={"n": 8, "t": 8}), r"\[grid\]: unknown key\(s\) 'n'; valid keys are u, v, t"),
        (dict(solver=3), r"\[solver\] must be a table"),
        (dict(solver={"trim": "false"}), r"\[solver\] trim = 'false' must be true or false"),
        (dict(cutter={"type": "ball", "d": 10.0, "h": 20.0, "radius": 2.0}),
         r"\[cutter\]: unknown key\(s\) 'radius'"),
        (dict(tiem={"start": 0.0}), r"unknown key\(s\) 'tiem'; valid top-level"),
        (dict(motion={"cutter": "20*t"}), r"\[motion\]: \[cutter\] must be a table"),
        (dict(motion={"cutter": {"a": True}}), r"\[motion.cutter\] a = True must be"),
        (dict(motion={"cutter": {"start": {"a": 0.0}, "end": "x"}}),
         r"\[motion.cutter\]: \[end\] must be a table"),
        (dict(cutter={"type": "drill", "d": 10.0, "h": 20.0, "point_angle": 190.0}),
         r"point_angle = .*190°.* 0 < point_angle ≤ π"),
    ]
    for tables, message in cases:
        with pytest.raises(ConjugateError, match=message):
            problem(**tables)


def test_video_takes_size_fps_and_duration(tmp_path):
    import av

    film = tmp_path / "groove.mp4"
    proc = _run(ROOT / "examples/conjugate/bullnose_groove.toml", "--grid", 32, 12, "--video", film,
                "--size", "96x64", "--fps", 6, "--duration", 1.5)
    assert proc.returncode == 0, proc.stderr
    with av.open(str(film)) as container:
        frames = [f for f in container.decode(video=0)]
    assert len(frames) == 9 and (frames[0].width, frames[0].height) == (96, 64)
    bad = _run(ROOT / "examples/conjugate/bullnose_groove.toml", "--video", tmp_path / "x.mp4",
               "--duration", "-1")
    assert bad.returncode == 2 and "--duration" in bad.stderr and len(bad.stderr.splitlines()) == 1
    assert not (tmp_path / "x.mp4").exists()
