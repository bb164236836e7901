"""Channel and ChannelBatch share one set of interpolation kernels: they agree bit for
bit, for every interpolation, rotation channels, one-key channels and times outside
the keys (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from kinegraph.motion import INTERPOLATIONS, Channel, ChannelBatch
from kinegraph.motion.interpolants import bezier_parameter

FINITE = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)


@st.composite
def channels(draw, dim: int, rotation: bool):
    """A random channel of ``dim`` values: 1 to 6 keys, any interpolations, random
    handles (or automatic ones) and TCB parameters."""
    k = draw(st.integers(1, 6))
    start = draw(st.floats(-3.0, 3.0))
    gaps = draw(st.lists(st.floats(0.01, 2.0), min_size=k - 1, max_size=k - 1))
    times = start + np.concatenate([[0.0], np.cumsum(gaps)])
    values = np.array(draw(st.lists(st.lists(FINITE, min_size=dim, max_size=dim),
                                    min_size=k, max_size=k)))
    if rotation:
        values[np.linalg.norm(values, axis=1) < 1e-3] = [1.0, 0.0, 0.0, 0.0]
    kinds = draw(st.lists(st.sampled_from(INTERPOLATIONS), min_size=k, max_size=k))

    def handle(sign):
        return st.one_of(st.none(), st.tuples(st.floats(0.0, 3.0).map(lambda x: sign * x),
                                              st.lists(FINITE, min_size=dim, max_size=dim)))

    ins = draw(st.lists(handle(-1.0), min_size=k, max_size=k))
    outs = draw(st.lists(handle(1.0), min_size=k, max_size=k))
    tcb = [draw(st.lists(st.floats(-1.0, 1.0), min_size=k, max_size=k)) for _ in range(3)]
    return Channel(times, values, kinds, rotation=rotation, in_handles=ins, out_handles=outs,
                   tension=tcb[0], continuity=tcb[1], bias=tcb[2])


@st.composite
def batches(draw):
    """Channels of one value size (rotations or plain vectors mixed) and times to
    evaluate them at: shared ones reaching beyond every end, and one per channel."""
    dim = draw(st.sampled_from([1, 3, 4]))
    kinds = st.booleans() if dim == 4 else st.just(False)
    group = draw(st.lists(kinds.flatmap(lambda r: channels(dim, r)), min_size=1, max_size=8))
    shared = draw(st.lists(st.floats(-6.0, 16.0), min_size=1, max_size=6))
    own = []
    for c in group:  # per channel: one of its keys, or a time anywhere around them
        own.append(draw(st.one_of(st.sampled_from(c.times.tolist()),
                                  st.floats(c.domain[0] - 1.0, c.domain[1] + 1.0))))
    return group, shared, np.array(own)


@settings(max_examples=150, deadline=None)
@given(batches())
def test_batch_equals_its_channels_exactly(case):
    group, shared, own = case
    batch = ChannelBatch(group)
    assert len(batch) == len(group)
    for t in shared:
        np.testing.assert_array_equal(batch(t), np.array([c(t) for c in group]))
    np.testing.assert_array_equal(batch(own), np.array([c(x) for c, x in zip(group, own)]))


@settings(max_examples=100, deadline=None)
@given(st.booleans().flatmap(lambda r: channels(4 if r else 2, r)))
def test_keys_and_ends_are_exact(channel):
    # at each key's time, before the first and after the last key: the key's own value
    np.testing.assert_array_equal(channel(channel.times), channel.values)
    np.testing.assert_array_equal(channel(channel.domain[0] - 1.0), channel.values[0])
    np.testing.assert_array_equal(channel(channel.domain[1] + 1.0), channel.values[-1])


def test_rotation_bezier_end_is_the_last_key_in_channel_and_batch():
    # the two copies used to differ here: Channel renormalized the held last key of a
    # Bézier/TCB rotation channel (rounding it), ChannelBatch did not
    q = np.array([[0.3, 0.5, -0.2, 0.7], [0.1, -0.9, 0.3, 0.2], [0.6, 0.1, 0.7, -0.3]])
    for kind in ("bezier", "tcb"):
        channel = Channel([0.0, 1.0, 2.5], q, kind, rotation=True)
        for t in (2.5, 9.0):
            assert np.array_equal(channel(t), channel.values[-1])
            assert np.array_equal(ChannelBatch([channel])(t)[0], channel.values[-1])
        inside = channel(np.linspace(0.01, 2.49, 50))
        np.testing.assert_allclose(np.linalg.norm(inside, axis=1), 1.0, atol=1e-15)


def test_bezier_time_solve_does_not_depend_on_its_company():
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 1, (200, 4)), axis=1)
    t = rng.uniform(x[:, 0], x[:, 3])
    together = bezier_parameter(x, t)
    alone = np.array([bezier_parameter(x[i:i + 1], t[i:i + 1])[0] for i in range(len(t))])
    np.testing.assert_array_equal(together, alone)
