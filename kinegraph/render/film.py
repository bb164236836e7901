"""Render an Animation to a film (MP4, GIF, PNG sequence) or a still.

:func:`render_film` is the whole pipeline of the seed's *Tailor* stage in one call:
evaluate a frame, render it (one :class:`~kinegraph.render.api.Renderer` for the whole
film, so compiled kernels and uploaded meshes are reused), apply the fades, hand the
picture to the :class:`~kinegraph.io.video.VideoWriter` — one frame at a time, so a film
of any length renders in the memory of a few frames.
"""

from __future__ import annotations

from pathlib import Path

from kinegraph.errors import RenderError
from kinegraph.io.progress import progress as progress_bar
from kinegraph.io.video import VideoWriter, _fps, write_image
from kinegraph.render import effects
from kinegraph.render.api import Renderer, render


def frame_range(frames, count: int) -> tuple[int, int]:
    """``frames`` — None (the whole film), ``(a, b)`` or ``"A:B"`` (either end may be
    left out) — as a checked half-open range a ≤ i < b of a film of ``count`` frames."""
    if frames is None:
        return 0, count
    if isinstance(frames, str):
        parts = frames.split(":")
        if len(parts) != 2:
            raise RenderError(f"frame range {frames!r}: expected A:B (frames A to B−1), e.g. 0:{count}")
        try:
            a, b = (int(p) if p.strip() else d for p, d in zip(parts, (0, count)))
        except ValueError:
            raise RenderError(f"frame range {frames!r}: A and B must be whole frame numbers, "
                              f"e.g. 0:{count}") from None
    else:
        try:
            a, b = frames
            a, b = int(a), (count if b is None else int(b))
        except (TypeError, ValueError):
            raise RenderError(f"frame range {frames!r}: expected (first, stop) frame numbers") from None
    if not (0 <= a < b <= count):
        raise RenderError(f"frame range {a}:{b} is empty or outside the film, which has frames "
                          f"0:{count} (first included, stop excluded)")
    return a, b


def film_frame_count(animation, fps=None, include_end: bool = False) -> int:
    """Frames in the film of ``animation`` at ``fps`` frames per second (default: the
    animation's): round(duration × fps), at least one — the count :func:`render_film`
    renders, which differs from ``animation.frame_count`` when the rate does. With
    ``include_end`` one more: the closing pose at t = duration."""
    rate = _fps(animation.fps if fps is None else fps)
    return max(1, int(round(float(animation.duration) * float(rate)))) + (1 if include_end else 0)


def render_film(animation, path, frames=None, fps=None, size=(640, 480), shading: str = "phong",
                aa: int = 1, backend: str = "auto", fade_in: int = 0, fade_out: int = 0,
                fade_color=(0.0, 0.0, 0.0), progress: bool | None = True, renderer=None,
                include_end: bool = False, **writer_options) -> Path:
    """Render ``animation`` to ``path`` and return the path.

    frames : None for the whole film, ``(a, b)`` or ``"A:B"`` — frames a ≤ i < b.
    fps : output frame rate (default: the animation's). Frame i shows time i / fps, so
        a different rate resamples the motion; the film keeps its duration and has
        round(duration × fps) frames.
    include_end : False (the default, right for loops): the frames are half-open, the
        pose at t = duration is not drawn. True adds that closing frame (number
        round(duration × fps), at t = duration) for films that must end on it.
    size, shading, aa, backend : passed to the renderer (``renderer`` may be given
        ready instead).
    fade_in, fade_out : lengths in frames of a fade from / to ``fade_color`` (RGB 0–1)
        at the start / end of the rendered range.
    progress : True shows a bar on a terminal's stderr (frames/s, time left), False
        never, None only when stderr is a terminal — True does the same here, so that
        tests and pipes stay quiet.
    writer_options : codec, quality, options, loop … for :class:`VideoWriter`.
    """
    rate = _fps(animation.fps if fps is None else fps)
    first, stop = frame_range(frames, film_frame_count(animation, rate, include_end))
    duration = float(animation.duration)
    # Open the output first: a bad path fails before minutes of rendering, not after.
    writer = VideoWriter(path, fps=rate, **writer_options)
    own_renderer = renderer is None
    if own_renderer:
        renderer = Renderer(size=size, shading=shading, aa=aa, backend=backend)

    def pictures():
        indices = range(first, stop)
        shown = progress_bar(indices, total=len(indices), label=writer.path.name,
                             force=None if progress else False)
        for i in shown:
            # the closing frame of include_end shows the duration itself, not a bit past it
            yield renderer.render(animation.evaluate(min(float(i / rate), duration), index=i))

    images = pictures()
    if fade_in:
        images = effects.fade_in(images, fade_in, fade_color)
    if fade_out:
        images = effects.fade_out(images, fade_out, fade_color)
    try:
        with writer:
            for image in images:
                writer.write(image)
    finally:
        if own_renderer:
            renderer.close()  # a GL context is let go now, not at garbage collection
    return writer.path


def render_still(animation, time: float, path=None, size=(640, 480), shading: str = "phong",
                 aa: int = 1, backend: str = "auto", alpha: bool = False):
    """The animation at ``time`` seconds as an image; saved as a PNG when ``path`` is
    given (then the path is returned, else the H×W×3 (×4 with ``alpha``) array)."""
    t = float(time)
    if not (0.0 <= t <= float(animation.duration)):
        raise RenderError(f"still time {time!r} s is outside the animation, which runs from 0 to "
                          f"{float(animation.duration):g} s")
    image = render(animation.evaluate(t), size=size, shading=shading, aa=aa, backend=backend, alpha=alpha)
    if path is None:
        return image
    return write_image(path, image)
