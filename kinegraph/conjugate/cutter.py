"""The generic cutter of nine parameters (the APT ``CUTTER/`` statement).

The profile lies in the (x, z) half-plane of the cutter frame — x the radius, z the
height, the tool tip Oc at the origin — and is revolved about z. Going from the tip
outwards and up, it is made of

* ``bottom`` OcP: the line z = x·tan α through the origin;
* ``corner`` PQ: the arc of centre A = (e, f) and radius |r|; r > 0 is a convex arc
  (turning counter-clockwise, towards +z), r < 0 a concave one (turning clockwise);
* ``side`` QS: the line at angle β from the z axis through R, the point where it meets
  the bottom line: **d is the diameter measured at R**, so R = (d/2, (d/2)·tan α) and
  QS is x = d/2 + (z − (d/2)·tan α)·tan β, up to the non-parallel height h (z_S = h);
* ``shank`` ST: a line parallel to the axis, of height h1 (the parallel height);
* ``top``: the flat end of the shank back to the axis, which closes the tool.

With ``fillet=True`` (is-fillet-radius) the arc is tangent to both lines: e and f
follow from f·cos α − e·sin α = r and (d/2 − e)·cos β + (f − (d/2)·tan α)·sin β = r,
that is e = d/2 − r·(cos α − sin β)/cos(α + β) and f = (r + e·sin α)/cos α. Without it,
P is the first meeting of the corner circle with the bottom line going out from the
tip, and Q the last meeting with the side line going up. When the fillet is set and
β = 0, h may be left out: it is then z_Q (the side segment has no length). The
profile is parametrized by arc length u from the tip, with segment lengths
s1 = |OcP|, s2 = |r|·(turn from P to Q), s3 = |QS|, s4 = h1; each segment of non-zero
length is one patch of the cutter surface, x = ρ(u) cos v, y = ρ(u) sin v, z = ζ(u),
v ∈ [0, 2π). −π/2 < α, β < π/2; a convex fillet needs α + β < π/2, a concave one
α + β > π/2. Lengths in scene units, angles in radians (``from_degrees`` takes
degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from kinegraph.conjugate.symbolic import Surface, u, v
from kinegraph.errors import ConjugateError
from kinegraph.geometry.revolve import revolve

_EPS = 1e-9  # relative tolerance on lengths when checking tangency and order
# the profile segments, from the tip outwards and up (see the module docstring)
SEGMENT_KINDS = ("bottom", "corner", "side", "shank", "top")
_NAMES = {"bottom": "bottom line OcP", "corner": "corner arc PQ", "side": "side line QS",
          "shank": "shank ST", "top": "top", "axis": "axis"}
@dataclass(frozen=True)
class ProfileSegment:
    """One piece of the profile: ``kind`` (bottom, corner, side, shank, top),
    arc-length range [u0, u1], and ρ(u), ζ(u) as SymPy expressions of u."""

    kind: str
    u0: float
    u1: float
    rho: sp.Expr
    zeta: sp.Expr
    start: tuple[float, float]
    end: tuple[float, float]

    @property
    def length(self) -> float:
        return self.u1 - self.u0

    def surface(self, name: str) -> Surface:
        """The segment revolved about z, with its outward unit normal."""
        drho, dzeta = sp.diff(self.rho, u), sp.diff(self.zeta, u)
        normal = (dzeta * sp.cos(v), dzeta * sp.sin(v), -drho)
        return Surface(self.rho * sp.cos(v), self.rho * sp.sin(v), self.zeta,
                       u_range=(self.u0, self.u1), v_range=(0.0, 2 * math.pi),
                       periodic_v=True, normal=normal, name=f"{name}.{self.kind}")

    def sample(self, count: int) -> np.ndarray:
        """(count, 2) profile points (ρ, ζ) at equal arc-length steps."""
        uu = np.linspace(self.u0, self.u1, count)
        f = sp.lambdify(u, [self.rho, self.zeta], "numpy")
        rho, zeta = (np.broadcast_to(np.asarray(c, float), uu.shape) for c in f(uu))
        return np.stack([rho, zeta], axis=1)


class GenericCutter:
    """A revolved cutter of parameters d, r, e, f, alpha, beta, h, h1 (see module doc).

    Parameters
    ----------
    d : diameter measured at R, where the bottom line meets the side line (> 0).
    r : corner radius; > 0 convex, < 0 concave, 0 a sharp corner at R.
    e, f : corner centre A (radius, height); computed when ``fillet`` is true (given
        values are then checked against the tangent ones).
    alpha : bottom angle above the x axis, radians, −π/2 < α < π/2.
    beta : side angle from the z axis, radians, −π/2 < β < π/2.
    h : height of S, the top of the side line (> 0); derived (z_Q) when left out with
        the fillet set and β = 0. h1 : shank height above it (≥ 0).
    fillet : the arc is tangent to both lines (APT's is-fillet-radius).
    """

    def __init__(self, d, r, e=None, f=None, alpha=0.0, beta=0.0, h=None, h1=0.0,
                 fillet: bool = True, name: str = "cutter"):
        self.name = name
        self.d = _positive(d, "d (diameter)", strict=True)
        self.r = _finite(r, "r (corner radius)")
        self.h1 = _positive(h1, "h1 (shank height)", strict=False)
        self.alpha = _finite(alpha, "alpha")
        self.beta = _finite(beta, "beta")
        self.fillet = bool(fillet)
        for label, x in (("alpha", self.alpha), ("beta", self.beta)):
            if not -math.pi / 2 < x < math.pi / 2:
                raise ConjugateError(
                    f"cutter {name!r}: {label} = {x:.6g} rad ({math.degrees(x):.4g}°) is out "
                    f"of range; valid: −π/2 < {label} < π/2 (−90° to 90°, exclusive)")
        if abs(math.cos(self.alpha + self.beta)) < 1e-12:
            raise ConjugateError(
                f"cutter {name!r}: alpha + beta = {math.degrees(self.alpha + self.beta):.4g}° "
                "makes the bottom and side lines parallel, so they do not meet at R; "
                "valid: alpha + beta ≠ ±90°")
        half = self.d / 2.0
        self.R = (half, half * math.tan(self.alpha))
        self.e, self.f = self._corner_centre(e, f)
        self.P, self.Q, self._theta_p, self._sweep = self._corner_points()
        if h is None:
            if not (self.fillet and self.beta == 0.0):
                raise ConjugateError(
                    f"cutter {name!r}: the height h is missing; give h > 0, the height of "
                    "the top of the side line (it is derived only with fillet = true and "
                    "beta = 0)")
            h = self.Q[1]
        self.h = _positive(h, "h (height)", strict=True)
        self._check_heights()
        self.segments = self._build_segments()
        self._check_simple()

    # ------------------------------------------------------------ constructors
    @classmethod
    def from_degrees(cls, d, r, e=None, f=None, alpha=0.0, beta=0.0, h=None, h1=0.0,
                     fillet: bool = True, name: str = "cutter") -> GenericCutter:
        """The same parameters with alpha and beta in degrees (as in APT)."""
        return cls(d, r, e, f, math.radians(_finite(alpha, "alpha")),
                   math.radians(_finite(beta, "beta")), h, h1, fillet, name)

    @classmethod
    def flat(cls, d, h, h1=0.0, name="flat end mill") -> GenericCutter:
        """Flat end mill (d, 0, d/2, 0, 0, 0)."""
        return cls(d, 0.0, alpha=0.0, beta=0.0, h=h, h1=h1, name=name)

    @classmethod
    def ball(cls, d, h, h1=0.0, name="ball end mill") -> GenericCutter:
        """Ball end mill (d, d/2, 0, d/2, 0, 0); h ≥ d/2."""
        return cls(d, d / 2.0, alpha=0.0, beta=0.0, h=h, h1=h1, name=name)

    @classmethod
    def bull_nose(cls, d, r, h, h1=0.0, name="bull-nose end mill") -> GenericCutter:
        """Bull-nose (toroidal) end mill (d, r, d/2 − r, r, 0, 0); 0 < r ≤ d/2."""
        return cls(d, r, alpha=0.0, beta=0.0, h=h, h1=h1, name=name)

    @classmethod
    def tapered(cls, d, r, beta, h, h1=0.0, name="tapered end mill") -> GenericCutter:
        """Tapered end mill: flat bottom, corner radius r, side leaning out by beta (rad)."""
        return cls(d, r, alpha=0.0, beta=beta, h=h, h1=h1, name=name)

    @classmethod
    def drill(cls, d, h, h1=0.0, point_angle=math.radians(118.0),
              name="drill") -> GenericCutter:
        """Twist drill: a cone point of included angle ``point_angle`` (radians,
        118° by default, so alpha = 31°), cylindrical side."""
        angle = _finite(point_angle, "point_angle")
        if not 0.0 < angle <= math.pi:
            raise ConjugateError(
                f"cutter {name!r}: point_angle = {angle:.6g} rad ({math.degrees(angle):.4g}°) "
                "is out of range; the included angle of the point must satisfy "
                "0 < point_angle ≤ π (0° to 180°, radians here: 118° is math.radians(118))")
        alpha = math.pi / 2 - angle / 2
        return cls(d, 0.0, alpha=alpha, beta=0.0, h=h, h1=h1, name=name)

    # ----------------------------------------------------------------- checks
    def _corner_centre(self, e, f) -> tuple[float, float]:
        a, b, r, half = self.alpha, self.beta, self.r, self.d / 2.0
        if self.fillet:
            turn = math.pi / 2 - a - b      # the turn from the bottom to the side direction
            if r > 0 and turn < 0 or r < 0 and turn > 0:
                kind, need = (("convex", "alpha + beta < 90°") if r > 0
                              else ("concave", "alpha + beta > 90°"))
                raise ConjugateError(
                    f"cutter {self.name!r}: a {kind} corner (r = {r:g}) tangent to both "
                    f"lines needs {need}, but alpha + beta = {math.degrees(a + b):.4g}°: the "
                    "arc would loop back and the profile would cross itself; valid: "
                    f"r {'<' if r > 0 else '>'} 0 or r = 0 here")
            ec = half - r * (math.cos(a) - math.sin(b)) / math.cos(a + b)
            fc = (r + ec * math.sin(a)) / math.cos(a)
            for given, computed, label in ((e, ec, "e"), (f, fc, "f")):
                if given is not None and abs(float(given) - computed) > _EPS * max(1.0, self.d):
                    raise ConjugateError(
                        f"cutter {self.name!r}: with fillet = true the corner arc must be tangent "
                        f"to both lines, which needs e = {ec:.6g}, f = {fc:.6g}; "
                        f"{label} = {float(given):.6g} was given (leave e and f out, or set "
                        "fillet = false)")
            return ec, fc
        if r == 0.0:
            return (self.R if e is None or f is None else (_finite(e, "e"), _finite(f, "f")))
        if e is None or f is None:
            raise ConjugateError(f"cutter {self.name!r}: with fillet = false the corner "
                                 "centre e and f must be given")
        return _finite(e, "e"), _finite(f, "f")

    def _fillet_k(self) -> float:
        """x_P = d/2 − r·k for the tangent fillet (k from the formulas for e and T1)."""
        a, b = self.alpha, self.beta
        return (math.cos(a) - math.sin(b)) / math.cos(a + b) - math.sin(a)

    def _corner_points(self):
        """P, Q, the angle of P about A and the arc's turn (radians, ≥ 0)."""
        a, b, r, e, f = self.alpha, self.beta, self.r, self.e, self.f
        tol = _EPS * max(1.0, self.d)
        if r == 0.0:
            return self.R, self.R, 0.0, 0.0
        if self.fillet:
            p = (e + r * math.sin(a), f - r * math.cos(a))
            q = (e + r * math.cos(b), f - r * math.sin(b))
            sweep = abs(math.pi / 2 - a - b)
        else:
            p = self._meet_line((0.0, 0.0), (math.cos(a), math.sin(a)), first=True,
                                label="bottom")
            q = self._meet_line(self.R, (math.sin(b), math.cos(b)), first=False, label="side")
            tp, tq = math.atan2(p[1] - f, p[0] - e), math.atan2(q[1] - f, q[0] - e)
            sweep = ((tq - tp) if r > 0 else (tp - tq)) % (2 * math.pi)
            if sweep > 2 * math.pi - 1e-12:
                sweep = 0.0
        s1 = p[0] * math.cos(a) + p[1] * math.sin(a)
        if s1 < -tol:
            if self.fillet and self._fillet_k() * r > 0:
                bound = self.d / 2 / self._fillet_k()
                valid = f"0 ≤ r ≤ {bound:.6g}" if bound > 0 else f"{bound:.6g} ≤ r ≤ 0"
                raise ConjugateError(
                    f"cutter {self.name!r}: the corner arc would cross the axis (P at x = "
                    f"{p[0]:.6g}); valid corner radii for d = {self.d:g}, alpha = "
                    f"{math.degrees(a):.4g}°, beta = {math.degrees(b):.4g}° are {valid}")
            raise ConjugateError(
                f"cutter {self.name!r}: P = ({p[0]:.6g}, {p[1]:.6g}) lies behind the tip on "
                "the bottom line, so the profile crosses itself at the axis; valid: a corner "
                "circle that meets the bottom line at x ≥ 0")
        return p, q, math.atan2(p[1] - f, p[0] - e), sweep

    def _check_heights(self) -> None:
        tol = _EPS * max(1.0, self.d)
        if self.Q[1] > self.h + tol:
            raise ConjugateError(
                f"cutter {self.name!r}: the corner arc ends at Q at height {self.Q[1]:.6g}, "
                f"above the height h = {self.h:g}; valid: h ≥ {self.Q[1]:.6g}")
        if self.S[0] <= tol:
            b = self.beta
            limit = self.R[1] + self.d / 2 / max(-math.tan(b), 1e-300)
            raise ConjugateError(
                f"cutter {self.name!r}: the side line reaches the axis below the height "
                f"h = {self.h:g} (beta = {math.degrees(b):.4g}°); valid: "
                f"h < {limit:.6g} or a larger beta")

    def _check_simple(self) -> None:
        """Reject a profile that, closed along the axis, crosses itself or the axis."""
        pts, kinds = [], []
        for seg in self.segments:
            n = 64 if seg.kind == "corner" else 2
            p = seg.sample(n)
            pts.append(p[:-1])
            kinds += [seg.kind] * (len(p) - 1)
        pts.append(self.segments[-1].sample(2)[-1:])
        poly = np.concatenate(pts)
        poly = np.concatenate([poly, poly[:1]])     # the closing edge runs down the axis
        kinds.append("axis")
        tol = _EPS * max(1.0, self.d)
        low = int(np.argmin(poly[:, 0]))
        if poly[low, 0] < -tol:
            raise ConjugateError(
                f"cutter {self.name!r}: the {_NAMES[kinds[min(low, len(kinds) - 1)]]} crosses "
                f"the axis (x = {poly[low, 0]:.6g} at z = {poly[low, 1]:.6g}); valid: a "
                "profile with x ≥ 0")
        a, b = poly[:-1], poly[1:]
        n = len(a)

        def orient(p, q, s):
            return ((q[..., 0] - p[..., 0]) * (s[..., 1] - p[..., 1])
                    - (q[..., 1] - p[..., 1]) * (s[..., 0] - p[..., 0]))

        A, B = a[:, None], b[:, None]
        C, D = a[None, :], b[None, :]
        scale = tol * max(1.0, self.d)
        d1, d2 = orient(A, B, C), orient(A, B, D)
        d3, d4 = orient(C, D, A), orient(C, D, B)
        cross = (d1 * d2 < -scale ** 2) & (d3 * d4 < -scale ** 2)
        idx = np.arange(n)
        near = np.abs(idx[:, None] - idx[None, :])
        cross &= (near > 1) & (near < n - 1)
        if cross.any():
            i, j = (int(k) for k in np.argwhere(cross)[0])
            where = (a[i] + b[i]) / 2
            raise ConjugateError(
                f"cutter {self.name!r}: the profile is self-intersecting: the "
                f"{_NAMES[kinds[i]]} crosses the {_NAMES[kinds[j]]} near "
                f"(x, z) = ({where[0]:.4g}, {where[1]:.4g}); valid: angles, radius and "
                "heights whose profile goes out from the tip and up without crossing")
        area = 0.5 * float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))
        if area <= 0:
            raise ConjugateError(
                f"cutter {self.name!r}: the profile encloses no material (signed area "
                f"{area:.6g}); valid: a profile that goes out from the tip and up")

    # ------------------------------------------------------------- geometry
    @property
    def S(self) -> tuple[float, float]:
        """Top of the side line: (d/2 + (h − (d/2)·tan α)·tan β, h)."""
        return (self.d / 2 + (self.h - self.R[1]) * math.tan(self.beta), self.h)

    @property
    def T(self) -> tuple[float, float]:
        """Top of the shank: (x_S, h + h1)."""
        return (self.S[0], self.h + self.h1)

    @property
    def points(self) -> dict[str, tuple[float, float]]:
        """The thesis's named points Oc, P, Q, R, S, T and the corner centre A, (x, z)."""
        return {"Oc": (0.0, 0.0), "P": self.P, "Q": self.Q, "R": self.R, "S": self.S,
                "T": self.T, "A": (self.e, self.f)}

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        """s1 = |OcP|, s2 = arc PQ, s3 = |QS|, s4 = h1 (scene units)."""
        s1 = math.hypot(*self.P)
        s2 = abs(self.r) * self._sweep
        s3 = math.hypot(self.S[0] - self.Q[0], self.S[1] - self.Q[1])
        return (s1, s2, s3, self.h1)

    # --------------------------------------------------------------- profile
    def _build_segments(self) -> list[ProfileSegment]:
        b, r, e, f = self.beta, self.r, self.e, self.f
        sb, cb = math.sin(b), math.cos(b)
        tol = _EPS * max(1.0, self.d)
        p, q, (xs, hs) = self.P, self.Q, self.S
        s1, s2, s3, s4 = self.lengths
        segs: list[ProfileSegment] = []
        pos = 0.0

        def add(kind, length, rho, zeta, start, end):
            nonlocal pos
            if length > tol:
                segs.append(ProfileSegment(kind, pos, pos + length, sp.nsimplify(0) + rho,
                                           sp.nsimplify(0) + zeta, start, end))
                pos += length

        ca, sa = math.cos(self.alpha), math.sin(self.alpha)
        add("bottom", s1, u * ca, u * sa, (0.0, 0.0), p)
        s = u - sp.Float(pos)
        if r != 0.0:
            # θ(u) = θ_P + (u − s1)/r: counter-clockwise for r > 0, clockwise for r < 0
            ang = self._theta_p + s / r
            add("corner", s2, e + abs(r) * sp.cos(ang), f + abs(r) * sp.sin(ang), p, q)
        s = u - sp.Float(pos)
        add("side", s3, q[0] + s * sb, q[1] + s * cb, q, (xs, hs))
        s = u - sp.Float(pos)
        add("shank", s4, sp.Float(xs) + 0 * s, hs + s, (xs, hs), (xs, hs + s4))
        s = u - sp.Float(pos)
        add("top", xs, xs - s, sp.Float(hs + s4) + 0 * s, (xs, hs + s4), (0.0, hs + s4))
        return segs

    def _meet_line(self, p0, w, first: bool, label: str):
        """Where a profile line meets the corner circle (no fillet): the first hit
        going out along the bottom line, the last going up along the side line."""
        c = np.array([self.e, self.f])
        p = np.asarray(p0) - c
        bq = float(np.dot(p, w))
        disc = bq * bq - (float(np.dot(p, p)) - self.r ** 2)
        if disc < 0:
            dist = math.sqrt(max(float(np.dot(p, p)) - bq * bq, 0.0))
            raise ConjugateError(
                f"cutter {self.name!r}: the corner circle (centre ({self.e:g}, {self.f:g}), "
                f"r = {self.r:g}) does not reach the {label} line (distance {dist:.6g}), so "
                f"they do not meet; valid: |r| ≥ {dist:.6g}, or fillet = true to compute e "
                "and f")
        s = -bq - math.sqrt(disc) if first else -bq + math.sqrt(disc)
        point = np.asarray(p0) + s * np.asarray(w)
        return (float(point[0]), float(point[1]))

    # ------------------------------------------------------------- surfaces
    @property
    def height(self) -> float:
        """Overall height h + h1."""
        return self.h + self.h1

    def patches(self, kinds=None) -> list[Surface]:
        """One Surface per profile segment (optionally only the given kinds)."""
        return [s.surface(self.name) for s in self.segments if kinds is None or s.kind in kinds]

    def profile(self, per_arc: int = 24) -> np.ndarray:
        """(K, 2) polyline of the profile (ρ, ζ) from the tip to the top centre."""
        pts = []
        for seg in self.segments:
            count = max(2, int(per_arc * (seg.u1 - seg.u0) / max(abs(self.r), 1e-300)
                               * 2 / math.pi) + 2) if seg.kind == "corner" else 2
            p = seg.sample(count)
            pts.append(p if not pts else p[1:])
        return np.concatenate(pts)

    def to_mesh(self, segments: int = 48, per_arc: int = 16, color=(0.72, 0.74, 0.78)):
        """A closed, outward-oriented triangle mesh of the tool: the profile
        revolved in ``segments`` steps (arcs sampled with ``per_arc`` points per
        quarter turn)."""
        return revolve(self.profile(per_arc), segments, name=self.name).with_color(color)

    def describe(self) -> dict:
        return {"d": self.d, "r": self.r, "e": self.e, "f": self.f,
                "alpha": self.alpha, "beta": self.beta, "h": self.h, "h1": self.h1,
                "fillet": self.fillet,
                "points": {k: list(p) for k, p in self.points.items()},
                "lengths": list(self.lengths),
                "segments": [{"kind": s.kind, "u": [s.u0, s.u1], "start": list(s.start),
                              "end": list(s.end)} for s in self.segments]}

    def __repr__(self) -> str:
        return (f"GenericCutter(d={self.d:g}, r={self.r:g}, e={self.e:g}, f={self.f:g}, "
                f"alpha={self.alpha:g}, beta={self.beta:g}, h={self.h:g}, h1={self.h1:g}, "
                f"fillet={self.fillet})")


def _finite(value, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConjugateError(f"cutter parameter {what} = {value!r} is not a number") from None
    if not math.isfinite(x):
        raise ConjugateError(f"cutter parameter {what} = {value!r} must be finite")
    return x


def _positive(value, what: str, strict: bool) -> float:
    x = _finite(value, what)
    if (x <= 0) if strict else (x < 0):
        raise ConjugateError(f"cutter parameter {what} = {x:g} is "
                             f"{'not positive' if strict else 'negative'}; valid: "
                             f"{what.split()[0]} {'>' if strict else '≥'} 0")
    return x
