"""Effects checked numerically: fades, cross-dissolve, page turn, matte, onion skin."""

from __future__ import annotations

import numpy as np
import pytest

from kinegraph.errors import KinegraphError, RenderError
from kinegraph.render import effects
from kinegraph.render.effects import (
    cross_dissolve,
    dissolve,
    fade,
    fade_in,
    fade_out,
    matte,
    over_image,
    page_turn,
    page_turn_transition,
)


def solid(value, w=8, h=6, channels=3) -> np.ndarray:
    img = np.empty((h, w, channels), np.uint8)
    img[...] = value
    return img


def gradient(w=40, h=30) -> np.ndarray:
    """An image with many different values (so that exactness checks mean something)."""
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([(x * 6) % 256, (y * 8) % 256, (x + y) * 3 % 256], axis=2).astype(np.uint8)


# ----------------------------------------------------------------- fade
def test_fade_midpoint_is_half_intensity():
    out = fade(solid(200), 0.5)
    assert out.dtype == np.uint8 and out.shape == (6, 8, 3)
    assert np.all(out == 100)
    # towards white: halfway between 200 and 255 is 227.5, rounded half up
    assert np.all(fade(solid(200), 0.5, color=(1, 1, 1)) == 228)


def test_fade_ends_are_exact_and_keep_alpha():
    img = gradient()
    assert np.array_equal(fade(img, 0.0), img)
    assert np.all(fade(img, 1.0, color=(1.0, 0.5, 0.0)) == np.array([255, 128, 0]))
    rgba = np.concatenate([img, np.full(img.shape[:2] + (1,), 77, np.uint8)], axis=2)
    out = fade(rgba, 0.5)
    assert np.all(out[:, :, 3] == 77)
    assert np.array_equal(out[:, :, :3], np.floor(img / 2 + 0.5).astype(np.uint8))


def test_fade_in_ramp_values():
    frames = list(fade_in((solid(200) for _ in range(6)), 4))
    assert len(frames) == 6
    # frame i < 4 is faded by 1 - i/4: intensity 200 * i / 4
    assert [int(f[0, 0, 0]) for f in frames] == [0, 50, 100, 150, 200, 200]


def test_fade_out_ramp_mirrors_fade_in():
    frames = list(fade_out((solid(200) for _ in range(6)), 4))
    assert [int(f[0, 0, 0]) for f in frames] == [200, 200, 150, 100, 50, 0]
    # a shot shorter than the fade keeps the slope: the last frame is still solid colour
    short = list(fade_out((solid(200) for _ in range(2)), 4))
    assert [int(f[0, 0, 0]) for f in short] == [50, 0]


def test_fade_out_is_lazy_and_holds_only_n_frames():
    pulled = []

    def shot():
        for i in range(100):
            pulled.append(i)
            yield solid(i)

    it = fade_out(shot(), 3)
    first = next(it)
    assert int(first[0, 0, 0]) == 0
    assert len(pulled) == 4  # one out, three held back


def test_fade_rejects_bad_input():
    with pytest.raises(RenderError, match="amount"):
        fade(solid(10), 1.5)
    with pytest.raises(RenderError, match="uint8"):
        fade(np.zeros((4, 4, 3), np.float32), 0.5)
    with pytest.raises(RenderError, match=r"\(height, width, 3\)"):
        fade(np.zeros((4, 4), np.uint8), 0.5)
    with pytest.raises(RenderError, match=r"in \[0, 1\]"):
        fade(solid(10), 0.5, color=(255, 0, 0))
    with pytest.raises(RenderError, match="whole number"):
        list(fade_in([solid(1)], -2))


# --------------------------------------------------------- cross-dissolve
def test_cross_dissolve_values_and_length():
    a = [solid(0) for _ in range(4)]
    b = [solid(240) for _ in range(5)]
    out = list(cross_dissolve(a, b, 3))
    assert len(out) == 4 + 5 - 3
    # overlap weights 1/4, 2/4, 3/4 of shot B
    assert [int(f[0, 0, 0]) for f in out] == [0, 60, 120, 180, 240, 240]


def test_cross_dissolve_zero_overlap_is_a_cut():
    a, b = [solid(1), solid(2)], [solid(3)]
    assert [int(f[0, 0, 0]) for f in cross_dissolve(a, b, 0)] == [1, 2, 3]


def test_dissolve_midpoint_and_ends():
    a, b = gradient(), 255 - gradient()
    assert np.array_equal(dissolve(a, b, 0.0), a)
    assert np.array_equal(dissolve(a, b, 1.0), b)
    mid = dissolve(a, b, 0.5).astype(int)
    assert np.all(np.abs(mid - 127.5) <= 0.5)  # a + (255 − a) halves to 127.5, rounded


def test_cross_dissolve_size_mismatch_names_both_sizes():
    with pytest.raises(RenderError) as info:
        list(cross_dissolve([solid(0, 8, 6)], [solid(0, 10, 4)], 1))
    msg = str(info.value)
    assert "8×6" in msg and "10×4" in msg


def test_cross_dissolve_too_short_shot():
    with pytest.raises(RenderError, match="shot A, which has 2"):
        list(cross_dissolve([solid(0)] * 2, [solid(1)] * 5, 3))
    with pytest.raises(RenderError, match="shot B, which has 1"):
        list(cross_dissolve([solid(0)] * 5, [solid(1)] * 1, 3))


# ------------------------------------------------------------ page turn
@pytest.mark.parametrize("direction", effects.DIRECTIONS)
def test_page_turn_ends_are_exact(direction):
    a, b = gradient(), 255 - gradient()
    assert np.array_equal(page_turn(a, b, 0.0, direction), a)
    assert np.array_equal(page_turn(a, b, 1.0, direction), b)


def test_page_turn_left_boundary_moves_from_the_right():
    w, h = 100, 20
    a, b = solid(40, w, h), solid(200, w, h)
    half = page_turn(a, b, 0.5, "left")
    # every row is the same (the edge is vertical)
    assert np.all(half == half[:1])
    row = half[0, :, 0].astype(int)
    # the left part is still the old page, the right border already shows the new one
    assert np.all(row[:40] == 40)
    assert row[-1] == 200
    # in between: the shadow darkens B next to the edge, never below A's side of the mix
    edge = int(np.argmax(row > 40))
    assert 40 < edge < 60
    assert row[edge + 1] < 200  # shadowed
    assert np.all(np.diff(row[edge + 1:]) >= 0)  # the shadow fades away from the edge
    # a later page turn has revealed more
    later = page_turn(a, b, 0.8, "left")[0, :, 0]
    assert np.sum(later > 40) > np.sum(row > 40)


def test_page_turn_directions_are_mirror_images():
    a, b = solid(0, 60, 40), solid(255, 60, 40)
    left = page_turn(a, b, 0.3, "left")
    right = page_turn(a, b, 0.3, "right")
    up = page_turn(a, b, 0.3, "up")
    down = page_turn(a, b, 0.3, "down")
    assert np.array_equal(left, right[:, ::-1])
    assert np.array_equal(up, down[::-1])
    assert right[0, 0, 0] == 255 and right[0, -1, 0] == 0  # "right": revealed from the left
    assert down[0, 0, 0] == 255 and down[-1, 0, 0] == 0    # "down": revealed from the top


def test_page_turn_errors():
    with pytest.raises(RenderError, match="valid: left, right, up, down"):
        page_turn(solid(0), solid(1), 0.5, "sideways")
    with pytest.raises(RenderError, match="8×6.*4×4"):
        page_turn(solid(0), solid(1, 4, 4), 0.5)


def test_page_turn_transition_frames():
    a = [solid(0, 30, 10) for _ in range(3)]
    b = [solid(250, 30, 10) for _ in range(3)]
    out = list(page_turn_transition(a, b, 3))
    assert len(out) == 3
    revealed = [int(np.sum(f[0, :, 0] > 0)) for f in out]
    assert revealed == sorted(revealed) and revealed[0] < revealed[-1]


# ---------------------------------------------------------------- matte
def test_matte_alpha_zero_shows_background_unchanged():
    bg = gradient()
    fg = np.zeros(bg.shape[:2] + (4,), np.uint8)
    fg[..., :3] = 255
    fg[..., 3] = 0
    fg[10:20, 10:20, 3] = 255  # an opaque white square
    out = matte(fg, bg)
    assert out.shape == bg.shape
    mask = fg[..., 3] == 0
    assert np.array_equal(out[mask], bg[mask])
    assert np.all(out[10:20, 10:20] == 255)


def test_matte_partial_alpha_blends_linearly():
    bg = solid(100)
    fg = solid((200, 0, 50, 128), channels=4)
    out = matte(fg, bg).astype(int)
    a = 128 / 255
    expected = np.floor(np.array([100 + (200 - 100) * a, 100 * (1 - a), 100 + (50 - 100) * a]) + 0.5)
    assert np.all(out == expected)


def test_matte_over_rgba_background_is_porter_duff_over():
    bg = solid((0, 0, 255, 255), channels=4)
    fg = solid((255, 0, 0, 0), channels=4)
    assert np.array_equal(matte(fg, bg), bg)
    half_bg = solid((0, 0, 255, 128), channels=4)
    out = matte(solid((255, 0, 0, 128), channels=4), half_bg)
    # alpha: a + b(1 − a) ≈ 0.75
    assert abs(int(out[0, 0, 3]) - 191) <= 1
    assert out[0, 0, 0] > out[0, 0, 2]  # the foreground colour dominates


def test_matte_errors():
    with pytest.raises(RenderError, match="RGBA"):
        matte(solid(0), solid(0))
    with pytest.raises(RenderError) as info:
        matte(solid(0, 8, 6, 4), solid(0, 5, 5))
    assert "8×6" in str(info.value) and "5×5" in str(info.value)
    assert isinstance(info.value, KinegraphError)


def test_over_image_applies_matte_to_every_frame():
    bg = gradient(16, 12)
    frames = [np.zeros((12, 16, 4), np.uint8) for _ in range(3)]
    out = list(over_image(frames, bg))
    assert len(out) == 3 and all(np.array_equal(f, bg) for f in out)


def test_over_video_composites_over_decoded_frames(tmp_path):
    from kinegraph.io.video import write_video

    path = tmp_path / "bg"  # a PNG sequence: lossless, so the check is exact
    backgrounds = [solid(v, 16, 12) for v in (10, 20)]
    write_video(path, backgrounds)
    fg = [np.zeros((12, 16, 4), np.uint8) for _ in range(3)]
    fg[1][..., :3], fg[1][..., 3] = 255, 255
    out = list(effects.over_video(fg, path))
    assert [int(f[0, 0, 0]) for f in out] == [10, 255, 10]  # the background loops
    with pytest.raises(RenderError, match="16×12"):
        list(effects.over_video([np.zeros((5, 5, 4), np.uint8)], path))


# ----------------------------------------------------------- onion skin
def _sliding_box():
    """A red box sliding along x over a grey ground, seen by a fixed camera."""
    import kinegraph as kg
    from kinegraph.motion import Channel

    box = kg.Node("box", mesh=kg.cuboid((1, 1, 1), center=True), material=kg.Material(color=(0.9, 0.1, 0.1)))
    ground = kg.Node("ground", mesh=kg.grid(8, 3), material=kg.Material(color=(0.5, 0.55, 0.6)))
    anim = kg.Animation(kg.Node("root", children=[box, ground]), fps=12,
                        camera=kg.PerspectiveCamera().look_at((0, -9, 3), (0, 0, 0)),
                        background=(1.0, 1.0, 1.0))
    anim.bind(box, "translation", Channel([0, 1], [[-2.5, 0, 0.5], [2.5, 0, 0.5]]))
    return anim


def _red(img):
    return (img[:, :, 0].astype(int) - img[:, :, 1].astype(int)) > 60


def test_superimpose_draws_every_pose_older_ones_fainter():
    from kinegraph.render import Renderer
    from kinegraph.render.onion import superimpose

    anim = _sliding_box()
    size = (96, 48)
    out = superimpose(anim, [0.0, 0.5, 1.0], size=size, shading="flat", fade=0.5, backend="cpu")
    assert out.shape == (48, 96, 3) and out.dtype == np.uint8
    solo = Renderer(size, "flat", backend="cpu")
    alone = [solo.render(anim.evaluate(t)) for t in (0.0, 0.5, 1.0)]
    empty = solo.render(_without_box(anim.evaluate(0.0)))
    masks = [np.any(a != empty, axis=2) for a in alone]  # where each box is seen
    assert all(m.sum() > 40 for m in masks)
    assert not np.any(masks[0] & masks[2])
    # the scenery is drawn once and solid: untouched wherever no box ever is
    nowhere = ~(masks[0] | masks[1] | masks[2])
    assert np.array_equal(out[nowhere], empty[nowhere])
    # the newest pose is opaque: exactly as rendered alone
    newest = masks[2] & ~masks[1]
    assert np.array_equal(out[newest], alone[2][newest])
    # older poses are translucent: between the scenery and the solid box, and the
    # oldest (opacity 0.25) fainter than the middle one (0.5)
    only_old = masks[0] & ~masks[1]
    only_mid = masks[1] & ~masks[0] & ~masks[2]

    def change(img, m):
        return float(np.mean(np.abs(img[m].astype(int) - empty[m])))

    assert 0 < change(out, only_old) < change(alone[0], only_old)
    assert 0 < change(out, only_mid) < change(alone[1], only_mid)
    assert change(out, only_old) / change(alone[0], only_old) < \
        change(out, only_mid) / change(alone[1], only_mid)
    # without fading every pose is solid
    solid_all = superimpose(anim, [0.0, 0.5, 1.0], size=size, shading="flat", fade=1.0, backend="cpu")
    assert np.array_equal(solid_all[only_old], alone[0][only_old])
    # one pose is just that frame
    assert np.array_equal(superimpose(anim, [0.0], size=size, shading="flat", backend="cpu"), alone[0])


def _without_box(frame):
    from kinegraph.animation import Frame

    keep = [i for i, p in enumerate(frame.paths) if not p.endswith("box")]
    return Frame(frame.time, None, [frame.paths[i] for i in keep], frame.matrices[keep],
                 [frame.meshes[i] for i in keep], [frame.materials[i] for i in keep],
                 [frame.nodes[i] for i in keep], frame.camera, frame.lights, frame.background)


def test_superimpose_default_key_times_and_frames_input():
    from kinegraph.render.onion import superimpose

    anim = _sliding_box()
    times = anim.key_times()
    assert times[0] == 0.0 and times[-1] == 1.0 and len(times) == 9  # only 0 and 1: nine samples
    frames = [anim.evaluate(t) for t in (0.0, 1.0)]
    a = superimpose(frames, size=(48, 32), shading="flat", backend="cpu")
    b = superimpose(anim, [0.0, 1.0], size=(48, 32), shading="flat", backend="cpu")
    assert np.array_equal(a, b)


def test_superimpose_errors():
    from kinegraph.render import Renderer
    from kinegraph.render.onion import superimpose

    anim = _sliding_box()
    with pytest.raises(RenderError, match="fade"):
        superimpose(anim, [0, 1], fade=0.0, backend="cpu")
    with pytest.raises(RenderError, match="finite times"):
        superimpose(anim, [], backend="cpu")
    with pytest.raises(RenderError, match="min_opacity"):
        superimpose(anim, [0, 1], min_opacity=2, backend="cpu")
    # a ready renderer may be passed
    img = superimpose(anim, [0, 1], renderer=Renderer((16, 12), "flat", backend="cpu"))
    assert img.shape == (12, 16, 3)
    with pytest.raises(RenderError, match="Animation or a list of Frames"):
        superimpose(42)


def test_merge_frames_holds_every_item():
    from kinegraph.render import render
    from kinegraph.render.onion import merge_frames

    anim = _sliding_box()
    frames = [anim.evaluate(t) for t in (0.0, 0.5, 1.0)]
    merged = merge_frames(frames, still_once=False)
    assert len(merged) == 3 * len(frames[0])
    assert merged.triangle_count == 3 * frames[0].triangle_count
    assert merged.paths[0].endswith("@0") and merged.paths[-1].endswith("@2")
    # by default the ground, the same in every frame, is kept once (from the newest)
    once = merge_frames(frames)
    assert sorted(once.paths) == ["root/box@0", "root/box@1", "root/box@2", "root/ground@2"]
    assert merged.time == 1.0
    # world positions of each copy are kept
    assert np.allclose(merged.position("root/box@0"), [-2.5, 0, 0.5])
    assert np.allclose(merged.position("root/box@2"), [2.5, 0, 0.5])
    img = render(merged, size=(96, 48), shading="flat", backend="cpu")
    cols = np.nonzero(_red(img).any(axis=0))[0]
    assert cols.min() < 30 and cols.max() > 66  # boxes at both ends (and between)
    faded = merge_frames(frames, fade=0.5)
    box_opacity = [m.opacity for p, m in zip(faded.paths, faded.materials) if "box" in p]
    assert box_opacity == [0.25, 0.5, 1.0]
    floor = merge_frames(frames, fade=0.5, min_opacity=0.4)
    assert [m.opacity for p, m in zip(floor.paths, floor.materials) if "box" in p] == [0.4, 0.5, 1.0]
    with pytest.raises(RenderError, match="at least one Frame"):
        merge_frames([])
    with pytest.raises(RenderError, match="expected a Frame"):
        merge_frames([frames[0], "frame"])


def test_superimpose_times_outside_the_film_are_errors():
    """Frame numbers passed as times (a common slip) are named, with the film's range."""
    from kinegraph.render.onion import superimpose

    anim = _sliding_box()
    for bad in ([0.0, 12.0], [-0.5]):
        with pytest.raises(RenderError, match=r"outside the animation, which runs from 0 to 1 s"):
            superimpose(anim, bad, size=(16, 12), backend="cpu")
