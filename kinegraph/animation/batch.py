"""An Animation evaluated at many times at once: the frames exporters sample.

:func:`evaluate_many` gives the same :class:`~kinegraph.animation.Frame` s as calling
:meth:`Animation.evaluate` at each time, but evaluates each binding over the whole
time grid in one call (keyframe channels, curves, increments, paths, time maps) and
composes the local and world matrices of all S samples together with numpy. What
cannot be vectorised is still evaluated one time at a time, inside the same pass:

* plain Python functions and unknown sources are called per time;
* look-at constraints, the camera, lights, visibility, meshes and materials that
  bindings change are resolved per sample from the values computed in bulk.

A scene holding Models is rebuilt per configuration: :func:`evaluate_many` returns
None for it (and for any value the per-frame path would refuse, so that the
per-frame evaluation raises its own error), and the caller evaluates frame by frame.

Times are seconds.
"""

from __future__ import annotations

import numpy as np

from kinegraph.animation import framing, pose
from kinegraph.animation.binding import (
    ChannelMotion,
    ConstantMotion,
    CurveMotion,
    IncrementsMotion,
    PathMotion,
)
from kinegraph.animation.frame import Frame
from kinegraph.animation.plan import TRS
from kinegraph.animation.targets import LIGHT_CLASSES
from kinegraph.motion.quaternion import quat_multiply
from kinegraph.scene.material import DEFAULT_MATERIAL, Material
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node
from kinegraph.scene.transform import compose

# node properties that shape the local matrix (pose.node_matrix)
_MATRIX_PROPS = (*TRS, "increments", "path", "matrix")


class _PerFrame(Exception):
    """Something the bulk pass does not reproduce exactly: evaluate frame by frame."""


def evaluate_many(animation, times) -> list[Frame] | None:
    """The frames of ``animation`` at ``times`` (seconds, a 1-D array), equal to
    ``[animation.evaluate(t) for t in times]``; None when the scene must be
    evaluated frame by frame (it holds Models, or a value would be refused)."""
    grid = evaluate_grid(animation, times)
    return None if grid is None else grid[0]


def evaluate_grid(animation, times) -> tuple[list[Frame], np.ndarray] | None:
    """:func:`evaluate_many`'s frames and the local matrices (S, K, 4, 4) of every
    instance (in the frames' ``instance_paths`` order, the same at every time);
    None as for :func:`evaluate_many`."""
    times = np.asarray(times, dtype=np.float64).reshape(-1)
    if len(times) == 0 or not np.all(np.isfinite(times)):
        return None
    anim = animation
    anim._fresh()
    anim._groups()
    groups, packed, loose = anim._plan
    inst = anim._prefix()
    if anim._has_models or any(isinstance(groups[k][0].target, Model) for k in loose):
        return None
    try:
        bulk = _Bulk(anim, times, groups, packed, loose, inst)
        return bulk.frames(), bulk.local
    except _PerFrame:
        return None


class _Bulk:
    """One pass over S times of an animation whose instance table is fixed."""

    def __init__(self, anim, times, groups, packed, loose, inst):
        self.anim, self.times, self.inst = anim, times, inst
        self.groups, self.packed, self.loose = groups, packed, loose
        self.s = len(times)
        self.duration = anim.duration

    # ------------------------------------------------------------- values
    def chosen(self, group) -> np.ndarray:
        """Index in ``group`` of the binding in force at each time (Animation._active
        over the whole grid: the latest started at or before t, else the first to
        start)."""
        t = self.times
        starts = np.array([b.start for b in group])
        best = np.zeros(self.s, dtype=np.int64)
        for j in range(1, len(group)):
            cur = starts[best]
            b_on, cur_on = starts[j] <= t, cur <= t
            take = (b_on & (~cur_on | (starts[j] >= cur))) | (~b_on & ~cur_on & (starts[j] < cur))
            best = np.where(take, j, best)
        return best

    def values(self, b, t: np.ndarray):
        """The binding's values at times ``t``: an array (one row per time), a dict of
        such arrays (increments, paths), or a list (anything else)."""
        motion = b.motion
        if isinstance(motion, ConstantMotion):
            return [b.source] * len(t)
        if isinstance(motion, (ChannelMotion, CurveMotion)):
            out = np.asarray(motion.values(b.local(t, self.duration)))
            if out.dtype == object or out.shape[:1] != (len(t),):
                raise _PerFrame
            return out
        if isinstance(motion, (IncrementsMotion, PathMotion)):
            out = motion.source.evaluate(b.local(t, self.duration))
            out = {k: np.asarray(v, dtype=np.float64) for k, v in out.items()}
            if any(v.shape[:1] != (len(t),) for v in out.values()):
                raise _PerFrame
            return out
        return [b.value_at(float(x), self.duration) for x in t]  # functions: one call per time

    def gathered(self, key):
        """(target, prop, values over all S times) for one loose (target, prop)."""
        group = self.groups[key]
        best = self.chosen(group)
        first = group[0]
        if len(group) == 1:
            return first, self.values(first, self.times)
        parts = {j: self.values(group[j], self.times[best == j]) for j in np.unique(best)}
        return first, _merge(parts, best, self.s)

    # ------------------------------------------------------------- frames
    def frames(self) -> list[Frame]:
        anim, inst, s_count = self.anim, self.inst, self.s
        node_values: dict[int, dict] = {}     # id(node) → prop → values
        node_of: dict[int, Node] = {}
        looks: list = []                      # (target, values: per-sample LookAt list)
        per_sample: list = []                 # (kind, target, prop, values) read per sample
        for key in self.loose:
            b, vals = self.gathered(key)
            target, prop = b.target, b.prop
            if prop == "look_at":
                looks.append((target, b.paths, _as_list(vals, s_count)))
            elif isinstance(target, Node):
                node_values.setdefault(id(target), {})[prop] = vals
                node_of[id(target)] = target
            elif isinstance(target, Material):
                per_sample.append(("material", target, prop, vals))
            elif isinstance(target, str):
                per_sample.append(("camera", target, prop, vals))
            elif isinstance(target, LIGHT_CLASSES):
                if not any(target is light for light in anim.lights):
                    raise _PerFrame  # evaluate names the light
                per_sample.append(("light", target, prop, vals))
            else:
                raise _PerFrame

        local = np.array(np.broadcast_to(anim._rest_locals(inst), (s_count, len(inst), 4, 4)))
        if self.packed.keys:
            self.apply_packed(local)
        rows = anim._rows(inst)
        row_changes: list = []   # (rows, prop, values) for visible / mesh / material
        for nid, values in node_values.items():
            node = node_of[nid]
            node_rows = rows.get(nid, [])
            m = _node_matrices(node, values, s_count)
            if m is not None:
                local[:, node_rows] = m[:, None]
            for prop, vals in values.items():
                if prop not in _MATRIX_PROPS:
                    row_changes.append((node_rows, prop, vals))
        world = _world_many(inst, local)
        aims = [None] * s_count
        if looks:
            for k in range(s_count):
                node_looks = [(t, paths, v[k]) for t, paths, v in looks if isinstance(t, Node)]
                camera_looks = [v[k] for t, _, v in looks if not isinstance(t, Node)]
                world[k], aims[k] = anim._look(inst, rows, local[k], world[k], node_looks, camera_looks)
        self.local = local   # turned by the look-ats
        return self.assemble(world, row_changes, per_sample, aims)

    def apply_packed(self, local: np.ndarray) -> None:
        """PackedChannels.apply at every time: each packed channel over the grid."""
        p = self.packed
        comps = {prop: np.array(np.broadcast_to(p.rest[prop], (self.s, *p.rest[prop].shape)))
                 for prop in TRS}
        for b in p.bindings:
            # held at local time 0 before its start, as PackedChannels.apply does
            v = np.asarray(b.source(np.maximum(self.times - b.start, 0.0)), dtype=np.float64)
            v = v.reshape(self.s, -1)
            comps[b.prop][:, p.position[id(b.target)]] = np.repeat(v, 3, axis=1) if v.shape[1] == 1 else v
        n = len(p.node_ids)
        mats = compose(comps["translation"].reshape(-1, 3), comps["rotation"].reshape(-1, 4),
                       comps["scale"].reshape(-1, 3)).reshape(self.s, n, 4, 4)
        local[:, p.row_of] = mats[:, p.node_of_row]

    def assemble(self, world, row_changes, per_sample, aims) -> list[Frame]:
        anim, inst = self.anim, self.inst
        cam0 = anim.camera
        follow = anim._follow if isinstance(anim._follow, framing.FollowCamera) and anim._camera is None \
            else None
        static_draw = None if row_changes or any(k == "material" for k, *_ in per_sample) \
            else anim._static_draw_list()
        frames = []
        for k, t in enumerate(self.times):
            material_changes: dict[int, dict] = {}
            light_changes: dict[int, dict] = {}
            camera_changes: dict = {}
            for kind, target, prop, vals in per_sample:
                value = pose.plain(vals[k])
                if kind == "material":
                    material_changes.setdefault(id(target), {})[prop] = value
                elif kind == "light":
                    light_changes.setdefault(id(target), {})[prop] = value
                else:
                    camera_changes[prop] = value
            if static_draw is not None:
                paths, meshes, materials, nodes, keep = static_draw
            else:
                paths, meshes, materials, nodes, keep = self.draw_list(k, row_changes, material_changes)
            wk = world[k]
            matrices = wk[keep] if len(keep) else np.zeros((0, 4, 4))
            lights = [light.with_(**light_changes[id(light)]) if id(light) in light_changes else light
                      for light in anim.lights]
            cam = cam0
            if follow is not None:
                camera_changes.update(follow.at(anim, float(t)))
            if aims[k] is not None:
                camera_changes["target"] = aims[k]
            if camera_changes:
                cam = cam.with_(**camera_changes)
            frames.append(Frame(float(t), None, paths, matrices, meshes, materials, nodes, cam, lights,
                                anim.background, instance_paths=inst.paths, world_matrices=wk))
        return frames

    def draw_list(self, k: int, row_changes, material_changes):
        """The draw list of sample ``k`` (pose.draw_list with this sample's values)."""
        inst = self.inst
        visibility: dict[int, bool] = {}
        meshes_override: dict = {}
        material_override: dict = {}
        fields_of: dict[int, dict] = {}
        base_of: dict[int, object] = {}
        for node_rows, prop, vals in row_changes:
            value = vals[k]
            for r in node_rows:
                if prop == "visible":
                    visibility[r] = bool(value)
                elif prop == "mesh":
                    if value is not None and not hasattr(value, "triangles"):
                        raise _PerFrame
                    meshes_override[r] = value
                elif prop == "material":
                    base_of[r] = value
                elif isinstance(prop, str) and prop.startswith("material."):
                    fields_of.setdefault(r, {})[prop[9:]] = pose.plain(value)
        for r in set(base_of) | set(fields_of):
            base = base_of.get(r) or inst.materials[r] or DEFAULT_MATERIAL
            fields_ = fields_of.get(r)
            material_override[r] = base.with_(**fields_) if fields_ else base
        visible = pose.visibility(inst, visibility) if visibility else inst.visible
        row_materials = pose.row_materials(inst, material_override, material_changes)
        return pose.draw_list(inst, visible, meshes_override, row_materials)


def _merge(parts: dict, best: np.ndarray, s_count: int):
    """Values of several bindings (index → values at its times) laid on the grid."""
    kinds = {type(v) for v in parts.values()}
    if kinds == {np.ndarray}:
        shapes = {v.shape[1:] for v in parts.values()}
        if len(shapes) == 1:
            out = np.empty((s_count, *shapes.pop()))
            for j, v in parts.items():
                out[best == j] = v
            return out
    if kinds == {dict}:
        keys = {tuple(sorted(v)) for v in parts.values()}
        if len(keys) == 1:
            return {key: _merge({j: v[key] for j, v in parts.items()}, best, s_count) for key in keys.pop()}
    out = [None] * s_count
    for j, v in parts.items():
        for slot, item in zip(np.flatnonzero(best == j), _as_list(v, len(v) if not isinstance(v, dict)
                                                                   else len(next(iter(v.values()))))):
            out[slot] = item
    return out


def _as_list(values, n: int) -> list:
    """Per-sample values as a list (rows of arrays, dicts of rows)."""
    if isinstance(values, dict):
        return [{k: v[i] for k, v in values.items()} for i in range(n)]
    return list(values)


def _numeric(values, n: int, size: int | tuple) -> np.ndarray:
    """Per-sample values as a finite float array (n, size); _PerFrame otherwise (the
    per-frame evaluation then names the bad value)."""
    try:
        a = np.asarray(values if not isinstance(values, list) else np.stack(
            [np.asarray(v, dtype=np.float64).reshape(-1) for v in values]), dtype=np.float64)
    except (TypeError, ValueError):
        raise _PerFrame from None
    a = a.reshape(n, -1) if a.size else a
    sizes = size if isinstance(size, tuple) else (size,)
    if a.ndim != 2 or a.shape[1] not in sizes or not np.all(np.isfinite(a)):
        raise _PerFrame
    return a


def _node_matrices(node: Node, values: dict, n: int) -> np.ndarray | None:
    """(n, 4, 4) local matrices of a node over the grid (pose.node_matrix for all
    samples at once), or None when its matrix is not animated."""
    if "matrix" in values:
        return _numeric(values["matrix"], n, 16).reshape(n, 4, 4)
    if not any(k in values for k in _MATRIX_PROPS):
        return None
    t0, r0, s0 = (np.array(x, dtype=np.float64) for x in node.trs())
    t = np.broadcast_to(t0, (n, 3))
    r = np.broadcast_to(r0, (n, 4))
    s = np.broadcast_to(s0, (n, 3))
    if "translation" in values:
        t = _numeric(values["translation"], n, 3)
    if "rotation" in values:
        r = _numeric(values["rotation"], n, 4)
    if "scale" in values:
        v = _numeric(values["scale"], n, (1, 3))
        s = np.repeat(v, 3, axis=1) if v.shape[1] == 1 else v
    offset = np.zeros((n, 3))
    inc = values.get("increments")
    if inc is not None:
        inc = _dict_rows(inc, n)
        offset = inc["translation"]
        r = quat_multiply(inc["rotation"], r)
        s = s * inc["scale"]
    path = values.get("path")
    if path is not None:
        path = _dict_rows(path, n)
        t = path["translation"]
        if "rotation" in path:
            r = quat_multiply(path["rotation"], r)
    return compose(t + offset, r, s)


def _dict_rows(values, n: int) -> dict:
    """Increments/path values over the grid as a dict of float arrays (n, …)."""
    if isinstance(values, dict):
        return values
    if not values or not all(isinstance(v, dict) for v in values):
        raise _PerFrame
    return {k: np.stack([np.asarray(v[k], dtype=np.float64) for v in values]) for k in values[0]}


def _world_many(inst, local: np.ndarray) -> np.ndarray:
    """(S, K, 4, 4) world matrices from local ones (Instances.world_matrices for all
    samples: one batched product per depth)."""
    world = local.copy()
    levels = inst.levels
    if not levels:
        return world
    parents = inst._parents
    for level in levels[1:]:
        world[:, level] = world[:, parents[level]] @ local[:, level]
    return world
