"""Animation: motion bound to scene targets over time, and its evaluation.

An :class:`Animation` is data: a scene (a Node DAG, possibly holding parametric
:class:`~kinegraph.scene.Model` s), a list of :class:`Binding` s — each a motion source
bound to one property of one target over a time interval — plus camera, lights, frame
rate and background. :meth:`Animation.evaluate` turns it into a :class:`Frame` for one
time: a flat list of draw items (world matrix, mesh, material), the camera and the
lights. Evaluation is pure: the same time always gives the same frame, and nothing in
the scene is modified, so frames can be computed in any order or in parallel.

Targets and properties
----------------------
=========================  ===================================================
target                      properties
=========================  ===================================================
Node (or its name/path)     ``translation`` (3), ``rotation`` (quaternion wxyz),
                            ``scale`` (3, or 1 for uniform), ``matrix`` (4×4),
                            ``increments`` (an Increments sequence, applied on
                            top of the rest transform), ``path`` (a FollowPath:
                            sets the translation, and the heading when oriented),
                            ``visible`` (bool), ``mesh`` (time-varying geometry),
                            ``material`` (a Material) or ``material.<field>``
Model (or its name)         any of its DOF names, or a tuple of names bound to
                            one curve in configuration space (one coordinate each)
Material                    any field (``color``, ``opacity``, ``emissive``, …)
light, camera               any field (``intensity``, ``position``, ``fov``, …)
=========================  ===================================================

Sources and their clocks
------------------------
* a keyframe :class:`~kinegraph.motion.Channel`: its key times are seconds after
  ``start``; it ends with its last key (or at ``end`` if given: it holds there);
* a curve (``Bezier``, ``BSpline``, … anything with ``domain``): its domain is
  stretched over [start, end];
* ``Increments``: frame numbers (t − start)·fps; it ends after its frames;
* ``FollowPath``: its parameter runs over [0, 1] on [start, end];
* a plain function: called with the seconds since ``start`` (held within
  [0, end − start]; ``end`` defaults to the animation's duration);
* anything else: a constant.
A ``time_map`` ([0, 1] → [0, 1], e.g. an easing function or a storyboard segment's
sub-timing) reshapes the elapsed fraction of [start, end] for every kind of source.
Before its start a binding holds its first value, after its end its last. When
several bindings drive the same property, the one that started last (at or before t)
is in force — so consecutive segments (MOVE chains, storyboards) hand over cleanly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

import numpy as np

from kinegraph.errors import AnimationError
from kinegraph.motion.channel import Channel, ChannelBatch
from kinegraph.motion.quaternion import quat_multiply
from kinegraph.scene.flatten import Instances, expand, flatten
from kinegraph.scene.lights import default_lights
from kinegraph.scene.material import DEFAULT_MATERIAL, Material
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node
from kinegraph.scene.transform import compose

NODE_PROPERTIES = ("translation", "rotation", "scale", "matrix", "increments", "path",
                   "visible", "mesh", "material")
_TRS = ("translation", "rotation", "scale")


# ------------------------------------------------------------------ sources
def _kind(source) -> str:
    """Classify a motion source by what it offers (duck typing keeps the motion
    module free to grow new curve classes)."""
    if hasattr(source, "frame_count") and hasattr(source, "evaluate"):
        return "increments"
    if hasattr(source, "curve") and hasattr(source, "evaluate"):
        return "path"
    if hasattr(source, "times") and hasattr(source, "values") and callable(source):
        return "channel"
    if hasattr(source, "domain") and callable(source):
        return "curve"
    if callable(source) and not isinstance(source, (Node, Material)):
        return "function"
    return "constant"


@dataclass
class Binding:
    """One motion source driving one property of one target from ``start`` to
    ``end`` (seconds). ``segment`` labels the storyboard segment or actor it
    belongs to (exporters make one clip per label)."""

    target: Any
    prop: str
    source: Any
    start: float = 0.0
    end: float | None = None
    time_map: Callable | None = None
    segment: str | None = None
    fps: float = 24.0
    kind: str = field(init=False)
    paths: tuple = field(init=False, default=())  # instance paths of a Node target

    def __post_init__(self):
        self.kind = _kind(self.source)
        self.start = float(self.start)
        if self.end is None:
            self.end = self._natural_end()
        if self.end is not None:
            self.end = float(self.end)
            if self.end < self.start:
                raise AnimationError(f"binding of {_label(self.target)}.{self.prop}: end {self.end} "
                                     f"is before start {self.start}; expected end ≥ start")

    def _natural_end(self) -> float | None:
        if self.kind == "channel":
            return self.start + float(np.max(self.source.times))
        if self.kind == "increments":
            return self.start + self.source.frame_count / self.fps
        return None

    def local(self, t: np.ndarray, duration: float) -> np.ndarray:
        """The source's own parameter at absolute times ``t`` (array)."""
        t = np.asarray(t, dtype=np.float64)
        end = self.end if self.end is not None else max(duration, self.start)
        span = end - self.start
        if self.kind == "channel" or self.kind == "function":
            # seconds since start, held at both ends; a time map reshapes them in between
            local = np.clip(t - self.start, 0.0, span)
            if self.time_map is not None and span > 0:
                local = span * np.asarray(self.time_map(local / span), dtype=np.float64)
            return local
        u = np.clip((t - self.start) / span, 0.0, 1.0) if span > 0 else (t >= self.start).astype(float)
        if self.time_map is not None:
            u = np.asarray(self.time_map(u), dtype=np.float64)
        if self.kind == "curve":
            u0, u1 = self.source.domain
            return u0 + (u1 - u0) * u
        if self.kind == "increments":
            return u * self.source.frame_count
        return u  # path

    def value_at(self, t: float, duration: float):
        """The source's value at absolute time ``t`` (seconds)."""
        if self.kind == "constant":
            return self.source
        x = self.local(np.array([t]), duration)
        if self.kind in ("increments", "path"):
            out = self.source.evaluate(x)
            return {k: np.asarray(v)[0] for k, v in out.items()}
        if self.kind == "function":
            return self.source(float(x[0]))
        return np.asarray(self.source(x))[0]


def _label(target) -> str:
    name = getattr(target, "name", None)
    return repr(name) if name is not None else type(target).__name__


# -------------------------------------------------------------------- frame
@dataclass(frozen=True)
class DrawItem:
    """One thing to draw: a mesh placed by a world matrix, with its material."""

    path: str
    matrix: np.ndarray
    mesh: Any
    material: Material
    node: Node


class Frame:
    """The scene at one time, flattened for renderers and exporters.

    Attributes: ``time`` (s), ``index`` (frame number or None), ``camera``,
    ``lights`` (tuple), ``background`` (RGB, or a (top, bottom) pair for a vertical
    gradient), and for the draw list parallel sequences ``paths``, ``matrices``
    (K×4×4), ``meshes``, ``materials``; ``items`` gives them as :class:`DrawItem` s.
    ``instance_paths`` and ``world_matrices`` cover every instance, drawn or not.
    """

    def __init__(self, time, index, paths, matrices, meshes, materials, nodes, camera, lights,
                 background, instance_paths=None, world_matrices=None):
        self.time = float(time)
        self.index = index
        self.paths = paths
        self.matrices = matrices
        self.meshes = meshes
        self.materials = materials
        self.nodes = nodes
        self.camera = camera
        self.lights = tuple(lights)
        self.background = background
        # every instance of the scene DAG, drawn or not (empty groups, hidden nodes)
        self.instance_paths = list(paths) if instance_paths is None else instance_paths
        self.world_matrices = matrices if world_matrices is None else world_matrices
        self._index = None

    def __len__(self) -> int:
        return len(self.paths)

    def __repr__(self) -> str:
        return f"Frame(t={self.time:g}, {len(self.paths)} items, {self.triangle_count} triangles)"

    @property
    def items(self) -> tuple[DrawItem, ...]:
        return tuple(DrawItem(p, m, mesh, mat, n) for p, m, mesh, mat, n in
                     zip(self.paths, self.matrices, self.meshes, self.materials, self.nodes))

    @property
    def triangle_count(self) -> int:
        return int(sum(m.triangle_count for m in self.meshes))

    def world(self, path: str) -> np.ndarray:
        """World matrix of any instance (drawn or not) by its path, or by a bare node
        name when only one instance has it."""
        if self._index is None:
            self._index = {p: i for i, p in enumerate(self.instance_paths)}
            names: dict[str, list[int]] = {}
            for p, i in self._index.items():
                names.setdefault(p.rsplit("/", 1)[-1], []).append(i)
            self._names = names
        i = self._index.get(path)
        if i is None:
            hits = self._names.get(path, [])
            if len(hits) != 1 and "/" in path:  # a path relative to the root
                hits = [k for p, k in self._index.items() if p.endswith("/" + path)]
            if len(hits) != 1:
                shown = [self.instance_paths[k] for k in hits] or self.instance_paths
                raise AnimationError(f"frame has no single instance {path!r} ({len(hits)} match); "
                                     f"paths: {', '.join(shown[:10])}")
            i = hits[0]
        return self.world_matrices[i]

    def position(self, path: str) -> np.ndarray:
        """World position (x, y, z) of an instance's origin."""
        return self.world(path)[:3, 3].copy()

    def sample_points(self, per_mesh: int = 2000) -> np.ndarray:
        """Up to ``per_mesh`` vertices of every drawn mesh, in world space (N×3):
        enough to frame the picture tightly without touching every vertex."""
        out = []
        for m, mesh in zip(self.matrices, self.meshes):
            v = mesh.vertices
            if len(v) > per_mesh:
                v = v[:: int(np.ceil(len(v) / per_mesh))]
            if len(v):
                out.append(v @ m[:3, :3].T + m[:3, 3])
        return np.concatenate(out) if out else np.zeros((0, 3))

    def bounds(self) -> np.ndarray:
        """(2, 3) world-space bounding box of everything drawn."""
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for m, mesh in zip(self.matrices, self.meshes):
            if mesh.vertex_count == 0:
                continue
            corners = np.array(np.meshgrid(*mesh.bounds.T)).reshape(3, -1).T
            world = corners @ m[:3, :3].T + m[:3, 3]
            lo, hi = np.minimum(lo, world.min(0)), np.maximum(hi, world.max(0))
        if not np.all(np.isfinite(lo)):
            return np.zeros((2, 3))
        return np.stack([lo, hi])


# ---------------------------------------------------------------- animation
class Animation:
    """Motion bound to a scene over time.

    Parameters
    ----------
    scene : root :class:`Node` (Models may sit anywhere below it).
    duration : seconds; by default the end of the last binding (1 s with none).
    fps : frames per second of :meth:`frames` (24, Puppet Theater's rate).
    camera : a camera; by default one that frames the whole motion (seen from
        ``view``, a direction from the scene towards the camera).
    lights : light sources; by default a key, a fill and some ambient light.
    background : RGB (0–1), or ``(top, bottom)`` for a vertical gradient.
    """

    def __init__(self, scene, duration: float | None = None, fps: float = 24.0, camera=None,
                 lights=None, background=(1.0, 1.0, 1.0), name: str = "animation",
                 view=(1.0, -1.4, 0.9)):
        if isinstance(scene, Model):
            scene = Node(scene.name + "_root", children=[scene])
        if not isinstance(scene, Node):
            raise AnimationError(f"animation {name!r}: the scene is a {type(scene).__name__}; "
                                 "expected a Node (or a Model)")
        if not (np.isfinite(fps) and fps > 0):
            raise AnimationError(f"animation {name!r}: fps = {fps}; expected a positive number")
        if duration is not None and not (np.isfinite(duration) and duration > 0):
            raise AnimationError(f"animation {name!r}: duration = {duration}; expected seconds > 0")
        self.scene = scene
        self.name = name
        self.fps = float(fps)
        self._duration = None if duration is None else float(duration)
        self._camera = camera
        self.lights = tuple(default_lights() if lights is None else lights)
        self.background = background
        self.view = view
        self.bindings: list[Binding] = []
        self.invalidate()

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
        target, paths = self._resolve(target)
        self._check_property(target, prop)
        binding = Binding(target, prop, source, start, end, time_map, segment, self.fps)
        binding.paths = paths
        self.bindings.append(binding)
        self.invalidate()
        return binding

    def invalidate(self):
        """Forget what was cached about the scene's structure. ``bind`` does this;
        call it after adding or removing nodes once the animation has been evaluated."""
        self._plan = None
        self._static = None
        self._static_locals = self._static_rows = self._static_draw = None
        self._auto_camera = None

    def _resolve(self, target) -> tuple:
        """(target, instance paths): a name or path is looked up in the scene — Models
        by name, those inside other Models' builds too, then nodes. A named node is
        remembered by its paths, since a node inside a Model is rebuilt at every
        evaluation."""
        if not isinstance(target, str):
            return target, ()
        if target == "camera":
            return "camera", ()
        inst = flatten(self.scene)
        models = {model.name: model for _, model, _ in inst.models}
        if target in models:
            return models[target], ()
        node = inst.find(target)
        full = target if target.split("/")[0] == self.scene.name else f"{self.scene.name}/{target}"
        paths = tuple(p for p, n in zip(inst.paths, inst.nodes)
                      if n.name == node.name and (p == full or "/" not in target))
        return node, paths

    def _check_property(self, target, prop):
        from dataclasses import fields

        def check_fields(obj_type, key, what):
            known = {f.name for f in fields(obj_type)} - {"name"}
            if key not in known:
                raise AnimationError(f"{what} has no animatable property {key!r}; "
                                     f"valid: {', '.join(sorted(known))}")

        if isinstance(target, Node):
            if prop in NODE_PROPERTIES:
                return
            if isinstance(prop, str) and prop.startswith("material."):
                check_fields(Material, prop[9:], f"node {target.name!r} material")
                return
            raise AnimationError(f"node {target.name!r} has no animatable property {prop!r}; "
                                 f"valid: {', '.join(NODE_PROPERTIES)}, material.<field>")
        if isinstance(target, Model):
            for name in (prop if isinstance(prop, tuple) else (prop,)):
                target.dof(name)  # raises naming the valid DOFs
            return
        if isinstance(target, str) and target == "camera":
            from kinegraph.scene.camera import PerspectiveCamera

            check_fields(type(self._camera) if self._camera is not None else PerspectiveCamera,
                         prop, "the camera")
            return
        if hasattr(target, "with_") and hasattr(target, "__dataclass_fields__"):
            check_fields(type(target), prop, f"{type(target).__name__} {_label(target)}")
            return
        raise AnimationError(f"cannot animate a {type(target).__name__}; expected a Node, a Model, "
                             "a Material, a light or the camera")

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
        self._duration = float(value)

    @property
    def frame_count(self) -> int:
        """Frames in the film: duration × fps, rounded (frame i is at t = i / fps)."""
        return max(1, int(round(self.duration * self.fps)))

    def frame_time(self, index: int) -> float:
        return index / self.fps

    def frames(self, start: int = 0, stop: int | None = None, step: int = 1) -> Iterator[Frame]:
        """Frames ``start`` ≤ i < ``stop`` (default: the whole film)."""
        stop = self.frame_count if stop is None else stop
        for i in range(start, stop, step):
            yield self.evaluate(i / self.fps, index=i)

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
                if b.kind == "channel":
                    found.update(b.start + float(t) for t in np.atleast_1d(b.source.times))
        times = sorted({round(float(t), 9) for t in found if 0.0 <= t <= duration})
        if len(times) < 3:
            times = np.linspace(0.0, duration, 9).tolist()
        return times

    # -------------------------------------------------------------- camera
    @property
    def camera(self):
        """The camera given, or one framing the whole motion (sampled at 9 times)."""
        if self._camera is not None:
            return self._camera
        if self._auto_camera is None:
            from kinegraph.scene.camera import framing_camera

            clouds = [self._evaluate(t, None, camera=False).sample_points()
                      for t in np.linspace(0, self.duration, 9)]
            points = np.concatenate(clouds) if clouds else np.zeros((0, 3))
            if len(points) == 0 or np.ptp(points, axis=0).max() == 0:
                base = points[0] if len(points) else np.zeros(3)
                points = np.stack([base - 0.5, base + 0.5])
            self._auto_camera = framing_camera(points, direction=self.view)
        return self._auto_camera

    @camera.setter
    def camera(self, value):
        self._camera = value

    # ---------------------------------------------------------- evaluation
    def evaluate(self, t: float, index: int | None = None) -> Frame:
        """The :class:`Frame` at time ``t`` seconds (pure: no side effects)."""
        t = float(t)
        if not np.isfinite(t):
            raise AnimationError(f"animation {self.name!r}: time {t} is not a finite number of seconds")
        return self._evaluate(t, index, camera=True)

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
            packed = _PackedChannels.build(self, groups)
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
        for b in active.values():
            target, prop = b.target, b.prop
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
                material_changes.setdefault(id(target), {})[prop] = _plain(b.value_at(t, duration))
            elif isinstance(target, str):
                camera_changes[prop] = _plain(b.value_at(t, duration))
            else:
                light_changes.setdefault(id(target), {})[prop] = _plain(b.value_at(t, duration))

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
                m = _node_matrix(node, values)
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
                fields_ = {k[9:]: _plain(v) for k, v in values.items()
                           if isinstance(k, str) and k.startswith("material.")}
                if "material" in values or fields_:
                    base = values.get("material") or inst.materials[r] or DEFAULT_MATERIAL
                    material_override[r] = base.with_(**fields_) if fields_ else base
        world = inst.world_matrices(local)

        changed = {mid: c for mid, c in material_changes.items()}
        if inst is self._static and not (visibility or meshes_override or material_override or changed):
            paths, meshes, materials, nodes, keep = self._static_draw_list()
        else:
            visible = _visibility(inst, visibility) if visibility else inst.visible
            row_materials = _row_materials(inst, material_override, changed)
            paths, meshes, materials, nodes, keep = _draw_list(inst, visible, meshes_override,
                                                               row_materials)
        matrices = world[keep] if len(keep) else np.zeros((0, 4, 4))

        lights = [light.with_(**light_changes[id(light)]) if id(light) in light_changes else light
                  for light in self.lights]
        cam = None
        if camera:
            cam = self.camera
            if camera_changes:
                cam = cam.with_(**camera_changes)
        return Frame(t, index, paths, matrices, meshes, materials, nodes, cam, lights,
                     self.background, instance_paths=inst.paths, world_matrices=world)

    # ------------------------------------------------ cached structure
    def _static_draw_list(self):
        if self._static_draw is None:
            p, me, ma, no, keep = _draw_list(self._static, self._static.visible, {},
                                             _row_materials(self._static, {}, {}))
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
        target, _ = self._resolve(target)
        times = np.atleast_1d(np.asarray(times, dtype=np.float64))
        out = []
        for t in times:
            key = (id(target), prop)
            b = self._active(float(t), [key])[key] if key in self._groups() else None
            if b is None:
                raise AnimationError(f"nothing drives {_label(target)}.{prop}")
            out.append(_plain(b.value_at(float(t), self.duration)))
        return np.asarray(out)

    def info(self) -> dict:
        """A summary for people: nodes, DOFs, duration, frames, triangles."""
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


def _visibility(inst: Instances, own: dict[int, bool]) -> list[bool]:
    """Visibility of every row: its own flag (a binding's value, else the node's),
    and its parent's — rows are depth first, so parents come before children."""
    out = [False] * len(inst)
    for i, node in enumerate(inst.nodes):
        flag = own.get(i, node.visible)
        parent = inst.parents[i]
        out[i] = flag and (parent < 0 or out[parent])
    return out


def _row_materials(inst: Instances, override: dict[int, Material], changed: dict[int, dict]) -> list:
    """The material of every row: an override (inherited by children without a
    material of their own), else the node's own or inherited one; then the changes
    animated on Material objects themselves."""
    if not override:
        out = [m or DEFAULT_MATERIAL for m in inst.materials]
    else:
        out = []
        for i, node in enumerate(inst.nodes):
            if i in override:
                m = override[i]
            elif node.material is not None or inst.parents[i] < 0:
                m = inst.materials[i] or DEFAULT_MATERIAL
            else:
                m = out[inst.parents[i]]
            out.append(m)
    if changed:
        cache: dict[int, Material] = {}
        for i, m in enumerate(out):
            if id(m) in changed:
                if id(m) not in cache:
                    cache[id(m)] = m.with_(**changed[id(m)])
                out[i] = cache[id(m)]
    return out


def _draw_list(inst: Instances, visible, meshes_override: dict, row_materials: list):
    """Paths, meshes, materials, nodes and instance rows of everything drawn."""
    paths, meshes, materials, nodes, keep = [], [], [], [], []
    for i, node in enumerate(inst.nodes):
        if not visible[i]:
            continue
        mesh = meshes_override.get(i, node.mesh)
        if mesh is None:  # no geometry (or a time-varying mesh absent at this time)
            continue
        keep.append(i)
        paths.append(inst.paths[i])
        meshes.append(mesh)
        materials.append(row_materials[i])
        nodes.append(node)
    return paths, meshes, materials, nodes, keep


def _plain(value):
    if isinstance(value, np.ndarray):
        flat = value.reshape(-1)
        return float(flat[0]) if flat.size == 1 else tuple(float(x) for x in flat)
    return value


def _node_matrix(node: Node, values: dict):
    """The local matrix of a node given its animated values, or None if unchanged."""
    if "matrix" in values:
        return _sized(values["matrix"], (4, 4), node, "matrix", "a 4×4 matrix")
    if not any(k in values for k in (*_TRS, "increments", "path")):
        return None
    t, r, s = (np.array(x, dtype=np.float64) for x in node.trs())
    if "translation" in values:
        t = _sized(values["translation"], (3,), node, "translation", "(x, y, z)")
    if "rotation" in values:
        r = _sized(values["rotation"], (4,), node, "rotation",
                   "a quaternion (w, x, y, z) — for angles use kinegraph.motion.euler_to_quaternion")
    if "scale" in values:
        v = np.asarray(values["scale"], dtype=np.float64).reshape(-1)
        s = np.full(3, v[0]) if v.size == 1 else _sized(v, (3,), node, "scale",
                                                         "(sx, sy, sz) or one number")
    offset = np.zeros(3)
    inc = values.get("increments")
    if inc is not None:
        offset = np.asarray(inc["translation"], dtype=np.float64)
        r = quat_multiply(np.asarray(inc["rotation"], dtype=np.float64), r)
        s = s * np.asarray(inc["scale"], dtype=np.float64)
    path = values.get("path")
    if path is not None:
        t = np.asarray(path["translation"], dtype=np.float64)
        if "rotation" in path:
            r = quat_multiply(np.asarray(path["rotation"], dtype=np.float64), r)
    return compose(t + offset, r, s)[0]


def _sized(value, shape, node: Node, prop: str, valid: str) -> np.ndarray:
    """An animated value as a float array of ``shape``, or an error naming the node,
    the property and what it should be."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.size != int(np.prod(shape)) or not np.all(np.isfinite(a)):
        got = "no numbers" if a is None else f"{a.size} value(s)"
        raise AnimationError(f"node {node.name!r} {prop}: its source gave {got} ({str(value)[:60]}); "
                             f"expected {valid}")
    return a.reshape(shape)


class _PackedChannels:
    """Many nodes' translation/rotation/scale keyed by Channels, evaluated together
    (one :class:`~kinegraph.motion.channel.ChannelBatch` per property and value size)
    instead of one Python call per channel; local matrices composed in one go."""

    def __init__(self, bindings):
        self.bindings = bindings
        self.keys = {(id(b.target), b.prop) for b in bindings}
        self.position: dict[int, int] = {}  # node id → its index among the packed nodes

    @classmethod
    def empty(cls):
        return cls([])

    @classmethod
    def build(cls, animation: Animation, groups: dict) -> "_PackedChannels":
        def packable(group):
            b = group[0]
            # a (node, prop) with several bindings switches between them: not packed
            return (len(group) == 1 and isinstance(b.target, Node) and b.prop in _TRS
                    and isinstance(b.source, Channel) and b.time_map is None
                    and b.target.matrix is None and b.end == b._natural_end())

        candidates = [g[0] for g in groups.values() if packable(g)]
        # A node whose transform is also driven by something evaluated on its own
        # (a path, increments, a curve…) is composed in one place, not packed.
        loose_nodes = {id(g[0].target) for g in groups.values()
                       if not packable(g) and isinstance(g[0].target, Node)
                       and g[0].prop in (*_TRS, "matrix", "increments", "path")}
        candidates = [b for b in candidates if id(b.target) not in loose_nodes]
        # only nodes outside Models keep their rows from frame to frame
        rows = animation._rows(animation._static)
        candidates = [b for b in candidates if id(b.target) in rows]
        plan = cls(candidates)
        if not candidates:
            return plan
        uniq = {id(b.target): b.target for b in candidates}
        plan.node_ids = list(uniq)
        pos = plan.position = {nid: k for k, nid in enumerate(plan.node_ids)}
        plan.rest = {p: np.array([np.asarray(uniq[nid].trs()[i], dtype=np.float64)
                                  for nid in plan.node_ids]) for i, p in enumerate(_TRS)}
        plan.row_of = np.concatenate([rows[nid] for nid in plan.node_ids]).astype(np.int64)
        plan.node_of_row = np.concatenate([[pos[nid]] * len(rows[nid]) for nid in plan.node_ids])
        plan.batches = []  # (prop, node positions, start times, ChannelBatch)
        for p in _TRS:
            want = 4 if p == "rotation" else 3
            by_dim: dict[int, list] = {}
            for b in candidates:
                if b.prop == p:
                    by_dim.setdefault(b.source.dim, []).append(b)
            for dim, group in by_dim.items():
                if dim != want and not (p == "scale" and dim == 1):
                    raise AnimationError(f"node {group[0].target.name!r} {p} channel has values "
                                         f"of size {dim}; expected {want}")
                plan.batches.append((p, np.array([pos[id(b.target)] for b in group]),
                                     np.array([b.start for b in group]),
                                     ChannelBatch([b.source for b in group])))
        return plan

    def apply(self, t: float, local: np.ndarray) -> np.ndarray:
        """Write the packed nodes' local matrices into their rows of ``local``; returns
        the matrices, one per packed node (in ``node_ids`` order)."""
        comps = {p: self.rest[p].copy() for p in _TRS}
        for p, idx, starts, batch in self.batches:
            # before its start a binding holds its value at local time 0 (keys at
            # negative times are not played early), as Binding.local does
            values = batch(np.maximum(t - starts, 0.0))
            comps[p][idx] = np.repeat(values, 3, axis=1) if values.shape[1] == 1 else values
        mats = compose(comps["translation"], comps["rotation"], comps["scale"])
        local[self.row_of] = mats[self.node_of_row]
        return mats
