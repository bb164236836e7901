"""The inverse problem for a ball cutter: the tool path that generates a given
surface of revolution.

Any two of the cutter Σ1, the blank surface Σ2 and the relative motion determine the
third. For a ball of radius ρ_b the motion follows in closed form: the ball's centre
stays at distance ρ_b from Σ2 along its normal, so over the meridian z = g(x) of a
surface of revolution about z the centre runs along the offset curve

    c(x) = (x, g(x)) + ρ_b·(−g′(x), 1)/√(1 + g′(x)²),

and the tool tip (the cutter frame's origin, ρ_b below the centre) along c − (0, ρ_b).
Moving the ball along that path in the plane y = 0 (the blank may spin about z; the
surface does not change) regenerates the meridian, and so Σ2. The general inverse
problem (any Σ1, any Σ2, a motion of several parameters) has no such closed form and
is not solved here. Lengths in scene units; the path parameter t is x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.conjugate.symbolic import Motion, Surface, t
from kinegraph.errors import ConjugateError
from kinegraph.expressions import parse_expression

_x = sp.Symbol("x", real=True)


@dataclass(frozen=True)
class BallPath:
    """The NC path of a ball cutter over z = g(x): tool-tip coordinates a(t), c(t)
    (t = x along the meridian) as SymPy expressions, and the motion they make."""

    profile: sp.Expr          # g(t)
    radius: float             # the ball's radius ρ_b
    a: sp.Expr                # tool tip x(t)
    c: sp.Expr                # tool tip z(t)
    t_range: tuple[float, float]

    @property
    def motion(self) -> Motion:
        return Motion.of(cutter={"a": self.a, "c": self.c})

    def centre(self, tt):
        """(…, 2) ball centres (x, z) at path parameters ``tt``."""
        fa = sp.lambdify(t, self.a, "numpy")
        fc = sp.lambdify(t, self.c + self.radius, "numpy")
        tt = np.asarray(tt, float)
        return np.stack([np.broadcast_to(fa(tt), tt.shape),
                         np.broadcast_to(fc(tt), tt.shape)], axis=-1)


def ball_path_over_revolution(profile, radius: float, x_range) -> BallPath:
    """The tool path of a ball end mill of ``radius`` that generates the surface of
    revolution about z whose meridian is z = ``profile`` (an expression of x, in the
    restricted grammar) over ``x_range``."""
    rb = float(radius)
    if not rb > 0:
        raise ConjugateError(f"ball path: radius = {radius}; valid: a radius > 0")
    lo, hi = (float(v) for v in x_range)
    if not hi > lo:
        raise ConjugateError(f"ball path: x_range = {x_range}; valid: (x0, x1) with x1 > x0")
    if isinstance(profile, sp.Expr):
        g = profile.subs(sp.Symbol("x"), _x)
    else:
        g = parse_expression(str(profile), {"x": _x}, "ball path profile", ConjugateError)
    g = g.subs(_x, t)
    _check_no_gouge(g, rb, lo, hi)
    dg = sp.diff(g, t)
    norm = sp.sqrt(1 + dg ** 2)
    a = t - sp.Float(rb) * dg / norm
    c = g + sp.Float(rb) / norm - sp.Float(rb)
    return BallPath(g, rb, a, c, (lo, hi))


def ball_surface(radius: float, name: str = "ball"):
    """The ball of ``radius`` resting on the cutter frame's origin (centre at
    (0, 0, ρ_b)), parametrized by latitude u and longitude v, outward normal: its
    meridians v = 0 and v = π lie in the plane y = 0."""
    rb = float(radius)
    eps = 1e-6   # the poles are singular points of the parametrization
    return Surface.from_expressions(f"{rb}*cos(u)*cos(v)", f"{rb}*cos(u)*sin(v)",
                                    f"{rb} + {rb}*sin(u)", (-1.5707963267948966 + eps,
                                                            1.5707963267948966 - eps),
                                    (0.0, 6.283185307179586), periodic_v=True,
                                    flip_normal=True, name=name)


def regenerate_meridian(path: BallPath, samples: int = 64):
    """Solve the forward problem for ``path`` and return the generated points of the
    meridian plane y = 0 on the material side ((K, 3), blank frame): the longitude
    grid holds v = 0 and v = π exactly, the ball's two meridians in that plane (the
    contact with Σ2 is on v = π where the surface falls away from the axis, on v = 0
    where it rises)."""
    res = solve_envelope(ball_surface(path.radius), path.motion, grid=(65, int(samples)),
                         t_range=path.t_range, solve="u", trim=False)
    patch = res.patches[0]
    rows = [0, int(np.argmin(np.abs(patch.grid - np.pi)))]
    pts = patch.points[rows]                          # (2, nt, roots, 3)
    centre_z = path.centre(np.asarray(patch.times))[:, 1]
    # of the two contacts on these meridians, the lower one (below the centre) is on Σ2
    below = np.isfinite(pts).all(axis=-1) & (pts[..., 2] < centre_z[None, :, None])
    return pts[below], res


def _check_no_gouge(g: sp.Expr, rb: float, lo: float, hi: float) -> None:
    """The ball fits every hollow of the meridian: where z = g(x) curves up (g″ > 0,
    the material below), its radius of curvature (1 + g′²)^{3/2}/g″ must exceed ρ_b,
    or the offset path loops and the ball cuts into the surface beside the contact."""
    f = sp.lambdify(t, [sp.diff(g, t), sp.diff(g, t, 2)], "numpy")
    xs = np.linspace(lo, hi, 2001)
    d1, d2 = (np.broadcast_to(np.asarray(v, float), xs.shape) for v in f(xs))
    if not (np.isfinite(d1).all() and np.isfinite(d2).all()):
        raise ConjugateError("ball path: the profile has no finite slope or curvature "
                             f"somewhere on x ∈ [{lo:g}, {hi:g}]; valid: a smooth profile")
    with np.errstate(divide="ignore"):
        radius = np.where(d2 > 0, (1 + d1 ** 2) ** 1.5 / np.where(d2 > 0, d2, 1), np.inf)
    k = int(np.argmin(radius))
    if radius[k] <= rb:
        raise ConjugateError(
            f"ball path: the ball (radius {rb:g}) does not fit the hollow of the profile at "
            f"x = {xs[k]:.4g}, whose radius of curvature is {radius[k]:.4g}: it would gouge "
            f"the surface; valid: a ball radius < {radius[k]:.4g}")
