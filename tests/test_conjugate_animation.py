"""Films of a surface being generated (time-varying geometry) and the examples."""

import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np

from kinegraph.conjugate.animate import animate_cam, animate_generation
from kinegraph.conjugate.cams import LiftLaw, disc_cam
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.conjugate.symbolic import Motion

ROOT = Path(__file__).resolve().parents[1]


def test_generated_surface_grows_and_cutter_follows_its_motion():
    cutter = GenericCutter.bull_nose(10, 2, h=6)
    res = solve_envelope(cutter, Motion.of(cutter={"a": "20*t"}), grid=(48, 16))
    anim = animate_generation(res, cutter.to_mesh(24, 6), duration=2.0, fps=12)
    tris = [anim.evaluate(tau).triangle_count for tau in (0.0, 1.0, 2.0)]
    assert tris[0] < tris[1] < tris[2]
    # the tool is at a = 10 half way through
    frame = anim.evaluate(1.0)
    assert np.allclose(frame.world("conjugate/cutter")[:3, 3], [10, 0, 0])
    # the same time gives the same geometry (evaluation is pure)
    a, b = anim.evaluate(1.5), anim.evaluate(1.5)
    assert a.triangle_count == b.triangle_count


def test_cam_film_turns_the_cam():
    import math

    cam = disc_cam(LiftLaw.rise_dwell_return(5, "harmonic"), 20, grid=(2, 60))
    anim = animate_cam(cam, duration=2.0, fps=6)
    m = anim.evaluate(1.0).world("disc_cam/cam")
    assert np.allclose(m[:2, :2], [[math.cos(-math.pi), -math.sin(-math.pi)],
                                   [math.sin(-math.pi), math.cos(-math.pi)]], atol=1e-9)


def test_examples_define_animations():
    for name in ("cam2d", "barrel_cam", "cutter_path"):
        anim = runpy.run_path(str(ROOT / "examples" / f"{name}.py"))["animation"]
        assert anim.duration == 4.0 and anim.evaluate(2.0).triangle_count > 0


def test_cli_video_and_render_example(tmp_path):
    exe = Path(sys.executable).with_name("kinegraph")
    out = tmp_path / "cam.mp4"
    proc = subprocess.run([str(exe), "conjugate", str(ROOT / "examples/conjugate/disc_cam.toml"),
                           "--grid", "2", "31", "--video", str(out), "--json"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 1000
    film = tmp_path / "barrel.mp4"
    proc = subprocess.run([str(exe), "render", str(ROOT / "examples/barrel_cam.py"), "--frames",
                           "0:4", "--size", "96x72", "--quiet", "-o", str(film)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert film.stat().st_size > 500


def test_cam_film_rejects_a_film_without_length():
    import pytest

    from kinegraph.errors import ConjugateError

    cam = disc_cam(LiftLaw.rise_dwell_return(5, "harmonic"), 20, grid=(2, 24))
    for bad in (0.0, -1.0, float("nan"), "4"):
        with pytest.raises(ConjugateError, match=r"animate_cam: duration = .*seconds > 0"):
            animate_cam(cam, duration=bad)
    anim = animate_cam(cam, duration=2.0, fps=6)
    # the cam and its growing profile run on one clock: half the film, half a turn
    assert anim.evaluate(1.0).world("disc_cam/cam")[0, 0] == pytest.approx(-1.0, abs=1e-9)
