"""The thesis's own figures as examples: the eccentric cam, envelopes in the plane,
and the inverse problem for a ball cutter."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from kinegraph.conjugate.cams import eccentric_cam
from kinegraph.conjugate.inverse import ball_path_over_revolution, regenerate_meridian
from kinegraph.errors import ConjugateError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_eccentric_cam_flat_face_is_x2_plus_minus_k_cos_u():
    k, r = 5.0, 20.0
    cam = eccentric_cam(r, k, grid=(3, 91))
    p = cam.results[0].patches[0]
    seen = {+1: 0, -1: 0}
    for lab in range(p.points.shape[2]):
        pts, v = p.points[:, :, lab], p.roots[:, :, lab]
        ok = np.isfinite(pts).all(axis=-1) & ~p.sliding
        # u, the thesis's angle on the disc, is v − π/2 here (v is measured from x)
        u = v - math.pi / 2
        on_face = ok & (np.abs(pts[..., 1]) < 1e-6)             # the face y2 = 0
        mirror = ok & (np.abs(pts[..., 1] + 2 * r) < 1e-6)      # the far face y2 = −2r
        assert np.all(on_face | mirror | ~ok)
        assert np.abs(pts[on_face][:, 0] - k * np.cos(u[on_face])).max() < 1e-9
        assert np.abs(pts[mirror][:, 0] + k * np.cos(u[mirror])).max() < 1e-9
        seen[+1] += int(on_face.sum())
        seen[-1] += int(mirror.sum())
    assert seen[+1] > 100 and seen[-1] > 100
    face = cam.params["face_points"]
    face = face[np.isfinite(face).all(axis=-1)]
    assert np.abs(face[:, 1]).max() < 1e-9


def test_eccentric_cam_example_builds_a_film_with_the_disc_and_follower():
    mod = _example("eccentric_cam")
    assert set(mod.cam.parts) == {"cam", "follower"}
    assert mod.cam.parts["cam"].is_watertight and mod.animation.duration == 4.0


def test_envelopes_in_the_plane():
    mod = _example("envelopes_2d")
    pts, res = mod.circle_from_lines(60)
    assert len(pts) >= 60 * 3
    assert np.abs(np.hypot(pts[:, 0], pts[:, 1]) - mod.RHO).max() < 1e-9
    pts, res = mod.lines_from_circle(20)
    ys = np.unique(np.round(pts[:, 1], 6))
    assert ys.tolist() == [0.0, 2 * mod.RADIUS]
    assert np.abs(pts[:, 1] - np.where(pts[:, 1] > mod.RADIUS, 2 * mod.RADIUS, 0)).max() < 1e-9


@pytest.mark.parametrize("profile,x_range,g", [
    ("20 - x^2/40", (2.0, 18.0), lambda x: 20 - x ** 2 / 40),
    ("2 + x^2/30", (0.5, 16.0), lambda x: 2 + x ** 2 / 30),
])
def test_inverse_ball_path_regenerates_the_surface(profile, x_range, g):
    path = ball_path_over_revolution(profile, 2.5, x_range)
    pts, _ = regenerate_meridian(path, samples=40)
    assert len(pts) == 40
    assert np.abs(pts[:, 1]).max() < 1e-9
    assert np.abs(pts[:, 2] - g(pts[:, 0])).max() < 1e-6
    assert pts[:, 0].min() == pytest.approx(x_range[0]) and \
        pts[:, 0].max() == pytest.approx(x_range[1])
    # the centre keeps the ball's radius from Σ2, along its normal
    centres = path.centre(np.linspace(*x_range, 7))
    xs = np.linspace(*x_range, 4001)
    dist = np.min(np.hypot(centres[:, None, 0] - xs, centres[:, None, 1] - g(xs)), axis=1)
    assert dist == pytest.approx(2.5, abs=1e-4)


def test_inverse_ball_path_refuses_bad_input():
    with pytest.raises(ConjugateError, match="radius = -1; valid"):
        ball_path_over_revolution("x", -1, (0, 1))
    with pytest.raises(ConjugateError, match=r"does not fit the hollow of the profile at "
                       r"x = 9.4\d+, whose radius of curvature is 2.25: it would gouge"):
        ball_path_over_revolution("8 + 4*cos(x/3)", 2.5, (0.5, 20.0))
    with pytest.raises(ConjugateError, match="unknown symbol"):
        ball_path_over_revolution("y^2", 1, (0, 1))
