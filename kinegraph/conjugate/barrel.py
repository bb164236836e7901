"""The barrel cam with an offset translating roller: closed form, boundary curves
on the drum, and the grooved drum as a part.

The cam turns by θ about z. The roller (radius R_r) is a cylinder whose axis is the
fixed line y = −a, z = s(θ) parallel to x: a point of it is X = (u, −a + R_r cos v,
s + R_r sin v) in the fixed frame, u the distance along the axis, v the angle about
it. In the cam frame the point is Rz(−θ)·X. Its velocity relative to the cam is
(−a + R_r cos v, −u, s′) and the roller's normal is (0, cos v, sin v), so the
condition of contact is

    u = s′(θ)·tan v,

which does not involve the offset a. The groove meets the drum x² + y² = R² where
u² + (R_r cos v − a)² = R²; eliminating u gives, for each θ, the quartic in c = cos v

    R_r²·c⁴ − 2·a·R_r·c³ + (a² − R² − s′²)·c² + s′² = 0,

of which two roots lie in [−1, 1]: the lower boundary curve f1 and the upper f2.
Lengths in scene units, angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.machining import CUT_COLOR, cylinder_blank, swept_by_matrices
from kinegraph.errors import ConjugateError
from kinegraph.geometry.booleans import difference
from kinegraph.geometry.mesh import Mesh


def _params(cam) -> tuple:
    p = cam.params
    if cam.kind != "barrel cam":
        raise ConjugateError(f"expected a barrel cam (kinegraph.conjugate.cams.barrel_cam), "
                             f"not a {cam.kind}")
    return p["lift"], p["cam_radius"], p["roller_radius"], p["roller_length"], p["offset"]


def to_cam_frame(u, v, theta, lift, roller_radius: float, offset: float) -> np.ndarray:
    """(..., 3) roller points X(u, v) at cam angle θ, in the cam frame: Rz(−θ)·X."""
    u, v, theta = np.broadcast_arrays(*(np.asarray(x, float) for x in (u, v, theta)))
    x = u
    y = -offset + roller_radius * np.cos(v)
    z = lift(theta) + roller_radius * np.sin(v)
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * x + s * y, -s * x + c * y, z], axis=-1)


def flank_closed_form(lift, roller_radius: float, offset: float, u, theta):
    """The two contact angles v = atan2(u, s′) and v + π at each (u, θ), with the
    points they give in the cam frame: ``(v (..., 2), points (..., 2, 3))``."""
    u, theta = np.broadcast_arrays(np.asarray(u, float), np.asarray(theta, float))
    ds = lift.derivative(theta)
    v0 = np.arctan2(u, ds)
    v = np.stack([v0, v0 + math.pi], axis=-1)
    pts = to_cam_frame(u[..., None], v, theta[..., None], lift, roller_radius, offset)
    return v, pts


@dataclass(frozen=True)
class BoundaryCurves:
    """Where the groove meets the drum x² + y² = R², at each cam angle ``theta``:
    ``lower`` (f1) and ``upper`` (f2) as (N, 3) points in the cam frame, with the
    roller parameters (u, v) of each (NaN where no valid root exists)."""

    theta: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    u: np.ndarray          # (N, 2): lower, upper
    v: np.ndarray          # (N, 2)

    @property
    def f1(self) -> np.ndarray:
        """Heights of the lower boundary curve."""
        return self.lower[:, 2]

    @property
    def f2(self) -> np.ndarray:
        """Heights of the upper boundary curve."""
        return self.upper[:, 2]


def quartic_coefficients(lift, cam_radius: float, roller_radius: float, offset: float,
                         theta) -> np.ndarray:
    """(N, 5) coefficients, highest power first, of the quartic in cos v at each θ."""
    ds = np.atleast_1d(lift.derivative(np.asarray(theta, float)))
    rr, a, big = float(roller_radius), float(offset), float(cam_radius)
    one = np.ones_like(ds)
    return np.stack([rr * rr * one, -2 * a * rr * one, a * a - big * big - ds * ds,
                     0 * ds, ds * ds], axis=1)


def _quartic_roots(coef: np.ndarray) -> np.ndarray:
    """All four complex roots of each row of ``coef`` at once: the eigenvalues of the
    companion matrices (what numpy.roots does for one polynomial), then two Newton
    steps on the real parts (three), which restore the digits a near-double root loses."""
    monic = coef[:, 1:] / coef[:, :1]
    n = len(coef)
    comp = np.zeros((n, 4, 4))
    comp[:, 0, :] = -monic
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
    roots = np.linalg.eigvals(comp)
    real = roots.real.copy()
    for _ in range(3):
        val = sum(coef[:, [4 - k]] * real ** k for k in range(5))
        der = sum(k * coef[:, [4 - k]] * real ** (k - 1) for k in range(1, 5))
        step = np.where(np.abs(der) > 1e-300, val / np.where(der == 0, 1, der), 0.0)
        real = real - step
    return real + 1j * roots.imag


def boundary_curves(cam, theta=None, count: int = 721) -> BoundaryCurves:
    """f1(θ) and f2(θ) of a barrel cam (:func:`~kinegraph.conjugate.cams.barrel_cam`),
    from the quartic in cos v solved for every θ at once (``count`` angles over the
    lift law unless ``theta`` is given)."""
    lift, big, rr, _depth, a = _params(cam)
    theta = (np.linspace(lift.start, lift.end, int(count)) if theta is None
             else np.atleast_1d(np.asarray(theta, float)))
    ds = lift.derivative(theta)
    roots = _quartic_roots(quartic_coefficients(lift, big, rr, a, theta))
    scale = max(1.0, big)
    c = roots.real
    ok = (np.abs(roots.imag) < 1e-7) & (np.abs(c) <= 1 + 1e-12) & (np.abs(c) > 1e-300)
    c = np.clip(c, -1.0, 1.0)
    # the sign of sin v that makes u = s′·tan v positive (the roller is on +x)
    sin_v = np.sign(ds[:, None] * c) * np.sqrt(1 - c * c)
    v = np.arctan2(sin_v, c)
    u = ds[:, None] * sin_v / np.where(c == 0, 1, c)
    ok &= u > 0
    # in a dwell (s′ = 0) the double root is c = 0: the flanks v = ±π/2, u from |r| = R
    dwell = np.abs(ds) < 1e-12 * scale
    z = np.where(ok, lift(theta)[:, None] + rr * np.sin(v), np.nan)
    order = np.argsort(np.where(ok, z, np.inf), axis=1)[:, :2]
    pick = np.take_along_axis
    u2, v2, ok2 = pick(u, order, 1), pick(v, order, 1), pick(ok, order, 1)
    u2 = np.where(ok2, u2, np.nan)
    v2 = np.where(ok2, v2, np.nan)
    if dwell.any():
        u2[dwell] = math.sqrt(max(big * big - a * a, 0.0))
        v2[dwell] = [-math.pi / 2, math.pi / 2]
    pts = to_cam_frame(u2, v2, theta[:, None], lift, rr, a)
    return BoundaryCurves(theta, pts[:, 0], pts[:, 1], u2, v2)


def roller_matrices(cam, theta) -> list[np.ndarray]:
    """4×4 placements, in the cam frame, of a tool along +x whose flat end is at the
    groove's floor (radius R − depth) on the roller's axis, at each cam angle θ:
    Rz(−θ)·Trans(R − depth, −a, s(θ))·Ry(π/2)."""
    lift, big, _rr, depth, a = _params(cam)
    out = []
    ry = np.array([[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1.0]])
    for th, s in zip(np.atleast_1d(theta), lift(np.atleast_1d(theta))):
        c, si = math.cos(th), math.sin(th)
        rz = np.array([[c, si, 0, 0], [-si, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        tr = np.eye(4)
        tr[:3, 3] = (big - depth, -a, s)
        out.append(rz @ tr @ ry)
    return out


def grooved_drum(cam, poses: int = 240, segments: int = 128) -> Mesh:
    """The barrel cam as a part, in the cam frame: a drum of the cam's radius with the
    groove cut by the roller's solid (the flat-ended cylinder (2R_r, 0, R_r, 0, 0, 0),
    its end at the groove's floor), swept by the convex hulls of ``poses``
    consecutive roller positions over the lift law and subtracted with manifold3d.

    The envelope solver's trimmed solid of this tool is open where the roller's end
    disc meets the contact line (|a| < R_r), so the hull sweep is used throughout: its
    error is the chord of the path, R·(Δθ)²/8 (0.017 for R = 50 and 240 poses)."""
    lift, big, rr, depth, _a = _params(cam)
    s_all = lift(np.linspace(lift.start, lift.end, 721))
    lo, hi = float(np.nanmin(s_all)) - 2.5 * rr, float(np.nanmax(s_all)) + 2.5 * rr
    drum = cylinder_blank(big, hi - lo, base=(0.0, 0.0, lo), segments=segments,
                          name="barrel cam")
    tool = GenericCutter.flat(2 * rr, h=depth + 0.25 * big, name="roller").to_mesh(48)
    theta = np.linspace(lift.start, lift.end, int(poses))
    swept = swept_by_matrices(tool.with_color(CUT_COLOR), roller_matrices(cam, theta))
    return difference(drum, swept, name="grooved drum")
