"""The generic cutter as the thesis defines it: d measured at R, signed r, signed angles.

The expected values are the thesis's own formulas (Algorithm 3.2.3), written out here
independently of kinegraph's construction.
"""

import math

import numpy as np
import pytest

from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.errors import ConjugateError


def thesis_profile(d, r, a, b, h, h1, e=None, f=None):
    """e, f, P, Q, R, S, T and s1…s4 by the thesis's formulas (angles in radians)."""
    ta, tb, ca, cb = math.tan(a), math.tan(b), math.cos(a), math.cos(b)
    if e is None:
        e = d / 2 - r * (math.cos(a) - math.sin(b)) / math.cos(a + b)
        f = (r + e * math.sin(a)) / ca
    m = (e + f * ta) * ca ** 2
    xp = m - math.sqrt(max(m * m - (e * e + f * f - r * r) * ca ** 2, 0.0))
    g = e + d / 2 * (ta * tb - 1)
    n = (f + g * tb) * cb ** 2
    zq = n + math.sqrt(max(n * n - (f * f + g * g - r * r) * cb ** 2, 0.0))
    xq = zq * tb - d / 2 * (ta * tb - 1)
    xs = h * tb - d / 2 * ta * tb + d / 2
    P, Q = (xp, xp * ta), (xq, zq)
    s1 = math.hypot(*P)
    # s2 = r·(θ_Q − θ_P), the thesis's arctan read as the angle about A in its quadrant
    # (the principal arctan is off by π when the arc crosses the vertical through A)
    turn = math.atan2(zq - f, xq - e) - math.atan2(P[1] - f, xp - e)
    s2 = abs(r) * ((turn if r > 0 else -turn) % (2 * math.pi))
    s3 = math.hypot(xs - xq, h - zq)
    return dict(e=e, f=f, P=P, Q=Q, R=(d / 2, d / 2 * ta), S=(xs, h), T=(xs, h + h1),
                s=(s1, s2, s3, h1))


# (d, r, alpha°, beta°, h, h1): the issue's check, plain, α < 0, β < 0, both < 0, r < 0
PARAMS = [
    (12, 1.5, 10, 8, 15, 3),
    (10, 2, 0, 0, 12, 4),
    (12, 1.5, -15, 10, 15, 2),
    (12, 1.5, 10, -12, 15, 0),
    (8, 1, -20, -10, 10, 1),
    (12, -1.5, 60, 45, 20, 2),
    (10, -0.8, 80, 25, 40, 5),
]


@pytest.mark.parametrize("d,r,a,b,h,h1", PARAMS)
def test_points_and_lengths_match_the_thesis(d, r, a, b, h, h1):
    c = GenericCutter.from_degrees(d, r, alpha=a, beta=b, h=h, h1=h1)
    want = thesis_profile(d, r, math.radians(a), math.radians(b), h, h1)
    assert (c.e, c.f) == pytest.approx((want["e"], want["f"]), abs=1e-12)
    got = c.points
    # The thesis finds P and Q as roots of quadratics; for a tangent fillet the root is
    # double and the formula loses half the digits, hence 1e-6 there and the tangent
    # points T1 = (e + r sin α, f − r cos α), T2 = (e + r cos β, f − r sin β) to 1e-12.
    for key in "PQRST":
        assert got[key] == pytest.approx(want[key], abs=1e-6), key
    ar, br = math.radians(a), math.radians(b)
    p, q = got["P"], got["Q"]
    assert p == pytest.approx((c.e + r * math.sin(ar), c.f - r * math.cos(ar)), abs=1e-12)
    assert q == pytest.approx((c.e + r * math.cos(br), c.f - r * math.sin(br)), abs=1e-12)
    assert c.lengths == pytest.approx(want["s"], abs=1e-6)
    # the segments carry the same lengths and run end to end in arc length
    lengths = {s.kind: s.length for s in c.segments}
    for kind, s in zip(("bottom", "corner", "side", "shank"), want["s"]):
        assert lengths.get(kind, 0.0) == pytest.approx(s, abs=1e-6)


def test_issue_check_values():
    c = GenericCutter.from_degrees(12, 1.5, alpha=10, beta=8, h=15, fillet=True)
    assert c.e == pytest.approx(4.666, abs=5e-4) and c.f == pytest.approx(2.346, abs=5e-4)
    # the diameter at R is exactly d: R is on the bottom line and on the side line
    xr, zr = c.R
    assert 2 * xr == 12.0
    assert zr == pytest.approx(xr * math.tan(math.radians(10)), abs=1e-15)
    side = next(s for s in c.segments if s.kind == "side")
    (x0, z0), (x1, z1) = side.start, side.end
    assert 2 * (x0 + (zr - z0) * (x1 - x0) / (z1 - z0)) == pytest.approx(12.0, abs=1e-12)


@pytest.mark.parametrize("d,r,a,b,h,h1", PARAMS)
def test_arc_length_parametrization_is_continuous(d, r, a, b, h, h1):
    c = GenericCutter.from_degrees(d, r, alpha=a, beta=b, h=h, h1=h1)
    assert c.segments[0].u0 == 0.0
    for s, t in zip(c.segments, c.segments[1:]):
        assert s.u1 == pytest.approx(t.u0, abs=1e-12)
        assert np.allclose(s.sample(2)[-1], t.sample(2)[0], atol=1e-9)
    for s in c.segments:      # unit speed: the chord lengths of a fine sampling add up to u1 − u0
        p = s.sample(400)
        assert np.sum(np.hypot(*np.diff(p, axis=0).T)) == pytest.approx(s.length, rel=1e-5)
        assert np.allclose(p[0], s.start, atol=1e-9) and np.allclose(p[-1], s.end, atol=1e-9)


def test_concave_corner_turns_clockwise_and_is_tangent():
    c = GenericCutter.from_degrees(12, -1.5, alpha=60, beta=45, h=20)
    corner = next(s for s in c.segments if s.kind == "corner")
    p = corner.sample(50)
    centre = np.array([c.e, c.f])
    assert np.allclose(np.hypot(*(p - centre).T), 1.5)
    ang = np.unwrap(np.arctan2(p[:, 1] - c.f, p[:, 0] - c.e))
    assert np.all(np.diff(ang) < 0)                          # clockwise
    # the centre lies outside the material: below the bottom line, outside the side line
    assert c.f < c.e * math.tan(math.radians(60))
    m = c.to_mesh(segments=128, per_arc=64)
    assert m.is_watertight and m.volume > 0


def test_height_is_derived_for_a_fillet_with_a_straight_side():
    c = GenericCutter(10, 2, h=None, h1=5)
    q = c.points["Q"]
    assert c.h == pytest.approx(2.0) and q == pytest.approx((5.0, 2.0))
    assert [s.kind for s in c.segments] == ["bottom", "corner", "shank", "top"]
    with pytest.raises(ConjugateError, match="derived only with fillet = true and beta = 0"):
        GenericCutter(10, 2, beta=0.1, h=None)


def test_non_fillet_points_are_the_thesis_roots():
    a, b = math.radians(5), math.radians(3)
    c = GenericCutter(10, 2.5, e=3, f=2, alpha=a, beta=b, h=8, fillet=False)
    want = thesis_profile(10, 2.5, a, b, 8, 0.0, e=3, f=2)
    for key in "PQS":
        assert c.points[key] == pytest.approx(want[key], abs=1e-9)


@pytest.mark.parametrize("kwargs,needle", [
    (dict(d=10, r=1, alpha=1.0, beta=0.8, h=9), "a convex corner (r = 1) tangent to both "
     "lines needs alpha + beta < 90°"),
    (dict(d=10, r=-1, alpha=0.2, beta=0.1, h=9), "a concave corner (r = -1) tangent to "
     "both lines needs alpha + beta > 90°"),
    (dict(d=10, r=1, alpha=1.0, beta=math.pi / 2 - 1.0, h=9), "do not meet at R"),
    (dict(d=10, r=1, e=3, f=3, h=8, fillet=False), "does not reach the bottom line"),
    (dict(d=10, r=-2.5, e=3, f=1, h=3, fillet=False), "self-intersecting: the corner arc PQ "
     "crosses the top"),
    (dict(d=10, r=1, alpha=math.radians(-90), h=9), "−π/2 < alpha < π/2"),
    (dict(d=10, r=0, beta=math.radians(-40), h=9), "the side line reaches the axis"),
])
def test_impossible_profiles_say_why(kwargs, needle):
    with pytest.raises(ConjugateError) as err:
        GenericCutter(**kwargs)
    assert needle in str(err.value)


def test_negative_angles_build_closed_tools():
    for a, b in ((-20, 0), (0, -10), (-15, -5)):
        m = GenericCutter.from_degrees(10, 1, alpha=a, beta=b, h=12, h1=2).to_mesh()
        assert m.is_watertight and m.volume > 0
