"""Keyframe channels and Puppet Theater increments."""

import json

import numpy as np
import pytest

from kinegraph.errors import MotionError
from kinegraph.motion import (
    CatmullRom,
    Channel,
    Increments,
    Key,
    KochanekBartels,
    euler_to_quaternion,
    quat_from_axis_angle,
    quat_rotate,
    quat_to_axis_angle,
    quat_to_matrix,
    slerp,
)


def test_step_and_linear_values_and_constant_extrapolation():
    channel = Channel([0.0, 1.0, 3.0], [0.0, 10.0, 4.0], ["step", "linear", "linear"])
    t = np.array([-1.0, 0.0, 0.5, 0.999, 1.0, 2.0, 3.0, 9.0])
    np.testing.assert_allclose(channel(t)[:, 0], [0, 0, 0, 0, 10, 7, 4, 4])
    assert channel(t).shape == (8, 1)
    assert channel(2.0).shape == (1,)
    assert channel.dim == 1 and channel.domain == (0.0, 3.0)
    assert channel.is_linear
    assert channel.interpolations == ("step", "linear", "linear")


def test_vector_channel_linear():
    channel = Channel([0, 2], [[0, 0, 0], [2, 4, 6]])
    np.testing.assert_allclose(channel([0.5, 1.0]), [[0.5, 1, 1.5], [1, 2, 3]])
    assert channel.values.shape == (2, 3) and channel.dim == 3


def test_bezier_default_handles_ease_in_and_out():
    channel = Channel([0.0, 2.0], [1.0, 3.0], "bezier")
    assert not channel.is_linear
    t = np.linspace(0, 2, 201)
    v = channel(t)[:, 0]
    assert v[0] == 1.0 and v[-1] == 3.0
    assert v[100] == pytest.approx(2.0)  # symmetric ease: half way at half time
    slope = np.diff(v) / np.diff(t)
    assert slope[0] < 0.05 and slope[-1] < 0.05  # flat at both ends
    assert slope.max() > 1.0  # faster than linear in the middle
    # flat auto handles give x(s) linear in s, so the curve is smoothstep-shaped
    np.testing.assert_allclose(v, 1 + 2 * (3 * (t / 2) ** 2 - 2 * (t / 2) ** 3), atol=1e-9)


def test_bezier_explicit_handles_relative_and_absolute():
    # out-handle of key 0 and in-handle of key 1 as (dt, dvalue); dt = h/3 makes the
    # segment's time linear in s, so the value is a plain cubic with known tangents
    rel = Channel([0.0, 3.0], [0.0, 3.0], "bezier", out_handles=[(1.0, 2.0), None],
                  in_handles=[None, (-1.0, 0.0)])
    s = np.linspace(0, 1, 11)
    expected = 3 * (1 - s) ** 2 * s * 2.0 + 3 * (1 - s) * s ** 2 * 3.0 + s ** 3 * 3.0
    np.testing.assert_allclose(rel(3 * s)[:, 0], expected, atol=1e-9)
    absolute = Channel([0.0, 3.0], [0.0, 3.0], "bezier", out_handles=[(1.0, 2.0), None],
                       in_handles=[None, (2.0, 3.0)], handles="absolute")
    np.testing.assert_allclose(absolute(3 * s), rel(3 * s), atol=1e-12)
    # the key values are hit exactly
    np.testing.assert_allclose(rel([0.0, 3.0])[:, 0], [0.0, 3.0])
    with pytest.raises(MotionError, match="out-handle of key 0 points backwards"):
        Channel([0.0, 3.0], [0.0, 3.0], "bezier", out_handles=[(-1.0, 2.0), None])


def test_overlong_bezier_handles_are_shortened_not_reversed():
    channel = Channel([0.0, 1.0], [0.0, 1.0], "bezier", out_handles=[(2.0, 0.0), None],
                      in_handles=[None, (-2.0, 0.0)])
    v = channel(np.linspace(0, 1, 101))[:, 0]
    assert np.all(np.isfinite(v)) and np.all(np.diff(v) >= -1e-12)


def test_auto_handles_are_flat_at_extrema():
    channel = Channel([0.0, 1.0, 2.0], [0.0, 1.0, 0.0], "bezier")
    t = np.linspace(0, 2, 2001)
    v = channel(t)[:, 0]
    assert v.max() == pytest.approx(1.0, abs=1e-12)  # no overshoot past the key
    assert np.argmax(v) == 1000


def test_tcb_channel_matches_kochanek_bartels_curve():
    values = [0.0, 2.0, 1.0, 3.0, 2.5]
    channel = Channel([0, 1, 2, 3, 4], values, "tcb", tension=0.2, bias=-0.3)
    curve = KochanekBartels(values, tension=0.2, bias=-0.3)
    t = np.linspace(0, 4, 81)
    np.testing.assert_allclose(channel(t), curve(t), atol=1e-12)
    plain = Channel([0, 1, 2, 3, 4], values, "tcb")
    np.testing.assert_allclose(plain(t), CatmullRom(values, alpha=0.0)(t), atol=1e-12)
    np.testing.assert_allclose(plain([0, 1, 2, 3, 4])[:, 0], values)
    # uneven key times: still through the keys, and speed continuous at the inner keys
    uneven = Channel([0, 1, 3, 3.5, 6], values, "tcb")
    np.testing.assert_allclose(uneven([0, 1, 3, 3.5, 6])[:, 0], values, atol=1e-12)
    h = 1e-7
    for key in (1.0, 3.0, 3.5):
        left = (uneven(key) - uneven(key - h)) / h
        right = (uneven(key + h) - uneven(key)) / h
        np.testing.assert_allclose(left, right, rtol=1e-4, atol=1e-5)


def test_mixed_interpolations_per_key_from_keys():
    channel = Channel.from_keys([
        Key(0.0, 0.0, "step"),
        Key(1.0, 1.0, "linear"),
        Key(2.0, 3.0, "bezier"),
        Key(3.0, 2.0, "tcb", tension=0.5),
        Key(4.0, 5.0),
    ])
    np.testing.assert_allclose(channel([0.5, 1.5, 2.0, 3.0, 4.0])[:, 0], [0, 2, 3, 2, 5])
    mid_bezier = channel(2.5)[0]
    assert 2.0 < mid_bezier < 3.0
    assert channel.interpolations == ("step", "linear", "bezier", "tcb", "linear")
    assert channel.tension[3] == 0.5


def test_keys_out_of_order_or_duplicated_are_rejected():
    with pytest.raises(MotionError, match=r"keys out of order: key 2 .* key 1"):
        Channel.from_keys([Key(0.0, 0.0), Key(2.0, 1.0), Key(1.0, 2.0)])
    with pytest.raises(MotionError, match=r"keys 1 and 2 have the same time 1"):
        Channel([0.0, 1.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(MotionError, match="interpolation 'cubic'"):
        Channel([0.0, 1.0], [0.0, 1.0], "cubic")
    with pytest.raises(MotionError, match="no keys"):
        Channel.from_keys([])
    with pytest.raises(MotionError, match="shape"):
        Channel([0.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(MotionError, match="tension"):
        Channel([0.0, 1.0], [0.0, 1.0], "tcb", tension=3)


def test_single_key_channel_is_constant():
    channel = Channel([1.0], [[1.0, 2.0]])
    np.testing.assert_allclose(channel([0.0, 1.0, 5.0]), [[1, 2]] * 3)


def test_rotation_channel_slerps_the_short_way():
    q0 = quat_from_axis_angle([0, 0, 1], 0.0)
    q1 = -quat_from_axis_angle([0, 0, 1], 1.0)   # negated on purpose
    q2 = quat_from_axis_angle([1, 0, 0], 1.0)
    channel = Channel([0, 1, 2], [q0, q1, q2], rotation=True)
    assert channel.dim == 4 and channel.is_linear
    t = np.linspace(0, 2, 41)
    out = channel(t)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
    _, angle = quat_to_axis_angle(channel(0.5))
    assert angle == pytest.approx(0.5)
    np.testing.assert_allclose(np.abs(out[30] @ slerp(q1, q2, 0.5)), 1.0, atol=1e-12)
    smooth = Channel([0, 1, 2], [q0, q1, q2], "bezier", rotation=True)
    np.testing.assert_allclose(np.linalg.norm(smooth(t), axis=1), 1.0, atol=1e-12)
    with pytest.raises(MotionError, match="quaternions"):
        Channel([0, 1], [[0, 0, 0], [1, 1, 1]], rotation=True)


def test_channel_serialization_round_trip():
    channel = Channel.from_keys([Key(0.0, [0.0, 1.0], "bezier", out_handle=(0.3, [1.0, 0.0])),
                                 Key(1.0, [2.0, 0.0], "tcb", continuity=0.4),
                                 Key(2.5, [1.0, 1.0], "step"), Key(3.0, [0.0, 0.0])],
                                name="arm.alpha")
    data = json.loads(json.dumps(channel.to_dict()))
    again = Channel.from_dict(data)
    t = np.linspace(-0.5, 3.5, 57)
    np.testing.assert_array_equal(again(t), channel(t))
    assert again.name == "arm.alpha" and again.interpolations == channel.interpolations
    assert len(channel.keys) == 4 and channel.keys[1].continuity == pytest.approx(0.4)
    with pytest.raises(MotionError, match="times"):
        Channel.from_dict({"values": [1, 2]})


# -- Puppet Theater increments ---------------------------------------------------------

def test_increments_two_sequences_keeping_increments():
    first = Increments(rotation=(0.0, 0.0, 0.05), translation=(0.1, 0.0, 0.0), frames=24)
    both = first.then(frames=24, scale=1.02)  # rotation and translation kept
    assert both.frame_count == 48
    frames = np.arange(49)
    pose = both.evaluate(frames)
    np.testing.assert_allclose(pose["translation"][:, 0], 0.1 * frames, atol=1e-12)
    np.testing.assert_allclose(pose["euler"][:, 2], 0.05 * frames, atol=1e-12)
    expected_scale = np.where(frames <= 24, 1.0, 1.02 ** np.maximum(frames - 24, 0))
    np.testing.assert_allclose(pose["scale"][:, 0], expected_scale, rtol=1e-12)
    # the rotation is the accumulated angle about z: closed form
    expected_q = np.column_stack([np.cos(0.025 * frames), np.zeros(49), np.zeros(49),
                                  np.sin(0.025 * frames)])
    np.testing.assert_allclose(pose["rotation"], expected_q, atol=1e-12)


def test_increments_two_sequences_changing_increments():
    seq = Increments.sequence([
        {"frames": 24, "rotation": (0.0, 0.0, 0.1), "translation": (0.0, 0.0, 0.5)},
        {"frames": 24, "rotation": (0.05, 0.0, 0.0), "translation": (0.0, -0.25, 0.0)},
    ])
    pose = seq.evaluate([0, 12, 24, 36, 48, 60, 30.5])
    np.testing.assert_allclose(pose["translation"], [
        [0, 0, 0], [0, 0, 6], [0, 0, 12], [0, -3, 12], [0, -6, 12], [0, -6, 12],
        [0, -0.25 * 6.5, 12]], atol=1e-12)
    np.testing.assert_allclose(pose["euler"][3], [0.6, 0.0, 2.4], atol=1e-12)
    expected = euler_to_quaternion([[0.05 * 24, 0.0, 2.4]])[0]
    np.testing.assert_allclose(pose["rotation"][4], expected, atol=1e-12)
    assert seq == Increments.from_dict(json.loads(json.dumps(seq.to_dict())))


def test_increment_matrices_turn_about_the_own_origin():
    inc = Increments(rotation=(0, 0, np.pi / 48), scale=(1.0, 1.0, 1.05),
                     translation=(1, 0, 0))
    m = inc.matrices(np.array([0.0, 24.0]))
    assert m.shape == (2, 4, 4)
    np.testing.assert_allclose(m[0], np.eye(4), atol=1e-15)
    # the object's origin only translates; a point on it turns by a quarter turn
    np.testing.assert_allclose(m[1] @ [0, 0, 0, 1], [24, 0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(m[1] @ [1, 0, 1, 1], [24, 1, 1.05 ** 24, 1], atol=1e-12)
    pose = inc.evaluate(24)
    np.testing.assert_allclose(quat_rotate(pose["rotation"], [1, 0, 0]), [0, 1, 0],
                               atol=1e-12)
    np.testing.assert_allclose(m[1, :3, :3], quat_to_matrix(pose["rotation"])
                               @ np.diag(pose["scale"]), atol=1e-12)


def test_increment_errors():
    with pytest.raises(MotionError, match="positive"):
        Increments(scale=(1, 0, 1))
    with pytest.raises(MotionError, match="whole number"):
        Increments(frames=2.5)
    for frames in ("x", None):  # not numbers at all: still a MotionError naming frames
        with pytest.raises(MotionError, match="frames"):
            Increments(frames=frames)
    with pytest.raises(MotionError, match="rotation"):
        Increments(rotation="fast")
    with pytest.raises(MotionError, match="sequence 1"):
        Increments().then(rotation=(1, 2))
    with pytest.raises(MotionError, match="unknown key"):
        Increments.sequence([{"frames": 24, "spin": 1}])


def test_channel_batch_agrees_with_its_channels_for_every_interpolation():
    from kinegraph.motion import ChannelBatch

    rng = np.random.default_rng(5)
    channels = []
    for _ in range(120):
        k = int(rng.integers(1, 6))
        times = np.sort(rng.uniform(0, 5, k)) + np.arange(k) * 1e-3
        rotation = bool(rng.integers(0, 2))
        values = rng.normal(size=(k, 4))
        if rotation:
            values /= np.linalg.norm(values, axis=1, keepdims=True)
        kinds = list(rng.choice(["step", "linear", "bezier", "tcb"], size=k))
        channels.append(Channel(times, values, kinds, rotation=rotation))
    batch = ChannelBatch(channels)
    for t in np.linspace(-1, 6, 29):
        expected = np.array([c(np.array([t]))[0] for c in channels])
        np.testing.assert_array_equal(batch(t), expected)
    with pytest.raises(MotionError, match="one size"):
        ChannelBatch([Channel([0, 1], [0, 1]), Channel([0, 1], [[0, 0], [1, 1]])])


def test_channel_batch_with_one_long_channel_among_short_ones():
    from kinegraph.motion import ChannelBatch

    rng = np.random.default_rng(8)
    short = [Channel([0.0, 0.5 + rng.uniform()], rng.normal(size=(2, 3)), "bezier")
             for _ in range(300)]
    one_key = Channel([0.7], [[1.0, 2.0, 3.0]])
    long = Channel(np.linspace(0.0, 40.0, 4801), rng.normal(size=(4801, 3)))  # 120 fps mocap
    channels = short + [one_key, long]
    batch = ChannelBatch(channels)
    # key times are stored end to end, not as a (channels × longest channel) table
    total = sum(len(c.times) for c in channels)
    arrays = [a for a in [*vars(batch).values(), *vars(batch.segments).values()]
              if isinstance(a, np.ndarray)]
    assert sum(a.size for a in arrays) < 100 * total
    for t in [-1.0, 0.0, 0.35, 1.0, 12.3, long.times[2400], 40.0, 41.0]:
        expected = np.array([c(t) for c in channels])
        assert np.allclose(batch(t), expected, rtol=0, atol=1e-12)
    # each channel at its own time, landing exactly on its keys
    own = np.array([rng.choice(c.times) for c in channels])
    assert np.allclose(batch(own), [c(x) for c, x in zip(channels, own)], rtol=0, atol=1e-12)
