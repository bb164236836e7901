"""The envelope solver: the surface a moving cutter generates (REFERENCE.md §1.2–§1.4).

For every sample (g, t) of the grid parameter g (the surface parameter that is not
solved for) and the time t, the condition of contact con(u, v, t) = 0 is solved for
the other parameter s — on the whole grid at once:

1. *scan*: con on a (g, s, t) lattice as one matrix product (surface part ⊗ twist,
   see :mod:`kinegraph.conjugate.symbolic`), done in chunks of t to bound memory;
   sign changes along s are brackets;
2. *refine*: every bracket at once by vectorized Illinois regula falsi (iterations
   over arrays; converged brackets leave the working set);
3. *classify*: a parallel circle whose |con| stays below a tolerance for every s is
   *sliding contact* (the whole circle touches: flagged, filled from its
   neighbours, never a failure); roots are labelled by the slope of con (rising or
   falling) and their rank, which keeps sheets continuous; a point where the
   generated surface's tangents ∂r2/∂g, ∂r2/∂t become parallel, or where its
   orientation flips, is *singular*: flagged, reported, and the mesh is split there;
4. *mesh*: sheets are triangulated in the blank frame, the trimming surfaces at the
   first and last instant are added (§1.4), non-tangent profile corners are bridged
   by seams, boundary vertices are welded, triangles face out of the cut.

Lengths in scene units, angles in radians, time in seconds.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from kinegraph.conjugate import meshing
from kinegraph.conjugate.folds import (find_folds, recover_close_roots, regula_falsi,
                                       zip_folds)
from kinegraph.conjugate.symbolic import Derivation, Motion, Surface, derive
from kinegraph.errors import ConjugateError
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.surface_grid import grid_triangles

ENVELOPE_COLOR = (0.86, 0.56, 0.26)
TRIM_COLOR = (0.55, 0.68, 0.86)
_SCAN_CHUNK = 3_000_000      # lattice points per scan chunk (about 24 MB per array)


@dataclass
class PatchSolution:
    """The solution on one cutter patch.

    Arrays are indexed (g, t, label): ``roots`` the solved parameter (NaN where
    no root), ``points`` (…, 3) in the blank frame, ``normals`` unit outward cutter
    normals there, ``residual`` |n2·v2| / (|n2||v2|); ``sliding`` (g, t) is true on
    parallel circles in sliding contact; ``extended`` marks roots filled in there;
    ``singular`` marks singular points; ``count`` (g, t) the roots found by the scan.
    """

    surface: Surface
    derivation: Derivation
    solve: str
    grid: np.ndarray
    times: np.ndarray
    labels: list[str]
    roots: np.ndarray
    count: np.ndarray
    sliding: np.ndarray
    extended: np.ndarray = None
    points: np.ndarray = None
    normals: np.ndarray = None
    residual: np.ndarray = None
    singular: np.ndarray = None
    iterations: int = 0
    folds: dict | None = None

    @property
    def name(self) -> str:
        return self.surface.name

    @property
    def periodic(self) -> bool:
        return self.solve == "v" and self.surface.periodic_v

    def label_index(self, label: str) -> int | None:
        return self.labels.index(label) if label in self.labels else None

    def uv(self, g, s):
        """(u, v) arrays from grid values and solved values."""
        return (g, s) if self.solve == "v" else (s, g)


@dataclass
class Sheet:
    """One sheet of the generated surface: points (g, t, 3) on the blank frame
    (NaN where there is no contact), from patch ``patch`` with root ``label``."""

    patch: str
    label: str
    grid: np.ndarray
    times: np.ndarray
    roots: np.ndarray
    points: np.ndarray
    residual: np.ndarray
    sliding: np.ndarray
    singular: np.ndarray


@dataclass
class EnvelopeResult:
    """What :func:`solve_envelope` returns: the mesh in the blank frame, the patch
    solutions, timings (seconds) and the options used."""

    mesh: Mesh
    patches: list[PatchSolution]
    times: np.ndarray
    trim: bool
    connected: bool
    timings: dict = field(default_factory=dict)
    trim_samples: int = 16
    trim_ends: tuple = (True, True)

    @property
    def sheets(self) -> list[Sheet]:
        out = []
        for p in self.patches:
            for k, lab in enumerate(p.labels):
                out.append(Sheet(p.name, lab, p.grid, p.times, p.roots[:, :, k],
                                 p.points[:, :, k], p.residual[:, :, k], p.sliding,
                                 p.singular[:, :, k]))
        return out

    @property
    def roots(self) -> dict[str, np.ndarray]:
        """Roots per (g, t) and label, by patch name."""
        return {p.name: p.roots for p in self.patches}

    @property
    def residuals(self) -> dict[str, np.ndarray]:
        return {p.name: p.residual for p in self.patches}

    @property
    def flags(self) -> dict[str, dict[str, np.ndarray]]:
        """Sliding (g, t) and singular (g, t, label) masks by patch name."""
        return {p.name: {"sliding": p.sliding, "singular": p.singular} for p in self.patches}

    def contact_points(self, include_extended: bool = False) -> np.ndarray:
        """(K, 3) every generated point (roots of con) in the blank frame."""
        pts = []
        for p in self.patches:
            m = np.isfinite(p.roots)
            if not include_extended:
                m &= ~p.extended
            pts.append(p.points[m])
        return np.concatenate(pts) if pts else np.zeros((0, 3))

    def partial_mesh(self, fraction: float) -> Mesh:
        """The surface generated from the start up to ``fraction`` (0..1) of the
        time range, with the trimming surfaces at the start and at that instant."""
        f = float(np.clip(fraction, 0.0, 1.0))
        last = int(round(f * (len(self.times) - 1)))
        return assemble(self.patches, last, self.trim, self.connected, self.trim_samples,
                        (self.trim_ends[0], True))

    def transform(self, time: float) -> np.ndarray:
        """M21 at ``time`` (seconds): the cutter's placement in the blank frame, 4×4."""
        return self.patches[0].derivation.transform(float(time))

    def diagnostics(self) -> dict:
        """Roots found, sliding and singular regions, residuals, mesh facts."""
        roots = sliding = singular = extended = no_contact = multiple = 0
        max_res = 0.0
        slide_regions, sing_regions = [], []
        for p in self.patches:
            m = np.isfinite(p.roots)
            roots += int((m & ~p.extended).sum())
            extended += int(p.extended.sum())
            sliding += int(p.sliding.sum())
            singular += int(p.singular.sum())
            no_contact += int(((p.count == 0) & ~p.sliding).sum())
            multiple += int((p.count > (2 if p.periodic else 1)).sum())
            if (m & ~p.extended).any():
                max_res = max(max_res, float(np.nanmax(p.residual[m & ~p.extended])))
            slide_regions += _regions(p, p.sliding)
            sing_regions += _regions(p, p.singular.any(axis=2))
        mesh = self.mesh
        edges = mesh.edges_unique_counts[1] if mesh.triangle_count else np.zeros(0)
        return {
            "patches": len(self.patches),
            "grid": [int(sum(len(p.grid) for p in self.patches)), int(len(self.times))],
            "roots_found": roots,
            "sliding_points": sliding,
            "sliding_filled": extended,
            "sliding_regions": slide_regions[:20],
            "singular_points": singular,
            "singular_regions": sing_regions[:20],
            "no_contact_points": no_contact,
            "fold_points": int(sum(0 if p.folds is None else len(p.folds["row"])
                                   for p in self.patches)),
            "multiple_root_points": multiple,
            "max_residual": max_res,
            "vertices": mesh.vertex_count,
            "triangles": mesh.triangle_count,
            "watertight": bool(mesh.is_watertight),
            # edges used by one triangle: the open rim of an untrimmed or partial cut,
            # holes at singular points, and fold curves where two roots merge
            "boundary_edges": int(np.sum(edges == 1)),
            "trimmed": self.trim,
            "timings": {k: round(v, 6) for k, v in self.timings.items()},
        }


def _regions(p: PatchSolution, mask: np.ndarray) -> list[dict]:
    if not mask.any():
        return []
    from scipy import ndimage

    lab, n = ndimage.label(mask)
    out = []
    for k, sl in enumerate(ndimage.find_objects(lab)[:20]):
        gs, ts = sl
        out.append({"patch": p.name, "u" if p.solve == "v" else "v":
                    [float(p.grid[gs.start]), float(p.grid[gs.stop - 1])],
                    "t": [float(p.times[ts.start]), float(p.times[ts.stop - 1])],
                    "points": int((lab[sl] == k + 1).sum())})
    return out


# ---------------------------------------------------------------------- driver
def solve_envelope(cutter, motion, grid=(128, 128), t_range=(0.0, 1.0), solve: str = "v",
                   scan: int = 32, trim: bool = True, kinds: Sequence[str] | None = None,
                   slide_tol: float = 1e-9, singular_tol: float = 1e-6,
                   trim_samples: int = 16, progress: Callable[[str], None] | None = None,
                   use_disk_cache: bool = True) -> EnvelopeResult:
    """The surface ``cutter`` generates in the blank frame under ``motion``.

    Parameters
    ----------
    cutter : a :class:`~kinegraph.conjugate.cutter.GenericCutter` (one patch per
        profile segment, connected), a :class:`Surface`, or a list of Surfaces.
    motion : a :class:`Motion` (or a dict ``{"cutter": {...}, "blank": {...}}``).
    grid : (n_g, n_t) samples of the grid parameter (spread over a generic cutter's
        segments by length) and of time.
    t_range : (start, end) seconds.
    solve : "v" or "u", the parameter con = 0 is solved for ("v" for a revolved
        cutter, whose v is the angle).
    scan : samples of the solved parameter when scanning for sign changes.
    trim : add the trimming surfaces at start and end (closed cutters only).
    kinds : only these segment kinds of a generic cutter (e.g. ("corner",)).
    progress : called with a short message after each stage.
    """
    from kinegraph.conjugate.curves import PiecewiseMotion

    if isinstance(motion, PiecewiseMotion):
        if len(motion.pieces) == 1:
            ta, tb, motion = motion.pieces[0]
            t_range = (ta, tb)
        else:
            return _solve_pieces(cutter, motion, grid, solve, scan, trim, kinds, slide_tol,
                                 singular_tol, trim_samples, progress, use_disk_cache)
    return _solve_one(cutter, motion, grid, t_range, solve, scan, trim, kinds, slide_tol,
                      singular_tol, trim_samples, progress, use_disk_cache)


def _solve_one(cutter, motion, grid, t_range, solve, scan, trim, kinds, slide_tol,
               singular_tol, trim_samples, progress, use_disk_cache,
               trim_ends=(True, True)) -> EnvelopeResult:
    from kinegraph.conjugate.cutter import GenericCutter

    started = _time.perf_counter()
    if isinstance(motion, dict):
        motion = Motion.of(motion.get("cutter"), motion.get("blank"))
    if not isinstance(motion, Motion):
        raise ConjugateError(f"motion must be a Motion or a dict of cutter/blank parameters, "
                             f"not {type(motion).__name__}")
    if solve not in ("u", "v"):
        raise ConjugateError(f"solve = {solve!r}: the contact condition is solved for 'u' or 'v'")
    ng, nt = _grid_counts(grid)
    t0, t1 = (float(x) for x in t_range)
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise ConjugateError(f"time range [{t0}, {t1}] must be finite with start < end")
    if int(scan) < 4:
        raise ConjugateError(f"scan = {scan}: scan the solved parameter with at least 4 samples")

    connected = isinstance(cutter, GenericCutter)
    if connected:
        if solve != "v":
            raise ConjugateError("a generic cutter is a surface of revolution: its contact "
                                 "condition is solved for v (the angle); use solve = 'v'")
        segs = [s for s in cutter.segments if kinds is None or s.kind in kinds]
        if not segs:
            raise ConjugateError(f"cutter {cutter.name!r} has no segment of kind(s) {kinds}; "
                                 f"it has {[s.kind for s in cutter.segments]}")
        # connected only if the chosen segments are consecutive
        all_kinds = [s.kind for s in cutter.segments]
        pos = [all_kinds.index(s.kind) for s in segs]
        connected = pos == list(range(pos[0], pos[0] + len(pos)))
        surfaces = [s.surface(cutter.name) for s in segs]
        lengths = np.array([s.length for s in segs])
        counts = np.maximum(3, np.round(ng * lengths / lengths.sum()).astype(int))
        grids = [np.linspace(s.u0, s.u1, c) for s, c in zip(segs, counts)]
    else:
        surfaces = [cutter] if isinstance(cutter, Surface) else list(cutter)
        if not surfaces or not all(isinstance(s, Surface) for s in surfaces):
            raise ConjugateError("cutter must be a GenericCutter, a Surface or a list of Surfaces")
        grids = []
        for s in surfaces:
            s.validate()
            lo, hi = s.u_range if solve == "v" else s.v_range
            grids.append(np.linspace(lo, hi, ng))
    times = np.linspace(t0, t1, nt)
    timings = {}

    tick = _time.perf_counter()
    derivations = [derive(s, motion, use_disk=use_disk_cache) for s in surfaces]
    timings["derive"] = _time.perf_counter() - tick
    timings["derive_symbolic"] = sum(d.seconds for d in derivations)
    _check_finite_motion(derivations[0], motion, times)
    if progress:
        progress("derived")

    tick = _time.perf_counter()
    patches = [_solve_patch(d, s, solve, g, times, int(scan), slide_tol)
               for d, s, g in zip(derivations, surfaces, grids)]
    for p in patches:
        if p.solve == "v" and p.periodic:
            d = p.derivation
            twt = _layout(d.twist(p.times))
            recover_close_roots(p, lambda g, v, ti: _con_at(d, "v", g, v, twt, ti))
        _extend_within(p)
    if connected:
        _extend_across(patches)
    for p in patches:
        _evaluate(p, singular_tol)
        _locate_folds(p)
    timings["solve"] = _time.perf_counter() - tick
    if progress:
        progress("solved")

    tick = _time.perf_counter()
    mesh = assemble(patches, nt - 1, trim, connected, trim_samples, trim_ends)
    timings["mesh"] = _time.perf_counter() - tick
    timings["total"] = _time.perf_counter() - started
    if progress:
        progress("meshed")
    return EnvelopeResult(mesh, patches, times, trim, connected, timings, trim_samples,
                          tuple(trim_ends))


def _check_finite_motion(d: Derivation, motion: Motion, times: np.ndarray) -> None:
    """Raise where the motion, its velocity or its acceleration is not finite at a
    time sample (e.g. sqrt(t) at t = 0): the contact condition is undefined there.
    The time parts are the same for every patch, so one derivation suffices."""
    with np.errstate(all="ignore"):
        parts = (("position", d.transform(times)[:, :3, :]), ("velocity", d.twist(times)),
                 ("acceleration", d.twist_rate(times)))
        for what, values in parts:
            bad = ~np.isfinite(values).reshape(len(times), -1).all(axis=1)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                moving = {f"{frame}.{name}": text for frame, params in motion.describe().items()
                          for name, text in params.items() if text != "0"}
                raise ConjugateError(
                    f"the motion's {what} is not finite at t = {times[k]:g} (time sample "
                    f"{k}; motion {moving}); the condition of contact needs a motion that is "
                    "twice differentiable over the whole time range: move the time range off "
                    "that instant or use a smooth expression")


def _grid_counts(grid) -> tuple[int, int]:
    """(n_g, n_t) from ``grid``, checked: two integers, each at least 2."""
    try:
        ng, nt = (int(x) for x in grid)
    except (TypeError, ValueError):
        raise ConjugateError(f"grid {grid!r} must be two integers (samples of the surface "
                             "parameter and of time)") from None
    if ng < 2 or nt < 2:
        raise ConjugateError(f"grid ({ng}, {nt}) is empty or too small: the envelope needs at "
                             "least 2 samples of the surface parameter and 2 of time")
    return ng, nt


def _solve_pieces(cutter, motion, grid, solve, scan, trim, kinds, slide_tol, singular_tol,
                  trim_samples, progress, use_disk_cache) -> "CompositeEnvelopeResult":
    """A piecewise motion: each smooth piece solved on its own time samples (in
    proportion to its duration), trimmed only at the very start and end."""
    ng, nt = _grid_counts(grid)
    t0, t1 = motion.t_range
    parts = []
    n = len(motion.pieces)
    for k, (ta, tb, m) in enumerate(motion.pieces):
        nt_k = max(3, int(round(nt * (tb - ta) / (t1 - t0))) + 1)
        parts.append(_solve_one(cutter, m, (ng, nt_k), (ta, tb), solve, scan, trim, kinds,
                                slide_tol, singular_tol, trim_samples, None, use_disk_cache,
                                (k == 0, k == n - 1)))
    if progress:
        for stage in ("derived", "solved", "meshed"):
            progress(stage)
    return CompositeEnvelopeResult.join(parts)


class CompositeEnvelopeResult(EnvelopeResult):
    """The solution of a piecewise motion: one :class:`EnvelopeResult` per smooth
    piece (``parts``), their meshes joined along the shared instants."""

    parts: list

    @classmethod
    def join(cls, parts: list[EnvelopeResult]) -> "CompositeEnvelopeResult":
        mesh = _join_meshes([p.mesh for p in parts])
        timings = {}
        for p in parts:
            for k, v in p.timings.items():
                timings[k] = timings.get(k, 0.0) + v
        times = np.concatenate([parts[0].times] + [p.times[1:] for p in parts[1:]])
        out = cls(mesh, [pt for p in parts for pt in p.patches], times, parts[0].trim,
                  parts[0].connected, timings, parts[0].trim_samples, (True, True))
        out.parts = parts
        return out

    def partial_mesh(self, fraction: float) -> Mesh:
        t = self.times[0] + float(np.clip(fraction, 0.0, 1.0)) * (self.times[-1] - self.times[0])
        meshes = []
        for k, part in enumerate(self.parts):
            a, b = float(part.times[0]), float(part.times[-1])
            if t >= b and k < len(self.parts) - 1:
                meshes.append(part.mesh)
                continue
            meshes.append(part.partial_mesh((t - a) / (b - a)))
            break
        return _join_meshes(meshes)

    def transform(self, time: float) -> np.ndarray:
        for part in self.parts:
            if time <= part.times[-1]:
                return part.transform(time)
        return self.parts[-1].transform(time)


def _join_meshes(meshes: list[Mesh]) -> Mesh:
    """Meshes that meet along open rims, merged and welded there."""
    from kinegraph.geometry.mesh import merge

    meshes = [m for m in meshes if m.triangle_count]
    if not meshes:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.int64), name="generated surface")
    if len(meshes) == 1:
        return meshes[0]
    joined = merge(meshes, name="generated surface")
    edges, counts = joined.edges_unique_counts
    rim = np.unique(edges[counts == 1])
    size = float(np.linalg.norm(joined.extents)) or 1.0
    mapping = meshing.weld_subset(np.asarray(joined.vertices), rim, 1e-8 * size)
    (pts, tris, fc), _ = meshing.compact(np.asarray(joined.vertices), mapping[joined.triangles],
                                         np.zeros((joined.vertex_count, 3)))
    keep = _kept_faces(joined.triangles, mapping)
    colors = None if joined.face_colors is None else np.asarray(joined.face_colors)[keep]
    return Mesh(pts, tris, face_colors=colors, name="generated surface")


def _kept_faces(triangles: np.ndarray, mapping: np.ndarray) -> np.ndarray:
    t = mapping[triangles]
    return (t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 2] != t[:, 0])


def _apply(mats: np.ndarray, ti: np.ndarray, vec: np.ndarray, affine: bool = False) -> np.ndarray:
    """out[i, n] = Σ_j mats[i, j, ti[n]] · vec[j, n] (+ mats[i, 3, ti[n]] if affine).

    ``mats`` holds one small matrix per time sample, laid out (rows, cols, n_t) so
    that gathering an entry for every point is a contiguous 1-D take — far faster
    than gathering (n, 3, 4) blocks and a batched einsum."""
    rows = mats.shape[0]
    out = np.empty((rows, vec.shape[1]))
    for i in range(rows):
        acc = mats[i, 0].take(ti) * vec[0]
        for j in range(1, 3):
            acc += mats[i, j].take(ti) * vec[j]
        if affine:
            acc += mats[i, 3].take(ti)
        out[i] = acc
    return out


def _layout(mats: np.ndarray) -> np.ndarray:
    """(n_t, r, c) → contiguous (r, c, n_t) for :func:`_apply`."""
    return np.ascontiguousarray(np.moveaxis(mats, 0, -1))


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Column-wise dot product of two (3, n) arrays."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


# ------------------------------------------------------------------- scanning
def _solve_patch(d: Derivation, surface: Surface, solve: str, grid: np.ndarray,
                 times: np.ndarray, scan: int, slide_tol: float) -> PatchSolution:
    s0, s1 = surface.v_range if solve == "v" else surface.u_range
    periodic = solve == "v" and surface.periodic_v
    ss = s0 + (s1 - s0) * np.arange(scan) / scan if periodic else np.linspace(s0, s1, scan + 1)
    ns, ng, nt = len(ss), len(grid), len(times)
    G, S = np.meshgrid(grid, ss, indexing="ij")
    uu, vv = (G, S) if solve == "v" else (S, G)
    sf = d.surface(uu, vv, ("r1", "n1"))
    r1h = np.concatenate([sf["r1"], np.ones((1, ng, ns))])
    n1 = sf["n1"]
    # con = Σ n1_i W_ij r1h_j: a (g·s, 12) × (12, t) product; |v2|² likewise with WᵀW.
    k_con = np.einsum("igs,jgs->gsij", n1, r1h).reshape(ng * ns, 12)
    k_vel = np.einsum("igs,jgs->gsij", r1h, r1h).reshape(ng * ns, 16)
    n_len2 = np.einsum("igs,igs->gs", n1, n1)                   # |n1|², (g, s)
    tw = d.twist(times)                                         # (t, 3, 4)
    wtw = np.einsum("tki,tkj->tij", tw, tw).reshape(nt, 16)
    w12 = tw.reshape(nt, 12)

    sliding = np.zeros((ng, nt), bool)
    count = np.zeros((ng, nt), np.int64)
    br = {k: [] for k in ("g", "t", "k", "rise", "fa", "fb")}
    chunk = max(1, _SCAN_CHUNK // max(ng * ns, 1))
    for c0 in range(0, nt, chunk):
        c1 = min(nt, c0 + chunk)
        con = (k_con @ w12[c0:c1].T).reshape(ng, ns, c1 - c0).transpose(0, 2, 1)
        vel2 = (k_vel @ wtw[c0:c1].T).reshape(ng, ns, c1 - c0)
        scale = np.sqrt(np.maximum((n_len2[:, :, None] * vel2).max(axis=1), 0.0))  # (g, tc)
        slide = np.abs(con).max(axis=2) <= slide_tol * scale
        slide |= scale <= 0.0                                   # no relative motion at all
        sliding[:, c0:c1] = slide
        pos = con >= 0.0
        if periodic:
            # the pair (last sample, first sample) closes the circle
            change = np.concatenate([pos[..., :-1] != pos[..., 1:],
                                     pos[..., -1:] != pos[..., :1]], axis=2)
        else:
            change = pos[..., :-1] != pos[..., 1:]
        change &= ~slide[:, :, None]
        gi, ti, ki = np.nonzero(change)
        count[:, c0:c1] = change.sum(axis=2)
        br["g"].append(gi)
        br["t"].append(ti + c0)
        br["k"].append(ki)
        br["rise"].append(~pos[gi, ti, ki])
        br["fa"].append(con[gi, ti, ki])
        br["fb"].append(con[gi, ti, (ki + 1) % ns])
    gi, ti, ki, rise, fa, fb = (np.concatenate(br[k]) for k in ("g", "t", "k", "rise", "fa", "fb"))
    step = (s1 - s0) / scan
    a = s0 + ki * step
    b = a + step
    roots_flat, iters = _illinois(d, solve, grid[gi], ti, a, b, fa, fb, _layout(tw),
                                  xtol=1e-13 * max(1.0, abs(s1 - s0)))
    if periodic:
        roots_flat = s0 + np.mod(roots_flat - s0, s1 - s0)

    # rank of each root among the roots of the same (g, t) and slope sign
    sign = np.where(rise, 0, 1)
    order = np.lexsort((ki, sign, ti, gi))
    key = (gi[order] * nt + ti[order]) * 2 + sign[order]
    first = np.r_[0, np.flatnonzero(np.diff(key)) + 1]
    rank_sorted = np.arange(len(order)) - np.repeat(first, np.diff(np.r_[first, len(order)]))
    rank = np.empty_like(rank_sorted)
    rank[order] = rank_sorted
    kmax = int(rank.max()) + 1 if len(rank) else 1
    labels = [f"+{r}" for r in range(kmax)] + [f"-{r}" for r in range(kmax)]
    roots = np.full((ng, nt, 2 * kmax), np.nan)
    roots[gi, ti, sign * kmax + rank] = roots_flat
    return PatchSolution(surface, d, solve, grid, times, labels, roots, count, sliding,
                         iterations=iters)


def _con_at(d: Derivation, solve: str, g, s, twt, ti) -> np.ndarray:
    uu, vv = (g, s) if solve == "v" else (s, g)
    sf = d.surface(uu, vv, ("r1", "n1"))
    return _dot(sf["n1"], _apply(twt, ti, sf["r1"], affine=True))


def _illinois(d, solve, g, ti, a, b, fa, fb, twt, xtol, max_iter: int = 100):
    """Refine every bracket of con at once (vectorized Illinois regula falsi)."""
    return regula_falsi(lambda idx, x: _con_at(d, solve, g[idx], x, twt, ti[idx]),
                        a, b, fa, fb, xtol, max_iter)


# --------------------------------------------------------- sliding extension
def _fill_nearest(values: np.ndarray, donor: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Copy into ``target`` (g, t) points the value of the nearest ``donor`` point
    along g at the same t."""
    ng = values.shape[0]
    idx = np.arange(ng)[:, None]
    fwd = np.maximum.accumulate(np.where(donor, idx, -1), axis=0)
    bwd = np.minimum.accumulate(np.where(donor, idx, ng)[::-1], axis=0)[::-1]
    dist_f = np.where(fwd >= 0, idx - fwd, ng + 1)
    dist_b = np.where(bwd < ng, bwd - idx, ng + 1)
    src = np.where(dist_f <= dist_b, fwd, bwd)
    ok = target & (np.minimum(dist_f, dist_b) <= ng)
    out = values.copy()
    cols = np.broadcast_to(np.arange(values.shape[1]), values.shape)
    out[ok] = values[src[ok], cols[ok]]
    return out


def _extend_within(p: PatchSolution) -> None:
    """Sliding circles take the contact angle of the nearest circle that is not
    sliding: the limit of the contact curve, which keeps the sheet continuous."""
    p.extended = np.zeros(p.roots.shape, bool)
    if not p.sliding.any():
        return
    for k in range(len(p.labels)):
        r = p.roots[:, :, k]
        donor = np.isfinite(r) & ~p.sliding
        filled = _fill_nearest(r, donor, p.sliding)
        p.extended[:, :, k] = p.sliding & np.isfinite(filled)
        p.roots[:, :, k] = np.where(p.sliding, filled, r)


def _extend_across(patches: list[PatchSolution]) -> None:
    """A patch sliding over a whole time column (a flat bottom or top translated
    in its plane) takes the contact angles at its shared edge with the neighbour."""
    for _ in range(len(patches)):
        changed = False
        for i, p in enumerate(patches):
            need = p.sliding.all(axis=0)                          # (t,)
            if not need.any():
                continue
            for j, row in ((i - 1, -1), (i + 1, 0)):
                if not 0 <= j < len(patches):
                    continue
                q = patches[j]
                for k, lab in enumerate(p.labels):
                    kq = q.label_index(lab)
                    if kq is None:
                        continue
                    src = q.roots[row, :, kq]
                    cols = need & np.isfinite(src) & ~np.isfinite(p.roots[:, :, k]).any(axis=0)
                    if cols.any():
                        p.roots[:, cols, k] = src[cols]
                        p.extended[:, cols, k] = True
                        changed = True
        if not changed:
            break


# ------------------------------------------------------------------ evaluation
def _evaluate(p: PatchSolution, singular_tol: float) -> None:
    ng, nt, nl = p.roots.shape
    p.points = np.full((ng, nt, nl, 3), np.nan)
    p.normals = np.full((ng, nt, nl, 3), np.nan)
    p.residual = np.full((ng, nt, nl), np.nan)
    p.singular = np.zeros((ng, nt, nl), bool)
    gi, ti, li = np.nonzero(np.isfinite(p.roots))
    if len(gi) == 0:
        return
    d = p.derivation
    uu, vv = p.uv(p.grid[gi], p.roots[gi, ti, li])
    sf = d.surface(uu, vv)
    tw = _layout(d.twist(p.times))
    twd = _layout(d.twist_rate(p.times))
    m21 = _layout(d.transform(p.times)[:, :3, :])
    r1, n1 = sf["r1"], sf["n1"]

    vel = _apply(tw, ti, r1, affine=True)                       # v2 in the cutter frame
    con = _dot(n1, vel)
    n_len = np.sqrt(_dot(n1, n1))
    v_len = np.sqrt(_dot(vel, vel))
    denom = n_len * v_len
    residual = np.where(denom > 0, np.abs(con) / np.where(denom > 0, denom, 1.0), 0.0)
    r2 = _apply(m21, ti, r1, affine=True)
    n2 = _apply(m21, ti, n1) / np.where(n_len > 0, n_len, 1.0)

    # Tangents of the generated surface by the implicit function theorem:
    # s*(g, t) solves con = 0, so ds/dg = −con_g/con_s and ds/dt = −con_t/con_s.
    if p.solve == "v":
        r_s, r_g, n_s, n_g = sf["r1_v"], sf["r1_u"], sf["n1_v"], sf["n1_u"]
    else:
        r_s, r_g, n_s, n_g = sf["r1_u"], sf["r1_v"], sf["n1_u"], sf["n1_v"]
    con_s = _dot(n_s, vel) + _dot(n1, _apply(tw, ti, r_s))
    con_g = _dot(n_g, vel) + _dot(n1, _apply(tw, ti, r_g))
    con_t = _dot(n1, _apply(twd, ti, r1, affine=True))
    with np.errstate(divide="ignore", invalid="ignore"):
        ds_dg = -con_g / con_s
        ds_dt = -con_t / con_s
    t_g = r_g + r_s * ds_dg
    t_t = vel + r_s * ds_dt
    cross = np.stack([t_g[1] * t_t[2] - t_g[2] * t_t[1], t_g[2] * t_t[0] - t_g[0] * t_t[2],
                      t_g[0] * t_t[1] - t_g[1] * t_t[0]])
    jac = np.sqrt(_dot(cross, cross))
    orient = _dot(cross, n1)
    ext = p.extended[gi, ti, li]
    live = ~ext & np.isfinite(jac)
    ref = 0.0
    if live.any():
        ref = float(np.median(np.sqrt(_dot(t_g[:, live], t_g[:, live])))
                    * np.median(np.sqrt(_dot(t_t[:, live], t_t[:, live]))))
    sing = ~ext & (~np.isfinite(jac) | (jac <= singular_tol * ref))

    p.points[gi, ti, li] = r2.T
    p.normals[gi, ti, li] = n2.T
    p.residual[gi, ti, li] = residual
    p.singular[gi, ti, li] = sing
    # A flip of the surface's orientation between grid neighbours means a singular
    # curve (a cusp, an edge of regression) runs between them: flag both sides.
    osign = np.zeros((ng, nt, nl), np.int8)
    osign[gi, ti, li] = np.where(live & ~sing, np.sign(orient), 0).astype(np.int8)
    for axis in (0, 1):
        a = np.take(osign, range(0, osign.shape[axis] - 1), axis=axis)
        b = np.take(osign, range(1, osign.shape[axis]), axis=axis)
        flip = (a * b) < 0
        if flip.any():
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis] = slice(0, osign.shape[axis] - 1)
            hi[axis] = slice(1, osign.shape[axis])
            p.singular[tuple(lo)] |= flip
            p.singular[tuple(hi)] |= flip


def _locate_folds(p: PatchSolution) -> None:
    """Fold points (where the two roots merge) with their position and normal."""
    p.folds = None
    if p.solve != "v":
        return
    d = p.derivation
    twt = _layout(d.twist(p.times))
    folds = find_folds(p, lambda g, v, ti: _con_at(d, "v", g, v, twt, ti))
    if folds is None:
        return
    sf = d.surface(folds["g"], folds["v"], ("r1", "n1"))
    m21 = _layout(d.transform(p.times)[:, :3, :])
    ti = folds["col"]
    folds["point"] = _apply(m21, ti, sf["r1"], affine=True).T
    n2 = _apply(m21, ti, sf["n1"])
    folds["normal"] = (n2 / np.maximum(np.sqrt(_dot(n2, n2)), 1e-300)).T
    p.folds = folds


# ---------------------------------------------------------------------- meshing
class _Builder:
    def __init__(self):
        self.points, self.normals, self.tris, self.kinds, self.candidates = [], [], [], [], []
        self.blocks = []
        self.count = 0

    def add_points(self, pts, nrm) -> np.ndarray:
        ids = np.arange(self.count, self.count + len(pts))
        self.points.append(pts)
        self.normals.append(nrm)
        self.count += len(pts)
        return ids

    def add_tris(self, tris, kind: int, loose: bool = False):
        """A block of consistently wound triangles (oriented together by a vote),
        or ``loose`` ones (each oriented by itself)."""
        if len(tris):
            self.tris.append(tris)
            self.kinds.append(np.full(len(tris), kind, np.int8))
            self.blocks.append(loose)


def _grid_ids(builder: _Builder, pts: np.ndarray, nrm: np.ndarray, valid: np.ndarray):
    ids = np.full(valid.shape, -1, np.int64)
    ids[valid] = builder.add_points(pts[valid], nrm[valid])
    return ids


class _Group:
    """Consecutive patches of one connected cutter seen as one grid along g (their
    shared junction circles appear twice and weld), so that fold curves and
    trimming surfaces cross from patch to patch."""

    def __init__(self, patches: list[PatchSolution], last: int):
        self.patches = patches
        self.offsets = np.cumsum([0] + [len(p.grid) for p in patches])
        self.grid = np.concatenate([p.grid for p in patches])
        cut = slice(0, last + 1)
        self.roots = np.concatenate([p.roots[:, cut] for p in patches])
        self.count = np.concatenate([p.count[:, cut] for p in patches])
        self.sliding = np.concatenate([p.sliding[:, cut] for p in patches])
        self.period = patches[0].surface.v_range[1] - patches[0].surface.v_range[0]
        self.folds = None
        parts = []
        for k, p in enumerate(patches):
            f = _folds_until(p, last)
            if f is not None:
                f = dict(f)
                f["row"] = f["row"] + self.offsets[k]
                parts.append(f)
        if parts:
            self.folds = {key: np.concatenate([f[key] for f in parts]) for key in parts[0]}
        # Is the first / last row a pole, where the two sheets meet in one point?
        self.pole_low = self.pole_high = None
        if len(patches[0].labels) == 2 and len(patches[-1].labels) == 2:
            lo, hi = patches[0].points[0, cut], patches[-1].points[-1, cut]
            size = max(float(np.nanmax(np.abs(lo))) if np.isfinite(lo).any() else 0.0,
                       float(np.nanmax(np.abs(hi))) if np.isfinite(hi).any() else 0.0, 1e-300)
            with np.errstate(invalid="ignore"):
                self.pole_low = np.linalg.norm(lo[:, 0] - lo[:, 1], axis=1) <= 1e-9 * size
                self.pole_high = np.linalg.norm(hi[:, 0] - hi[:, 1], axis=1) <= 1e-9 * size

    def patch_of(self, rows: np.ndarray) -> np.ndarray:
        return np.searchsorted(self.offsets, rows, side="right") - 1

    def cutter_points(self, rows: np.ndarray, g: np.ndarray, v: np.ndarray, col: int):
        """Points and normals of the cutter at (g, v) at time sample ``col``."""
        r2 = np.empty((len(rows), 3))
        n2 = np.empty((len(rows), 3))
        which = self.patch_of(rows)
        for k, p in enumerate(self.patches):
            m = which == k
            if not m.any():
                continue
            d = p.derivation
            sf = d.surface(*p.uv(g[m], v[m]), ("r1", "n1"))
            mat = d.transform(p.times[col])
            r2[m] = (mat[:3, :3] @ sf["r1"]).T + mat[:3, 3]
            n2[m] = (mat[:3, :3] @ sf["n1"]).T
        return r2, n2


def assemble(patches: list[PatchSolution], last: int, trim: bool, connected: bool,
             trim_samples: int = 16, trim_ends=(True, True)) -> Mesh:
    """The mesh of the surface generated over time samples 0..``last``: sheets
    (closed along fold curves), trimming surfaces at sample 0 and at ``last``, seams
    at sharp profile corners; boundary vertices welded; triangles facing out of
    the cut."""
    bld = _Builder()
    sheet_ids = []
    for p in patches:
        ids_p = []
        for k in range(len(p.labels)):
            pts = p.points[:, : last + 1, k]
            valid = np.isfinite(pts).all(axis=2) & ~p.singular[:, : last + 1, k]
            ids = _grid_ids(bld, pts, p.normals[:, : last + 1, k], valid)
            bld.candidates += [ids[0], ids[-1], ids[:, 0], ids[:, -1]]
            ids_p.append(ids)
        sheet_ids.append(ids_p)

    two_sheet = [p.periodic and p.labels == ["+0", "-0"] for p in patches]
    if connected and all(two_sheet):
        groups = [list(range(len(patches)))]
    else:
        groups = [[i] for i in range(len(patches))]
    for members in groups:
        group = _Group([patches[i] for i in members], last)
        usable = all(two_sheet[i] for i in members)
        fold_ids = None
        if usable and group.folds is not None:
            fold_ids = bld.add_points(group.folds["point"], group.folds["normal"])
            bld.candidates.append(fold_ids)
        comb = None
        if usable:
            comb = [np.concatenate([sheet_ids[i][k] for i in members]) for k in range(2)]
        for i in members:
            for ids in sheet_ids[i]:
                if last >= 1:
                    bld.add_tris(grid_triangles(ids, paired=False), 0)
        if comb is not None and fold_ids is not None and last >= 1:
            # the two sheets end on the fold curve, where they meet each other
            for k in range(2):
                bld.add_tris(zip_folds(comb[k], group.folds, fold_ids, last,
                                       group.pole_low, group.pole_high), 0)
            caps = _fold_birth_caps(group, comb, fold_ids, last)
            if len(caps):
                bld.add_tris(caps, 0, loose=True)
        if trim and comb is not None:
            for col, at_end, wanted in ((0, False, trim_ends[0]), (last, True, trim_ends[1])):
                if wanted:
                    _add_trim(bld, group, comb, col, at_end, trim_samples, fold_ids)
    if connected:
        for p, q, ip, iq in zip(patches[:-1], patches[1:], sheet_ids[:-1], sheet_ids[1:]):
            _add_seams(bld, p, q, ip, iq, last, _half(trim_samples))

    if not bld.tris:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.int64), name="generated surface")
    pts = np.concatenate(bld.points)
    nrm = np.concatenate(bld.normals)
    # A block (one sheet, trim or seam grid) winds consistently; flip those whose
    # winding disagrees with the known outward normals (a vote, robust to slivers).
    tris = np.concatenate([meshing.orient_by_normals(pts, t, nrm) if loose else
                           meshing.orient_block(pts, t, nrm)
                           for t, loose in zip(bld.tris, bld.blocks)])
    kinds = np.concatenate(bld.kinds)
    size = float(np.linalg.norm(np.ptp(pts, axis=0))) or 1.0
    cand = np.concatenate([np.ravel(c) for c in bld.candidates])
    mapping = meshing.weld_subset(pts, cand[cand >= 0], 1e-8 * size)
    tris = mapping[tris]
    (pts, tris, nrm), keep = meshing.compact(pts, tris, nrm)
    kinds = kinds[keep]
    colors = np.where(kinds[:, None] == 1, TRIM_COLOR, ENVELOPE_COLOR)
    return Mesh(pts, tris, face_colors=colors, name="generated surface")


def _fold_birth_caps(group: _Group, comb, fold_ids, last: int) -> np.ndarray:
    """A fold curve that emerges from a sharp corner of the profile starts on the
    corner circle: close the first cell with the triangle (A, B, fold point)."""
    f = group.folds
    first_rows = set(int(o) for o in group.offsets[1:-1])
    last_rows = set(int(o) - 1 for o in group.offsets[1:-1])
    have = {(int(c), bool(tp)) for c, tp in zip(f["col"], f["top"])}
    caps = []
    for k in range(len(f["col"])):
        j, top, row = int(f["col"][k]), bool(f["top"][k]), int(f["row"][k])
        edge_row = row if top else row + 1
        if edge_row not in (first_rows if top else last_rows):
            continue
        for nb in (j - 1, j + 1):
            if 0 <= nb <= last and (nb, top) not in have:
                a, b = comb[0][edge_row, j], comb[1][edge_row, j]
                if a >= 0 and b >= 0:
                    caps.append((a, b, int(fold_ids[k])))
                break
    return np.array(caps, np.int64).reshape(-1, 3)


def _folds_until(p: PatchSolution, last: int) -> dict | None:
    if p.folds is None:
        return None
    keep = p.folds["col"] <= last
    if not keep.any():
        return None
    return {k: v[keep] for k, v in p.folds.items()}


def _half(samples: int) -> int:
    """Steps of each half of a seam row: half a trim arc's, so that seam rows and
    trim rows sample the same angles and weld."""
    return max(int(samples) // 2, 1)


def _add_trim(bld, group: _Group, comb, col, at_end, samples, fold_ids=None):
    """Part of the cutter between the two contact curves at one instant: the half
    facing along the motion at the end (con > 0), away from it at the start.

    Circles without contact that face wholly along the motion (end) or away from
    it (start) belong to the trim entirely; fold points close it between the two
    kinds of rows. Every row has 2m+1 samples: an arc row fills the first m+1
    (the rest repeat its end, and vanish), a whole circle spends m+1 on the arc
    its neighbour covers and m on the rest, which a sharp corner's seam covers."""
    period = group.period
    ng = len(group.grid)
    m = 2 * _half(samples)
    va, vb = group.roots[:, col, 0], group.roots[:, col, 1]
    ia, ib = comb[0][:, col], comb[1][:, col]
    ok = (ia >= 0) & (ib >= 0)
    gap = np.mod(vb - va, period)                   # con > 0 from va up to vb
    if at_end:
        start, sweep, first, last_ids = va, gap, ia, ib
    else:
        start, sweep, first, last_ids = vb, period - gap, ib, ia
    want = 1.0 if at_end else -1.0
    folds = group.folds
    fold_at: dict[int, int] = {}
    if folds is not None:
        for k in np.flatnonzero(folds["col"] == col):
            fold_at[int(folds["row"][k])] = int(k)
    # Rootless circles wholly on this trim's side (sign of con there).
    cand = np.flatnonzero(~ok & (group.count[:, col] == 0) & ~group.sliding[:, col])
    full = np.zeros(ng, bool)
    if len(cand):
        sign = np.zeros(ng)
        for k, pch in enumerate(group.patches):
            sel = cand[(cand >= group.offsets[k]) & (cand < group.offsets[k + 1])]
            if len(sel):
                twt = _layout(pch.derivation.twist(pch.times[col:col + 1]))
                sign[sel] = np.sign(_con_at(pch.derivation, "v", group.grid[sel],
                                            np.zeros(len(sel)), twt, np.zeros(len(sel), int)))
        full[cand] = sign[cand] == want
    # The split of a whole circle follows its nearest anchor in g: beyond a fold it
    # is the whole turn from the fold angle (the arcs there grow to a full turn);
    # across a sharp corner it is the arc of the circle's twin row.
    anchor_pos = [float(i) for i in np.flatnonzero(ok)]
    anchor_split = [(start[i], sweep[i]) for i in np.flatnonzero(ok)]
    for row, k in fold_at.items():
        anchor_pos.append(row + 0.5)
        anchor_split.append((folds["v"][k], period))
    split0 = np.zeros(ng)
    split1 = np.zeros(ng)
    if anchor_pos:
        pos = np.array(anchor_pos)
        nearest = np.abs(np.arange(ng)[:, None] - pos[None, :]).argmin(axis=1)
        split0 = np.array([anchor_split[j][0] for j in nearest])
        split1 = np.array([anchor_split[j][1] for j in nearest])
    junction = set(int(o) for o in group.offsets[1:-1])   # first rows of later patches

    frac = np.arange(m + 1) / m
    rows: list = []   # (owner row, g, angles (2m+1,) or None, fixed ids (2m+1,) or None)
    for i in range(ng):
        if i in junction and rows and rows[-1] is not None:
            prev_kind = rows[-1][4]
            kind = "arc" if ok[i] else "full" if full[i] else None
            if kind != prev_kind:
                rows.append(None)        # the same circle twice: never bridge two kinds
        if ok[i]:
            ang = np.concatenate([start[i] + sweep[i] * frac, np.full(m, start[i] + sweep[i])])
            fixed = np.full(2 * m + 1, -1, np.int64)
            fixed[0], fixed[m:] = first[i], last_ids[i]
            rows.append((i, group.grid[i], ang, fixed, "arc"))
        elif full[i]:
            a0, sw = split0[i], split1[i]
            ang = np.concatenate([a0 + sw * frac, a0 + sw + (period - sw) * frac[1:]])
            rows.append((i, group.grid[i], ang, np.full(2 * m + 1, -1, np.int64), "full"))
        else:
            rows.append(None)
        k = fold_at.get(i)
        if k is not None and fold_ids is not None:
            fid = int(fold_ids[k])
            owner = i if folds["top"][k] else i + 1
            if folds["sign"][k] == want:
                # a whole turn from the fold point back to it, then nothing
                v0 = folds["v"][k]
                ang = np.concatenate([v0 + period * frac, np.full(m, v0 + period)])
                fixed = np.full(2 * m + 1, -1, np.int64)
                fixed[0], fixed[m:] = fid, fid
            else:
                ang = np.full(2 * m + 1, folds["v"][k])
                fixed = np.full(2 * m + 1, fid, np.int64)
            rows.append((owner, folds["g"][k], ang, fixed, "fold"))
    if not any(r is not None for r in rows):
        return
    ids = np.full((len(rows), 2 * m + 1), -1, np.int64)
    new_rows, new_g, new_v, where_r, where_c = [], [], [], [], []
    for r, row in enumerate(rows):
        if row is None:
            continue
        owner, g, ang, fixed, _ = row
        ids[r] = fixed
        cols = np.flatnonzero(fixed < 0)
        if len(cols):
            new_rows.append(np.full(len(cols), owner))
            new_g.append(np.full(len(cols), g))
            new_v.append(ang[cols])
            where_r.append(np.full(len(cols), r))
            where_c.append(cols)
    if new_g:
        r2, n2 = group.cutter_points(np.concatenate(new_rows), np.concatenate(new_g),
                                     np.concatenate(new_v), col)
        ids[np.concatenate(where_r), np.concatenate(where_c)] = bld.add_points(r2, n2)
    bld.add_tris(grid_triangles(ids, paired=False), 1)
    bld.candidates.append(ids)


def _add_seams(bld, p: PatchSolution, q: PatchSolution, ip, iq, last, samples: int = 8):
    """Bridge a sharp corner between consecutive profile segments.

    The corner's circle touches wherever some normal between the two segments'
    normals is perpendicular to the velocity. Where both segments have contact
    angles, that is the two arcs joining them (A to A, B to B); where one segment
    has none (its circle faces wholly along or against the motion), it is the arc
    between the other segment's two contact angles on the side where its own
    con has the opposite sign. Each instant gives one row of two half-strips."""
    if not (p.periodic and q.periodic and p.labels == ["+0", "-0"] == q.labels):
        return
    period = p.surface.v_range[1] - p.surface.v_range[0]
    cols = np.arange(last + 1)
    pa, pb = p.roots[-1, cols, 0], p.roots[-1, cols, 1]
    qa, qb = q.roots[0, cols, 0], q.roots[0, cols, 1]
    ipa, ipb = ip[0][-1, cols], ip[1][-1, cols]
    iqa, iqb = iq[0][0, cols], iq[1][0, cols]
    p_ok, q_ok = (ipa >= 0) & (ipb >= 0), (iqa >= 0) & (iqb >= 0)

    def side(r: PatchSolution, row: int) -> np.ndarray:
        """Sign of con on a contact-free edge circle (0 where it has contact)."""
        none = (r.count[row, cols] == 0) & ~r.sliding[row, cols] & \
            ~np.isfinite(r.roots[row, cols]).any(axis=1)
        sign = np.zeros(len(cols))
        if none.any():
            twt = _layout(r.derivation.twist(r.times))
            j = cols[none]
            sign[none] = np.sign(_con_at(r.derivation, "v", np.full(len(j), r.grid[row]),
                                         np.zeros(len(j)), twt, j))
        return sign

    sp_, sq = side(p, -1), side(q, 0)
    both = p_ok & q_ok
    q_none = p_ok & (sq != 0)
    p_none = q_ok & (sp_ != 0)
    wrap = lambda x: np.mod(x + period / 2, period) - period / 2  # noqa: E731
    if not (q_none.any() or p_none.any()):
        if not both.any() or max(np.abs(wrap(qa - pa)[both]).max(),
                                 np.abs(wrap(qb - pb)[both]).max()) <= 1e-9:
            return                                  # tangent corner: welding joins them

    def arc(va, vb, positive):
        """Start and signed length of the arc from va to vb on con's positive
        (va → vb increasing) or negative side."""
        gap = np.mod(vb - va, period)
        return va, np.where(positive, gap, gap - period)

    # half-strip 1 runs from x0 to x1, half-strip 2 from y0 to y1 (angles)
    x0 = np.full(len(cols), np.nan)
    x1, y0, y1 = x0.copy(), x0.copy(), x0.copy()
    x0[both], x1[both], y0[both], y1[both] = pa[both], pa[both] + wrap(qa - pa)[both], \
        qb[both], qb[both] + wrap(pb - qb)[both]
    m_q = q_none & ~both
    st, ln = arc(pa, pb, sq < 0)
    mid = st + ln / 2
    x0[m_q], x1[m_q], y0[m_q], y1[m_q] = pa[m_q], mid[m_q], mid[m_q], (st + ln)[m_q]
    m_p = p_none & ~both & ~m_q
    st, ln = arc(qa, qb, sp_ < 0)
    mid = st + ln / 2
    x0[m_p], x1[m_p], y0[m_p], y1[m_p] = mid[m_p], qa[m_p], (st + ln)[m_p], mid[m_p]
    row_ok = np.isfinite(x0)
    if not row_ok.any():
        return
    n = int(samples)
    frac = np.arange(n + 1) / n
    strips = []
    for a0, a1, first, last_id in ((x0, x1, np.where(m_p, -2, ipa), np.where(m_q, -2, iqa)),
                                   (y0, y1, np.where(m_q, -2, iqb), np.where(m_p, -2, ipb))):
        vv = a0[:, None] + (a1 - a0)[:, None] * frac[None, :]          # (t, n+1)
        ids = np.full(vv.shape, -1, np.int64)
        need = row_ok[:, None] & np.ones_like(vv, bool)
        # ends that are sheet vertices reuse them; the rest are new points
        ends = np.stack([first, last_id], 1)
        use_end = ends >= 0
        need[:, 0] &= ~use_end[:, 0]
        need[:, -1] &= ~use_end[:, 1]
        tt = np.broadcast_to(cols[:, None], vv.shape)[need]
        sel_v = vv[need]
        d = p.derivation
        sf = d.surface(*p.uv(np.full(len(sel_v), p.grid[-1]), sel_v), ("r1", "n1"))
        nq = q.derivation.surface(*q.uv(np.full(len(sel_v), q.grid[0]), sel_v), ("n1",))["n1"]
        nsum = sf["n1"] / np.maximum(np.linalg.norm(sf["n1"], axis=0), 1e-300) + \
            nq / np.maximum(np.linalg.norm(nq, axis=0), 1e-300)
        mats = _layout(d.transform(p.times)[:, :3, :])
        r2 = _apply(mats, tt, sf["r1"], affine=True).T
        n2 = _apply(mats, tt, nsum).T
        ids[need] = bld.add_points(r2, n2)
        ids[:, 0] = np.where(row_ok & use_end[:, 0], first, ids[:, 0])
        ids[:, -1] = np.where(row_ok & use_end[:, 1], last_id, ids[:, -1])
        bld.add_tris(grid_triangles(ids, paired=False), 0)
        bld.candidates.append(ids)
        strips.append(ids)
    # Where the kind of row changes, the gap between the half-strips (which the
    # other segment's sheets fill while it has contact) closes with one triangle.
    s1, s2 = strips
    extra = []
    for j in range(last):
        if both[j] and (m_q[j + 1] or m_p[j + 1]):
            extra.append((s1[j, -1] if m_q[j + 1] else s1[j, 0], s2[j, 0] if m_q[j + 1] else
                          s2[j, -1], s1[j + 1, -1] if m_q[j + 1] else s1[j + 1, 0]))
        elif both[j + 1] and (m_q[j] or m_p[j]):
            extra.append((s1[j + 1, -1] if m_q[j] else s1[j + 1, 0], s2[j + 1, 0] if m_q[j]
                          else s2[j + 1, -1], s1[j, -1] if m_q[j] else s1[j, 0]))
    extra = [t for t in extra if min(t) >= 0]
    if extra:
        bld.add_tris(np.array(extra, np.int64), 0, loose=True)
