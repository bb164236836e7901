"""The barrel cam with an offset translating roller: closed form, boundary curves,
the grooved drum."""

import math

import numpy as np
import pytest

from kinegraph.conjugate import barrel
from kinegraph.conjugate.cams import LiftLaw, barrel_cam
from kinegraph.errors import ConjugateError

LIFT = LiftLaw.rise_dwell_return(15.0, "polynomial345", rise=math.radians(120),
                                 dwell=math.radians(60), ret=math.radians(120))
R, RR, DEPTH = 50.0, 5.0, 12.0


@pytest.fixture(scope="module", params=[0.0, 6.0, -3.0])
def cam(request):
    return barrel_cam(LIFT, R, RR, DEPTH, grid=(120, 48), offset=request.param)


def test_flank_matches_the_closed_form_over_the_whole_motion(cam):
    a = cam.params["offset"]
    for res in cam.results:
        p = res.patches[0]
        _, exact = barrel.flank_closed_form(LIFT, RR, a, p.grid[:, None], p.times[None, :])
        for k in range(p.points.shape[2]):
            got = p.points[:, :, k]
            ok = np.isfinite(got).all(axis=-1)
            assert ok.sum() > 0.9 * ok.size
            err = np.min(np.linalg.norm(got[:, :, None, :] - exact, axis=-1), axis=-1)
            assert err[ok].max() < 1e-9


def test_contact_relation_does_not_involve_the_offset(cam):
    # u = s′(θ)·tan v at every generated point, whatever the offset
    for res in cam.results:
        p = res.patches[0]
        ds = LIFT.derivative(p.times)[None, :, None]
        v = p.roots
        u = p.grid[:, None, None]
        ok = np.isfinite(v)
        resid = u * np.cos(v) - ds * np.sin(v)
        assert np.abs(resid[ok]).max() < 1e-9 * R


def test_dwell_flanks_are_still_planes(cam):
    dwell = cam.results[1]
    z = np.unique(np.round(dwell.contact_points()[:, 2], 9))
    assert np.allclose(z, [15.0 - RR, 15.0 + RR], atol=1e-9)


def test_boundary_curves_solve_the_quartic_and_match_the_mesh_rim(cam):
    a = cam.params["offset"]
    times = np.concatenate([r.times for r in cam.results])
    bc = barrel.boundary_curves(cam, theta=times)
    for pts in (bc.lower, bc.upper):
        assert np.isfinite(pts).all()
        assert np.abs(np.hypot(pts[:, 0], pts[:, 1]) - R).max() < 1e-9
    assert np.all(bc.f1 < bc.f2)
    c = np.cos(bc.v)
    coef = barrel.quartic_coefficients(LIFT, R, RR, a, bc.theta)
    value = sum(coef[:, [4 - k]] * c ** k for k in range(5))
    assert np.abs(value).max() < 1e-9 * R ** 2
    # the mesh's rim: along each generated line u ↦ r2(u, t), where |r2| crosses R
    start, worst, found = 0, 0.0, 0
    for res in cam.results:
        p = res.patches[0]
        for k in range(p.points.shape[2]):
            pts = p.points[:, :, k]
            rad = np.hypot(pts[..., 0], pts[..., 1]) - R
            for j in range(pts.shape[1]):
                for i in np.nonzero(np.diff(np.sign(rad[:, j])) != 0)[0]:
                    w = rad[i, j] / (rad[i, j] - rad[i + 1, j])
                    q = pts[i, j] + w * (pts[i + 1, j] - pts[i, j])
                    both = np.stack([bc.lower[start + j], bc.upper[start + j]])
                    worst = max(worst, np.linalg.norm(both - q, axis=1).min())
                    found += 1
        start += len(p.times)
    assert found > len(times)
    assert worst < 1e-5 * R      # linear interpolation between grid lines of u


def test_boundary_curves_in_a_dwell_are_the_flank_heights():
    cam = barrel_cam(LIFT, R, RR, DEPTH, grid=(6, 24), offset=4.0)
    bc = barrel.boundary_curves(cam, theta=[math.radians(150), math.radians(330)])
    assert bc.f1 == pytest.approx([15 - RR, -RR]) and bc.f2 == pytest.approx([15 + RR, RR])


def _inside(part, points, size=0.2):
    """Which points lie inside the closed mesh: a small cube at each, intersected."""
    from kinegraph.conjugate.meshing import box
    from kinegraph.geometry.booleans import intersection

    out = []
    for q in points:
        probe = box((size, size, size), q)
        out.append(intersection(part, probe).volume / probe.volume)
    return np.array(out)


def test_grooved_drum_is_a_part_with_the_groove_between_f1_and_f2():
    cam = barrel_cam(LIFT, R, RR, DEPTH, grid=(6, 24), offset=6.0)
    part = barrel.grooved_drum(cam, poses=90, segments=96)
    assert part.is_watertight
    theta = np.linspace(0.1, 6.0, 9)
    bc = barrel.boundary_curves(cam, theta=theta)
    ang = np.arctan2(bc.lower[:, 1], bc.lower[:, 0])
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    mid = (bc.f1 + bc.f2) / 2
    inside_groove = np.column_stack([ring * (R - 2), mid])
    below, above = np.column_stack([ring * (R - 2), bc.f1 - 2]), np.column_stack(
        [ring * (R - 2), bc.f2 + 2])
    assert np.all(_inside(part, inside_groove) < 1e-9)
    assert np.all(_inside(part, below) > 1 - 1e-9) and np.all(_inside(part, above) > 1 - 1e-9)


def test_offset_past_the_floor_is_refused():
    with pytest.raises(ConjugateError, match=r"\|offset\| \+ roller radius < cam radius"):
        barrel_cam(LIFT, R, RR, DEPTH, offset=40.0)
