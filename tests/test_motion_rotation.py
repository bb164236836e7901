"""Quaternions, slerp, squad, Euler angles and degrees."""

import numpy as np
import pytest

from kinegraph.errors import MotionError
from kinegraph.motion import (
    Quaternion,
    SquadSpline,
    align_hemisphere,
    euler_to_matrix,
    euler_to_quaternion,
    quat_conjugate,
    quat_from_axis_angle,
    quat_from_matrix,
    quat_multiply,
    quat_normalize,
    quat_rotate,
    quat_to_axis_angle,
    quat_to_matrix,
    quaternion_to_euler,
    radians,
    slerp,
    squad,
    squad_controls,
    to_degrees,
)
from kinegraph.motion.euler import ORDERS

RNG = np.random.default_rng(3)


def random_quats(count):
    return quat_normalize(RNG.normal(size=(count, 4)))


def elemental(axis, angle):
    c, s = np.cos(angle), np.sin(angle)
    return {0: np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            1: np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            2: np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def test_axis_angle_rotation_follows_right_hand_rule():
    q = Quaternion.from_axis_angle([0, 0, 1], np.pi / 2)
    np.testing.assert_allclose(q.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(q.to_matrix(), elemental(2, np.pi / 2), atol=1e-15)
    axis, angle = q.to_axis_angle()
    np.testing.assert_allclose(axis, [0, 0, 1])
    assert angle == pytest.approx(np.pi / 2)
    assert q.to_matrix4().shape == (4, 4)


def test_quaternion_algebra():
    a, b = (Quaternion(*q) for q in random_quats(2))
    v = RNG.normal(size=(5, 3))
    # (a·b) rotates like b then a
    np.testing.assert_allclose((a * b).rotate(v), a.rotate(b.rotate(v)), atol=1e-12)
    np.testing.assert_allclose((a * a.conjugate()).array, [1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(a.multiply(a.inverse()).array, [1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(a.rotate(v), v @ a.to_matrix().T, atol=1e-12)
    assert Quaternion(2, 0, 0, 0).normalized() == Quaternion()
    assert Quaternion(0, 3, 0, 4).norm == pytest.approx(5.0)
    assert np.asarray(a).shape == (4,)
    with pytest.raises(AttributeError):
        a.array = np.zeros(4)
    with pytest.raises(MotionError, match="zero quaternion"):
        Quaternion(0, 0, 0, 0).normalized()
    with pytest.raises(MotionError, match="shape"):
        Quaternion([1, 2, 3])


def test_array_helpers_match_the_class():
    qs = random_quats(20)
    mats = quat_to_matrix(qs)
    assert mats.shape == (20, 3, 3)
    np.testing.assert_allclose(np.einsum("kij,kjl->kil", mats, mats.transpose(0, 2, 1)),
                               np.broadcast_to(np.eye(3), (20, 3, 3)), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(mats), 1.0)
    back = quat_from_matrix(mats)
    np.testing.assert_allclose(np.abs(np.sum(back * qs, axis=1)), 1.0, atol=1e-12)
    ps = random_quats(20)
    prod = quat_multiply(qs, ps)
    for k in (0, 7, 19):
        np.testing.assert_allclose(prod[k], (Quaternion(qs[k]) * Quaternion(ps[k])).array)
    np.testing.assert_allclose(quat_multiply(qs, quat_conjugate(qs)),
                               np.tile([1, 0, 0, 0], (20, 1)), atol=1e-12)
    axes = RNG.normal(size=(20, 3))
    angles = RNG.uniform(0, np.pi, 20)
    qa = quat_from_axis_angle(axes, angles)
    axis_back, angle_back = quat_to_axis_angle(qa)
    np.testing.assert_allclose(angle_back, angles, atol=1e-9)
    np.testing.assert_allclose(axis_back, axes / np.linalg.norm(axes, axis=1, keepdims=True),
                               atol=1e-9)
    v = RNG.normal(size=(20, 3))
    np.testing.assert_allclose(quat_rotate(qs, v), np.einsum("kij,kj->ki", mats, v),
                               atol=1e-12)
    # half turns (w = 0) survive the matrix round trip
    half = quat_from_axis_angle([[1, 0, 0], [0, 1, 1]], [np.pi, np.pi])
    np.testing.assert_allclose(np.abs(np.sum(quat_from_matrix(quat_to_matrix(half)) * half,
                                             axis=1)), 1.0, atol=1e-12)


def test_slerp_unit_norm_hits_ends_and_constant_angular_speed():
    q0, q1 = random_quats(2)
    t = np.linspace(0, 1, 101)
    path = slerp(q0, q1, t)
    assert path.shape == (101, 4)
    np.testing.assert_allclose(np.linalg.norm(path, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(path[0], q0, atol=1e-14)
    sign = np.sign(q0 @ q1)
    np.testing.assert_allclose(path[-1], sign * q1, atol=1e-14)
    steps = 2 * np.arccos(np.clip(np.abs(np.sum(path[1:] * path[:-1], axis=1)), 0, 1))
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-6)


def test_slerp_takes_the_shortest_path():
    q0 = quat_from_axis_angle([0, 0, 1], 0.0)
    q1 = -quat_from_axis_angle([0, 0, 1], 0.5)  # same rotation, opposite sign
    mid = slerp(q0, q1, 0.5)
    axis, angle = quat_to_axis_angle(mid)
    assert angle == pytest.approx(0.25)
    # nearly equal quaternions: no division by a vanishing sine
    near = slerp(q0, quat_from_axis_angle([0, 0, 1], 1e-12), [0.0, 0.5, 1.0])
    assert np.all(np.isfinite(near))
    # batched: K pairs with K parameters
    a, b = random_quats(5), random_quats(5)
    out = slerp(a, b, np.linspace(0, 1, 5))
    np.testing.assert_allclose(out[0], a[0], atol=1e-14)
    assert out.shape == (5, 4)


def test_squad_hits_keys_and_is_c1_continuous():
    keys = align_hemisphere(quat_from_axis_angle(
        [[0, 0, 1], [0, 1, 1], [1, 0, 0], [1, 1, 0], [0, 0, 1]],
        [0.0, 0.8, 1.5, 0.7, 2.0]))
    spline = SquadSpline(keys)
    np.testing.assert_allclose(np.abs(np.sum(spline(np.arange(5.0)) * keys, axis=1)), 1.0,
                               atol=1e-12)
    u = np.linspace(0, 4, 401)
    np.testing.assert_allclose(np.linalg.norm(spline(u), axis=1), 1.0, atol=1e-12)
    h = 1e-6
    for key in (1.0, 2.0, 3.0):
        left = (spline(key) - spline(key - h)) / h
        right = (spline(key + h) - spline(key)) / h
        np.testing.assert_allclose(left, right, atol=1e-4)   # continuous velocity
        np.testing.assert_allclose(spline(key - 1e-9), spline(key + 1e-9), atol=1e-7)
    # without the squad controls (plain slerp) velocity jumps at the keys
    def lerp_velocity(i, side):
        t = 1 - h if side < 0 else h
        seg = i - 1 if side < 0 else i
        base = 1.0 if side < 0 else 0.0
        return (slerp(keys[seg], keys[seg + 1], t) - slerp(keys[seg], keys[seg + 1], base)) \
            / (t - base)
    assert np.linalg.norm(lerp_velocity(2, -1) - lerp_velocity(2, 1)) > 0.1
    controls = squad_controls(keys)
    np.testing.assert_allclose(squad(keys[1], keys[2], controls[1], controls[2], 0.0),
                               keys[1], atol=1e-12)
    np.testing.assert_allclose(squad(keys[1], keys[2], controls[1], controls[2], 1.0),
                               keys[2], atol=1e-12)


@pytest.mark.parametrize("order", ORDERS)
def test_euler_round_trip_every_order(order):
    angles = np.column_stack([RNG.uniform(-3, 3, 50), RNG.uniform(-1.5, 1.5, 50),
                              RNG.uniform(-3, 3, 50)])
    q = euler_to_quaternion(angles, order)
    axes = ["xyz".index(c) for c in order]
    expected = np.array([elemental(axes[2], a[2]) @ elemental(axes[1], a[1])
                         @ elemental(axes[0], a[0]) for a in angles])
    np.testing.assert_allclose(quat_to_matrix(q), expected, atol=1e-12)
    np.testing.assert_allclose(quaternion_to_euler(q, order), angles, atol=1e-9)
    # gimbal lock: the rotation is still reproduced
    locked = np.array([0.4, np.pi / 2, 0.3])
    back = quaternion_to_euler(euler_to_quaternion(locked, order), order)
    np.testing.assert_allclose(euler_to_matrix(back, order), euler_to_matrix(locked, order),
                               atol=1e-9)


def test_default_order_matches_the_documented_product():
    # docs/algorithms.md#euler-angles: R = Rz(ψ) Ry(φ) Rx(θ) for angles (θ, φ, ψ)
    theta, phi, psi = 0.3, -0.7, 1.1
    expected = elemental(2, psi) @ elemental(1, phi) @ elemental(0, theta)
    np.testing.assert_allclose(Quaternion.from_euler([theta, phi, psi]).to_matrix(), expected,
                               atol=1e-12)
    np.testing.assert_allclose(Quaternion.from_euler([theta, phi, psi]).to_euler(),
                               [theta, phi, psi], atol=1e-12)
    with pytest.raises(MotionError, match="xyz"):
        euler_to_quaternion([0, 0, 0], order="xxz")
    with pytest.raises(MotionError, match="three angles"):
        euler_to_quaternion([0, 0])


def test_degree_helpers_are_named_as_numpy_names_them():
    # API change on purpose: radians() converts degrees to radians, as numpy.radians
    assert radians(180) == pytest.approx(np.pi) and isinstance(radians(180), float)
    np.testing.assert_allclose(radians([0, 45, 360]), [0, np.pi / 4, 2 * np.pi])
    assert to_degrees(np.pi / 2) == pytest.approx(90.0)
    q = Quaternion.from_axis_angle([1, 0, 0], radians(90))
    np.testing.assert_allclose(q.rotate([0, 1, 0]), [0, 0, 1], atol=1e-15)
    import kinegraph as kg

    assert kg.radians(90) == pytest.approx(np.pi / 2)


@pytest.mark.parametrize("where, name", [("kinegraph", "degrees"),
                                         ("kinegraph", "from_degrees"),
                                         ("kinegraph.motion", "degrees"),
                                         ("kinegraph.motion", "from_degrees"),
                                         ("kinegraph.motion.euler", "degrees"),
                                         ("kinegraph.motion.euler", "from_degrees")])
def test_removed_degree_names_say_what_to_use(where, name):
    import importlib

    from kinegraph.errors import KinegraphError

    module = importlib.import_module(where)
    with pytest.raises(AttributeError, match=r"use kg\.radians\(\.\.\.\)") as caught:
        getattr(module, name)
    assert isinstance(caught.value, KinegraphError)
    assert f"{where}.{name}" in str(caught.value)
    with pytest.raises(ImportError):
        exec(f"from {where} import {name}", {})
    assert not hasattr(module, "radianz")  # other unknown names stay plain misses


def test_identity_axis_angle_is_plus_z_in_the_api_and_the_text_exporters():
    from kinegraph.io._text import axis_angle

    for identity in ([1.0, 0.0, 0.0, 0.0], [-2.0, 0.0, 0.0, 0.0]):
        axis, angle = quat_to_axis_angle(identity)
        assert axis.tolist() == [0.0, 0.0, 1.0] and angle == 0.0
        assert axis_angle(identity).tolist() == [[0.0, 0.0, 1.0, 0.0]]
    axis, angle = Quaternion().to_axis_angle()
    assert axis.tolist() == [0.0, 0.0, 1.0] and angle == 0.0
    # and away from the identity the two are one function
    q = random_quats(20)
    a, theta = quat_to_axis_angle(q)
    np.testing.assert_array_equal(axis_angle(q), np.column_stack([a, theta]))
