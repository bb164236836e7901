"""Animation: motion bound to scene targets over time, and its evaluation.

An :class:`Animation` is data: a scene (a Node DAG, possibly holding parametric
:class:`~kinegraph.scene.Model` s), a list of :class:`Binding` s — each a motion source
bound to one property of one target over a time interval — plus camera, lights, frame
rate and background. :meth:`Animation.evaluate` turns it into a :class:`Frame` for one
time: a flat list of draw items (world matrix, mesh, material), the camera and the
lights. Evaluation is pure: the same time always gives the same frame, and nothing in
the scene is modified, so frames can be computed in any order or in parallel.

Editing the scene
-----------------
Nodes and Models are mutable and may be edited between evaluations: every setter
bumps the scene revision (:mod:`kinegraph.scene.revision`), and the animation drops
what it cached (instance table, rest matrices, packed plan, framing camera) when the
revision moved since. Materials, lights and cameras are immutable values: give their
holder a new one (``node.material = m.with_(…)``, ``animation.lights = …``). Edit the
scene between evaluations, not from another thread during one.

Targets, properties, sources and their clocks are described in the package
docstring (:mod:`kinegraph.animation`). This module holds the document and how it is
built (scene, bindings, time, camera, queries); its evaluation at one time, and the
caches kept for it, are :mod:`~kinegraph.animation.evaluation`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from kinegraph import validate
from kinegraph.animation import framing, pose, targets
from kinegraph.animation.binding import Binding, label
from kinegraph.animation.evaluation import Evaluation
from kinegraph.animation.frame import Frame, check_framable
from kinegraph.animation.targets import CAMERA_TYPES
from kinegraph.errors import AnimationError
from kinegraph.scene import revision
from kinegraph.scene.camera import VIEWS, framing_camera, view_direction
from kinegraph.scene.lights import default_lights
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node


class Animation(Evaluation):
    """Motion bound to a scene over time.

    Parameters
    ----------
    scene : root :class:`Node` (Models may sit anywhere below it).
    duration : seconds; by default the end of the last binding (1 s with none).
    fps : frames per second of :meth:`frames` (24, Puppet Theater's rate).
    camera : a camera, or the name of a view (``"front"``, ``"back"``, ``"left"``,
        ``"right"``, ``"top"``, ``"bottom"``, ``"iso"``: Z up, −Y the front) for a
        camera that frames the whole motion from there; by default one that frames
        it from ``view``.
    view : a direction from the scene towards the framing camera, or a view name.
    lights : light sources; by default a key, a fill and some ambient light.
    background : RGB (0–1), or ``(top, bottom)`` for a vertical gradient.
    render_settings, size, shading, aa, backend, edges, line_color, fade_in, fade_out,
        fade_color, matte : how the film should be rendered — a
        :class:`kinegraph.render.settings.RenderSettings` (or a dict), and/or its
        fields as keywords, laid over it (fades in frames). Kept, checked, as
        :attr:`render_settings`; the command line overrides them.

    ``scene``, ``camera``, ``lights``, ``background``, ``view`` and ``duration`` may be
    assigned later; edits to the nodes and Models of the scene are seen by the next
    evaluation (see "Editing the scene" above).
    """

    def __init__(self, scene, duration: float | None = None, fps: float = 24.0, camera=None,
                 lights=None, background=(1.0, 1.0, 1.0), name: str = "animation",
                 view=(1.0, -1.4, 0.9), render_settings=None, **render_options):
        self.name = name
        from kinegraph.render import settings  # render after animation in start-up order

        self.render_settings = settings.make(render_settings, render_options,
                                             f"animation {name!r}")
        self.fps = validate.fps(fps, f"animation {name!r}: fps", AnimationError)
        self._duration = self._checked_duration(duration)
        self._scene = self._checked_scene(scene)
        self._view = view
        self._view_direction(view)  # refused here, not at the first render
        self._camera = None
        self._follow = None  # a FollowCamera (camera_follow) or a Framed camera
        self.camera = camera  # a view name sets the view
        if lights is not None and (isinstance(lights, (str, bytes)) or not hasattr(lights, "__iter__")):
            raise AnimationError(f"animation {name!r}: lights = {lights!r:.40}: expected a list of "
                                 "lights, or None for the default lights")
        self.lights = tuple(default_lights() if lights is None else lights)
        self.background = background
        self.bindings: list[Binding] = []
        self.invalidate()

    def _checked_scene(self, scene) -> Node:
        if isinstance(scene, Model):
            scene = Node(scene.name + "_root", children=[scene])
        if not isinstance(scene, Node):
            raise AnimationError(f"animation {self.name!r}: the scene is a {type(scene).__name__}; "
                                 "expected a Node (or a Model)")
        return scene

    @property
    def scene(self) -> Node:
        """The root Node. Assigning a new one (or a Model) re-plans the animation."""
        return self._scene

    @scene.setter
    def scene(self, value):
        self._scene = self._checked_scene(value)
        self.invalidate()

    @property
    def view(self):
        """Direction from the scene towards the framing camera (when none is given)."""
        return self._view

    @view.setter
    def view(self, value):
        self._view_direction(value)
        self._view = value
        self._auto_camera = None

    def _view_direction(self, view) -> tuple:
        return view_direction(view, f"animation {self.name!r}: view", AnimationError)

    def _checked_duration(self, duration):
        if duration is None:
            return None
        return validate.positive(duration, f"animation {self.name!r}: duration", AnimationError,
                                 kind="duration in seconds")

    def __repr__(self) -> str:
        return (f"Animation({self.name!r}, {self.duration:g} s at {self.fps:g} fps, "
                f"{len(self.bindings)} bindings)")

    # ------------------------------------------------------------ building
    def bind(self, target, prop, source, start: float = 0.0, end: float | None = None,
             time_map: Callable | None = None, segment: str | None = None) -> Binding:
        """Drive ``prop`` of ``target`` by ``source`` from ``start`` to ``end`` (s).

        See the module docstring for targets, properties and sources. A node shared
        by several parents is one node: its binding moves every instance of it.
        Binding by name or path looks the node up in the whole scene; to bind many
        thousands of nodes, pass the Node objects.
        """
        target, paths = targets.resolve(self, target)
        targets.check_property(self, target, prop)
        if prop == "look_at":  # a node to face (see kinegraph.animation.look_at)
            source = targets.look_at_source(self, target, source)
        source = targets.checked_source(target, prop, source)
        what = f"binding of {label(target) if target != 'camera' else 'the camera'}.{prop}"
        start = validate.number(start, f"{what}: start", AnimationError, kind="time in seconds")
        if end is not None:
            end = validate.number(end, f"{what}: end", AnimationError,
                                  kind="time in seconds")  # Binding refuses end < start
        binding = Binding(target, prop, source, start, end, time_map, segment, self.fps)
        binding.paths = paths
        self.bindings.append(binding)
        self.invalidate()
        return binding

    def invalidate(self):
        """Forget what was cached about the scene. There is no need to call it: every
        change to a node or a Model bumps the scene revision
        (:mod:`kinegraph.scene.revision`), which the next evaluation compares with the
        one its caches were made at, and ``bind`` re-plans."""
        self._revision = revision.current()
        self._plan = None
        self._static = None
        self._static_locals = self._static_rows = self._static_draw = None
        self._auto_camera = None

    # ---------------------------------------------------------------- time
    @property
    def duration(self) -> float:
        """Length in seconds."""
        if self._duration is not None:
            return self._duration
        ends = [b.end for b in self.bindings if b.end is not None]
        return max(ends) if ends and max(ends) > 0 else 1.0

    @duration.setter
    def duration(self, value: float):
        self._duration = self._checked_duration(value)
        self._auto_camera = None  # it frames the motion over the duration

    @property
    def frame_count(self) -> int:
        """Frames in the film: duration × fps, rounded (frame i is at t = i / fps).

        The frames are half-open: the pose at t = duration is not one of them, so a
        loop does not show its first pose twice. ``frames(include_end=True)`` (and
        ``kinegraph render --include-end``) add it for films that must end on it."""
        return max(1, int(round(self.duration * self.fps)))

    def frames(self, start: int = 0, stop: int | None = None, step: int = 1,
               include_end: bool = False) -> Iterator[Frame]:
        """Frames ``start`` ≤ i < ``stop`` (default: the whole film, ``frame_count``
        frames; with ``include_end`` one more, frame ``frame_count``, at t = duration)."""
        if stop is None:
            stop = self.frame_count + (1 if include_end else 0)
        start = validate.count(start, f"animation {self.name!r} frames: start", AnimationError,
                               kind="frame number")
        stop = validate.count(stop, f"animation {self.name!r} frames: stop", AnimationError,
                              kind="frame number")
        step = validate.count(step, f"animation {self.name!r} frames: step", AnimationError,
                              low=1, kind="whole number of frames")
        for i in range(start, stop, step):
            # the closing frame shows the duration itself, never a bit past it
            yield self.evaluate(min(i / self.fps, self.duration), index=i)

    @property
    def segments(self) -> dict[str, tuple[float, float]]:
        """Labelled segments (storyboard segments, actors): name → (start, end) s."""
        spans: dict[str, list[float]] = {}
        for b in self.bindings:
            if b.segment is None:
                continue
            end = b.end if b.end is not None else self.duration
            lo, hi = spans.get(b.segment, (b.start, end))
            spans[b.segment] = [min(lo, b.start), max(hi, end)]
        return {k: (v[0], v[1]) for k, v in spans.items()}

    def key_times(self) -> list[float]:
        """Moments worth drawing at once (superimposition, onion skin), seconds:
        the boundaries of the labelled segments (storyboard segments, actors) when
        there are any; else the starts and ends of bindings and the keys of keyframe
        channels; nine even times when that gives fewer than three."""
        duration = float(self.duration)
        spans = self.segments
        if spans:
            found = {t for span in spans.values() for t in span}
        else:
            found = {0.0, duration}
            for b in self.bindings:
                found.add(b.start)
                if b.end is not None:
                    found.add(b.end)
                found.update(b.start + t for t in b.motion.key_times())
        times = sorted({round(float(t), 9) for t in found if 0.0 <= t <= duration})
        if len(times) < 3:
            times = np.linspace(0.0, duration, 9).tolist()
        return times

    # -------------------------------------------------------------- camera
    @property
    def camera(self):
        """The camera given, or the one of :meth:`camera_follow` (at time 0), or a
        :class:`~kinegraph.animation.framing.Framed` one, or one framing the whole
        motion (:meth:`framing`)."""
        if self._camera is not None:
            return self._camera
        self._fresh()
        if self._auto_camera is None:
            if self._follow is not None:  # follows a node, or frames some
                self._auto_camera = self._follow.camera(self)
            else:
                frames = framing.sample_frames(self, framing.sample_times(self, None),
                                               skip_failures=True)
                for frame in frames:
                    check_framable(frame)
                if all(framing.frame_box(f) is None for f in frames):  # nothing drawn: the unit cube
                    direction, up = self._view_direction(self.view)
                    self._auto_camera = framing_camera(np.zeros(3), direction=direction, up=up)
                else:
                    self._auto_camera = framing.frame_film(self, frames=frames)
        return self._auto_camera

    def framing(self, nodes=None, samples: int | None = None, view=None, margin: float = 1.15,
                aspect: float | None = None):
        """A camera that keeps ``nodes`` (Nodes or instance paths such as
        ``"luxo/friend"``; default everything drawn) in the picture at every sampled
        time of the film: the union of their bounds over ``samples`` evenly spread
        times (default every frame, at most 61), seen from ``view`` (default the
        animation's) at width/height ``aspect`` (default the render size's, else
        4:3) with ``margin`` to spare. Assign it: ``animation.camera =
        animation.framing(["luxo/luxo"])``."""
        return framing.frame_film(self, nodes, samples, view, margin=margin, aspect=aspect)

    def camera_follow(self, node, smoothing: float = 0.5, distance: float | None = None,
                      view=None, fov: float = np.radians(35.0)):
        """Let the camera follow ``node`` (a Node or instance path): it aims at the
        centre of the node's bounds, which it tracks with a critically damped spring
        of time constant ``smoothing`` seconds (0: rigidly), from a fixed ``view``
        direction (default the animation's) at ``distance`` (default: room for the
        node three times over). Replaces the camera; assigning one ends following.
        Returns the :class:`~kinegraph.animation.framing.FollowCamera`."""
        follow = framing.FollowCamera(self, node, smoothing, distance, view, fov)
        self._camera, self._follow, self._auto_camera = None, follow, None
        return follow

    @camera.setter
    def camera(self, value):
        if isinstance(value, framing.Framed):
            self._camera, self._follow, self._auto_camera = None, value, None
            return
        if isinstance(value, str):  # a named view of the auto-framed scene
            view_direction(value, f"animation {self.name!r}: camera", AnimationError)
            self.view = value
            self._camera = None
            return
        if value is not None and not isinstance(value, CAMERA_TYPES):
            raise AnimationError(f"animation {self.name!r}: camera = {value!r:.60} is a "
                                 f"{type(value).__name__}; expected a PerspectiveCamera, an "
                                 f"OrthographicCamera, None (auto-framed) or a view name "
                                 f"({', '.join(VIEWS)})")
        self._camera = value
        self._follow = None

    # ------------------------------------------------------------ queries
    def sample(self, target, prop: str, times) -> np.ndarray:
        """Values of one property at an array of times (for exporters and tests)."""
        self._fresh()
        target, _ = targets.resolve(self, target)
        times = np.atleast_1d(np.asarray(times, dtype=np.float64))
        out = []
        for t in times:
            key = (id(target), prop)
            b = self._active(float(t), [key])[key] if key in self._groups() else None
            if b is None:
                raise AnimationError(f"nothing drives {label(target)}.{prop}")
            out.append(pose.plain(b.value_at(float(t), self.duration)))
        return np.asarray(out)

    def info(self) -> dict:
        """A summary for people: nodes, DOFs, duration, frames, triangles."""
        self._fresh()
        inst = self._instances({})
        frame = self.evaluate(0.0)
        dofs = {}
        for _, model, _ in inst.models:
            for d in model.dofs:
                dofs[f"{model.name}.{d.name}"] = {"range": d.range, "default": d.default, "unit": d.unit}
        return {
            "name": self.name, "duration": self.duration, "fps": self.fps,
            "frames": self.frame_count, "nodes": len(inst), "drawn": len(frame),
            "triangles": frame.triangle_count, "dofs": dofs, "bindings": len(self.bindings),
            "segments": self.segments,
        }
