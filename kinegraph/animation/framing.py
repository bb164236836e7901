"""Cameras that keep the action in frame: framing the whole film, following a node.

:func:`film_bounds` is the union, over sampled times, of the world bounding boxes of
what is drawn (everything, or the subtrees named): where the motion goes during the
film, not where it starts. :func:`frame_film` puts a perspective camera at a fixed
viewing direction just far enough back for that box to fit the picture at every
sampled time; the automatic camera of an :class:`~kinegraph.animation.Animation`
is this (``Animation.framing``).

:class:`Framed` is that camera made when first needed (``animation.camera =
Framed(["luxo/luxo"])``). :class:`FollowCamera` tracks one node smoothly: the camera's target follows the node
with a critically damped spring (no overshoot, no oscillation; ``smoothing`` is the
spring's time constant in seconds), and the camera keeps a fixed offset from its
target. The spring is integrated once over the film at twice the frame rate, exactly
for a goal held constant over each step, and the result is interpolated; so any
time can be evaluated in any order, and the same time always gives the same camera.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph import validate
from kinegraph.errors import AnimationError
from kinegraph.scene import revision
from kinegraph.scene.camera import PerspectiveCamera, framing_camera
from kinegraph.scene.node import Node, flatten

# Times sampled by the automatic camera: every frame of a short film, evenly spread
# over a long one (each sample is one evaluation; the margin of the framing covers
# the motion between samples). A film whose meshes are made at every frame (a bound
# ``mesh`` source: a surface being generated, a part being cut) costs a build per
# sample, so it is framed from fewer.
AUTO_SAMPLES = 61
AUTO_SAMPLES_BUILT = 9


def sample_times(animation, samples: int | None) -> np.ndarray:
    """``samples`` evenly spread times over the film, ends included (default: every
    frame and the end, at most :data:`AUTO_SAMPLES`, or :data:`AUTO_SAMPLES_BUILT`
    when a mesh is built at every frame)."""
    if samples is None:
        built = any(b.prop == "mesh" for b in animation.bindings)
        samples = min(animation.frame_count + 1, AUTO_SAMPLES_BUILT if built else AUTO_SAMPLES)
    samples = validate.count(samples, f"animation {animation.name!r}: framing samples",
                             AnimationError, low=1)
    return np.linspace(0.0, float(animation.duration), max(1, samples))


def sample_frames(animation, times, skip_failures: bool = False) -> list:
    """Frames (without the camera) at ``times``. With ``skip_failures`` a time whose
    evaluation raises in the scene's own code is left out: a camera framed while the
    film renders must not report that error as the frame being rendered's — the
    film reports it at its own frame, with its time."""
    frames = []
    for t in times:
        try:
            frames.append(animation._evaluate(float(t), None, camera=False))
        except Exception:
            if not skip_failures:
                raise
    return frames


def prefixes(animation, nodes) -> list[str] | None:
    """The instance paths whose subtrees ``nodes`` name: strings are instance paths
    as frames show them (``"luxo/friend"``); a Node stands for every instance of it
    in the scene (a Model's build is matched by its path string). None: everything."""
    if nodes is None:
        return None
    if isinstance(nodes, (str, Node)):
        nodes = [nodes]
    found = []
    inst = None
    for node in nodes:
        if isinstance(node, str):
            found.append(node.rstrip("/"))
        elif isinstance(node, Node):
            inst = flatten(animation.scene) if inst is None else inst
            paths = [p for p, n in zip(inst.paths, inst.nodes) if n is node]
            if not paths:
                raise AnimationError(f"animation {animation.name!r}: node {node.name!r} is not in "
                                     "its scene; frame nodes of the scene, or instance paths")
            found.extend(paths)
        else:
            raise AnimationError(f"animation {animation.name!r}: cannot frame a "
                                 f"{type(node).__name__}; give Nodes or instance paths such as "
                                 f"'{animation.scene.name}/…'")
    return found


def frame_box(frame, paths=None) -> np.ndarray | None:
    """(2, 3) world bounding box of the items of ``frame`` under ``paths`` (instance
    paths; None: all), from ``Frame.sample_points`` (tight, without touching every
    vertex of a big mesh), or None when none of them is drawn."""
    points = frame.sample_points(paths=paths)
    return np.stack([points.min(axis=0), points.max(axis=0)]) if len(points) else None


def film_bounds(animation, nodes=None, samples: int | None = None, frames=None) -> np.ndarray:
    """The union of :func:`frame_box` over the film's sampled times (seconds), (2, 3).
    ``frames`` may give evaluated frames instead. Nothing drawn at all is an error
    naming the nodes."""
    paths = prefixes(animation, nodes)
    if frames is None:
        frames = sample_frames(animation, sample_times(animation, samples))
    boxes = [b for b in (frame_box(f, paths) for f in frames) if b is not None]
    if not boxes:
        what = "nothing is drawn" if nodes is None else f"none of {list(nodes)!r} is drawn"
        raise AnimationError(f"animation {animation.name!r}: cannot frame the film: {what} at "
                             "any sampled time")
    return np.stack([np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)])


def frame_film(animation, nodes=None, samples: int | None = None, view=None,
               fov: float = np.radians(35.0), margin: float = 1.15, aspect: float | None = None,
               frames=None) -> PerspectiveCamera:
    """A camera looking from ``view`` (a direction or view name; default the
    animation's) at the box :func:`film_bounds` gives, just far enough back for all
    of it to fit at width/height ``aspect`` (default: the animation's render size,
    else 4:3) with ``margin`` to spare."""
    box = film_bounds(animation, nodes, samples, frames)
    if np.ptp(box, axis=0).max() == 0:
        box = np.stack([box[0] - 0.5, box[1] + 0.5])
    direction, up = animation._view_direction(animation.view if view is None else view)
    if aspect is None:
        settings = animation.render_settings  # RenderSettings, or a dict assigned later
        size = settings.get("size") if isinstance(settings, dict) else getattr(settings, "size", None)
        aspect = size[0] / size[1] if size else 4 / 3
    return framing_camera(box, direction=direction, up=up, fov=fov, margin=margin, aspect=aspect)


@dataclass(frozen=True)
class Framed:
    """A camera to be framed when first needed: ``animation.camera = Framed(nodes)``
    keeps ``nodes`` (Nodes or instance paths; None: everything drawn) in the picture
    at every sampled time, as :func:`frame_film` with these arguments — computed on
    the first render, not when the script loads, and again after the scene changes."""

    nodes: tuple | None = None
    samples: int | None = None
    view: tuple | str | None = None
    margin: float = 1.15
    aspect: float | None = None

    def camera(self, animation) -> PerspectiveCamera:
        frames = sample_frames(animation, sample_times(animation, self.samples), skip_failures=True)
        return frame_film(animation, self.nodes, self.samples, self.view, margin=self.margin,
                          aspect=self.aspect, frames=frames)


class FollowCamera:
    """The camera of :meth:`Animation.camera_follow`: position and target at a time.

    node : the Node (or instance path) followed; the camera aims at the centre of
        its drawn subtree's bounding box.
    smoothing : time constant of the critically damped spring, seconds (0: rigid).
    distance : camera-to-target distance (default: the node's size framed with room
        around it, from its bounds at time 0).
    view : direction from the target towards the camera (default: the animation's).
    fov : vertical field of view, radians.
    """

    def __init__(self, animation, node, smoothing: float = 0.5, distance: float | None = None,
                 view=None, fov: float = np.radians(35.0)):
        what = f"animation {animation.name!r}: camera_follow"
        self.smoothing = validate.number(smoothing, f"{what}: smoothing", AnimationError,
                                         low=0.0, kind="time in seconds")
        if distance is not None:
            distance = validate.positive(distance, f"{what}: distance", AnimationError)
        self.distance = distance
        self.node = node
        self.view = view
        self.fov = validate.number(fov, f"{what}: fov", AnimationError, low=1e-3, high=3.1,
                                   kind="angle in radians")
        self._paths = prefixes(animation, node)
        self._path = None   # (revision, times, targets, position offset, up)

    def _centre(self, animation, t: float):
        frame = animation._evaluate(t, None, camera=False)
        box = frame_box(frame, self._paths)
        if box is None:
            raise AnimationError(f"animation {animation.name!r}: camera_follow: {self.node!r} "
                                 f"is not drawn at t = {t:g} s")
        return box.mean(axis=0), box

    def _solve(self, animation):
        stamp = (revision.current(), float(animation.duration), float(animation.fps))
        if self._path is not None and self._path[0] == stamp:
            return self._path
        duration = float(animation.duration)
        steps = max(1, int(np.ceil(duration * float(animation.fps) * 2)))
        times = np.linspace(0.0, duration, steps + 1)
        goals = []
        box0 = None
        for t in times:
            centre, box = self._centre(animation, float(t))
            goals.append(centre)
            box0 = box if box0 is None else box0
        goals = np.array(goals)
        targets = _critically_damped(goals, times, self.smoothing)
        direction, up = animation._view_direction(animation.view if self.view is None else self.view)
        distance = self.distance
        if distance is None:  # the node at t = 0 filling about a third of the picture
            radius = max(float(np.linalg.norm(box0[1] - box0[0])) / 2, 1e-6)
            distance = 3.0 * radius / np.sin(self.fov / 2)
        offset = np.asarray(direction, float) * distance
        self._path = (stamp, times, targets, offset, tuple(up))
        return self._path

    def at(self, animation, t: float) -> dict:
        """``position`` and ``target`` of the camera at time ``t`` (seconds)."""
        _, times, targets, offset, _ = self._solve(animation)
        target = np.array([np.interp(t, times, targets[:, k]) for k in range(3)])
        return {"target": tuple(target), "position": tuple(target + offset)}

    def camera(self, animation) -> PerspectiveCamera:
        """The camera at time 0 (its near and far planes cover the whole film)."""
        _, times, targets, offset, up = self._solve(animation)
        reach = float(np.linalg.norm(offset))
        spread = float(np.linalg.norm(np.ptp(targets, axis=0)))
        return PerspectiveCamera(fov=self.fov, position=tuple(targets[0] + offset),
                                 target=tuple(targets[0]), up=up, near=max(1e-3, reach * 1e-3),
                                 far=10 * (reach + spread) + 1.0)


def _critically_damped(goals: np.ndarray, times: np.ndarray, tau: float) -> np.ndarray:
    """Positions of a critically damped follower x'' = ω²(g − x) − 2ω x' (ω = 1/τ),
    at rest on the first goal at the first time, the goal held constant over each step
    (the exact solution of each step, so the result does not depend on the step size
    beyond that hold). τ = 0: the goals themselves."""
    if tau == 0.0:
        return goals.copy()
    omega = 1.0 / tau
    x = goals[0].astype(float).copy()
    v = np.zeros(3)
    out = [x.copy()]
    for k in range(1, len(times)):
        h = times[k] - times[k - 1]
        g = goals[k - 1]
        c1 = x - g
        c2 = v + omega * c1
        decay = np.exp(-omega * h)
        x = g + (c1 + c2 * h) * decay
        v = (c2 - omega * (c1 + c2 * h)) * decay
        out.append(x.copy())
    return np.array(out)
