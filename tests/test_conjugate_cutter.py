"""The nine-parameter generic cutter."""

import math

import numpy as np
import pytest

from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.errors import ConjugateError


def test_bull_nose_corner_centre_and_tangent_points():
    c = GenericCutter.bull_nose(10, 2, h=12, h1=3)
    assert (c.e, c.f) == pytest.approx((3.0, 2.0))
    kinds = [s.kind for s in c.segments]
    assert kinds == ["bottom", "corner", "side", "shank", "top"]
    corner = c.segments[1]
    assert corner.start == pytest.approx((3.0, 0.0)) and corner.end == pytest.approx((5.0, 2.0))
    assert corner.length == pytest.approx(math.pi)          # quarter circle of radius 2
    assert c.segments[-1].end == pytest.approx((0.0, 15.0))


def test_generic_fillet_solves_tangency_with_angles():
    c = GenericCutter.from_degrees(12, 1.5, alpha=10, beta=8, h=15)
    a, b = math.radians(10), math.radians(8)
    assert c.f * math.cos(a) - c.e * math.sin(a) == pytest.approx(1.5)
    # d is measured at R = (d/2, (d/2)·tan α), where the bottom line meets the side line
    assert (6 - c.e) * math.cos(b) + (c.f - 6 * math.tan(a)) * math.sin(b) == pytest.approx(1.5)
    # arc-length parametrization is continuous: each segment starts where the last ends
    for s, t in zip(c.segments, c.segments[1:]):
        assert s.u1 == pytest.approx(t.u0)
        assert np.allclose(s.sample(2)[-1], t.sample(2)[0])


def test_named_constructors():
    assert [s.kind for s in GenericCutter.ball(10, 8).segments] == ["corner", "side", "top"]
    assert [s.kind for s in GenericCutter.flat(10, 5).segments] == ["bottom", "side", "top"]
    drill = GenericCutter.drill(8, 20)
    assert math.degrees(drill.alpha) == pytest.approx(31.0)
    assert drill.segments[0].end == pytest.approx((4.0, 4.0 * math.tan(drill.alpha)))
    tap = GenericCutter.tapered(10, 1, math.radians(5), h=20)
    assert tap.segments[-1].start[0] == pytest.approx(5 + 20 * math.tan(math.radians(5)))


@pytest.mark.parametrize("kwargs,needle", [
    (dict(d=10, r=6, h=10), "valid corner radii for d = 10, alpha = 0°, beta = 0° are 0 ≤ r ≤ 5"),
    (dict(d=10, r=1, h=-2), "h (height) = -2 is not positive"),
    (dict(d=10, r=1, h=5, h1=-1), "h1 (shank height) = -1 is negative"),
    (dict(d=10, r=1, alpha=math.radians(95), h=5), "−π/2 < alpha < π/2"),
    (dict(d=10, r=1, beta=math.radians(-91), h=5), "−π/2 < beta < π/2"),
    (dict(d=10, r=1, e=2, f=1, h=5), "needs e = 4, f = 1"),
    (dict(d=10, r=4, h=2), "valid: h ≥ 4"),
])
def test_inconsistent_cutters_are_rejected_with_valid_values(kwargs, needle):
    with pytest.raises(ConjugateError) as err:
        GenericCutter(**kwargs)
    assert needle in str(err.value)


def test_non_fillet_corner_circle_must_meet_the_lines():
    with pytest.raises(ConjugateError, match="does not reach the bottom line"):
        GenericCutter(10, 1, e=3, f=3, h=8, fillet=False)
    c = GenericCutter(10, 2.5, e=3, f=2, h=8, fillet=False)   # circle crosses both lines
    corner = [s for s in c.segments if s.kind == "corner"][0]
    assert corner.start[1] == pytest.approx(0.0) and corner.end[0] == pytest.approx(5.0)


def test_tool_mesh_is_closed_and_has_the_right_volume():
    flat = GenericCutter.flat(10, 6, 4)
    m = flat.to_mesh(segments=256)
    assert m.is_watertight
    assert m.volume == pytest.approx(math.pi * 25 * 10, rel=1e-3)
    ball = GenericCutter.ball(10, 5).to_mesh(segments=256, per_arc=128)
    assert ball.is_watertight
    assert ball.volume == pytest.approx(2 / 3 * math.pi * 125, rel=1e-3)


def test_drill_point_angle_out_of_range_is_named():
    with pytest.raises(ConjugateError, match=r"point_angle = 118 rad .*0 < point_angle ≤ π"):
        GenericCutter.drill(10.0, 20.0, point_angle=118.0)  # degrees given by mistake
    assert GenericCutter.drill(10.0, 20.0, point_angle=math.pi).alpha == pytest.approx(0.0)
