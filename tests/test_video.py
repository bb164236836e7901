"""Video output read back: MP4 through PyAV, looping GIF through Pillow, PNG sequences."""

from __future__ import annotations

import io
from fractions import Fraction

import av
import numpy as np
import pytest
from PIL import Image

from kinegraph.errors import FormatError, KinegraphError
from kinegraph.io.progress import progress
from kinegraph.io.video import VideoWriter, read_video, write_image, write_video

W, H = 64, 48


def moving_square(n: int, w: int = W, h: int = H):
    """Frames of a yellow square sliding right over a dark background (lazily)."""
    for i in range(n):
        img = np.full((h, w, 3), 30, np.uint8)
        x = 2 + 3 * i
        img[16:32, x:x + 12] = (250, 210, 20)
        yield img


def square_x(frame: np.ndarray) -> float:
    """Horizontal centre of the bright square in a decoded frame."""
    cols = np.nonzero(frame[:, :, 0].astype(int).max(axis=0) > 140)[0]
    return float(cols.mean())


# ------------------------------------------------------------------ MP4
def test_mp4_reads_back_count_size_rate_and_motion(tmp_path):
    path = write_video(tmp_path / "square.mp4", moving_square(12), fps=24)
    assert path.is_file() and path.stat().st_size > 0
    with av.open(str(path)) as c:
        s = c.streams.video[0]
        assert s.codec_context.name == "h264"
        assert s.average_rate == 24
        assert (s.codec_context.width, s.codec_context.height) == (W, H)
        assert s.codec_context.pix_fmt == "yuv420p"
        decoded = [f.to_ndarray(format="rgb24") for f in c.decode(s)]
    assert len(decoded) == 12
    video = read_video(path)
    assert (video.fps, video.size, video.count) == (24, (W, H), 12)
    # the frames differ where the square moves, and it moves right by 3 px a frame
    xs = [square_x(f) for f in decoded]
    assert np.allclose(np.diff(xs), 3.0, atol=0.6)
    assert np.abs(decoded[0].astype(int) - decoded[-1].astype(int)).max() > 100
    # lossy but close: the still background is reproduced within a few levels
    assert np.abs(decoded[0][40:, :, :].astype(int) - 30).max() <= 4


@pytest.mark.parametrize("fps, expected", [(Fraction(30000, 1001), Fraction(30000, 1001)),
                                           (29.97, Fraction(2997, 100)), (12.5, Fraction(25, 2)),
                                           (1, 1)])
def test_mp4_any_frame_rate(tmp_path, fps, expected):
    path = write_video(tmp_path / "rate.mp4", moving_square(5), fps=fps)
    video = read_video(path)
    assert video.fps == expected and video.count == 5


def test_mp4_odd_size_is_padded_to_even(tmp_path):
    path = write_video(tmp_path / "odd.mp4", moving_square(3, 33, 21), fps=24)
    video = read_video(path)
    assert video.size == (34, 22)
    frame = next(video.frames)
    # the padding repeats the last column: it matches its neighbour
    assert np.abs(frame[:, -1].astype(int) - frame[:, -2].astype(int)).max() <= 6


def test_other_containers_and_codecs(tmp_path):
    mkv = write_video(tmp_path / "a.mkv", moving_square(4), fps=10)
    assert read_video(mkv).count == 4
    mp4 = write_video(tmp_path / "b.mp4", moving_square(4), fps=10, codec="mpeg4")
    with av.open(str(mp4)) as c:
        assert c.streams.video[0].codec_context.name == "mpeg4"
    with pytest.raises(FormatError, match="encoder 'no-such-codec'"):
        write_video(tmp_path / "c.mp4", moving_square(2), codec="no-such-codec")


def test_mp4_is_streamed_while_frames_arrive(tmp_path):
    """Frames are encoded as they come: the file grows during the writing, and the
    frame source is pulled one frame at a time."""
    rng = np.random.default_rng(1)
    path = tmp_path / "stream.mp4"
    sizes = []
    with VideoWriter(path, fps=24) as writer:
        for i in range(150):
            writer.write(rng.integers(0, 256, (96, 128, 3), dtype=np.uint8))  # noise: big packets
            if i % 50 == 49:
                sizes.append(writer.partial_path.stat().st_size)
                assert not path.exists()  # the film appears when it is complete
    assert sizes[0] < sizes[1] < sizes[2]
    assert writer.frames_written == 150 and read_video(path).count == 150


# ------------------------------------------------------------------ GIF
def test_gif_loops_and_has_every_frame(tmp_path):
    frames = list(moving_square(10))
    path = write_video(tmp_path / "square.gif", iter(frames), fps=24)
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.info["loop"] == 0
        assert im.n_frames == 10
        assert im.size == (W, H)
        durations = []
        decoded = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
            decoded.append(np.asarray(im.convert("RGB")))
    # centisecond delays average to the frame rate: 24 fps ≈ 41.7 ms a frame
    assert abs(np.mean(durations) - 1000 / 24) < 2.5
    # few colours: the palette holds them exactly
    for got, want in zip(decoded, frames):
        assert np.array_equal(got, want)
    video = read_video(path)
    assert video.count == 10 and video.size == (W, H) and video.fps == 24
    # FFmpeg's decoder agrees with Pillow's, frame for frame
    assert all(np.array_equal(a, b) for a, b in zip(video.frames, frames))


def test_gif_stores_only_what_changed(tmp_path):
    """A small thing moving over a large still picture costs little per frame."""
    y, x = np.mgrid[0:120, 0:160]
    backdrop = np.stack([x, y, (x + y) // 2], axis=2).astype(np.uint8)

    def film(n):
        for i in range(n):
            img = backdrop.copy()
            img[50:60, 5 + 4 * i:15 + 4 * i] = (255, 0, 0)
            yield img

    one = write_video(tmp_path / "one.gif", film(1), fps=24).stat().st_size
    many = write_video(tmp_path / "many.gif", film(30), fps=24).stat().st_size
    assert many < one + 30 * 0.05 * one  # each further frame: under 5 % of a full one
    decoded = list(read_video(tmp_path / "many.gif").frames)
    for got, want in zip(decoded, film(30)):
        assert np.abs(got.astype(int) - want.astype(int)).max() <= 12


def test_gif_palette_changes_between_shots(tmp_path):
    reds = [np.full((H, W, 3), (200, 10, 10), np.uint8) for _ in range(3)]
    blues = [np.full((H, W, 3), (10, 10, 200), np.uint8) for _ in range(3)]
    for img, v in zip(blues, (0, 80, 160)):
        img[:, :8] = v  # a stripe of changing grey
    frames = reds + blues
    path = write_video(tmp_path / "cut.gif", frames, fps=10)
    with Image.open(path) as im:
        got = []
        for k in range(im.n_frames):
            im.seek(k)
            got.append(np.asarray(im.convert("RGB")))
    assert all(np.array_equal(a, b) for a, b in zip(got, frames))
    assert all(np.array_equal(a, b) for a, b in zip(read_video(path).frames, frames))


def test_gif_with_many_colours_stays_close(tmp_path):
    y, x = np.mgrid[0:H, 0:W]
    base = np.stack([x * 4, y * 5, (x + y) * 2], axis=2).astype(np.uint8)
    frames = [np.roll(base, 2 * i, axis=1) for i in range(4)]
    path = write_video(tmp_path / "rich.gif", frames, fps=12)
    decoded = list(read_video(path).frames)
    assert len(decoded) == 4
    for got, want in zip(decoded, frames):
        assert np.abs(got.astype(int) - want.astype(int)).mean() < 6  # 256 of ~3000 colours


def test_gif_loop_count_option(tmp_path):
    path = write_video(tmp_path / "thrice.gif", moving_square(3), fps=8, loop=3)
    with Image.open(path) as im:
        assert im.info["loop"] == 3
    once = write_video(tmp_path / "once.gif", moving_square(3), fps=8, loop=None)
    with Image.open(once) as im:
        assert "loop" not in im.info and im.n_frames == 3
    with pytest.raises(FormatError, match="loop"):
        VideoWriter(tmp_path / "bad.gif", loop=-1)



def sky(width: int = 480, height: int = 64) -> np.ndarray:
    """A smooth horizontal sky gradient (274 distinct colours in a row) with a flat
    red block: more colours than a palette holds."""
    x = np.linspace(0.0, 1.0, width)[:, None]
    row = np.array([40, 90, 200]) * (1 - x) + np.array([200, 225, 255]) * x
    img = np.broadcast_to(row, (height, width, 3)).round().astype(np.uint8).copy()
    img[20:44, 300:360] = (200, 30, 30)
    return img


def longest_run(row: np.ndarray) -> int:
    """The longest run of identical colours along a W×3 row of pixels."""
    change = np.any(np.diff(row.astype(int), axis=0) != 0, axis=1)
    return int(np.diff(np.flatnonzero(np.r_[True, change, True])).max())


def test_gif_dithers_a_gradient_instead_of_banding(tmp_path):
    frame = sky()
    path = write_video(tmp_path / "sky.gif", [frame], fps=24)
    got = next(iter(read_video(path).frames)).astype(int)
    # the input changes every 1–2 pixels; undithered, the palette's ~23 sky colours
    # make bands 45 pixels wide (rows above and below the red block)
    assert longest_run(frame[5]) <= 3
    assert max(longest_run(got[r]) for r in (*range(20), *range(44, 64))) <= 24
    # the picture stays close, pixel by pixel and on average over 8×8 patches (where
    # bands leave an error of up to half a band's colour step: 6 levels undithered)
    error = got - frame
    assert np.abs(error).mean() < 3
    patches = error[:, :480].reshape(8, 8, 60, 8, 3).mean(axis=(1, 3))
    assert np.abs(patches).max() < 3
    # flat colour stays flat, and deterministic: the same picture gives the same bytes
    assert np.array_equal(got[20:44, 300:360], frame[20:44, 300:360])
    again = write_video(tmp_path / "again.gif", [frame], fps=24)
    assert again.read_bytes() == path.read_bytes()


def test_gif_dither_keeps_the_indices_of_pixels_that_did_not_change(tmp_path):
    """A thing moving over a dithered sky: the sky is the same in every frame."""
    frames = []
    for i in range(6):
        img = sky()
        img[5:15, 10 + 20 * i:30 + 20 * i] = (250, 250, 250)
        frames.append(img)
    path = write_video(tmp_path / "moving.gif", frames, fps=24)
    got = [f.astype(int) for f in read_video(path).frames]
    # the bottom rows never change: dithered the same way in every frame
    assert all(np.array_equal(g[40:], got[0][40:]) for g in got)
    one = write_video(tmp_path / "one.gif", frames[:1], fps=24).stat().st_size
    assert path.stat().st_size < one + 5 * 0.2 * one  # the sky is not stored again


# ------------------------------------------------------------------ PNG
def test_png_sequence_pattern(tmp_path):
    path = write_video(tmp_path / "out" / "frame_%04d.png", moving_square(7), fps=24)
    files = sorted((tmp_path / "out").glob("frame_*.png"))
    assert [f.name for f in files] == [f"frame_{i:04d}.png" for i in range(7)]
    video = read_video(path)
    assert video.count == 7 and video.size == (W, H) and video.fps is None
    assert all(np.array_equal(a, b) for a, b in zip(video.frames, moving_square(7)))


def test_png_sequence_in_a_directory_keeps_alpha(tmp_path):
    rgba = np.zeros((H, W, 4), np.uint8)
    rgba[..., 0], rgba[..., 3] = 200, 128
    write_video(tmp_path / "frames", [rgba, rgba], start_number=5)
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == ["frame_0005.png", "frame_0006.png"]
    with Image.open(tmp_path / "frames" / "frame_0005.png") as im:
        assert im.mode == "RGBA" and np.array_equal(np.asarray(im), rgba)
    assert read_video(tmp_path / "frames").count == 2


def test_png_is_written_at_once_and_moved_into_place_at_close(tmp_path):
    """Each frame is on disk as soon as it is written (memory does not grow), in a
    hidden staging folder; the sequence appears under its name when the writer closes."""
    with VideoWriter(tmp_path / "seq" / "f_%02d.png") as writer:
        for i, img in enumerate(moving_square(3)):
            writer.write(img)
            staged = [p.name for p in tmp_path.rglob("f_*.png")]
            assert len(staged) == i + 1 and not (tmp_path / "seq").exists()
    assert sorted(p.name for p in (tmp_path / "seq").iterdir()) == ["f_00.png", "f_01.png", "f_02.png"]
    assert [p.name for p in tmp_path.iterdir()] == ["seq"]  # no staging folder left


def test_a_sequence_replaces_its_frames_and_keeps_other_files(tmp_path):
    frames = tmp_path / "frames"
    write_video(frames, moving_square(3))
    (frames / "notes.txt").write_text("mine")
    write_video(frames, moving_square(5))
    assert sorted(p.name for p in frames.iterdir()) == \
        [f"frame_{i:04d}.png" for i in range(5)] + ["notes.txt"]
    with pytest.raises(ZeroDivisionError), VideoWriter(frames) as writer:
        writer.write(np.zeros((H, W, 3), np.uint8))
        raise ZeroDivisionError
    assert len(list(frames.iterdir())) == 6  # nothing replaced, no staging folder left
    first = next(read_video(frames).frames)
    assert np.array_equal(first, next(moving_square(1)))


def test_write_image(tmp_path):
    img = next(moving_square(1))
    path = write_image(tmp_path / "still" / "frame.png", img)
    with Image.open(path) as im:
        assert np.array_equal(np.asarray(im), img)


# ---------------------------------------------------------------- errors
def test_unknown_extension_lists_valid_ones(tmp_path):
    with pytest.raises(FormatError) as info:
        VideoWriter(tmp_path / "film.avi")
    msg = info.value.one_line() if hasattr(info.value, "one_line") else str(info.value)
    assert "'.avi'" in msg and ".mp4" in msg and ".gif" in msg and "%04d" in msg
    assert "\n" not in msg


def test_unwritable_path_is_named(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    bad = blocker / "film.mp4"
    with pytest.raises(FormatError) as info:
        VideoWriter(bad)
    assert str(bad) in str(info.value)
    folder = tmp_path / "x.mp4"
    folder.mkdir()
    with pytest.raises(FormatError, match="is a directory"):
        VideoWriter(folder)
    with pytest.raises(FormatError, match="cannot write '/proc/x.mp4'"):
        VideoWriter("/proc/x.mp4")  # found when the writer opens, before any frame


def test_png_path_without_pattern(tmp_path):
    with pytest.raises(FormatError, match="frame_%04d.png"):
        VideoWriter(tmp_path / "frame.png")


def test_frame_size_and_type_errors(tmp_path):
    with VideoWriter(tmp_path / "a.mp4") as writer:
        writer.write(np.zeros((H, W, 3), np.uint8))
        with pytest.raises(FormatError) as info:
            writer.write(np.zeros((10, 20, 3), np.uint8))
        assert "20×10" in str(info.value) and f"{W}×{H}" in str(info.value)
        with pytest.raises(FormatError, match="uint8"):
            writer.write(np.zeros((H, W, 3), np.float64))
    with pytest.raises(FormatError, match="no frames"):
        write_video(tmp_path / "empty.mp4", [])
    with pytest.raises(FormatError, match="frame rate"):
        VideoWriter(tmp_path / "b.mp4", fps=0)
    with pytest.raises(FormatError, match="size"):
        VideoWriter(tmp_path / "b.mp4", size=(0, 10))


@pytest.mark.parametrize("name", ["film.mp4", "film.gif", "frames/frame_%04d.png"])
def test_a_failing_render_leaves_the_old_film_and_no_temporary(tmp_path, name):
    """An exception while frames are being written: the film already there is
    byte-identical afterwards, and nothing else is left in the folder."""
    path = tmp_path / name
    write_video(path, moving_square(3), fps=24)
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    with pytest.raises(ZeroDivisionError) as info, VideoWriter(path, fps=24) as writer:
        for i, img in enumerate(moving_square(8)):
            writer.write(img)
            if i == 4:
                raise ZeroDivisionError
    after = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before
    assert sorted(tmp_path.rglob(".*")) == []
    from kinegraph.io.atomic import unchanged_note

    assert unchanged_note(info.value) == f"nothing written; {path.parent.name if '%' in name else name} unchanged"


def test_a_failed_first_film_leaves_nothing(tmp_path):
    with pytest.raises(KeyboardInterrupt) as info, VideoWriter(tmp_path / "new.mp4") as writer:
        writer.write(next(moving_square(1)))
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []
    from kinegraph.io.atomic import unchanged_note

    assert unchanged_note(info.value) == "nothing written"


def test_a_writer_never_closed_leaves_no_temporary(tmp_path):
    import gc

    writer = VideoWriter(tmp_path / "lost.gif")
    writer.write(next(moving_square(1)))
    assert len(list(tmp_path.iterdir())) == 1  # the temporary, under a hidden name
    assert all(p.name.startswith(".kinegraph-") for p in tmp_path.iterdir())
    del writer
    gc.collect()
    assert list(tmp_path.iterdir()) == []


def test_read_errors(tmp_path):
    with pytest.raises(FormatError, match="no such file"):
        read_video(tmp_path / "missing.mp4")
    (tmp_path / "junk.mp4").write_bytes(b"this is not a video")
    with pytest.raises(KinegraphError, match="junk.mp4"):
        read_video(tmp_path / "junk.mp4")


# -------------------------------------------------------------- progress
def test_progress_is_silent_off_a_terminal_and_passes_items_through():
    sink = io.StringIO()  # not a TTY
    assert list(progress(range(5), total=5, label="x", file=sink)) == [0, 1, 2, 3, 4]
    assert sink.getvalue() == ""


def test_progress_forced_shows_rate_and_time_left():
    sink = io.StringIO()
    assert list(progress(range(3), total=3, label="film.mp4", force=True, file=sink)) == [0, 1, 2]
    text = sink.getvalue()
    assert "film.mp4" in text and "3/3" in text and "frame/s" in text and "<" in text


def test_progress_environment_switch(monkeypatch):
    sink = io.StringIO()
    monkeypatch.setenv("KINEGRAPH_PROGRESS", "1")
    list(progress([1, 2], label="on", file=sink))
    assert "on" in sink.getvalue()
    monkeypatch.setenv("KINEGRAPH_PROGRESS", "0")
    sink2 = io.StringIO()
    list(progress([1, 2], label="off", file=sink2, force=None))
    assert sink2.getvalue() == ""


# ------------------------------------------------- rendered animations
def sliding_box(fps=12):
    """A red box sliding along x over a grey ground (1 s), seen by a fixed camera."""
    import kinegraph as kg
    from kinegraph.motion import Channel

    box = kg.Node("box", mesh=kg.cuboid((1, 1, 1), center=True), material=kg.Material(color=(0.9, 0.1, 0.1)))
    ground = kg.Node("ground", mesh=kg.grid(8, 3), material=kg.Material(color=(0.5, 0.55, 0.6)))
    anim = kg.Animation(kg.Node("root", children=[box, ground]), fps=fps,
                        camera=kg.PerspectiveCamera().look_at((0, -9, 3), (0, 0, 0)))
    anim.bind(box, "translation", Channel([0, 1], [[-2.5, 0, 0.5], [2.5, 0, 0.5]]))
    return anim


def box_x(frame: np.ndarray) -> float:
    """Mean column of the red box's pixels."""
    red = (frame[:, :, 0].astype(int) - frame[:, :, 2].astype(int)) > 40
    return float(np.nonzero(red)[1].mean())


def test_render_film_mp4_of_a_moving_scene(tmp_path):
    from kinegraph.render.film import render_film

    anim = sliding_box()
    path = render_film(anim, tmp_path / "box.mp4", size=(96, 64), shading="flat", backend="cpu")
    assert path == tmp_path / "box.mp4"
    video = read_video(path)
    assert (video.count, video.size, video.fps) == (12, (96, 64), 12)
    frames = list(video.frames)
    xs = [box_x(f) for f in frames]
    assert all(b > a for a, b in zip(xs, xs[1:]))  # the box moves right every frame
    assert xs[-1] - xs[0] > 30
    # frames differ where the box moves and nowhere near the top corners (sky)
    diff = np.abs(frames[0].astype(int) - frames[-1].astype(int)).max(axis=2)
    assert diff.max() > 100 and diff[:8, :8].max() <= 4


def test_render_film_fps_range_and_fades_png(tmp_path):
    from kinegraph.render import Renderer
    from kinegraph.render.film import render_film

    anim = sliding_box()
    # a PNG sequence is lossless: the fade can be checked exactly
    out = render_film(anim, tmp_path / "seq", frames="2:8", fps=24, size=(48, 32),
                      shading="flat", backend="cpu", fade_in=2, fade_out=3)
    video = read_video(out)
    assert video.count == 6
    got = list(video.frames)
    r = Renderer((48, 32), "flat", backend="cpu")
    plain = [r.render(anim.evaluate(i / 24)) for i in range(2, 8)]
    assert np.all(got[0] == 0)                                     # faded in from black
    assert np.array_equal(got[1], np.floor(plain[1] * 0.5 + 0.5).astype(np.uint8))
    assert np.array_equal(got[2], plain[2])                        # untouched in between
    assert np.array_equal(got[3], np.floor(plain[3] * (2 / 3) + 0.5).astype(np.uint8))
    assert np.all(got[5] == 0)                                     # faded out to black


def test_render_film_gif_preview_loops(tmp_path):
    from kinegraph.render.film import render_film

    path = render_film(sliding_box(), tmp_path / "preview.gif", size=(64, 40),
                       shading="wireframe", backend="cpu")
    with Image.open(path) as im:
        assert im.info["loop"] == 0 and im.n_frames == 12 and im.size == (64, 40)


def test_render_film_bad_input(tmp_path):
    from kinegraph.errors import RenderError
    from kinegraph.render.film import frame_range, render_film

    anim = sliding_box()
    with pytest.raises(RenderError, match="0:12"):
        render_film(anim, tmp_path / "a.mp4", frames=(5, 5), backend="cpu")
    with pytest.raises(RenderError, match="outside the film"):
        render_film(anim, tmp_path / "a.mp4", frames="10:20", backend="cpu")
    with pytest.raises(RenderError, match="A:B"):
        frame_range("1-4", 12)
    assert frame_range(":5", 12) == (0, 5) and frame_range("3:", 12) == (3, 12)
    assert frame_range(None, 12) == (0, 12) and frame_range((2, None), 12) == (2, 12)
    with pytest.raises(FormatError, match="valid"):
        render_film(anim, tmp_path / "a.avi", backend="cpu")
    with pytest.raises(RenderError, match="shading"):
        render_film(anim, tmp_path / "a.mp4", shading="toon", backend="cpu")
    assert not (tmp_path / "a.mp4").exists()


def test_render_still(tmp_path):
    from kinegraph.errors import RenderError
    from kinegraph.render.film import render_still

    anim = sliding_box()
    path = render_still(anim, 0.5, tmp_path / "still.png", size=(48, 32), shading="flat", backend="cpu")
    with Image.open(path) as im:
        assert im.size == (48, 32)
    image = render_still(anim, 0.5, size=(48, 32), shading="flat", backend="cpu")
    assert np.array_equal(np.asarray(Image.open(path)), image)
    with pytest.raises(RenderError, match="outside the animation"):
        render_still(anim, 3.0, backend="cpu")


def test_quality_outside_the_crf_range_is_refused(tmp_path):
    import pytest

    from kinegraph.errors import FormatError
    from kinegraph.io.video import VideoWriter

    with pytest.raises(FormatError, match="0–51"):
        VideoWriter(tmp_path / "x.mp4", quality=99)
