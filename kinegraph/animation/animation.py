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
docstring (:mod:`kinegraph.animation`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from kinegraph import validate
from kinegraph.animation import batch, framing, look_at, pose, targets
from kinegraph.animation.binding import Binding, label
from kinegraph.animation.frame import Frame, check_framable
from kinegraph.animation.plan import PackedChannels
from kinegraph.animation.targets import CAMERA_TYPES, LIGHT_CLASSES
from kinegraph.errors import AnimationError
from kinegraph.scene import revision
from kinegraph.scene.camera import VIEWS, framing_camera, view_direction
from kinegraph.scene.lights import default_lights
from kinegraph.scene.material import DEFAULT_MATERIAL, Material
from kinegraph.scene.model import Model
from kinegraph.scene.node import Instances, Node, expand, flatten


class Animation:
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

    # ---------------------------------------------------------- evaluation
    def evaluate(self, t: float, index: int | None = None) -> Frame:
        """The :class:`Frame` at time ``t`` seconds (pure: no side effects)."""
        t = validate.number(t, f"animation {self.name!r}: time", AnimationError,
                            kind="number of seconds")
        self._fresh()
        # Models' generating functions build and edit new nodes during the evaluation
        # without bumping the revision (revision.quiet), so an edit from another thread
        # meanwhile is not absorbed: the next evaluation sees it
        return self._evaluate(t, index, camera=True)

    def evaluate_many(self, times) -> list[Frame]:
        """The frames at ``times`` (seconds), equal to ``[evaluate(t) for t in
        times]``: each binding is evaluated over all the times at once and the
        matrices of all samples are composed together (see
        :mod:`kinegraph.animation.batch`); scenes holding Models, whose instance
        table is rebuilt per configuration, are evaluated frame by frame."""
        times = np.atleast_1d(np.asarray(times, dtype=np.float64)).reshape(-1)
        frames = batch.evaluate_many(self, times)
        return frames if frames is not None else [self.evaluate(float(t)) for t in times]

    def _fresh(self):
        """Drop the caches when the scene changed since they were made."""
        if revision.current() != self._revision:
            self.invalidate()

    def _active(self, t: float, keys=None) -> dict:
        """(target id, prop) → the binding in force at t (for ``keys``, default all)."""
        groups = self._groups()
        chosen: dict = {}
        for key in (groups if keys is None else keys):
            group = groups[key]
            best = group[0]
            for b in group[1:]:
                b_on, cur_on = b.start <= t, best.start <= t
                if (b_on and (not cur_on or b.start >= best.start)) or \
                        (not b_on and not cur_on and b.start < best.start):
                    best = b
            chosen[key] = best
        return chosen

    def _groups(self) -> dict:
        """(target id, prop) → its bindings, in the order they were added."""
        if self._plan is None:
            groups: dict = {}
            static = self._prefix()  # everything but the insides of Models
            where: dict[int, list[str]] = {}
            for p, n in zip(static.paths, static.nodes):
                where.setdefault(id(n), []).append(p)
            for b in self.bindings:
                groups.setdefault((id(b.target), b.prop), []).append(b)
                # a node built by a Model is rebuilt with every configuration: it is
                # found again by its path(s) in the rebuilt scene
                if id(b.target) in where or not b.paths:
                    b.paths = tuple(where.get(id(b.target), ()))
                if isinstance(b.target, Node) and not b.paths:
                    raise AnimationError(f"node {b.target.name!r} is animated but is not in the "
                                         f"scene under {self.scene.name!r}; add it to the scene, "
                                         "or bind a node inside a Model by its name or path")
            packed = PackedChannels.build(groups, self._rows(self._static))
            self._plan = (groups, packed, [k for k in groups if k not in packed.keys])
        return self._plan[0]

    def _evaluate(self, t: float, index, camera: bool) -> Frame:
        duration = self.duration
        self._groups()
        _, packed, loose = self._plan
        active = self._active(t, loose)
        # Values of everything the packed batch does not cover
        dof_values: dict = {}
        material_changes: dict[int, dict] = {}
        light_changes: dict[int, dict] = {}
        camera_changes: dict = {}
        node_values: dict[int, dict] = {}
        node_looks: list = []    # (looker node, its paths, LookAt)
        camera_looks: list = []  # LookAt of the camera
        for b in active.values():
            target, prop = b.target, b.prop
            if prop == "look_at":
                if isinstance(target, Node):
                    node_looks.append((target, b.paths, b.source))
                else:
                    camera_looks.append(b.source)
                continue
            if isinstance(target, Model):
                value = np.asarray(b.value_at(t, duration), dtype=np.float64).reshape(-1)
                names = prop if isinstance(prop, tuple) else (prop,)
                if len(value) != len(names):
                    raise AnimationError(f"model {target.name!r}: the source bound to {names} gives "
                                         f"{len(value)} values; expected {len(names)}")
                dof_values.setdefault(target, {}).update(zip(names, value.tolist()))
            elif isinstance(target, Node):
                entry = node_values.setdefault(id(target), {"_binding_paths": b.paths})
                entry[prop] = b.value_at(t, duration)
            elif isinstance(target, Material):
                material_changes.setdefault(id(target), {})[prop] = pose.plain(b.value_at(t, duration))
            elif isinstance(target, str):
                camera_changes[prop] = pose.plain(b.value_at(t, duration))
            elif isinstance(target, LIGHT_CLASSES):
                if not any(target is light for light in self.lights):
                    raise AnimationError(f"{type(target).__name__} {target.name!r} is animated but "
                                         f"is not one of the lights of animation {self.name!r} "
                                         f"({targets.light_names(self)}); bind the lights it has")
                light_changes.setdefault(id(target), {})[prop] = pose.plain(b.value_at(t, duration))
            else:
                raise AnimationError(f"cannot animate a {type(target).__name__}; expected a Node, "
                                     "a Model, a Material, a light or the camera")

        inst = self._instances(dof_values)
        local = self._rest_locals(inst).copy()
        if packed.keys:
            mats = packed.apply(t, local)
            # a packed node may also stand inside a Model's build: its rows there too
            for r in range(len(self._static), len(inst)):
                k = packed.position.get(id(inst.nodes[r]))
                if k is not None:
                    local[r] = mats[k]
        rows = self._rows(inst)
        visibility: dict[int, bool] = {}      # row → own visibility flag from a binding
        meshes_override: dict[int, Any] = {}  # row → mesh
        material_override: dict[int, Material] = {}  # row → material (inherited below)
        for nid, values in node_values.items():
            node_rows = rows.get(nid)
            if node_rows is None:  # inside a Model: the node was rebuilt, find it by path
                node_rows = [r for p in values["_binding_paths"] for r in rows.get(("path", p), ())]
            for r in node_rows:
                node = inst.nodes[r]
                m = pose.node_matrix(node, values)
                if m is not None:
                    local[r] = m
                if "visible" in values:
                    visibility[r] = bool(values["visible"])
                if "mesh" in values:
                    mesh = values["mesh"]
                    if mesh is not None and not hasattr(mesh, "triangles"):
                        raise AnimationError(f"node {node.name!r} mesh: its source gave a "
                                             f"{type(mesh).__name__}; expected a kinegraph Mesh "
                                             "(or None to hide it)")
                    meshes_override[r] = mesh
                fields_ = {k[9:]: pose.plain(v) for k, v in values.items()
                           if isinstance(k, str) and k.startswith("material.")}
                if "material" in values or fields_:
                    base = values.get("material") or inst.materials[r] or DEFAULT_MATERIAL
                    material_override[r] = base.with_(**fields_) if fields_ else base
        world = inst.world_matrices(local)
        aim = None
        if node_looks or camera_looks:
            world, aim = self._look(inst, rows, local, world, node_looks, camera_looks)

        changed = {mid: c for mid, c in material_changes.items()}
        if inst is self._static and not (visibility or meshes_override or material_override or changed):
            paths, meshes, materials, nodes, keep = self._static_draw_list()
        else:
            visible = pose.visibility(inst, visibility) if visibility else inst.visible
            row_materials = pose.row_materials(inst, material_override, changed)
            paths, meshes, materials, nodes, keep = pose.draw_list(inst, visible, meshes_override,
                                                               row_materials)
        matrices = world[keep] if len(keep) else np.zeros((0, 4, 4))

        lights = [light.with_(**light_changes[id(light)]) if id(light) in light_changes else light
                  for light in self.lights]
        cam = None
        if camera:
            cam = self.camera
            if isinstance(self._follow, framing.FollowCamera) and self._camera is None:
                camera_changes.update(self._follow.at(self, t))
            if aim is not None:
                camera_changes["target"] = aim
            if camera_changes:
                cam = cam.with_(**camera_changes)
        return Frame(t, index, paths, matrices, meshes, materials, nodes, cam, lights,
                     self.background, instance_paths=inst.paths, world_matrices=world)

    def _look(self, inst, rows, local, world, node_looks, camera_looks):
        """Turn the nodes bound to ``look_at`` (rows of ``local``, in place) and aim the
        camera; returns the world matrices after it, and the camera's target or None."""
        nodes = []
        for node, paths, look in node_looks:
            node_rows = rows.get(id(node)) or [r for p in paths for r in rows.get(("path", p), ())]
            target = look_at.target_row(look, inst, rows, f"node {node.name!r}")
            nodes.append((node_rows, target, node.name))
        cams = [look_at.target_row(look, inst, rows, "the camera") for look in camera_looks]
        return look_at.apply(inst, local, world, nodes, cams)

    # ------------------------------------------------ cached structure
    def _static_draw_list(self):
        if self._static_draw is None:
            p, me, ma, no, keep = pose.draw_list(self._static, self._static.visible, {},
                                             pose.row_materials(self._static, {}, {}))
            self._static_draw = (tuple(p), tuple(me), tuple(ma), tuple(no), np.asarray(keep, dtype=np.int64))
        return self._static_draw

    def _prefix(self) -> Instances:
        """The cached instance table of everything outside Models (their rows never
        move from one configuration to the next)."""
        if self._static is None:
            self._static = flatten(self.scene, defer_models=True)
            self._has_models = bool(self._static.deferred)
        return self._static

    def _instances(self, dof_values) -> Instances:
        """The instance table for a configuration: the prefix, with the Models'
        subtrees built for ``dof_values`` and appended."""
        prefix = self._prefix()
        return expand(prefix, dof_values) if self._has_models else prefix

    def _rest_locals(self, inst: Instances) -> np.ndarray:
        if self._static_locals is None:
            self._static_locals = self._static.local_matrices()
        if inst is self._static:
            return self._static_locals
        extra = Instances(inst.nodes[len(self._static):]).local_matrices()
        return np.concatenate([self._static_locals, extra])

    def _rows(self, inst: Instances) -> dict:
        """Node id (or ``("path", path)``) → the instance rows it occupies."""
        if self._static_rows is None:
            rows: dict = {}
            for i, node in enumerate(self._static.nodes):
                rows.setdefault(id(node), []).append(i)
                rows[("path", self._static.paths[i])] = [i]
            self._static_rows = rows
        if inst is self._static:
            return self._static_rows
        rows = dict(self._static_rows)
        for i in range(len(self._static), len(inst)):
            key = id(inst.nodes[i])
            rows[key] = rows.get(key, []) + [i]
            rows[("path", inst.paths[i])] = [i]
        return rows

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
