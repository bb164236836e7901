"""Render an Animation to a film (MP4, GIF, PNG sequence) or a still.

:func:`render_film` is the whole pipeline from animation to film in one call:
evaluate a frame, render it (one :class:`~kinegraph.render.api.Renderer` for the whole
film, so compiled kernels and uploaded meshes are reused), apply the fades, hand the
picture to the :class:`~kinegraph.io.video.VideoWriter` — one frame at a time, so a film
of any length renders in the memory of a few frames.

The film replaces an existing file only once it is complete: an error, Ctrl-C or
SIGTERM halfway leaves the old film as it was (see :mod:`kinegraph.io.atomic`). An
exception raised by the user's own code while a frame is evaluated (a bound function,
a mesh source) becomes a :class:`~kinegraph.errors.ScriptError` naming the time, the
frame, the exception and the user's file and line (:func:`evaluate_at`).
"""

from __future__ import annotations

import os
import sysconfig
import traceback
from pathlib import Path

import numpy as np

import kinegraph
from kinegraph import budgets, validate
from kinegraph.errors import KinegraphError, RenderError, ScriptError
from kinegraph.io.progress import progress as progress_bar
from kinegraph.io.video import VideoWriter, frame_rate, write_image
from kinegraph.render import effects
from kinegraph.render.api import Renderer, render
from kinegraph.render.overlay import draw_paths, path_overlays
from kinegraph.render.settings import settings_of


def user_location(exc: BaseException) -> tuple[str, int] | None:
    """(file, line) of the deepest traceback frame of ``exc`` in the user's own code —
    not in kinegraph, the standard library or an installed package — or None when
    there is none (the error is kinegraph's own). The file is relative to the current
    folder when it lies inside it."""
    skip = {str(Path(kinegraph.__file__).resolve().parent)}
    for key in ("stdlib", "platstdlib", "purelib", "platlib"):
        folder = sysconfig.get_paths().get(key)
        if folder:
            skip.add(str(Path(folder).resolve()))
    for frame in reversed(traceback.extract_tb(exc.__traceback__)):
        if frame.filename.startswith("<"):
            continue  # <frozen …>, <string>: not a file the user can open
        resolved = Path(frame.filename).resolve()
        if any(str(resolved).startswith(folder + os.sep) for folder in skip):
            continue
        try:
            shown = str(resolved.relative_to(Path.cwd()))
        except ValueError:
            shown = str(resolved)
        return shown, frame.lineno
    return None


def user_code_error(exc: BaseException, where: str) -> KinegraphError | None:
    """The one-line error for ``exc``, raised by the user's code at ``where`` (e.g.
    "t = 1.542 s (frame 37)"): ``file:line: where: Type: message``, a ScriptError; a
    KinegraphError keeps its class and gets ``where`` in front. None when ``exc`` is
    not the user's (kinegraph's own bug: let it show its traceback)."""
    if isinstance(exc, KinegraphError):
        try:
            return type(exc)(f"{where}: {exc.one_line()}")
        except TypeError:  # a subclass with its own constructor: keep it as it is
            return None
    location = user_location(exc)
    if location is None or not isinstance(exc, Exception):
        return None
    message = " ".join(str(exc).split())
    return ScriptError(f"{location[0]}:{location[1]}: {where}: {type(exc).__name__}"
                       f"{': ' + message if message else ''}")


def evaluate_at(animation, time: float, index: int | None = None):
    """``animation.evaluate(time, index)``; an exception from the user's code in it
    becomes the one-line error of :func:`user_code_error` (the original is its
    ``__cause__``, shown by ``kinegraph --debug``)."""
    try:
        return animation.evaluate(time, index=index)
    except Exception as exc:
        frame = "" if index is None else f" (frame {index})"
        error = user_code_error(exc, f"t = {time:.4g} s{frame}")
        if error is None:
            raise
        raise error from exc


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
        except (TypeError, ValueError):
            raise RenderError(f"frame range {frames!r}: expected (first, stop) frame numbers") from None
        a = validate.count(a, f"frame range {frames!r}: first", RenderError, kind="frame number")
        b = count if b is None else validate.count(b, f"frame range {frames!r}: stop", RenderError,
                                                  kind="frame number")
    if not (0 <= a < b <= count):
        raise RenderError(f"frame range {a}:{b} is empty or outside the film, which has frames "
                          f"0:{count} (first included, stop excluded)")
    return a, b


def film_frame_count(animation, fps=None, include_end: bool = False) -> int:
    """Frames in the film of ``animation`` at ``fps`` frames per second (default: the
    animation's): round(duration × fps), at least one — the count :func:`render_film`
    renders, which differs from ``animation.frame_count`` when the rate does. With
    ``include_end`` one more: the closing pose at t = duration."""
    rate = frame_rate(animation.fps if fps is None else fps)
    return max(1, int(round(float(animation.duration) * float(rate)))) + (1 if include_end else 0)


def render_film(animation, path, frames=None, fps=None, size=None, shading: str | None = None,
                aa: int | None = None, backend: str | None = None, fade_in: int | None = None,
                fade_out: int | None = None, fade_color=None, progress: bool | None = True,
                renderer=None, include_end: bool = False, edges: str | None = None,
                line_color=None, matte=None, cull: bool | None = None, show_paths: bool = False,
                shadows: bool | None = None, client=None, chunk: int | None = None, on_frame=None,
                **writer_options) -> Path:
    """Render ``animation`` to ``path`` and return the path.

    frames : None for the whole film, ``(a, b)`` or ``"A:B"`` — frames a ≤ i < b.
    fps : output frame rate (default: the animation's). Frame i shows time i / fps, so
        a different rate resamples the motion; the film keeps its duration and has
        round(duration × fps) frames.
    include_end : False (the default, right for loops): the frames are half-open, the
        pose at t = duration is not drawn. True adds that closing frame (number
        round(duration × fps), at t = duration) for films that must end on it.
    size, shading, aa, backend, edges, line_color, cull, shadows : passed to the renderer
        (``renderer`` may be given ready instead).
    fade_in, fade_out : lengths in frames of a fade from / to ``fade_color`` (RGB 0–1)
        at the start / end of the rendered range; neither longer than the range.
    matte : a picture or video file the frames are composited over (rendered with a
        transparent background; a shorter video loops).
    show_paths : draw every motion path over the film: the curve, its control points
        and polygon, and a tick where the node is at each frame
        (:mod:`kinegraph.render.overlay`).
    progress : True shows a bar on a terminal's stderr (frames/s, time left), False
        never, None only when stderr is a terminal — True does the same here, so that
        tests and pipes stay quiet.
    client : a ``dask.distributed.Client``: the frames are rendered on its workers
        (in chunks of ``chunk`` consecutive frames, one task each; see
        :mod:`kinegraph.farm`) and written here in order. The film is the one a
        serial render makes. Not with ``renderer``.
    on_frame : called with no argument after each frame is written (a job's progress).
    writer_options : codec, quality, options, loop … for :class:`VideoWriter`.

    Each look argument (size … matte) left None takes the animation's
    ``render_settings`` (see :mod:`kinegraph.render.settings`), else the default:
    640×480, phong, aa 1, backend auto, feature edges, no fades, black fades, no matte.

    The range rendered is within the frames budget (:mod:`kinegraph.budgets`, 100,000
    by default): an over-long film is an error before anything is opened.
    """
    look = settings_of(animation).resolved(
        size=size, shading=shading, aa=aa, backend=backend, edges=edges, line_color=line_color,
        fade_in=fade_in, fade_out=fade_out, fade_color=fade_color, matte=matte, cull=cull,
        shadows=shadows)
    fade_in, fade_out, fade_color = look["fade_in"], look["fade_out"], look["fade_color"]
    rate = frame_rate(animation.fps if fps is None else fps)
    first, stop = frame_range(frames, film_frame_count(animation, rate, include_end))
    # the time budget and the fades, checked before anything is opened or rendered
    budgets.check(budgets.FRAMES, stop - first, f"film of frames {first}:{stop} at {float(rate):g} fps",
                  RenderError)
    effects.check_fades(fade_in, fade_out, stop - first)
    duration = float(animation.duration)
    under = _matte(look["matte"])
    # Open the output first: a bad path fails before minutes of rendering, not after.
    # The writer puts the frames in a temporary beside ``path``; the film replaces
    # ``path`` only when the writer closes without an error.
    if client is not None and renderer is not None:
        raise RenderError("render_film: give a Dask client or a renderer, not both (the "
                          "workers make their own renderers)")
    options = _renderer_options(look, look["matte"] is not None, _overlays(animation, show_paths, rate))
    writer = VideoWriter(path, fps=rate, **writer_options)
    own_renderer = renderer is None and client is None
    if own_renderer:
        try:
            renderer = Renderer(**options)
        except BaseException as exc:
            writer.close(_failing=exc)  # no temporary left behind
            raise

    def pictures():
        indices = range(first, stop)
        shown = progress_bar(indices, total=len(indices), label=writer.path.name,
                             force=None if progress else False)
        for i in shown:
            # the closing frame of include_end shows the duration itself, not a bit past it
            yield renderer.render(evaluate_at(animation, min(float(i / rate), duration), index=i))

    if client is None:
        images = pictures()
    else:
        from kinegraph.farm.frames import farm_pictures, film_shots  # a farm only: start-up speed

        _ = animation.camera  # framed once here, not by every worker, and shipped framed
        shots = film_shots(first, stop, rate, duration)
        images = progress_bar(farm_pictures(client, animation, options, shots, chunk=chunk),
                              total=stop - first, label=writer.path.name,
                              force=None if progress else False)
    if under is not None:
        images = under(images)
    if fade_in:
        images = effects.fade_in(images, fade_in, fade_color)
    if fade_out:
        images = effects.fade_out(images, fade_out, fade_color)
    try:
        with writer:
            for image in images:
                writer.write(image)
                if on_frame is not None:
                    on_frame()
    finally:
        close = getattr(images, "close", None)
        if close is not None:
            close()  # a farm's generator cancels the chunks still on the cluster
        if own_renderer:
            renderer.close()  # a GL context is let go now, not at garbage collection
    return writer.path


_PICTURES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def _matte(matte):
    """None without a matte, else a function laying RGBA frames over ``matte``: one
    picture file (read now, so a bad one fails before the film opens), else a video
    (MP4, GIF, a PNG sequence folder or pattern) whose frames go under the film's."""
    if matte is None:
        return None
    path = Path(matte)
    if path.suffix.lower() in _PICTURES and "%" not in path.name and not path.is_dir():
        picture = _read_picture(path)
        return lambda images: effects.over_image(images, picture)
    if not path.exists() and "%" not in path.name:
        raise RenderError(f"matte {str(matte)!r}: no such file; give a picture or video file")
    return lambda images: effects.over_video(images, matte)


def _read_picture(path):
    """A picture file as an H×W×3 uint8 array; a missing or unreadable one is a
    RenderError naming it."""
    from PIL import Image  # Pillow, loaded when a matte is read: start-up speed

    try:
        with Image.open(path) as picture:
            return np.asarray(picture.convert("RGB"))
    except (OSError, ValueError) as exc:
        raise RenderError(f"matte {str(path)!r} cannot be read as a picture: {exc}") from None


def _overlays(animation, show_paths: bool, fps=None):
    """The motion paths to draw (``show_paths``), or None."""
    if not show_paths:
        return None
    return path_overlays(animation, fps=fps)


def _renderer_options(look: dict, alpha: bool, overlays=None) -> dict:
    """The :class:`~kinegraph.render.api.Renderer` (or ``render``) arguments of a
    resolved look; ``overlays`` only when there are some (``render`` takes none)."""
    options = {k: look[k] for k in ("size", "shading", "aa", "backend", "edges", "line_color",
                                    "cull", "shadows")}
    options["alpha"] = alpha
    if overlays:
        options["overlays"] = overlays
    return options


def _still_time(animation, time, what: str) -> float:
    """``time`` (seconds) checked to lie within the animation; an error names ``what``."""
    t = validate.number(time, what, RenderError, kind="number of seconds")
    if not (0.0 <= t <= float(animation.duration)):
        raise RenderError(f"{what} {time!r} s is outside the animation, which runs from 0 to "
                          f"{float(animation.duration):g} s")
    return t


def render_still(animation, time: float, path=None, size=None, shading: str | None = None,
                 aa: int | None = None, backend: str | None = None, alpha: bool = False,
                 edges: str | None = None, line_color=None, matte=None, cull: bool | None = None,
                 show_paths: bool = False, shadows: bool | None = None):
    """The animation at ``time`` seconds as an image; saved as a PNG when ``path`` is
    given (then the path is returned, else the H×W×3 (×4 with ``alpha``) array).
    The look arguments left None take the animation's ``render_settings``, as in
    :func:`render_film`; a matte (picture, or the first frame of a video) goes under
    the picture unless ``alpha`` is asked for; ``show_paths`` draws the motion paths
    over it (as :func:`render_film`)."""
    t = _still_time(animation, time, "still time")
    look = settings_of(animation).resolved(size=size, shading=shading, aa=aa, backend=backend,
                                           edges=edges, line_color=line_color, matte=matte,
                                           cull=cull, shadows=shadows)
    under = None if alpha else _matte(look["matte"])
    frame = evaluate_at(animation, t)
    image = render(frame, **_renderer_options(look, alpha or under is not None))
    if show_paths:
        image = draw_paths(np.array(image), frame, _overlays(animation, True),
                           scale=max(1, look["size"][0] // 640))
    if under is not None:
        image = next(iter(under([image])))
    if path is None:
        return image
    return write_image(path, image)


def render_stills(animation, times, size=None, shading: str | None = None, aa: int | None = None,
                  backend: str | None = None, alpha: bool = False, edges: str | None = None,
                  line_color=None, matte=None, cull: bool | None = None, client=None,
                  chunk: int | None = None, show_paths: bool = False, shadows: bool | None = None):
    """The pictures of the animation at each of ``times`` (seconds), in order, each
    the one :func:`render_still` makes (``show_paths`` as there); one renderer draws them all. With a Dask
    ``client`` they are rendered on its workers, ``chunk`` times per task (see
    :mod:`kinegraph.farm`). Every time is checked before anything renders."""
    checked = [_still_time(animation, time, f"still time {k + 1}") for k, time in enumerate(times)]
    look = settings_of(animation).resolved(size=size, shading=shading, aa=aa, backend=backend,
                                           edges=edges, line_color=line_color, matte=matte,
                                           cull=cull, shadows=shadows)
    under = None if alpha else _matte(look["matte"])
    options = _renderer_options(look, alpha or under is not None, _overlays(animation, show_paths))
    if client is not None:
        from kinegraph.farm.frames import farm_pictures  # a farm only: start-up speed

        images = farm_pictures(client, animation, options, [(None, t) for t in checked], chunk=chunk)
    else:
        def drawn():
            renderer = Renderer(**options)
            try:
                for t in checked:
                    yield renderer.render(evaluate_at(animation, t))
            finally:
                renderer.close()

        images = drawn()
    if under is not None:
        images = under(images)
    return images
