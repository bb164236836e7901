"""Video effects on rendered pictures: fades, cross-dissolve, page turn, matte.

These are Puppet Theater's "external raster operations": they know nothing about the
scene, only about images. An image is an ``H×W×3`` (RGB) or ``H×W×4`` (RGBA, straight
— not premultiplied — alpha) ``uint8`` numpy array; a shot is any iterable of such
images, consumed lazily so that films of any length stream through in constant memory
(the effects that must look ahead — fade-out, transitions — hold at most ``n`` frames).

Arithmetic
----------
Every blend is linear in floating point on the 0–255 values, then rounded half up
(``floor(x + 0.5)``) and clipped to 0–255 — the same rule everywhere, so a blend with
weight 0 or 1 returns its input exactly and the midpoint of a fade of 200 towards black
is exactly 100. Colours passed as arguments are RGB in 0–1, as everywhere in kinegraph.
Blending does not linearize sRGB: it is the classic video-mixer cross-fade.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator

import numpy as np

from kinegraph import validate
from kinegraph.errors import RenderError

DIRECTIONS = ("left", "right", "up", "down")


# ------------------------------------------------------------- helpers
def _image(image, what: str = "image") -> np.ndarray:
    """Check that ``image`` is an H×W×3 or H×W×4 uint8 array and return it."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        raise RenderError(f"{what} has dtype {a.dtype}; expected uint8 pixel values 0–255 "
                          "(convert with np.clip(x, 0, 255).astype(np.uint8))")
    if a.ndim != 3 or a.shape[2] not in (3, 4) or a.shape[0] == 0 or a.shape[1] == 0:
        raise RenderError(f"{what} has shape {a.shape}; expected (height, width, 3) for RGB "
                          "or (height, width, 4) for RGBA")
    return a


def _size(a: np.ndarray) -> str:
    return f"{a.shape[1]}×{a.shape[0]}"


def _same_size(a: np.ndarray, b: np.ndarray, what_a: str, what_b: str):
    if a.shape[:2] != b.shape[:2]:
        raise RenderError(f"{what_a} is {_size(a)} pixels but {what_b} is {_size(b)}; "
                          "both must have the same width × height")


def _to_uint8(x: np.ndarray) -> np.ndarray:
    """Round half up and clip: the one rounding rule of every effect."""
    return np.clip(np.floor(x + 0.5), 0, 255).astype(np.uint8)


def _color255(color, what: str = "color") -> np.ndarray:
    return np.asarray(validate.color(color, what, RenderError)) * 255.0


def _amount(value, what: str) -> float:
    return validate.fraction(value, what, RenderError)


def _count(n, what: str) -> int:
    return validate.count(n, what, RenderError, kind="whole number of frames")


def _mix(a: np.ndarray, b: np.ndarray, w) -> np.ndarray:
    """(1 − w)·a + w·b on the colour channels (w scalar or H×W), as uint8.

    Both inputs must have the same channel count; alpha, when present, is mixed too.
    """
    w = np.asarray(w, dtype=np.float32)
    if w.ndim == 2:
        w = w[:, :, None]
    af = a.astype(np.float32)
    return _to_uint8(af + (b.astype(np.float32) - af) * w)


def _match_channels(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Give an RGB image an opaque alpha channel when the other one has alpha."""
    if a.shape[2] == b.shape[2]:
        return a, b
    def opaque(x):
        return np.concatenate([x, np.full(x.shape[:2] + (1,), 255, np.uint8)], axis=2)

    return (opaque(a), b) if a.shape[2] == 3 else (a, opaque(b))


# ---------------------------------------------------------------- fades
def fade(image, amount: float, color=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The image faded towards ``color`` (RGB 0–1) by ``amount`` (0 unchanged, 1 solid).

    The alpha channel of an RGBA image is kept as it is.
    """
    a = _image(image)
    amount = _amount(amount, "fade amount")
    if amount == 0.0:
        return a.copy()
    c = _color255(color, "fade color")
    out = a.copy()
    rgb = a[:, :, :3].astype(np.float32)
    out[:, :, :3] = _to_uint8(rgb + (c.astype(np.float32) - rgb) * np.float32(amount))
    return out


def check_fades(fade_in: int, fade_out: int, frames: int) -> tuple[int, int]:
    """The fade lengths (in frames) of a film of ``frames`` frames, checked before it
    is rendered: whole numbers ≥ 0, neither longer than the film (a fade-out longer
    than the film would also hold more frames in memory than the film has)."""
    lengths = (_count(fade_in, "fade-in length"), _count(fade_out, "fade-out length"))
    for name, n in zip(("fade-in", "fade-out"), lengths):
        if n > frames:
            setting = name.replace("-", "_")
            raise RenderError(f"{name} of {n} frames (--{name}, or the script's {setting}) is "
                              f"longer than the film, which has {frames} frames; give at most "
                              f"{frames}")
    return lengths


def fade_in(frames: Iterable, n: int, color=(0.0, 0.0, 0.0)) -> Iterator[np.ndarray]:
    """Frames whose first ``n`` ramp up from ``color``: frame i < n is faded by
    1 − i/n (frame 0 is solid colour, frame n the first untouched one)."""
    n = _count(n, "fade-in length")
    _color255(color, "fade-in color")
    for i, frame in enumerate(frames):
        yield fade(frame, 1.0 - i / n, color) if i < n else _image(frame, f"frame {i}")


def fade_out(frames: Iterable, n: int, color=(0.0, 0.0, 0.0)) -> Iterator[np.ndarray]:
    """Frames whose last ``n`` ramp down to ``color``: the k-th frame from the end
    (k = 0 the last) is faded by 1 − k/n — the mirror image of :func:`fade_in`.

    Holds ``n`` frames back (it cannot know which frames are last before the shot
    ends), so memory is ``n`` frames whatever the length of the film.
    """
    n = _count(n, "fade-out length")
    _color255(color, "fade-out color")
    held: deque = deque()
    for i, frame in enumerate(frames):
        held.append(_image(frame, f"frame {i}"))
        if len(held) > n:
            yield held.popleft()
    k = len(held)  # the shot may be shorter than n: the ramp keeps its slope and starts late
    for j, frame in enumerate(held):
        from_end = k - 1 - j
        yield fade(frame, 1.0 - from_end / n, color)


# ----------------------------------------------------------- transitions
def _transition(shot_a: Iterable, shot_b: Iterable, n: int, blend, name: str) -> Iterator[np.ndarray]:
    """Shot A, then ``n`` frames where A's last n and B's first n overlap (frame j of
    the overlap is ``blend(a, b, (j + 1) / (n + 1))``), then the rest of shot B.
    The result has len(A) + len(B) − n frames."""
    n = _count(n, f"{name} length")
    held: deque = deque()
    count_a = 0
    for frame in shot_a:
        held.append(_image(frame, f"shot A frame {count_a}"))
        count_a += 1
        if len(held) > n:
            yield held.popleft()
    if count_a < n:
        raise RenderError(f"{name} of {n} frames needs at least {n} frames in shot A, "
                          f"which has {count_a}; shorten the {name} or lengthen the shot")
    it_b = iter(shot_b)
    for j in range(n):
        try:
            b = _image(next(it_b), f"shot B frame {j}")
        except StopIteration:
            raise RenderError(f"{name} of {n} frames needs at least {n} frames in shot B, "
                              f"which has {j}; shorten the {name} or lengthen the shot") from None
        a = held.popleft()
        _same_size(a, b, f"shot A frame {count_a - n + j}", f"shot B frame {j}")
        yield blend(a, b, (j + 1) / (n + 1))
    for j, b in enumerate(it_b, start=n):
        yield _image(b, f"shot B frame {j}")


def dissolve(image_a, image_b, amount: float) -> np.ndarray:
    """One frame of a cross-dissolve: (1 − amount)·A + amount·B."""
    a, b = _image(image_a, "image A"), _image(image_b, "image B")
    _same_size(a, b, "image A", "image B")
    a, b = _match_channels(a, b)
    return _mix(a, b, _amount(amount, "dissolve amount"))


def cross_dissolve(shot_a_frames: Iterable, shot_b_frames: Iterable, n: int) -> Iterator[np.ndarray]:
    """Shot A dissolving into shot B over an overlap of ``n`` frames.

    Overlap frame j (0 ≤ j < n) is (1 − w)·A + w·B with w = (j + 1)/(n + 1), so the ramp
    never repeats a pure frame of either shot; the film is len(A) + len(B) − n long.
    """
    return _transition(shot_a_frames, shot_b_frames, n, dissolve, "cross-dissolve")


def page_turn(image_a, image_b, progress: float, direction: str = "left",
              edge: float = 0.01, shadow: float = 0.06, darkness: float = 0.45) -> np.ndarray:
    """Image A turned away like a page to reveal image B (a wipe with a soft edge).

    The edge of the page travels across the picture in ``direction`` ("left": from the
    right border to the left one, as a book's page is turned; "right", "up", "down").
    B shows behind the edge, darkened by the shadow the lifted page casts on it: the
    shadow is ``darkness`` (0–1) deep at the edge and fades to nothing (quadratically)
    over ``shadow`` × the picture's extent in that direction. The edge itself is
    anti-aliased over ``edge`` × the extent (at least one pixel). ``progress`` runs
    0 → 1; the travel includes the edge and the shadow, so progress 0 is exactly A and
    progress 1 exactly B.
    """
    a, b = _image(image_a, "image A"), _image(image_b, "image B")
    _same_size(a, b, "image A", "image B")
    a, b = _match_channels(a, b)
    p = _amount(progress, "page-turn progress")
    if direction not in DIRECTIONS:
        raise RenderError(f"page-turn direction {direction!r} is unknown; valid: {', '.join(DIRECTIONS)}")
    for value, what in ((edge, "edge"), (shadow, "shadow"), (darkness, "darkness")):
        _amount(value, f"page-turn {what}")
    h, w = a.shape[:2]
    extent = w if direction in ("left", "right") else h
    soft = max(1.0, edge * extent)
    shadow_px = shadow * extent
    # Distance of each pixel centre along the direction of travel, measured from the
    # border where the edge starts; the edge moves from −soft/2 to extent + soft/2 +
    # shadow so that both ends of the travel are clean.
    s = np.arange(extent, dtype=np.float32) + 0.5
    if direction in ("left", "up"):
        s = extent - s  # "left": the edge starts at the right border
    front = -soft / 2 + p * (extent + soft + shadow_px)
    behind = front - s  # > 0: the page has already passed this pixel, B shows
    cover_b = np.clip(behind / soft + 0.5, 0.0, 1.0)
    if shadow_px > 0:
        # deepest at the edge, gone shadow_px behind it (only seen where B shows)
        d = np.clip(behind / shadow_px, 0.0, 1.0)
        dim = 1.0 - np.float32(darkness) * (1.0 - d) ** 2
    else:
        dim = np.ones_like(behind)
    # The 1-D profiles broadcast over the other axis.
    shape = (1, extent) if direction in ("left", "right") else (extent, 1)
    cover_b, dim = cover_b.reshape(shape), dim.reshape(shape)
    bf = b.astype(np.float32)
    bf[:, :, :3] *= np.broadcast_to(dim, (h, w))[:, :, None]
    af = a.astype(np.float32)
    return _to_uint8(af + (bf - af) * np.broadcast_to(cover_b, (h, w))[:, :, None])


def page_turn_transition(shot_a_frames: Iterable, shot_b_frames: Iterable, n: int,
                         direction: str = "left") -> Iterator[np.ndarray]:
    """Shot A turned away like a page over an overlap of ``n`` frames revealing shot B
    (same frame accounting as :func:`cross_dissolve`)."""
    if direction not in DIRECTIONS:
        raise RenderError(f"page-turn direction {direction!r} is unknown; valid: {', '.join(DIRECTIONS)}")
    return _transition(shot_a_frames, shot_b_frames, n,
                       lambda a, b, w: page_turn(a, b, w, direction), "page turn")


# ---------------------------------------------------------------- matte
def matte(foreground_rgba, background) -> np.ndarray:
    """The foreground composited over the background by its alpha ("over").

    ``foreground_rgba`` is H×W×4 with straight alpha (a rendered frame with
    ``alpha=True``); ``background`` an H×W×3 image (a still, or a frame of other
    footage) — the result is then RGB — or H×W×4, when the result is RGBA with the
    Porter–Duff "over" alpha. Where the foreground's alpha is 0 the background comes
    through exactly; where it is 255 the foreground replaces it exactly.
    """
    fg = _image(foreground_rgba, "matte foreground")
    if fg.shape[2] != 4:
        raise RenderError(f"matte foreground has {fg.shape[2]} channels; expected RGBA (4) — "
                          "render it with alpha=True so that its coverage is known")
    bg = _image(background, "matte background")
    _same_size(fg, bg, "matte foreground", "matte background")
    alpha = fg[:, :, 3:4].astype(np.float32) / np.float32(255.0)
    f = fg[:, :, :3].astype(np.float32)
    if bg.shape[2] == 3:
        b = bg.astype(np.float32)
        return _to_uint8(b + (f - b) * alpha)
    b_alpha = bg[:, :, 3:4].astype(np.float32) / np.float32(255.0)
    out_alpha = alpha + b_alpha * (1.0 - alpha)
    premultiplied = f * alpha + bg[:, :, :3].astype(np.float32) * b_alpha * (1.0 - alpha)
    rgb = np.divide(premultiplied, out_alpha, out=np.zeros_like(premultiplied), where=out_alpha > 0)
    return np.concatenate([_to_uint8(rgb), _to_uint8(out_alpha * 255.0)], axis=2)


def over_image(frames_rgba: Iterable, background) -> Iterator[np.ndarray]:
    """Each RGBA frame of a shot matted over one still background image."""
    bg = _image(background, "matte background")
    for i, frame in enumerate(frames_rgba):
        yield matte(_image(frame, f"frame {i}"), bg)


def over_video(frames_rgba: Iterable, background_video_path, loop: bool = True) -> Iterator[np.ndarray]:
    """Each RGBA frame of a shot matted over the matching frame of another video.

    The background (any file PyAV or :func:`kinegraph.io.video.read_video` reads: MP4,
    GIF, PNG sequence) is decoded frame by frame alongside the shot. When it is shorter
    than the shot it starts again (``loop=True``) or holds its last frame.
    """
    from kinegraph.io.video import read_video  # PyAV, imported on first use: start-up speed

    video = read_video(background_video_path)
    source = video.frames
    last = None
    for i, frame in enumerate(frames_rgba):
        try:
            last = next(source)
        except StopIteration:
            if last is None:
                raise RenderError(f"background video {str(background_video_path)!r} has no frames") from None
            if loop:
                source = read_video(background_video_path).frames
                last = next(source)
        fg = _image(frame, f"frame {i}")
        if fg.shape[:2] != last.shape[:2]:
            raise RenderError(f"frame {i} is {_size(fg)} pixels but the background video "
                              f"{str(background_video_path)!r} is {_size(last)}; render at the "
                              "video's size or resize the video")
        yield matte(fg, last)
