"""Curves: interpolation properties, derivatives, arc length, easing and time maps."""

import numpy as np
import pytest

from kinegraph.errors import MotionError
from kinegraph.motion import (
    EASINGS,
    ArcLength,
    Bezier,
    BezierTimeMap,
    BSpline,
    CatmullRom,
    FollowPath,
    Hermite,
    KochanekBartels,
    Polyline,
    arc_length_reparametrize,
    ease_in,
    ease_in_out,
    ease_out,
    easing,
    linear,
    smootherstep,
    smoothstep,
)

RNG = np.random.default_rng(7)
POINTS = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [3.0, 2.5, 1.0], [4.0, 0.0, 2.0],
                   [6.0, 1.0, 1.0], [7.0, 3.0, 0.0]])


def all_curves():
    tangents = RNG.normal(size=POINTS.shape)
    return [Polyline(POINTS), Bezier(POINTS), BSpline(POINTS), BSpline(POINTS, degree=2),
            BSpline(POINTS, knots="uniform"), BSpline(POINTS, degree=5),
            CatmullRom(POINTS), CatmullRom(POINTS, alpha=0.0),
            KochanekBartels(POINTS, tension=0.3, continuity=-0.2, bias=0.4),
            Hermite(POINTS, tangents), Hermite(POINTS, tangents, times=[0, 1, 3, 4, 7, 8])]


@pytest.mark.parametrize("curve", all_curves(), ids=lambda c: repr(c))
def test_shapes_and_domain(curve):
    u0, u1 = curve.domain
    u = np.linspace(u0, u1, 11)
    assert curve(u).shape == (11, 3)
    assert curve(u[3]).shape == (3,)
    assert curve.derivative(u, 2).shape == (11, 3)
    assert curve(u.reshape(11, 1)).shape == (11, 1, 3)
    assert curve.dim == 3
    # parameters outside the domain hold the ends
    np.testing.assert_allclose(curve([u0 - 5.0, u1 + 5.0]), curve([u0, u1]))


def _interior_params(curve, count=9):
    """Parameters away from breakpoints (where derivatives may jump)."""
    u0, u1 = curve.domain
    u = np.linspace(u0, u1, count + 2)[1:-1] + 0.0137 * (u1 - u0)
    breaks = np.asarray(curve.breakpoints)
    far = np.min(np.abs(u[:, None] - breaks[None, :]), axis=1) > 1e-3 * (u1 - u0)
    return u[far & (u < u1)]


@pytest.mark.parametrize("curve", all_curves(), ids=lambda c: repr(c))
def test_derivatives_match_finite_differences(curve):
    u = _interior_params(curve)
    h = 1e-6 * (curve.domain[1] - curve.domain[0])
    first = (curve(u + h) - curve(u - h)) / (2 * h)
    second = (curve.derivative(u + h) - curve.derivative(u - h)) / (2 * h)
    scale = 1.0 + np.abs(first).max()
    np.testing.assert_allclose(curve.derivative(u), first, atol=1e-5 * scale)
    np.testing.assert_allclose(curve.derivative(u, 2), second,
                               atol=1e-4 * (1.0 + np.abs(second).max()))


def test_derivative_order_is_checked():
    with pytest.raises(MotionError, match="order"):
        Bezier(POINTS).derivative(0.5, order=3)


def test_bezier_interpolates_end_points_any_degree():
    for degree in (1, 2, 3, 7, 15):
        ctrl = RNG.normal(size=(degree + 1, 4))
        curve = Bezier(ctrl)
        np.testing.assert_allclose(curve([0.0, 1.0]), ctrl[[0, -1]], atol=1e-12)
        # end tangents point along the control polygon: B'(0) = n (P1 − P0)
        np.testing.assert_allclose(curve.derivative(0.0), degree * (ctrl[1] - ctrl[0]),
                                   atol=1e-9)


def test_bezier_matches_bernstein_polynomials():
    ctrl = RNG.normal(size=(5, 2))
    u = np.linspace(0, 1, 13)
    from math import comb
    bern = np.stack([comb(4, i) * u ** i * (1 - u) ** (4 - i) for i in range(5)], axis=1)
    np.testing.assert_allclose(Bezier(ctrl)(u), bern @ ctrl, atol=1e-12)
    np.testing.assert_allclose(Bezier(ctrl).basis(u), bern, atol=1e-12)


def test_bezier_split_reproduces_the_curve():
    curve = Bezier(POINTS)
    left, right = curve.split(0.3)
    u = np.linspace(0, 1, 7)
    np.testing.assert_allclose(left(u), curve(0.3 * u), atol=1e-12)
    np.testing.assert_allclose(right(u), curve(0.3 + 0.7 * u), atol=1e-12)


@pytest.mark.parametrize("knots", ["clamped", "uniform"])
@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_bspline_basis_is_partition_of_unity(degree, knots):
    curve = BSpline(RNG.normal(size=(8, 2)), degree=degree, knots=knots)
    u = np.linspace(0, 1, 101)
    basis = curve.basis(u)
    assert basis.shape == (101, 8)
    np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-12)
    assert basis.min() >= -1e-14
    # the curve is the basis-weighted sum of its control points
    np.testing.assert_allclose(basis @ curve.control_points, curve(u), atol=1e-12)


def test_bspline_explicit_knots_and_clamped_ends():
    ctrl = RNG.normal(size=(6, 3))
    clamped = BSpline(ctrl)
    np.testing.assert_allclose(clamped([0.0, 1.0]), ctrl[[0, -1]], atol=1e-12)
    knots = [0, 0, 0, 0, 1, 1, 3, 3, 3, 3]  # a double interior knot
    curve = BSpline(ctrl, knots=knots)
    assert curve.domain == (0.0, 3.0)
    np.testing.assert_allclose(curve.basis(np.linspace(0, 3, 31)).sum(axis=1), 1.0)
    # degree 3 with a double knot: still C1 at u = 1
    left, right = curve.derivative([1 - 1e-9, 1 + 1e-9])
    np.testing.assert_allclose(left, right, atol=1e-6)
    # a B-spline with degree + 1 control points and clamped knots is a Bézier curve
    np.testing.assert_allclose(BSpline(ctrl[:4])(np.linspace(0, 1, 9)),
                               Bezier(ctrl[:4])(np.linspace(0, 1, 9)), atol=1e-12)


def test_bspline_errors_name_the_problem():
    with pytest.raises(MotionError, match="at least 4"):
        BSpline([[0, 0], [1, 1], [2, 0]], degree=3)
    with pytest.raises(MotionError, match="knot 2"):
        BSpline(np.zeros((4, 2)), degree=1, knots=[0, 1, 0.5, 2, 3, 4])
    with pytest.raises(MotionError, match="clamped"):
        BSpline(np.zeros((4, 2)), knots="periodic")
    with pytest.raises(MotionError, match="point 1"):
        BSpline([[0, 0], [np.nan, 1], [2, 0], [3, 3]])


def test_catmull_rom_passes_through_keys():
    for alpha in (0.0, 0.5, 1.0):
        curve = CatmullRom(POINTS, alpha=alpha)
        assert curve.domain == (0.0, 5.0)
        np.testing.assert_allclose(curve(np.arange(6.0)), POINTS, atol=1e-12)
    timed = CatmullRom(POINTS, times=[0, 0.5, 2, 2.5, 4, 6])
    np.testing.assert_allclose(timed([0, 0.5, 2, 2.5, 4, 6]), POINTS, atol=1e-12)


def test_uniform_catmull_rom_tangent_is_central_difference():
    curve = CatmullRom(POINTS, alpha=0.0)
    np.testing.assert_allclose(curve.derivative(2.0), (POINTS[3] - POINTS[1]) / 2,
                               atol=1e-12)


def test_catmull_rom_rejects_repeated_keys():
    with pytest.raises(MotionError, match="keys 1 and 2"):
        CatmullRom([[0, 0], [1, 1], [1, 1], [2, 0]])


def test_kochanek_bartels_zero_tcb_equals_catmull_rom():
    u = np.linspace(0, 5, 57)
    np.testing.assert_allclose(KochanekBartels(POINTS)(u),
                               CatmullRom(POINTS, alpha=0.0)(u), atol=1e-12)


def test_kochanek_bartels_parameters_change_shape():
    u = np.linspace(0, 5, 57)
    base = KochanekBartels(POINTS)(u)
    tense = KochanekBartels(POINTS, tension=1.0)
    # full tension: zero tangents at every key
    np.testing.assert_allclose(tense.derivative(np.arange(5.0) + 1e-12), 0.0, atol=1e-9)
    assert np.abs(tense(u) - base).max() > 0.05
    per_key = KochanekBartels(POINTS, continuity=[0, 0, 0.8, 0, 0, 0])
    np.testing.assert_allclose(per_key(np.arange(6.0)), POINTS, atol=1e-12)
    # continuity ≠ 0 makes a corner at key 2: left and right tangents differ
    left, right = per_key.derivative([2 - 1e-9, 2 + 1e-9])
    assert np.linalg.norm(left - right) > 0.1
    with pytest.raises(MotionError, match="tension of key 0"):
        KochanekBartels(POINTS, tension=[2, 0, 0, 0, 0, 0])


def test_hermite_matches_points_and_tangents():
    tangents = RNG.normal(size=POINTS.shape)
    times = np.array([0.0, 0.5, 2.0, 2.5, 4.0, 6.0])
    curve = Hermite(POINTS, tangents, times=times)
    np.testing.assert_allclose(curve(times), POINTS, atol=1e-12)
    # tangents are derivatives w.r.t. the curve parameter on either side of each key
    np.testing.assert_allclose(curve.derivative(times[:-1]), tangents[:-1], atol=1e-9)
    np.testing.assert_allclose(curve.derivative(times[1:] - 1e-12), tangents[1:], atol=1e-6)
    with pytest.raises(MotionError, match="one tangent per point"):
        Hermite(POINTS, tangents[:3])


def test_polyline_and_any_dimension():
    line = Polyline([0.0, 2.0, 3.0], times=[0.0, 1.0, 3.0])
    assert line.dim == 1
    np.testing.assert_allclose(line([0.5, 2.0]), [[1.0], [2.5]])
    np.testing.assert_allclose(line.derivative([0.5, 2.0]), [[2.0], [0.5]])
    config = Bezier(RNG.normal(size=(4, 6)))
    assert config(np.linspace(0, 1, 5)).shape == (5, 6)
    with pytest.raises(MotionError, match="time 2"):
        Polyline([0.0, 2.0, 3.0], times=[0.0, 1.0, 1.0])


@pytest.mark.parametrize("curve", [BSpline(POINTS), Bezier(POINTS), CatmullRom(POINTS),
                                   BSpline([[0, 0, 0], [1, 0, 0], [1.05, 0.02, 0],
                                            [1.1, 0, 0], [4, 3, 1], [5, 5, 0]])],
                         ids=lambda c: repr(c))
def test_arc_length_gives_constant_speed(curve):
    arc = ArcLength(curve)
    s = np.linspace(0.0, arc.length, 4001)
    points = arc(s)
    speeds = np.linalg.norm(np.diff(points, axis=0), axis=1) / (s[1] - s[0])
    assert np.all(np.abs(speeds - 1.0) < 0.005)
    # the original parametrization is far from constant speed on these curves
    u = np.linspace(*curve.domain, 4001)
    raw = np.linalg.norm(np.diff(curve(u), axis=0), axis=1)
    assert raw.max() / raw.min() > 1.2
    # the length matches a fine polyline
    fine = np.linalg.norm(np.diff(curve(np.linspace(*curve.domain, 200001)), axis=0),
                          axis=1).sum()
    assert arc.length == pytest.approx(fine, rel=1e-6)
    np.testing.assert_allclose(np.linalg.norm(arc.derivative(s[1:-1:50]), axis=1), 1.0,
                               atol=1e-9)
    np.testing.assert_allclose(arc([0.0, arc.length]), curve(list(curve.domain)),
                               atol=1e-9)


def test_arc_length_normalized_and_inverse():
    curve = Bezier([[0, 0], [0, 3], [4, 3], [4, 0]])
    arc = arc_length_reparametrize(curve, normalized=True)
    assert arc.domain == (0.0, 1.0)
    u = np.linspace(0, 1, 11)
    np.testing.assert_allclose(arc.arc_length_at(arc.parameter_at(u * arc.length)),
                               u * arc.length, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(arc.derivative(u[1:-1]), axis=1), arc.length)
    line = Polyline([[0, 0], [3, 4]])
    assert line.length() == pytest.approx(5.0)
    with pytest.raises(MotionError, match="zero length"):
        ArcLength(Polyline([[1, 1], [1, 1]]))


@pytest.mark.parametrize("name", sorted(EASINGS))
def test_easing_functions_map_ends(name):
    f = EASINGS[name]
    t = np.linspace(0, 1, 201)
    y = f(t)
    assert y.shape == t.shape
    assert y[0] == pytest.approx(0.0, abs=1e-12) and y[-1] == pytest.approx(1.0, abs=1e-12)
    if "back" not in name:
        assert np.all(np.diff(y) >= -1e-12)
        assert y.min() >= -1e-12 and y.max() <= 1 + 1e-12
    else:
        assert y.min() < 0 or y.max() > 1  # back overshoots on purpose


def test_easing_shapes():
    t = np.array([0.25, 0.5, 0.75])
    np.testing.assert_allclose(linear(t), t)
    np.testing.assert_allclose(ease_in(t, "quad"), t ** 2)
    np.testing.assert_allclose(ease_out(t, "quad"), 1 - (1 - t) ** 2)
    np.testing.assert_allclose(ease_in_out(t, "cubic"), [4 * 0.25 ** 3, 0.5,
                                                         1 - 4 * 0.25 ** 3])
    np.testing.assert_allclose(smoothstep(t), 3 * t ** 2 - 2 * t ** 3)
    assert smootherstep(0.5) == pytest.approx(0.5)
    assert easing("ease_in_out_sine")(0.5) == pytest.approx(0.5)
    assert ease_in(2.0) == 1.0  # clamped
    with pytest.raises(MotionError, match="quad"):
        ease_in(t, kind="wobbly")
    with pytest.raises(MotionError, match="ease_in_out_sine"):
        easing("bouncy")


def test_bezier_time_map_monotone_and_eases():
    tmap = BezierTimeMap([0.0, 0.0, 1.0, 1.0])
    t = np.linspace(0, 1, 101)
    y = tmap(t)
    assert y[0] == 0.0 and y[-1] == pytest.approx(1.0)
    assert np.all(np.diff(y) >= 0)
    np.testing.assert_allclose(y, smoothstep(t), atol=1e-12)  # 0,0,1,1 is smoothstep
    assert tmap.derivative(0.0) == pytest.approx(0.0)
    np.testing.assert_allclose(tmap(tmap.inverse(t)), t, atol=1e-9)
    inside = BezierTimeMap.from_times([2.0, 2.0, 2.5, 4.0], start=2.0, end=4.0)
    np.testing.assert_allclose(inside.control_values, [0.0, 0.0, 0.25, 1.0])
    assert BezierTimeMap.from_dict(tmap.to_dict())(0.3) == tmap(0.3)


def test_non_monotone_time_map_is_rejected_with_location():
    with pytest.raises(MotionError, match=r"turns back at t = 0\.") as info:
        BezierTimeMap([0.0, 1.2, -0.2, 1.0])
    # y(t) = 3.6 t − 7.8 t² + 5.2 t³ turns back at the first root of y' = 0
    coeffs = [3 * 5.2, -2 * 7.8, 3.6]
    first_root = min(r.real for r in np.roots(coeffs) if abs(r.imag) < 1e-12)
    assert f"t = {first_root:.4g}" in str(info.value)
    with pytest.raises(MotionError, match="start at 0 and end at 1"):
        BezierTimeMap([0.1, 0.5, 1.0])
    with pytest.raises(MotionError, match="turns back at t = 0 "):
        BezierTimeMap([0.0, -0.5, 1.0])


def test_follow_path_parametric_slows_where_points_crowd():
    ctrl = np.array([[0, 0, 0], [2, 0, 0], [4, 0, 0], [4.2, 0, 0], [4.4, 0, 0], [4.6, 0, 0],
                     [6.6, 0, 0], [8.6, 0, 0]], dtype=float)
    u = np.linspace(0, 1, 201)
    slow = FollowPath(ctrl)  # array → clamped cubic B-spline
    x = slow.evaluate(u)["translation"][:, 0]
    steps = np.diff(x)
    assert np.all(steps > 0)
    crowded = (x[:-1] > 4.1) & (x[:-1] < 4.5)
    open_ = (x[:-1] > 1.0) & (x[:-1] < 3.0)
    assert steps[crowded].mean() < 0.5 * steps[open_].mean()
    even = FollowPath(ctrl, speed="arc_length").evaluate(u)["translation"][:, 0]
    np.testing.assert_allclose(np.diff(even), np.diff(even).mean(), rtol=5e-3)
    np.testing.assert_allclose(slow.evaluate(u)["rotation"], np.tile([1, 0, 0, 0], (201, 1)))


def test_follow_path_orients_along_tangent_keeping_up():
    circle = CatmullRom([[np.cos(a), np.sin(a), 0.3 * a] for a in np.linspace(0, 4, 9)])
    path = FollowPath(circle, orient=True)
    u = np.linspace(0, 1, 41)
    pose = path.evaluate(u)
    from kinegraph.motion import quat_rotate
    forward = quat_rotate(pose["rotation"], [1.0, 0.0, 0.0])
    tangent = circle.derivative(np.linspace(*circle.domain, 41))
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    np.testing.assert_allclose(forward, tangent, atol=1e-9)
    up = quat_rotate(pose["rotation"], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(np.sum(up * tangent, axis=1), 0.0, atol=1e-9)
    # "up as far as possible": no roll, the side axis stays horizontal
    side = quat_rotate(pose["rotation"], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(side[:, 2], 0.0, atol=1e-9)
    assert np.all(up[:, 2] > 0)
    m = path.matrices(u)
    np.testing.assert_allclose(m[:, :3, 3], pose["translation"])


def test_follow_path_faces_the_way_it_arrives_where_end_points_are_doubled():
    # Doubled (or tripled) end control points stop the object there; its heading at
    # the last frame must still be the way it came, not reversed (−c'' vs c'') nor
    # reset to the rest pose (an arc-length path has no derivative at the stop).
    for ends in (2, 3):
        ctrl = [[0, 0, 0]] * ends + [[1, 0, 0]] + [[2, 1, 0]] * ends
        for speed in ("parametric", "arc_length"):
            path = FollowPath(ctrl, orient=True, speed=speed)
            heading = path.tangent([0.0, 0.999, 1.0])
            np.testing.assert_allclose(heading[0], [1, 0, 0], atol=1e-9)
            np.testing.assert_allclose(heading[2], [2 ** -0.5, 2 ** -0.5, 0], atol=1e-6)
            assert heading[1] @ heading[2] > 0.999


@pytest.mark.parametrize("build, fragment", [
    (lambda: Polyline([[0], [1]], times=["a", "b"]), "Polyline times"),
    (lambda: KochanekBartels([0, 1, 2], tension="x"), "tension"),
    (lambda: BSpline([[0], [1]], degree="a"), "degree"),
    (lambda: CatmullRom([0, 1], alpha="x"), "alpha"),
    (lambda: BezierTimeMap(["a", 1]), "control values"),
])
def test_non_numeric_arguments_raise_motion_error_not_value_error(build, fragment):
    with pytest.raises(MotionError, match=fragment):
        build()


def test_follow_path_time_map_and_errors():
    ctrl = [[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 1]]
    eased = FollowPath(ctrl, speed="arc_length", time_map=smoothstep)
    plain = FollowPath(ctrl, speed="arc_length")
    np.testing.assert_allclose(eased.evaluate(0.2)["translation"],
                               plain.evaluate(smoothstep(0.2))["translation"])
    with pytest.raises(MotionError, match="arc_length"):
        FollowPath(ctrl, speed="fast")
    with pytest.raises(MotionError, match="3-D"):
        FollowPath(Bezier(np.zeros((3, 4))))
    with pytest.raises(MotionError, match="parallel"):
        FollowPath(ctrl, up=(1, 0, 0))
