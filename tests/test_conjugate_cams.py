"""The cam case studies against their closed forms (docs/algorithms.md#cam-case-studies)."""

import math

import numpy as np
import pytest

from kinegraph.conjugate.cams import LiftLaw, LiftSegment, barrel_cam, disc_cam, disc_cam_closed_form, eccentric_cam
from kinegraph.errors import ConjugateError

HARMONIC_TURN = LiftLaw([LiftSegment(0, math.pi, "harmonic", 0, 20),
                         LiftSegment(math.pi, 2 * math.pi, "harmonic", 20, 0)])


def test_disc_cam_exact_case_is_a_circle():
    cam = disc_cam(HARMONIC_TURN, 40)
    pts = cam.contact_points()
    radius = np.hypot(pts[:, 0] + 10, pts[:, 1])
    assert len(pts) > 300
    assert np.abs(radius - 50).max() < 1e-6 * 100
    assert cam.parts["cam"].is_watertight and cam.parts["follower"].is_watertight
    assert cam.diagnostics()["max_residual"] < 1e-9


@pytest.mark.parametrize("law", ["harmonic", "cycloidal", "polynomial345"])
def test_disc_cam_matches_p_u_plus_dp_du(law):
    lift = LiftLaw.rise_dwell_return(8, law, rise=2.0, dwell=0.8, ret=2.0)
    cam = disc_cam(lift, 30, grid=(2, 240))
    for seg, res in zip(lift.segments, cam.results):
        p = res.patches[0]
        pts = p.points[0, :, 0, :2]
        exact = disc_cam_closed_form(lift, 30, np.clip(p.times, seg.start, seg.end - 1e-12))
        assert np.abs(pts - exact).max() < 1e-6 * 2 * 38


def test_eccentric_cam_generates_the_flat_face():
    cam = eccentric_cam(20, 5)
    face = cam.params["face_points"]
    face = face[np.isfinite(face).all(axis=-1)]
    assert np.abs(face[:, 1]).max() < 1e-6 * 40
    assert face[:, 0].min() >= -5 - 1e-9 and face[:, 0].max() <= 5 + 1e-9
    assert face[:, 0].max() - face[:, 0].min() > 0.99 * 10
    # where the contact point reverses, the motion is a pure turn about the
    # cylinder's own axis: reported as sliding, not as a failure
    assert cam.diagnostics()["sliding_points"] > 0


def test_barrel_cam_dwell_flanks_are_planes():
    lift = LiftLaw.rise_dwell_return(10, "cycloidal")
    cam = barrel_cam(lift, 50, 5, grid=(6, 180))
    dwell = cam.results[1]
    pts = dwell.contact_points()
    z = np.sort(np.unique(np.round(pts[:, 2], 9)))
    assert np.allclose(z, [5.0, 15.0], atol=1e-6 * 100)
    p = dwell.patches[0]
    rim = p.points[-1][np.isfinite(p.points[-1]).all(axis=-1)]
    assert np.abs(np.hypot(rim[:, 0], rim[:, 1]) - 50).max() < 1e-6 * 100
    assert set(cam.parts) == {"cam", "roller"} and cam.surface.triangle_count > 0


def test_bad_lift_laws():
    with pytest.raises(ConjugateError, match="unknown law 'sine'"):
        LiftLaw([LiftSegment(0, 1, "sine", 0, 1)])
    with pytest.raises(ConjugateError, match="must be consecutive"):
        LiftLaw([LiftSegment(0, 1, "harmonic", 0, 1), LiftSegment(2, 3, "dwell", 1, 1)])
    with pytest.raises(ConjugateError, match="less than a full turn"):
        LiftLaw.rise_dwell_return(5, rise=3, dwell=2, ret=2)


def test_lift_law_rejects_a_jump_between_segments_and_caches_its_functions():
    with pytest.raises(ConjugateError, match="segment 1 starts at lift 5, but segment 0 ends "
                                             "at lift 10.*s0 = 10"):
        LiftLaw([LiftSegment(0, 1, "harmonic", 0, 10), LiftSegment(1, 2, "dwell", 5, 5)])
    law = LiftLaw([LiftSegment(0, 1, "harmonic", 0, 10), LiftSegment(1, 2, "dwell", 10, 10)])
    assert law([0.0, 0.5, 1.5]) == pytest.approx([0.0, 5.0, 10.0])
    first = law.derivative(0.5)
    assert law.derivative(0.5) == pytest.approx(first) == pytest.approx(5 * math.pi)
    assert len(law._fns) == 2  # one compiled set per derivative order, reused


def test_cam_parts_are_built_by_the_geometry_package():
    from kinegraph.conjugate import meshing
    from kinegraph.geometry.primitives import cuboid, cylinder

    box = meshing.box((1.0, 2.0, 3.0), (1.0, 0.0, 0.0))
    assert np.allclose(box.vertices, cuboid((1.0, 2.0, 3.0), center=True).vertices + [1, 0, 0])
    assert box.is_watertight and box.volume == pytest.approx(6.0)
    drum = meshing.cylinder(2.0, 3.0, 48)
    assert np.allclose(drum.vertices, cylinder(2.0, 3.0, 48).vertices)
    assert drum.is_watertight and drum.volume > 0


def test_a_dwell_that_changes_its_lift_is_refused():
    with pytest.raises(ConjugateError, match="a dwell holds its lift"):
        LiftLaw([LiftSegment(0.0, 1.0, "dwell", 2.0, 3.0)])
