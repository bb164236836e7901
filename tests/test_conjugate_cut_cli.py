"""The [blank] table and `kinegraph conjugate --cut`."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from kinegraph.conjugate.problem import Problem
from kinegraph.errors import ConjugateError

ROOT = Path(__file__).resolve().parents[1]
EXE = Path(sys.executable).with_name("kinegraph")
GROOVE = ROOT / "examples/conjugate/bullnose_groove.toml"


def _run(*args):
    return subprocess.run([str(EXE), "conjugate", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def _problem(blank, source="p.toml"):
    data = {"cutter": {"type": "ball", "d": 10.0, "h": 20.0},
            "motion": {"cutter": {"a": "20*t"}}, "time": {"start": 0.0, "end": 1.0},
            "blank": blank}
    return Problem.from_dict(data, source)


def test_blank_tables(tmp_path):
    box = _problem({"type": "cuboid", "min": [0, -5, -5], "max": [10, 5, 2]}).blank
    assert box.is_watertight and box.volume == pytest.approx(10 * 10 * 7)
    drum = _problem({"type": "cylinder", "radius": 4, "height": 10, "axis": "y",
                     "segments": 256}).blank
    assert drum.volume == pytest.approx(np.pi * 16 * 10, rel=1e-3)
    trimesh.creation.box((2, 2, 2)).export(tmp_path / "cube.stl")
    cube = _problem({"type": "mesh", "path": "cube.stl"}, str(tmp_path / "p.toml")).blank
    assert cube.volume == pytest.approx(8.0)
    for blank, message in [
        ({"type": "sphere"}, r"\[blank\]: type = 'sphere'; valid: cuboid, cylinder, mesh"),
        ({"type": "cuboid", "min": [0, 0], "max": [1, 1, 1]}, r"min = \[0, 0\] must be three"),
        ({"type": "cuboid", "min": [0, 0, 0], "max": [1, 1, 1], "size": 2},
         r"unknown key\(s\) 'size'"),
        ({"type": "mesh", "path": "nowhere.stl"}, "does not exist"),
        ({"type": "cylinder", "radius": 1, "height": 1, "axis": "w"}, "axis = 'w'"),
    ]:
        with pytest.raises(ConjugateError, match=message):
            _problem(blank)


def test_cut_writes_the_machined_part(tmp_path):
    part = tmp_path / "part.stl"
    proc = _run(GROOVE, "--grid", 64, 8, "--cut", part, "--json")
    assert proc.returncode == 0, proc.stderr
    cut = json.loads(proc.stdout)["cut"]
    assert cut["method"] == "envelope" and cut["watertight"]
    mesh = trimesh.load(part)
    assert mesh.is_watertight
    # the example's block is 40 × 24 × 9; the groove is 20 long, 3 deep (see the
    # closed form in test_conjugate_machining)
    closed = (22 + 2 * np.pi) * 20 + np.pi * (18 + 6 * np.pi + 16 / 3 + 25)
    assert 40 * 24 * 9 - mesh.volume == pytest.approx(closed, rel=0.01)
    bad = _run(ROOT / "examples/conjugate/disc_cam.toml", "--cut", tmp_path / "x.stl")
    assert bad.returncode == 2 and "needs a [blank] table" in bad.stderr
    assert len(bad.stderr.splitlines()) == 1 and not (tmp_path / "x.stl").exists()


def test_video_with_cut_films_the_part(tmp_path):
    import av

    film = tmp_path / "cut.mp4"
    proc = _run(GROOVE, "--grid", 32, 8, "--cut", tmp_path / "p.stl", "--video", film,
                "--size", "96x64", "--fps", 4, "--duration", 1)
    assert proc.returncode == 0, proc.stderr
    with av.open(str(film)) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(frames) == 4
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 0.5
