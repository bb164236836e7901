"""Onion skin: several moments of a motion drawn in one picture.

The PLaSM++ paper previews an animation "by superimposition of key-frames" (showing
every sampled configuration of an arm at once); animators call the same thing
an onion skin, with the older poses fading.

Both are built the same way: :func:`merge_frames` puts the draw items of several
frames into one :class:`~kinegraph.animation.Frame`, and :func:`superimpose` renders
that frame once. Merging (rather than rendering each pose and compositing the
pictures) keeps true depth between the poses, and draws the scenery that does not move
— the ground, a fixed base — once and solid: composited pictures would repeat it in
every layer, and each newer layer's ground would wipe out the older poses standing on
it. Older poses fade through their material's opacity, which the renderer sorts and
blends: pose k of n is drawn with opacity max(fade^(n−1−k), min_opacity), the newest
one opaque.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from kinegraph import validate
from kinegraph.animation import Frame
from kinegraph.errors import RenderError
from kinegraph.render.api import render
from kinegraph.render.overlay import draw_paths, path_overlays


def _check_fade(fade) -> float:
    # each older pose is `fade` times as opaque as the next; 1 is no fading
    return validate.number(fade, "onion-skin fade", RenderError, low=0.0, high=1.0, low_open=True,
                           kind="opacity factor from one pose to the older one")


def opacities(count: int, fade: float, min_opacity: float = 0.0) -> np.ndarray:
    """Opacity of each of ``count`` poses, oldest first: fade^(count−1−k), never below
    ``min_opacity`` (the newest is 1)."""
    try:
        floor = float(min_opacity)
    except (TypeError, ValueError):
        floor = float("nan")
    if not (0.0 <= floor <= 1.0):
        raise RenderError(f"onion-skin min_opacity = {min_opacity!r}: expected a number from 0 to 1")
    return np.maximum(_check_fade(fade) ** np.arange(count - 1, -1, -1, dtype=np.float64), floor)


def _same_item(a: tuple, b: tuple) -> bool:
    """Whether two draw items (path, matrix, mesh, material) draw the same thing."""
    return (a[0] == b[0] and a[2] is b[2] and a[3] == b[3]
            and np.array_equal(a[1], b[1]))


def merge_frames(frames: Iterable[Frame], fade: float | None = None, camera=None,
                 min_opacity: float = 0.0, still_once: bool = True) -> Frame:
    """One Frame holding every draw item of ``frames`` (oldest first).

    Item paths get the suffix ``@k`` (k = position of their frame in ``frames``) so that
    they stay unique. With ``still_once``, an item that is the same in an older frame as
    in the newest (same path, mesh, world matrix and material) is kept only from the
    newest — scenery is drawn once. With ``fade``, the items of frame k have their
    material's opacity multiplied by max(fade^(n−1−k), ``min_opacity``), the newest
    frame staying as it was. Time, camera (unless ``camera`` is given), lights and
    background are the newest frame's.
    """
    frames = list(frames)
    if not frames:
        raise RenderError("merge_frames needs at least one Frame; got none")
    for k, f in enumerate(frames):
        if not isinstance(f, Frame):
            raise RenderError(f"merge_frames item {k} is a {type(f).__name__}; expected a Frame "
                              "(from Animation.evaluate)")
    n = len(frames)
    weights = opacities(n, fade, min_opacity) if fade is not None else np.ones(n)
    newest = frames[-1]
    newest_items = {}
    if still_once:
        for item in zip(newest.paths, newest.matrices, newest.meshes, newest.materials):
            newest_items[item[0]] = item
    paths, meshes, materials, nodes, matrices = [], [], [], [], []
    world_paths, world_matrices = [], []
    for k, (f, w) in enumerate(zip(frames, weights)):
        for item in zip(f.paths, f.matrices, f.meshes, f.materials, f.nodes):
            path, matrix, mesh, material, node = item
            if k < n - 1 and still_once and path in newest_items and _same_item(item, newest_items[path]):
                continue
            paths.append(f"{path}@{k}")
            matrices.append(np.asarray(matrix, dtype=np.float64))
            meshes.append(mesh)
            nodes.append(node)
            materials.append(material if w == 1.0 else material.with_(opacity=material.opacity * w))
        # every instance's world matrix (drawn or not), for Frame.world()/position()
        world_paths += [f"{p}@{k}" for p in f.instance_paths]
        world_matrices.append(np.asarray(f.world_matrices).reshape(-1, 4, 4))
    stacked = np.stack(matrices) if matrices else np.zeros((0, 4, 4))
    return Frame(newest.time, None, paths, stacked, meshes, materials, nodes,
                 camera if camera is not None else newest.camera, newest.lights,
                 newest.background, instance_paths=world_paths,
                 world_matrices=np.concatenate(world_matrices) if world_matrices else stacked)


def _times(times) -> np.ndarray:
    t = np.atleast_1d(np.asarray(times, dtype=np.float64)).reshape(-1)
    if t.size == 0 or not np.all(np.isfinite(t)):
        raise RenderError(f"superimpose times {times!r}: expected one or more finite times in seconds")
    return np.sort(t)


def superimpose(animation, times=None, size=(640, 480), shading: str = "phong", fade: float = 0.6,
                aa: int = 1, backend: str = "auto", min_opacity: float = 0.15,
                renderer=None, show_paths: bool = False, edges: str = "feature",
                line_color=None, cull: bool = False, shadows: bool = False,
                matte=None) -> np.ndarray:
    """An H×W×3 uint8 picture of the animation at several ``times`` (s) at once.

    ``animation`` is an :class:`~kinegraph.animation.Animation` (evaluated at ``times``;
    by default at its ``Animation.key_times()``) or a sequence of Frames (``times`` is then
    not used). All poses are seen by one camera (the latest frame's); the latest pose
    is opaque and each earlier one ``fade`` (0–1] times as opaque as the one after it,
    but never below ``min_opacity``; scenery that does not move is drawn once, solid.
    ``size``, ``shading``, ``aa`` and ``backend`` are the renderer's; a ready
    ``renderer`` (a :class:`~kinegraph.render.api.Renderer`) may be passed instead.
    ``show_paths`` draws the animation's motion paths over the picture, with a tick
    per frame (:mod:`kinegraph.render.overlay`). ``edges``, ``line_color``, ``cull``
    and ``shadows`` are the renderer's too (see :class:`~kinegraph.render.api.Renderer`):
    with ``shadows`` every pose casts its shadow, the faded ones included (translucent
    objects cast none, so faded poses cast only when ``fade`` is 1). ``matte`` (a
    picture or video file, whose first frame is used) goes under the picture, as in
    :func:`~kinegraph.render.film.render_still`; it needs the built-in renderer (no
    ``renderer``).
    """
    fade = _check_fade(fade)
    if isinstance(animation, Sequence) and not isinstance(animation, (str, bytes)):
        frames = list(animation)
        if not frames or not all(isinstance(f, Frame) for f in frames):
            raise RenderError("superimpose was given a sequence that is not a non-empty list of "
                              "Frames; pass an Animation or Frames from Animation.evaluate")
    elif hasattr(animation, "evaluate") and hasattr(animation, "duration"):
        t = _times(animation.key_times() if times is None else times)
        duration = float(animation.duration)
        outside = t[(t < 0.0) | (t > duration)]
        if len(outside):
            raise RenderError(f"superimpose time {outside[0]:g} s is outside the animation, which "
                              f"runs from 0 to {duration:g} s (times are seconds, not frames)")
        frames = [animation.evaluate(x) for x in t]
    else:
        raise RenderError(f"superimpose needs an Animation or a list of Frames; got a "
                          f"{type(animation).__name__}")
    under = None
    if matte is not None:
        if renderer is not None:
            raise RenderError("superimpose: give a matte or a ready renderer, not both (the "
                              "matte needs the picture's alpha, which the renderer's settings fix)")
        from kinegraph.render.film import _matte  # the film module (video I/O): start-up speed

        under = _matte(matte)       # read now: a bad matte fails before anything renders
    merged = merge_frames(frames, fade=fade, min_opacity=min_opacity)
    if renderer is not None:
        image = renderer.render(merged)
        image = image[:, :, :3] if image.shape[2] == 4 else image
    else:
        image = render(merged, size=size, shading=shading, aa=aa, backend=backend, cull=cull,
                       line_color=line_color, edges=edges, shadows=shadows,
                       alpha=under is not None)
    if show_paths and hasattr(animation, "bindings"):
        image = draw_paths(np.array(image), frames[-1], path_overlays(animation),
                           scale=max(1, image.shape[1] // 640))
    if under is not None:
        image = next(iter(under([image])))
    return image
