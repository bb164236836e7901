"""Cam case studies (docs/algorithms.md#cam-case-studies): cams generated as envelopes.

* :func:`disc_cam` — a disc cam turning about z with a centred, translating,
  flat-faced follower; the profile is generated in the cam frame and has the
  closed form P(φ) = p·u(φ) + p′·u′(φ), p = R_b + s(φ), u = (cos φ, sin φ).
* :func:`eccentric_cam` — the converse: an eccentric circular cam (radius r,
  offset k) generates, in the follower frame, the flat face y2 = 0 with contact
  points spanning x2 ∈ [−k, k].
* :func:`barrel_cam` — a cylindrical cam turning about z, a roller of radius R_r
  whose axis is the fixed line y = −a (the offset), z = s(θ), parallel to x; in a
  dwell the groove flanks are the planes z = s ± R_r (closed form, boundary curves
  and the grooved drum in :mod:`kinegraph.conjugate.barrel`).

Lift laws (:class:`LiftLaw`) are sequences of rise, return and dwell segments with
harmonic, cycloidal or 3-4-5 polynomial profiles; each segment is a smooth SymPy
expression of the cam angle, solved as its own problem (the law as a whole has
kinks in its higher derivatives, which the contact condition must not see).
Angles in radians, lengths in scene units; time t is the cam angle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from kinegraph.conjugate import meshing
from kinegraph.conjugate.envelope import EnvelopeResult, solve_envelope
from kinegraph.conjugate.symbolic import Motion, Surface, parse_expression, t
from kinegraph.errors import ConjugateError
from kinegraph.geometry.mesh import Mesh, merge
from kinegraph.geometry.surface_grid import grid_triangles

_x = sp.Symbol("x", real=True)
LAWS = {
    "harmonic": (1 - sp.cos(sp.pi * _x)) / 2,
    "cycloidal": _x - sp.sin(2 * sp.pi * _x) / (2 * sp.pi),
    "polynomial345": 10 * _x ** 3 - 15 * _x ** 4 + 6 * _x ** 5,
}


@dataclass(frozen=True)
class LiftSegment:
    """Lift from ``s0`` to ``s1`` (lengths) over cam angles [start, end] (radians)
    by ``law`` (harmonic, cycloidal, polynomial345 or dwell), or any smooth
    ``expression`` of t (the cam angle) when given."""

    start: float
    end: float
    law: str = "dwell"
    s0: float = 0.0
    s1: float = 0.0
    expression: sp.Expr | None = None

    def lift(self) -> sp.Expr:
        """s(t) on this segment as a SymPy expression of t."""
        if self.expression is not None:
            return self.expression
        if self.law == "dwell":
            return sp.Float(self.s0)
        x = (t - sp.Float(self.start)) / sp.Float(self.end - self.start)
        return sp.Float(self.s0) + sp.Float(self.s1 - self.s0) * LAWS[self.law].subs(_x, x)


class LiftLaw:
    """A follower lift s(φ) made of consecutive segments covering [φ_start, φ_end]."""

    def __init__(self, segments: Sequence[LiftSegment]):
        segs = list(segments)
        if not segs:
            raise ConjugateError("a lift law needs at least one segment")
        for k, s in enumerate(segs):
            if s.law not in LAWS and s.law != "dwell":
                raise ConjugateError(f"lift segment {k}: unknown law {s.law!r}; valid: "
                                     f"{', '.join([*LAWS, 'dwell'])}")
            if not s.end > s.start:
                raise ConjugateError(f"lift segment {k}: end angle {s.end} must exceed the "
                                     f"start angle {s.start}")
            if s.law == "dwell" and s.s1 != s.s0:
                raise ConjugateError(f"lift segment {k}: a dwell holds its lift, but s0 = {s.s0:g} "
                                     f"and s1 = {s.s1:g}; give s1 = s0 (or a rising law such as "
                                     "'cycloidal')")
            if k and abs(s.start - segs[k - 1].end) > 1e-12:
                raise ConjugateError(f"lift segment {k} starts at {s.start}, but segment "
                                     f"{k - 1} ends at {segs[k - 1].end}; segments must be "
                                     "consecutive")
        ends = [(float(sg.lift().subs(t, sg.start)), float(sg.lift().subs(t, sg.end)))
                for sg in segs]
        scale = max(1.0, max(abs(x) for pair in ends for x in pair))
        for k in range(1, len(segs)):
            before, after = ends[k - 1][1], ends[k][0]
            if abs(after - before) > 1e-9 * scale:
                raise ConjugateError(
                    f"lift segment {k} starts at lift {after:g}, but segment {k - 1} ends at "
                    f"lift {before:g} (cam angle {segs[k].start:g} rad); a follower cannot "
                    f"jump: start segment {k} at s0 = {before:g}")
        self.segments = segs
        self._fns: dict[int, list] = {}

    @classmethod
    def smooth(cls, expression, start: float = 0.0, end: float = 2 * math.pi) -> LiftLaw:
        """One smooth expression of t (the cam angle), e.g. ``"10*(1 - cos(t))"``."""
        expr = parse_expression(expression, "lift law", ("t",))
        return cls([LiftSegment(start, end, "dwell", expression=expr)])

    @classmethod
    def rise_dwell_return(cls, lift: float, law: str = "cycloidal", rise=math.pi / 2,
                          dwell=math.pi / 2, ret=math.pi / 2) -> LiftLaw:
        """Rise by ``lift`` over ``rise`` radians, dwell, return, and dwell low for
        the rest of the turn."""
        if rise + dwell + ret >= 2 * math.pi:
            raise ConjugateError(f"rise + dwell + return = {rise + dwell + ret:.4g} rad must be "
                                 "less than a full turn (2π)")
        a, b, c = rise, rise + dwell, rise + dwell + ret
        return cls([LiftSegment(0.0, a, law, 0.0, lift), LiftSegment(a, b, "dwell", lift, lift),
                    LiftSegment(b, c, law, lift, 0.0),
                    LiftSegment(c, 2 * math.pi, "dwell", 0.0, 0.0)])

    @property
    def start(self) -> float:
        return self.segments[0].start

    @property
    def end(self) -> float:
        return self.segments[-1].end

    def __call__(self, phi) -> np.ndarray:
        """s(φ) numerically."""
        return self._eval(phi, 0)

    def derivative(self, phi, order: int = 1) -> np.ndarray:
        return self._eval(phi, order)

    def _eval(self, phi, order: int) -> np.ndarray:
        phi = np.asarray(phi, dtype=np.float64)
        out = np.full(phi.shape, np.nan)
        fns = self._fns.get(order)
        if fns is None:  # compiled once per derivative order, not on every call
            fns = self._fns[order] = [sp.lambdify(t, sp.diff(s.lift(), t, order), "numpy")
                                      for s in self.segments]
        for k, (s, f) in enumerate(zip(self.segments, fns)):
            last = k == len(self.segments) - 1
            m = (phi >= s.start) & ((phi <= s.end) if last else (phi < s.end))
            out[m] = np.broadcast_to(f(phi[m]), phi[m].shape)
        return out


@dataclass
class CamResult:
    """A generated cam surface with its parts.

    ``surface`` the generated surface (in the blank frame of the case), ``results``
    the envelope solutions (one per lift segment), ``parts`` meshes in their own
    frames (cam, follower, roller), ``frames(t)`` their 4×4 placements in S0."""

    kind: str
    surface: Mesh
    results: list[EnvelopeResult]
    parts: dict[str, Mesh]
    params: dict = field(default_factory=dict)

    def contact_points(self) -> np.ndarray:
        return np.concatenate([r.contact_points() for r in self.results])

    def diagnostics(self) -> dict:
        ds = [r.diagnostics() for r in self.results]
        return {"kind": self.kind, "segments": len(ds),
                "roots_found": sum(d["roots_found"] for d in ds),
                "sliding_points": sum(d["sliding_points"] for d in ds),
                "singular_points": sum(d["singular_points"] for d in ds),
                "max_residual": max(d["max_residual"] for d in ds),
                "triangles": self.surface.triangle_count}

    def frames(self, time: float) -> dict[str, np.ndarray]:
        """Placement of each part in the fixed frame S0 at cam angle ``time``."""
        return {name: fn(float(time)) for name, fn in self.params["frames"].items()}


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def _shift(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _segment_grid(seg: LiftSegment, law: LiftLaw, n_t: int) -> int:
    return max(4, int(round(n_t * (seg.end - seg.start) / (law.end - law.start))) + 1)


def _surface_of(results: list[EnvelopeResult], name: str) -> Mesh:
    mesh = merge([r.mesh for r in results], name=name)
    return mesh.welded(1e-9 * max(float(np.linalg.norm(mesh.extents)), 1e-12)) \
        if mesh.vertex_count else mesh


def disc_cam(lift: LiftLaw, base_radius: float, thickness: float = 10.0,
             face_width: float | None = None, grid=(3, 360), scan: int = 32) -> CamResult:
    """Disc cam with a centred translating flat-faced follower (docs/algorithms.md#disc-cam).

    The follower face (the cutter) is the plane x = R_b + s(φ) of S0, normal −x;
    the cam (the blank) turns by −φ about z so that, in the cam frame, the follower
    sits at angle φ. Returns the generated profile surface (cam frame), the cam
    body and the follower (a plate whose face is its x = 0 plane)."""
    rb = float(base_radius)
    if not rb > 0:
        raise ConjugateError(f"disc cam: base radius {base_radius} must be positive")
    if not thickness > 0:
        raise ConjugateError(f"disc cam: thickness {thickness} must be positive")
    phi = np.linspace(lift.start, lift.end, 2001)
    smax = float(np.nanmax(np.abs(lift.derivative(phi))))
    width = float(face_width) if face_width else 1.5 * smax + 0.2 * rb
    if width <= smax:
        raise ConjugateError(f"disc cam: the follower face half-width {width:g} is smaller than "
                             f"the largest contact offset |s′| = {smax:.4g}; valid: > {smax:.4g}")
    face = Surface.from_expressions("0", "u", "v", (-width, width), (0.0, float(thickness)),
                                    flip_normal=True, name="follower face")
    n_v, n_t = (int(x) for x in grid)
    results = []
    for seg in lift.segments:
        motion = Motion.of(cutter={"a": sp.Float(rb) + seg.lift()}, blank={"psi": -t})
        results.append(solve_envelope(face, motion, grid=(n_v, _segment_grid(seg, lift, n_t)),
                                      t_range=(seg.start, seg.end), solve="u", scan=scan,
                                      trim=False))
    surface = _surface_of(results, "disc cam profile")
    # The cam body: the generated profile at the bottom, extruded, capped by fans
    # from the axis (a cam profile is star-shaped about its axis).
    ring = np.concatenate([r.patches[0].points[0, :-1, :, :].reshape(-1, 3) for r in results])
    ring = ring[np.isfinite(ring).all(axis=1)]
    cam = _extrude_star(ring[:, :2], float(thickness), "disc cam")
    plate_depth = 0.3 * rb
    follower = meshing.box((plate_depth, 2 * width, float(thickness)),
                           (plate_depth / 2, 0.0, thickness / 2), name="flat follower")
    frames = {"cam": lambda tt: _rz(-tt),
              "follower": lambda tt: _shift(rb + float(lift(tt)), 0.0, 0.0)}
    return CamResult("disc cam", surface, results, {"cam": cam, "follower": follower},
                     {"base_radius": rb, "lift": lift, "frames": frames})


def disc_cam_closed_form(lift: LiftLaw, base_radius: float, phi) -> np.ndarray:
    """P(φ) = p·u + p′·u′ (cam frame), (len(φ), 2): the exact disc-cam profile."""
    phi = np.asarray(phi, dtype=np.float64)
    p = base_radius + lift(phi)
    dp = lift.derivative(phi)
    return np.stack([p * np.cos(phi) - dp * np.sin(phi), p * np.sin(phi) + dp * np.cos(phi)], 1)


def _extrude_star(ring: np.ndarray, height: float, name: str) -> Mesh:
    """A closed prism over a polygon that is star-shaped about the origin."""
    ang = np.arctan2(ring[:, 1], ring[:, 0])
    order = np.argsort(ang)
    ring = ring[order]
    keep = np.r_[True, np.linalg.norm(np.diff(ring, axis=0), axis=1) > 1e-9]
    ring = ring[keep]
    n = len(ring)
    bottom = np.column_stack([ring, np.zeros(n)])
    top = np.column_stack([ring, np.full(n, height)])
    pts = np.concatenate([bottom, top, [[0, 0, 0], [0, 0, height]]])
    i = np.arange(n)
    j = (i + 1) % n
    cb, ct = 2 * n, 2 * n + 1
    tris = np.concatenate([np.stack([i, j, n + j], 1), np.stack([i, n + j, n + i], 1),
                           np.stack([np.full(n, cb), j, i], 1),
                           np.stack([np.full(n, ct), n + i, n + j], 1)])
    return Mesh(pts, tris, name=name).with_color((0.8, 0.8, 0.82))


def eccentric_cam(radius: float, offset: float, thickness: float = 10.0,
                  grid=(3, 181), scan: int = 32) -> CamResult:
    """An eccentric circular cam (the cutter: a cylinder of ``radius`` whose axis is
    ``offset`` from the rotation axis z) turning by t ∈ [0, 2π], pushing a
    translating flat-faced follower (the blank) along y. In the follower frame the
    generated surface is the flat face y2 = 0, contact points x2 ∈ [−k, k]."""
    r, k = float(radius), float(offset)
    if not r > 0 or k < 0 or k >= r:
        raise ConjugateError(f"eccentric cam: radius {radius} and offset {offset} need "
                             "radius > 0 and 0 ≤ offset < radius")
    cam = Surface.from_expressions(f"{k} + {r}*cos(v)", f"{r}*sin(v)", "u",
                                   (0.0, float(thickness)), (0.0, 2 * math.pi),
                                   periodic_v=True, flip_normal=True, name="eccentric cam")
    motion = Motion.of(cutter={"psi": t}, blank={"b": sp.Float(k) * sp.sin(t) + sp.Float(r)})
    res = solve_envelope(cam, motion, grid=grid, t_range=(0.0, 2 * math.pi), scan=scan,
                         trim=False)
    # Two contact curves per instant: on the face the cam pushes (y2 = 0) and on its
    # mirror across the cam. Which root label is which swaps when the motion
    # reverses (t = π), so pick per sample the root nearer to the face.
    patch = res.patches[0]
    dist = np.where(np.isfinite(patch.points[..., 1]), np.abs(patch.points[..., 1]), np.inf)
    choice = np.argmin(dist, axis=2)
    gi, ti = np.indices(choice.shape)
    pts = patch.points[gi, ti, choice]
    singular = patch.singular[gi, ti, choice]
    ids = np.full(pts.shape[:2], -1, np.int64)
    ok = np.isfinite(pts).all(axis=2) & ~singular & (np.take_along_axis(
        dist, choice[..., None], 2)[..., 0] < r)
    ids[ok] = np.arange(int(ok.sum()))
    tris = grid_triangles(ids, paired=False)
    (p2, t2), _ = meshing.compact(pts[ok], tris)
    surface = Mesh(p2, t2, name="generated follower face") if len(t2) else \
        Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.int64), name="generated follower face")
    face_points = np.where(ok[..., None], pts, np.nan)
    disc = meshing.cylinder(r, float(thickness), 64, name="eccentric cam").translated((k, 0, 0))
    follower = meshing.box((2.6 * r, 0.3 * r, float(thickness)),
                           (0.0, 0.15 * r, thickness / 2), name="flat follower")
    frames = {"cam": lambda tt: _rz(tt),
              "follower": lambda tt: _shift(0.0, k * math.sin(tt) + r, 0.0)}
    return CamResult("eccentric cam", surface, [res], {"cam": disc.with_color((0.8, 0.8, 0.82)),
                                                      "follower": follower},
                     {"radius": r, "offset": k, "face_points": face_points, "frames": frames})


def barrel_cam(lift: LiftLaw, cam_radius: float, roller_radius: float,
               roller_length: float | None = None, grid=(8, 360), scan: int = 32,
               offset: float = 0.0) -> CamResult:
    """A cylindrical (barrel) cam of radius R turning by θ about z with a translating
    roller of radius R_r whose axis is the fixed line y = −a, z = s(θ) parallel to x
    (a = ``offset``; a = 0 puts the axis on the x axis, through the cam's axis),
    reaching ``roller_length`` into the cam. The generated groove flanks are in the
    cam frame; :mod:`kinegraph.conjugate.barrel` has their closed form, the boundary
    curves on the drum and the grooved drum as a part."""
    big, rr = float(cam_radius), float(roller_radius)
    depth = float(roller_length) if roller_length else 0.3 * big
    a = float(offset)
    if not (big > 0 and rr > 0 and 0 < depth < big):
        raise ConjugateError(f"barrel cam: need cam radius > 0, roller radius > 0 and "
                             f"0 < roller length < cam radius (got {cam_radius}, "
                             f"{roller_radius}, {roller_length})")
    if not (math.isfinite(a) and abs(a) + rr < big - depth):
        raise ConjugateError(f"barrel cam: offset = {offset} puts the roller past the groove's "
                             f"floor; valid: |offset| + roller radius < cam radius − roller "
                             f"length ({big - depth - rr:g} here)")
    roller = Surface(sp.Symbol("u", real=True), rr * sp.cos(sp.Symbol("v", real=True)),
                     rr * sp.sin(sp.Symbol("v", real=True)), u_range=(big - depth, big),
                     v_range=(0.0, 2 * math.pi), periodic_v=True,
                     normal=(sp.Integer(0), sp.cos(sp.Symbol("v", real=True)),
                             sp.sin(sp.Symbol("v", real=True))), name="roller")
    roller.validate()
    n_u, n_t = (int(x) for x in grid)
    results = []
    for seg in lift.segments:
        motion = Motion.of(cutter={"b": sp.Float(-a), "c": seg.lift()}, blank={"psi": t})
        results.append(solve_envelope(roller, motion, grid=(n_u, _segment_grid(seg, lift, n_t)),
                                      t_range=(seg.start, seg.end), scan=scan, trim=False))
    surface = _surface_of(results, "barrel cam groove")
    s_all = lift(np.linspace(lift.start, lift.end, 721))
    lo, hi = float(np.nanmin(s_all)) - 2.5 * rr, float(np.nanmax(s_all)) + 2.5 * rr
    drum = meshing.cylinder(big - depth, hi - lo, 96, name="barrel cam").translated((0, 0, lo))
    roller_mesh = meshing.cylinder(rr, depth * 1.2, 48, name="roller")
    # the cylinder is along z; turn it onto x, starting at radius R − depth, at y = −a
    rot = np.array([[0, 0, 1, big - depth], [0, 1, 0, -a], [-1, 0, 0, 0], [0, 0, 0, 1.0]])
    roller_mesh = roller_mesh.transformed(rot).with_color((0.35, 0.4, 0.5))
    frames = {"cam": lambda tt: _rz(tt), "roller": lambda tt: _shift(0, 0, float(lift(tt)))}
    return CamResult("barrel cam", surface, results,
                     {"cam": drum.with_color((0.8, 0.8, 0.82)), "roller": roller_mesh},
                     {"cam_radius": big, "roller_radius": rr, "roller_length": depth,
                      "offset": a, "lift": lift, "frames": frames})
