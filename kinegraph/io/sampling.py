"""An Animation sampled per instance: the common ground of every exporter.

Exchange formats describe motion as key frames on a tree of transforms. This module
evaluates an :class:`~kinegraph.animation.Animation` at a grid of times and turns the
flat frames back into a tree: for every instance path, its *local* translation,
rotation (unit quaternion w, x, y, z) and scale per sample, the mesh drawn there per
sample (or None), its material, and whether it changes. It also records the camera,
the lights and the storyboard segments. Exporters then write LINEAR keys from these
samples — the robust general path for curves, increments, paths, functions and Model
DOFs — and use :func:`direct_tracks` where a source's own keys can be written as they
are (keyframe channels: LINEAR/STEP; cubic Hermite-type curves: CUBICSPLINE).

Times are seconds, lengths scene units (metres by convention), Z up.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from kinegraph import budgets, validate
from kinegraph.animation.batch import evaluate_grid
from kinegraph.animation.binding import ChannelMotion, CurveMotion
from kinegraph.animation.plan import node_properties, packable
from kinegraph.errors import FormatError
from kinegraph.io.progress import progress
from kinegraph.motion.hermite import tcb_tangents
from kinegraph.motion.quaternion import align_hemisphere
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node, flatten
from kinegraph.scene.transform import decompose

_TRS = ("translation", "rotation", "scale")


@dataclass
class SampledNode:
    """One instance (path from the root) over the sample times."""

    path: str
    name: str
    parent: int                      # index of the parent instance, −1 for the root
    node: object                     # the kinegraph Node (the first one met at this path)
    translation: np.ndarray          # (S, 3) local
    rotation: np.ndarray             # (S, 4) local, w x y z, sign-continuous
    scale: np.ndarray                # (S, 3) local
    meshes: list                     # per sample: Mesh or None (not drawn)
    material: object = None          # effective Material (the first drawn one)
    shared: bool = False             # the same Node object sits at several paths
    in_model: bool = False           # built by a Model (rebuilt per configuration)
    children: list = field(default_factory=list)

    def animated(self, prop: str, tol: float = 1e-9) -> bool:
        """Whether the local ``prop`` (translation|rotation|scale) changes over time."""
        v = getattr(self, prop)
        return bool(len(v) > 1 and np.ptp(v, axis=0).max() > tol)

    @property
    def geometry(self) -> str:
        """'none', 'static', 'morph' (same topology, moving vertices) or 'flipbook'
        (topology changes, or the mesh comes and goes)."""
        present = [m for m in self.meshes if m is not None]
        if not present:
            return "none"
        if len(present) < len(self.meshes):
            return "flipbook"
        first = present[0]
        if all(m is first for m in present):
            return "static"
        keys = {mesh_key(m) for m in present}
        if len(keys) == 1:
            return "static"
        if all(m.triangles.shape == first.triangles.shape and np.array_equal(m.triangles, first.triangles)
               for m in present):
            return "morph"
        return "flipbook"


@dataclass
class Sampled:
    """An Animation sampled at ``times`` (seconds)."""

    animation: object
    times: np.ndarray
    nodes: list                       # SampledNode, depth first (parents before children)
    cameras: list                     # camera per sample
    lights: list                      # tuple of lights per sample
    segments: dict                    # label → (start, end) seconds
    index: dict = field(default_factory=dict)   # path → node index

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0

    def roots(self) -> list:
        return [n for n in self.nodes if n.parent < 0]

    def dofs(self) -> dict:
        """``"model.dof"`` → (S,) values for every Model DOF a binding drives."""
        out = {}
        anim = self.animation
        for b in anim.bindings:
            if isinstance(b.target, Model):
                key = f"{b.target.name}.{b.prop}"
                if key not in out:
                    out[key] = np.asarray(anim.sample(b.target, b.prop, self.times),
                                          dtype=np.float64).reshape(len(self.times), -1)[:, 0]
        return out


def mesh_key(mesh) -> str:
    """A content fingerprint of a mesh (geometry, colours and texture coordinates), to
    share equal meshes."""
    h = hashlib.sha1()
    for a in (mesh.vertices, mesh.triangles, mesh.face_colors, mesh.vertex_colors, mesh.uvs):
        if a is not None:
            h.update(np.ascontiguousarray(a).tobytes())
            h.update(str(a.shape).encode())
        else:
            h.update(b"-")
    return h.hexdigest()


def check_samples(animation, count, rate=None) -> int:
    """``count`` sample times of ``animation``, checked against the samples budget
    (times × scene instances, see :mod:`kinegraph.budgets`) before any is evaluated;
    the scene's instance count (at least 1)."""
    nodes = max(1, len(flatten(animation.scene).paths))
    at = "" if rate is None else f" ({float(rate):g} per second over {float(animation.duration):g} s)"
    budgets.check(budgets.SAMPLES, float(count) * nodes,
                  f"sampling {budgets.shown(count)} times{at} × {nodes} nodes", FormatError)
    return nodes


def sample_times(animation, samples: float | None = None, extra=()) -> np.ndarray:
    """A uniform grid over [0, duration] at ``samples`` per second (default the
    animation's fps), plus the segment boundaries and any ``extra`` times."""
    rate = animation.fps if samples is None else validate.positive(
        samples, "samples", FormatError, kind="number of samples per second")
    duration = float(animation.duration)
    # the samples budget is checked on the count before any array is made: a rate of
    # 1e9 would otherwise ask for gigabytes of times alone
    check_samples(animation, max(2.0, np.ceil(duration * rate - 1e-9) + 1), rate)
    count = max(2, int(np.ceil(duration * rate - 1e-9)) + 1)
    grid = np.linspace(0.0, duration, count)
    bounds = [x for span in animation.segments.values() for x in span]
    times = np.concatenate([grid, np.asarray(bounds, dtype=np.float64), np.asarray(extra, dtype=np.float64)])
    # keys are stored as float32 in glTF: make the samples float32 values, so two
    # times closer than float32 resolution become one key instead of a repeated one
    times = np.unique(np.clip(times, 0.0, duration).astype(np.float32)).astype(np.float64)
    return times


def decompose_many(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K, 4, 4) affine matrices without shear → translations (K, 3), quaternions
    (K, 4, w first, w ≥ 0) and scales (K, 3): :func:`kinegraph.scene.transform.decompose`
    on a stack (kept under this name for the exporters)."""
    return decompose(np.asarray(m, dtype=np.float64).reshape(-1, 4, 4))


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """Flip signs so consecutive quaternions are on the same side (q and −q are the
    same rotation; interpolating between opposite signs would take the long way)."""
    return align_hemisphere(np.asarray(q, dtype=np.float64))


def _frame_instances(frame):
    """All instance paths and their world matrices in a Frame (drawn or not)."""
    return list(frame.instance_paths), np.asarray(frame.world_matrices)


def sample(animation, samples: float | None = None, times=None) -> Sampled:
    """Evaluate ``animation`` at a time grid and rebuild its instance tree.

    ``samples`` is samples per second (default fps); ``times`` an explicit array of
    seconds (overrides ``samples``). Instances that exist only at some times (a Model
    whose structure changes) are kept, hidden (scale 0, no mesh) where absent.
    """
    if times is None:
        times = sample_times(animation, samples)
    times = np.asarray(times, dtype=np.float64).reshape(-1)
    if len(times) == 0:
        raise FormatError("no sample times: expected at least one time in seconds")
    check_samples(animation, len(times))

    static = flatten(animation.scene)
    static_node = {p: n for p, n in zip(static.paths, static.nodes)}
    counts: dict[int, int] = {}
    for n in static.nodes:
        counts[id(n)] = counts.get(id(n), 0) + 1
    model_roots = [p for p, _, _ in static.models]

    order: list[str] = []
    seen: set = set()
    cameras, lights = [], []
    # every binding over the whole grid at once; frame by frame when the scene holds
    # Models (a long export shows a bar on a terminal, nothing in pipes and tests)
    grid = evaluate_grid(animation, times)
    frames, rows_local = grid if grid is not None else (None, None)
    if frames is None:
        frames = (animation.evaluate(float(t)) for t in times)
    frames = progress(frames, total=len(times), label="sampling", unit="sample")
    # Consecutive frames often share their instance list and draw list (the same
    # objects): each distinct one is read once. (index of the instance list, rows,
    # draw dict) per sample; ``worlds`` the world matrices per sample.
    layouts: list = []      # (instance paths, path → row)
    draws: list = []        # (frame, path → (mesh, material, node))
    layout_of, draw_of, worlds = [], [], []
    for frame in frames:
        paths, world = _frame_instances(frame)
        if not layouts or frame.instance_paths is not layouts[-1][0]:
            layouts.append((frame.instance_paths, dict(zip(paths, range(len(paths))))))
            for p in paths:
                if p not in seen:
                    seen.add(p)
                    order.append(p)
        last = draws[-1][0] if draws else None
        if last is None or not (frame.paths is last.paths and frame.meshes is last.meshes
                                and frame.materials is last.materials and frame.nodes is last.nodes):
            draws.append((frame, {p: (mesh, mat, node) for p, mesh, mat, node in
                                  zip(frame.paths, frame.meshes, frame.materials, frame.nodes)}))
        layout_of.append(len(layouts) - 1)
        draw_of.append(len(draws) - 1)
        worlds.append(world)
        cameras.append(frame.camera)
        lights.append(frame.lights)

    # parents are listed before children in every frame; keep that order across frames
    depth_sorted = sorted(range(len(order)), key=lambda i: (order[i].count("/"), i))
    order = _tree_order([order[i] for i in depth_sorted])
    index = {p: i for i, p in enumerate(order)}
    s_count, k = len(times), len(order)
    parent = np.array([index.get(p.rsplit("/", 1)[0], -1) if "/" in p else -1 for p in order])
    if rows_local is not None:
        # evaluated in bulk: one instance table throughout, whose local matrices are known
        local = np.empty((s_count, k, 4, 4))
        local[:, [index[p] for p in layouts[0][0]]] = rows_local
        present = np.ones((s_count, k), dtype=bool)
    else:
        world_all = np.tile(np.eye(4), (s_count, k, 1, 1))
        present = np.zeros((s_count, k), dtype=bool)
        layout_of = np.asarray(layout_of)
        for j, (_, where) in enumerate(layouts):
            samples = np.flatnonzero(layout_of == j)
            rows = [index[p] for p in where]
            world_all[np.ix_(samples, rows)] = np.stack([worlds[s] for s in samples])[:, list(where.values())]
            present[np.ix_(samples, rows)] = True
        local = world_all.copy()
        has_parent = parent >= 0
        if has_parent.any():
            pw = world_all[:, parent[has_parent]]
            local[:, has_parent] = _relative(pw, world_all[:, has_parent])

    # where an instance is absent, hold its nearest present transform (so nothing
    # drifts while it is hidden or about to appear) and collapse it with scale 0
    for i in np.flatnonzero(~present.all(axis=0)):
        here = np.flatnonzero(present[:, i])
        if len(here):
            nearest = here[np.clip(np.searchsorted(here, np.arange(s_count), side="right") - 1, 0, None)]
            local[:, i] = local[nearest, i]
    # one decomposition of all samples of all instances
    t_all, q_all, s_all = (a.reshape(s_count, k, -1) for a in decompose_many(local.reshape(-1, 4, 4)))
    nodes = []
    for i, p in enumerate(order):
        t_, q_, s_ = t_all[:, i].copy(), q_all[:, i].copy(), s_all[:, i].copy()
        s_[~present[:, i]] = 0.0
        material, node = None, static_node.get(p)
        items = [drawn.get(p) for _, drawn in draws]
        for item in items:   # distinct draw lists in the order they were first met
            if item is not None:
                material = material or item[1]
                node = node or item[2]
        drawn_meshes = [None if item is None else item[0] for item in items]
        meshes = [drawn_meshes[d] for d in draw_of] if len(draws) > 1 else drawn_meshes * s_count
        sn = SampledNode(path=p, name=p.rsplit("/", 1)[-1], parent=int(parent[i]), node=node,
                         translation=t_, rotation=continuous_quaternions(q_), scale=s_, meshes=meshes,
                         material=material,
                         shared=node is not None and counts.get(id(node), 0) > 1,
                         in_model=any(p == r or p.startswith(r + "/") for r in model_roots))
        nodes.append(sn)
    for i, n in enumerate(nodes):
        if n.parent >= 0:
            nodes[n.parent].children.append(i)
    return Sampled(animation=animation, times=times, nodes=nodes, cameras=cameras, lights=lights,
                   segments=dict(animation.segments), index=index)


def _relative(parent: np.ndarray, world: np.ndarray) -> np.ndarray:
    """parent⁻¹ · world for stacks of affine 4×4 matrices (the local matrices): the
    3×3 part inverted by cross products, which numpy does for all of them at once;
    a solve where a parent is (nearly) singular, as before."""
    a = parent[..., :3, :3]
    c0, c1, c2 = a[..., :, 0], a[..., :, 1], a[..., :, 2]
    rows = np.stack([np.cross(c1, c2), np.cross(c2, c0), np.cross(c0, c1)], axis=-2)
    det = np.einsum("...i,...i->...", c0, rows[..., 0, :])
    scale = np.abs(a).max(axis=(-1, -2)) ** 3
    if not np.all(np.abs(det) > 1e-9 * scale):
        return np.linalg.solve(parent, world)
    inv = np.zeros(parent.shape)
    inv[..., :3, :3] = rows / det[..., None, None]
    inv[..., :3, 3] = -np.einsum("...ij,...j->...i", inv[..., :3, :3], parent[..., :3, 3])
    inv[..., 3, 3] = 1.0
    return inv @ world


def _tree_order(paths: list[str]) -> list[str]:
    """Depth-first order (parents before children, siblings in first-seen order)."""
    children: dict[str, list[str]] = {}
    roots = []
    known = set(paths)
    for p in paths:
        par = p.rsplit("/", 1)[0] if "/" in p else None
        if par is None or par not in known:
            roots.append(p)
        else:
            children.setdefault(par, []).append(p)
    out = []
    stack = list(reversed(roots))
    while stack:
        p = stack.pop()
        out.append(p)
        stack.extend(reversed(children.get(p, [])))
    return out


def segment_paths(animation, sampled: Sampled) -> dict[str, set]:
    """segment label → the instance paths its bindings move: every instance of a bound
    Node, everything built by a bound Model, and ``"camera"`` for camera bindings."""
    model_roots: dict[int, list[str]] = {}
    for path, model, _ in flatten(animation.scene).models:
        model_roots.setdefault(id(model), []).append(path)
    by_node: dict[int, list[str]] = {}
    by_name: dict[str, list[str]] = {}
    for n in sampled.nodes:
        if n.node is not None:
            by_node.setdefault(id(n.node), []).append(n.path)
        by_name.setdefault(n.name, []).append(n.path)
    out: dict[str, set] = {label: set() for label in animation.segments}
    for b in animation.bindings:
        if b.segment is None:
            continue
        members = out.setdefault(b.segment, set())
        if isinstance(b.target, Node):
            members.update(by_node.get(id(b.target)) or by_name.get(b.target.name, []))
        elif isinstance(b.target, Model):
            for root in model_roots.get(id(b.target), []):
                members.update(p for p in sampled.index if p == root or p.startswith(root + "/"))
        elif b.target == "camera":
            members.add("camera")
    return out


# ------------------------------------------------------------ direct tracks
@dataclass
class Track:
    """Keys to write as they are: ``times`` (K,) seconds, ``values`` (K, dim) — or for
    CUBICSPLINE (K, 3, dim) as (in-tangent, value, out-tangent), tangents per second —
    and the interpolation ('LINEAR', 'STEP' or 'CUBICSPLINE')."""

    times: np.ndarray
    values: np.ndarray
    interpolation: str
    segment: str | None = None


def direct_tracks(animation) -> dict:
    """(id(Node), prop) → Track for translation/rotation/scale bindings whose source's
    own keys can be exported unchanged: the bindings :func:`kinegraph.animation.packable`
    lets play on their own, whose source is a keyframe channel with all-linear or
    all-step keys (or Bézier/TCB keys that are cubic Hermite in time), or a piecewise
    cubic Hermite curve (Hermite, Catmull–Rom, TCB) on translation or scale. Anything
    else is sampled."""
    groups: dict = {}
    for b in animation.bindings:
        groups.setdefault((id(b.target), b.prop), []).append(b)
    props = node_properties(animation.bindings)
    out = {}
    for (nid, prop), group in groups.items():
        if not packable(group, props):
            continue
        b = group[0]
        track = _channel_track(b, prop, animation.duration) if isinstance(b.motion, ChannelMotion) else \
            _cubic_track(b, prop, animation.duration) if isinstance(b.motion, CurveMotion) else None
        if track is not None:
            track.segment = b.segment
            out[(nid, prop)] = track
    return out


def _channel_track(b, prop, duration):
    times = np.atleast_1d(np.asarray(b.source.times, dtype=np.float64))
    values = np.asarray(b.source.values, dtype=np.float64).reshape(len(times), -1)
    interp = [str(x).lower() for x in getattr(b.source, "interpolations", ["linear"] * len(times))]
    kinds = set(interp[:-1]) if len(interp) > 1 else set(interp)
    dim = 4 if prop == "rotation" else 3
    if values.shape[1] not in (1, dim) or (values.shape[1] == 1 and prop != "scale") \
            or np.any(np.diff(times) <= 0):
        return None
    # The binding holds the channel at local time 0 and at end − start, and the film
    # stops at its duration: keys outside (a binding cut short, keys before 0 or after
    # the end of the film) would play on in the file, or be squeezed onto its last key.
    stop = min(b.end if b.end is not None else np.inf, float(duration))
    if times[0] < 0 or b.start + times[-1] > stop + 1e-12:
        return None
    if kinds == {"linear"}:
        mode = "LINEAR"
    elif kinds == {"step"}:
        mode = "STEP"
    elif prop != "rotation" and len(times) >= 2 and kinds in ({"tcb"}, {"bezier"}):
        keys = _cubic_channel_keys(b.source, times, values, kinds.pop())
        if keys is None:
            return None
        if keys.shape[2] == 1:
            keys = np.repeat(keys, 3, axis=2)
        return Track(times + b.start, keys, "CUBICSPLINE")
    else:
        return None
    if prop == "scale" and values.shape[1] == 1:
        values = np.repeat(values, 3, axis=1)
    if prop == "rotation":
        values = continuous_quaternions(values / np.linalg.norm(values, axis=1, keepdims=True))
    return Track(times + b.start, values, mode)


def _cubic_channel_keys(ch, times, values, kind):
    """(K, 3, dim) in-tangent/value/out-tangent keys (per second) of a channel whose
    segments are all Kochanek–Bartels, or all Bézier with handles a third of their
    segment long (then the time axis is linear in the curve parameter and the Bézier
    is exactly a cubic Hermite in time); None when neither holds."""
    h = np.diff(times)
    keys = np.zeros((len(times), 3, values.shape[1]))
    keys[:, 1] = values
    if kind == "tcb":
        out_t, in_t = tcb_tangents(values, times, np.asarray(ch.tension), np.asarray(ch.continuity),
                                   np.asarray(ch.bias))
        keys[:-1, 2] = out_t[:-1] / h[:, None]
        keys[1:, 0] = in_t[1:] / h[:, None]
        return keys
    out_h = np.asarray(ch.out_handles, dtype=np.float64)[:-1]
    in_h = np.asarray(ch.in_handles, dtype=np.float64)[1:]
    if not (np.allclose(out_h[:, 0], h / 3, rtol=0, atol=1e-12)
            and np.allclose(in_h[:, 0], -h / 3, rtol=0, atol=1e-12)):
        return None
    keys[:-1, 2] = out_h[:, 1:] / out_h[:, :1]
    keys[1:, 0] = in_h[:, 1:] / in_h[:, :1]
    return keys


def _cubic_track(b, prop, duration):
    src = b.source
    if prop == "rotation" or not all(hasattr(src, a) for a in ("times", "points", "out_tangents",
                                                                 "in_tangents", "domain")):
        return None
    knots = np.asarray(src.times, dtype=np.float64)
    pts = np.asarray(src.points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (1, 3) or len(knots) < 2:
        return None
    u0, u1 = src.domain
    end = b.end if b.end is not None else duration
    if not end > b.start or not u1 > u0 or end > float(duration) + 1e-12:
        return None  # (keys after the film's end would lengthen the clip: sample instead)
    times = b.start + (knots - u0) / (u1 - u0) * (end - b.start)
    dt = np.diff(times)
    out_t = np.asarray(src.out_tangents, dtype=np.float64)
    in_t = np.asarray(src.in_tangents, dtype=np.float64)
    k = len(times)
    keys = np.zeros((k, 3, pts.shape[1]))
    keys[:, 1] = pts
    # kinegraph's tangents are d/ds over one segment; glTF's are d/dt (per second)
    keys[:-1, 2] = out_t[:-1] / dt[:, None]
    keys[1:, 0] = in_t[1:] / dt[:, None]
    if pts.shape[1] == 1:
        keys = np.repeat(keys, 3, axis=2)
    return Track(times, keys, "CUBICSPLINE")
