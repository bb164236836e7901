"""Evaluation: an :class:`~kinegraph.animation.Animation` at one time → a :class:`Frame`.

:class:`Evaluation` is the half of :class:`~kinegraph.animation.Animation` that turns
its bindings into frames: which binding is in force at a time (seconds), the values
of everything the packed plan (:mod:`~kinegraph.animation.plan`) does not cover, the
local and world matrices (4×4) of every instance, the look-at constraint, the draw
list, the lights and the camera. It also keeps what is cached about the scene
between evaluations (the instance table of everything outside Models, its rest
matrices, rows and draw list, the packed plan), dropped when the scene revision
moved (:mod:`kinegraph.scene.revision`).

It is a base class, not a document of its own: it reads the attributes
:class:`~kinegraph.animation.Animation` sets (``scene``, ``bindings``, ``lights``,
``camera``, ``duration``, ``fps``, ``background``) and the caches its
:meth:`~kinegraph.animation.Animation.invalidate` resets.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from kinegraph import validate
from kinegraph.animation import batch, framing, look_at, pose, targets
from kinegraph.animation.frame import Frame
from kinegraph.animation.plan import PackedChannels
from kinegraph.animation.targets import LIGHT_CLASSES
from kinegraph.errors import AnimationError
from kinegraph.scene import revision
from kinegraph.scene.material import DEFAULT_MATERIAL, Material
from kinegraph.scene.model import Model
from kinegraph.scene.node import Instances, Node, expand, flatten


class Evaluation:
    """Evaluation of an Animation: :meth:`evaluate` and :meth:`evaluate_many`, and the
    caches they keep (see the module docstring)."""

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
