"""Motion paths drawn over the picture: the curve, its control polygon and points,
and a tick where the node is at every frame (``--show-paths``).

Puppet Theater showed its B-spline paths this way so that users *see* why the motion
speeds up where the control points crowd: the ticks, one per frame, spread apart
where the node moves fast. The overlay is an annotation, drawn on top of the
rendered image (never hidden by the scene, like a modeller's overlays) after either
backend has drawn it, so both backends give the same overlay pixels.

:func:`path_overlays` collects every ``path`` binding of an animation once (curve,
control points and the per-frame positions, in the space of the node's parent);
:func:`draw_paths` places them with each frame's parent matrices and camera and draws
them into the image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph.animation.framing import prefixes

CURVE_COLOR = (235, 120, 20)     # the path: orange
POLYGON_COLOR = (120, 120, 130)  # the control polygon: grey
POINT_COLOR = (30, 60, 200)      # control points: blue squares
TICK_COLOR = (20, 20, 20)        # where the node is at each frame: dark dots


@dataclass(frozen=True, eq=False)
class PathOverlay:
    """One followed path, in the space of the followed node's parent.

    parent_paths : instance paths of the node's parents (one per instance; "" for
        the scene's root), whose world matrices place the path in each frame.
    curve : (N, 3) points along the curve; control : (M, 3) control points;
    ticks : (F, 3) the node's place at each frame of the film.
    """

    parent_paths: tuple
    curve: np.ndarray
    control: np.ndarray
    ticks: np.ndarray


def path_overlays(animation, fps=None, samples: int = 400) -> list[PathOverlay]:
    """The :class:`PathOverlay` of every node bound to a ``path`` (a FollowPath) in
    ``animation``, with a tick per frame at ``fps`` (default the animation's)."""
    rate = float(animation.fps if fps is None else fps)
    duration = float(animation.duration)
    times = np.arange(0, int(round(duration * rate)) + 1) / rate
    found = []
    for binding in animation.bindings:
        if binding.prop != "path":
            continue
        follow = binding.source
        curve = getattr(follow, "curve", None)
        if curve is None:
            continue
        paths = binding.paths or tuple(prefixes(animation, binding.target))
        parents = tuple(p.rsplit("/", 1)[0] if "/" in p else "" for p in paths)
        d0, d1 = curve.domain
        points = _lift(curve(np.linspace(d0, d1, samples)))
        control = _lift(np.asarray(getattr(curve, "control_points", points[[0, -1]]), float))
        values = binding.values_at(times, duration)
        ticks = np.array([np.asarray(v["translation"], float).reshape(3) for v in values]) \
            if isinstance(values, list) else _lift(np.asarray(values, float).reshape(len(times), -1)[:, :3])
        found.append(PathOverlay(parents, points, control, ticks))
    return found


def _lift(points: np.ndarray) -> np.ndarray:
    points = np.atleast_2d(np.asarray(points, dtype=np.float64))
    if points.shape[1] == 2:
        return np.column_stack([points, np.zeros(len(points))])
    return points[:, :3]


def draw_paths(image: np.ndarray, frame, overlays: list[PathOverlay], scale: int = 1) -> np.ndarray:
    """``image`` (H×W×3 or ×4 uint8, changed in place and returned) with the
    ``overlays`` drawn as the frame's camera sees them; ``scale`` thickens the
    strokes for large pictures."""
    if not overlays or frame.camera is None:
        return image
    h, w = image.shape[:2]
    cam = frame.camera
    to_clip = cam.projection_matrix(w / h) @ cam.view_matrix
    for overlay in overlays:
        for parent in overlay.parent_paths:
            m = frame.world(parent) if parent else np.eye(4)
            place = to_clip @ m
            _polyline(image, _project(place, overlay.control), POLYGON_COLOR, scale)
            _polyline(image, _project(place, overlay.curve), CURVE_COLOR, 2 * scale)
            for p in _project(place, overlay.ticks):
                _dot(image, p, scale, TICK_COLOR)
            for p in _project(place, overlay.control):
                _dot(image, p, 2 * scale + 1, POINT_COLOR)
    return image


def _project(to_clip: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Normalized device coordinates (x, y in −1…1 on the picture) of ``points``, NaN
    behind the camera; :func:`_pixels` turns them into pixels of an image."""
    clip = np.c_[points, np.ones(len(points))] @ to_clip.T
    w = clip[:, 3:4]
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = np.where(w > 1e-9, clip[:, :2] / w, np.nan)
    return ndc


def _pixels(image, ndc) -> np.ndarray:
    h, w = image.shape[:2]
    return np.column_stack([(ndc[:, 0] * 0.5 + 0.5) * w, (0.5 - ndc[:, 1] * 0.5) * h])


def _polyline(image, ndc: np.ndarray, color, width: int) -> None:
    pts = _pixels(image, ndc)
    for a, b in zip(pts[:-1], pts[1:]):
        if not (np.isfinite(a).all() and np.isfinite(b).all()):
            continue
        steps = int(min(4 * max(image.shape), max(abs(b - a)) * 2)) + 1
        s = np.linspace(0.0, 1.0, steps)[:, None]
        _stamp(image, a + (b - a) * s, width, color)


def _dot(image, ndc_point: np.ndarray, radius: int, color) -> None:
    if np.isfinite(ndc_point).all():
        _stamp(image, _pixels(image, ndc_point[None]), 2 * radius, color)


def _stamp(image, points: np.ndarray, width: int, color) -> None:
    """Squares ``width`` pixels wide centred on ``points`` (pixel coordinates)."""
    h, w = image.shape[:2]
    half = (width - 1) / 2
    offsets = np.arange(width) - half
    xs = np.floor(points[:, 0:1] + offsets[None, :]).astype(np.int64)
    ys = np.floor(points[:, 1:2] + offsets[None, :]).astype(np.int64)
    xx = np.repeat(xs, width, axis=1).reshape(-1)
    yy = np.tile(ys, (1, width)).reshape(-1)
    inside = (xx >= 0) & (xx < w) & (yy >= 0) & (yy < h)
    image[yy[inside], xx[inside], :3] = color
    if image.shape[2] == 4:
        image[yy[inside], xx[inside], 3] = 255
