"""The generic cutter of nine parameters (the APT ``CUTTER/`` statement).

The profile lies in the (x, z) half-plane of the cutter frame — x the radius, z the
height, the tool tip at the origin — and is revolved about z. Going from the tip
outwards and up, it is made of

* ``bottom``: the line through the origin at angle α above the x axis;
* ``corner``: the arc of centre (e, f) and radius r;
* ``side``: the line at angle β from the z axis through (d/2, 0), up to height h;
* ``shank``: a line parallel to the axis, of height h1, above the side line;
* ``top``: the flat end of the shank back to the axis, which closes the tool.

With ``fillet=True`` the arc is tangent to both lines and e, f follow from
f·cos α − e·sin α = r and (d/2 − e)·cos β + f·sin β = r. The profile is
parametrized by arc length u from the tip; each segment of non-zero length is one
patch of the cutter surface, x = ρ(u) cos v, y = ρ(u) sin v, z = ζ(u), v ∈ [0, 2π).
Lengths in scene units, angles in radians (``from_degrees`` takes degrees).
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
    d : diameter where the extended side line meets the tip plane (> 0).
    r : corner radius (≥ 0).
    e, f : corner centre (radius, height); computed when ``fillet`` is true (given
        values are then checked against the tangent ones).
    alpha : bottom angle above the x axis, radians, 0 ≤ α < π/2.
    beta : side angle from the z axis, radians, −π/2 < β < π/2, with α + β < π/2.
    h : height of the side line's top (> 0); h1 : shank height above it (≥ 0).
    fillet : the arc is tangent to both lines (APT's is-fillet-radius).
    """

    def __init__(self, d, r, e=None, f=None, alpha=0.0, beta=0.0, h=None, h1=0.0,
                 fillet: bool = True, name: str = "cutter"):
        self.name = name
        self.d = _positive(d, "d (diameter)", strict=True)
        self.r = _positive(r, "r (corner radius)", strict=False)
        if h is None:
            raise ConjugateError(f"cutter {name!r}: the height h is missing; give h > 0, the "
                                 "height of the top of the side line")
        self.h = _positive(h, "h (height)", strict=True)
        self.h1 = _positive(h1, "h1 (shank height)", strict=False)
        self.alpha = _finite(alpha, "alpha")
        self.beta = _finite(beta, "beta")
        self.fillet = bool(fillet)
        if not 0.0 <= self.alpha < math.pi / 2:
            raise ConjugateError(
                f"cutter {name!r}: alpha = {self.alpha:.6g} rad ({math.degrees(self.alpha):.4g}°) "
                "is out of range; the bottom angle must satisfy 0 ≤ alpha < π/2 (0° to 90°)")
        if not -math.pi / 2 < self.beta < math.pi / 2:
            raise ConjugateError(
                f"cutter {name!r}: beta = {self.beta:.6g} rad ({math.degrees(self.beta):.4g}°) "
                "is out of range; the side angle must satisfy −π/2 < beta < π/2 (±90°)")
        if self.alpha + self.beta >= math.pi / 2 - 1e-12:
            raise ConjugateError(
                f"cutter {name!r}: alpha + beta = {math.degrees(self.alpha + self.beta):.4g}° "
                "makes the bottom and side lines parallel or crossed; valid: alpha + beta < 90°")
        self.e, self.f = self._corner_centre(e, f)
        self.segments = self._build_segments()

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
        ca, sa = math.cos(self.alpha), math.sin(self.alpha)
        cb, sb = math.cos(self.beta), math.sin(self.beta)
        half = self.d / 2.0
        if self.fillet:
            # f·cos α − e·sin α = r and (d/2 − e)·cos β + f·sin β = r
            mat = np.array([[-sa, ca], [-cb, sb]])
            rhs = np.array([self.r, self.r - half * cb])
            ec, fc = (float(x) for x in np.linalg.solve(mat, rhs))
            for given, computed, label in ((e, ec, "e"), (f, fc, "f")):
                if given is not None and abs(float(given) - computed) > _EPS * max(1.0, self.d):
                    raise ConjugateError(
                        f"cutter {self.name!r}: with fillet = true the corner arc must be tangent "
                        f"to both lines, which needs e = {ec:.6g}, f = {fc:.6g}; "
                        f"{label} = {float(given):.6g} was given (leave e and f out, or set "
                        "fillet = false)")
        else:
            if e is None or f is None:
                raise ConjugateError(f"cutter {self.name!r}: with fillet = false the corner "
                                     "centre e and f must be given")
            ec, fc = _finite(e, "e"), _finite(f, "f")
        if ec < -_EPS * self.d:
            raise ConjugateError(
                f"cutter {self.name!r}: the corner centre (e, f) = ({ec:.6g}, {fc:.6g}) lies on "
                f"the far side of the axis; valid corner radii for d = {self.d:g}, "
                f"alpha = {math.degrees(self.alpha):.4g}°, beta = {math.degrees(self.beta):.4g}° "
                f"are 0 ≤ r ≤ {self._max_radius():.6g}")
        return max(ec, 0.0), fc

    def _max_radius(self) -> float:
        """The largest fillet radius whose centre stays on the tool's side of the axis."""
        cb, sb = math.cos(self.beta), math.sin(self.beta)
        ca, sa = math.cos(self.alpha), math.sin(self.alpha)
        # e(r) is linear in r; solve e(r) = 0.
        mat = np.array([[-sa, ca], [-cb, sb]])
        e0 = np.linalg.solve(mat, [0.0, -self.d / 2 * cb])[0]
        e1 = np.linalg.solve(mat, [1.0, 1.0 - self.d / 2 * cb])[0] - e0
        return float(-e0 / e1) if e1 < 0 else float("inf")

    # --------------------------------------------------------------- profile
    def _build_segments(self) -> list[ProfileSegment]:
        a, b, r, e, f = self.alpha, self.beta, self.r, self.e, self.f
        ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        half, tol = self.d / 2.0, _EPS * max(1.0, self.d)
        if self.fillet:
            t1 = (e + r * sa, f - r * ca)
            t2 = (e + r * cb, f - r * sb)
            theta1, theta2 = a - math.pi / 2, -b
        else:
            t1, theta1 = self._meet_line((0.0, 0.0), (ca, sa), first=True, label="bottom")
            t2, theta2 = self._meet_line((half, 0.0), (sb, cb), first=False, label="side")
        if t1[0] < -tol:
            raise ConjugateError(
                f"cutter {self.name!r}: the corner arc (r = {r:g}) would cross the axis "
                f"(tangent point T1 at x = {t1[0]:.6g}); valid: 0 ≤ r ≤ {self._max_radius():.6g}")
        sweep = theta2 - theta1
        if sweep < -tol or sweep > math.pi + tol:
            raise ConjugateError(
                f"cutter {self.name!r}: the corner arc from T1 = ({t1[0]:.6g}, {t1[1]:.6g}) to "
                f"T2 = ({t2[0]:.6g}, {t2[1]:.6g}) turns the wrong way; the corner centre "
                f"(e, f) = ({e:.6g}, {f:.6g}) must lie inside the tool, above the bottom line "
                "and inside the side line")
        if t2[1] > self.h + tol:
            raise ConjugateError(
                f"cutter {self.name!r}: the corner arc ends at height {t2[1]:.6g}, above the "
                f"height h = {self.h:g}; valid: h ≥ {t2[1]:.6g}")
        top_radius = half + self.h * math.tan(b)
        if top_radius <= tol:
            raise ConjugateError(
                f"cutter {self.name!r}: the side line reaches the axis below the height "
                f"h = {self.h:g} (beta = {math.degrees(b):.4g}°); valid: "
                f"h < {half / max(-math.tan(b), 1e-300):.6g} or a larger beta")
        segs: list[ProfileSegment] = []
        pos = 0.0

        def add(kind, length, rho, zeta, start, end):
            nonlocal pos
            if length > tol:
                segs.append(ProfileSegment(kind, pos, pos + length, sp.nsimplify(0) + rho,
                                           sp.nsimplify(0) + zeta, start, end))
            pos += max(length, 0.0) if length > tol else 0.0

        s = u - sp.Float(pos)
        l1 = math.hypot(*t1)
        add("bottom", l1, u * ca, u * sa, (0.0, 0.0), t1)
        s = u - sp.Float(pos)
        arc = r * max(sweep, 0.0)
        ang = theta1 + s / r if r > 0 else sp.Float(0)
        add("corner", arc, e + r * sp.cos(ang), f + r * sp.sin(ang), t1, t2)
        s = u - sp.Float(pos)
        side_len = (self.h - t2[1]) / cb
        add("side", side_len, t2[0] + s * sb, t2[1] + s * cb, t2, (top_radius, self.h))
        s = u - sp.Float(pos)
        add("shank", self.h1, sp.Float(top_radius) + 0 * s, self.h + s,
            (top_radius, self.h), (top_radius, self.h + self.h1))
        s = u - sp.Float(pos)
        add("top", top_radius, top_radius - s, sp.Float(self.h + self.h1) + 0 * s,
            (top_radius, self.h + self.h1), (0.0, self.h + self.h1))
        return segs

    def _meet_line(self, p0, w, first: bool, label: str):
        """Where a profile line meets the corner circle (no fillet): the first hit
        going out along the bottom line, the last along the side line."""
        c = np.array([self.e, self.f])
        p = np.asarray(p0) - c
        bq = float(np.dot(p, w))
        disc = bq * bq - (float(np.dot(p, p)) - self.r ** 2)
        if disc < 0:
            dist = math.sqrt(max(float(np.dot(p, p)) - bq * bq, 0.0))
            raise ConjugateError(
                f"cutter {self.name!r}: the corner circle (centre ({self.e:g}, {self.f:g}), "
                f"r = {self.r:g}) does not reach the {label} line (distance {dist:.6g}); valid: "
                f"r ≥ {dist:.6g}, or fillet = true to compute e and f")
        s = -bq - math.sqrt(disc) if first else -bq + math.sqrt(disc)
        if first and s < -_EPS:
            s = -bq + math.sqrt(disc)
        point = np.asarray(p0) + s * np.asarray(w)
        q = point - c
        return (float(point[0]), float(point[1])), math.atan2(q[1], q[0])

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
            count = max(2, int(per_arc * (seg.u1 - seg.u0) / max(self.r, 1e-300)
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
