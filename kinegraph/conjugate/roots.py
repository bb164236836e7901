"""Roots of the condition of contact along the solved parameter.

Two ways to a root, shared by the envelope scan and the fold finder:

* :func:`regula_falsi`: every sign-change bracket refined at once by the
  Illinois variant of regula falsi (iterations over arrays; converged brackets
  leave the working set);
* closed forms on a parallel circle of a surface of revolution, where the
  condition of contact is exactly con(v) = A cos v + B sin v + C = R cos(v − φ) + C
  with R = √(A² + B²), φ = atan2(B, A): two roots φ ∓ acos(−C/R) while R > |C|
  (:func:`circle_roots`), one double root where they merge, R = |C|
  (:func:`double_root`), none beyond.

``con_at(g, v, ti)`` callbacks evaluate con on circles g at angles v (radians)
and time-sample indices ti; con is a length² per second (n·v₂, unnormalized).
"""

from __future__ import annotations

import math

import numpy as np


def regula_falsi(fn, a, b, fa, fb, xtol: float, max_iter: int = 100):
    """Every bracket [a, b] (fa·fb ≤ 0) refined at once by the Illinois variant of
    regula falsi; ``fn(idx, x)`` evaluates the function of brackets ``idx`` at x.
    Converged brackets leave the working set. Returns (roots, iterations)."""
    a, b, fa, fb = (np.array(x, dtype=np.float64) for x in (a, b, fa, fb))
    out = np.where(fb == 0.0, b, np.where(fa == 0.0, a, np.nan))
    ftol = 1e-15 * np.maximum(np.abs(fa), np.abs(fb))
    active = np.flatnonzero(np.isnan(out))
    iters = 0
    for iters in range(1, max_iter + 1):  # noqa: B007 — the count is returned after the loop
        if len(active) == 0:
            break
        A, B, FA, FB = a[active], b[active], fa[active], fb[active]
        x = B - FB * (B - A) / (FB - FA)
        # keep x inside the bracket even when the secant is ill-conditioned
        bad = ~np.isfinite(x) | (x < np.minimum(A, B)) | (x > np.maximum(A, B))
        x[bad] = 0.5 * (A[bad] + B[bad])
        fx = fn(active, x)
        cross = np.signbit(fx) != np.signbit(FB)
        # The bracket becomes [B, x] when the sign changed between B and x; else it
        # stays [A, x] and FA is halved (Illinois), so A is not kept for ever.
        new_a = np.where(cross, B, A)
        a[active] = new_a
        fa[active] = np.where(cross, FB, 0.5 * FA)
        b[active], fb[active] = x, fx
        done = (np.abs(fx) <= ftol[active]) | (np.abs(x - new_a) <= xtol)
        out[active[done]] = x[done]
        active = active[~done]
    if len(active):
        out[active] = b[active]
    return out, iters


def trig_coefficients(con_at, g, ti):
    """A, B, C of con(v) = A cos v + B sin v + C on the circles (g, t_i)."""
    c0 = con_at(g, np.zeros_like(g), ti)
    c1 = con_at(g, np.full_like(g, math.pi / 2), ti)
    c2 = con_at(g, np.full_like(g, math.pi), ti)
    c_ = 0.5 * (c0 + c2)
    return 0.5 * (c0 - c2), c1 - c_, c_


def trig_model_holds(con_at, g, ti) -> bool:
    """True when con(v) = A cos v + B sin v + C on the circles (g, t_i) (checked
    at two more angles), as for every surface of revolution."""
    if len(g) == 0:
        return False
    A, B, C = trig_coefficients(con_at, g, ti)
    scale = np.abs(A) + np.abs(B) + np.abs(C) + 1e-300
    for v in (1.0, 4.2):
        pred = A * math.cos(v) + B * math.sin(v) + C
        actual = con_at(g, np.full_like(g, v), ti)
        if np.max(np.abs(pred - actual) / scale) > 1e-8:
            return False
    return True


def circle_roots(A, B, C, R=None):
    """The two roots (radians, not wrapped) of con(v) = A cos v + B sin v + C on
    circles where R = √(A² + B²) > |C|: con = R cos(v − φ) + C rises through zero
    at φ − θ and falls at φ + θ, θ = acos(−C/R)."""
    R = np.hypot(A, B) if R is None else R
    phase = np.arctan2(B, A)
    theta = np.arccos(np.clip(-C / R, -1.0, 1.0))
    return phase - theta, phase + theta


def double_root(A, B, C):
    """Where the two roots of con(v) = A cos v + B sin v + C merge (R = |C|), in
    [0, 2π): the maximum of con at φ when C < 0, its minimum at φ + π when C > 0."""
    return np.mod(np.arctan2(B, A) + np.where(C > 0, math.pi, 0.0), 2 * math.pi)


def recover_close_roots(p, con_at) -> int:
    """Roots the scan missed because they lie closer together than its step
    (near a fold), found in closed form on circles where con is first-order
    trigonometric: v = atan2(B, A) ∓ acos(−C/R). Returns how many circles gained
    roots."""
    if not p.periodic or len(p.labels) != 2:
        return 0
    gi, ti = np.nonzero((p.count == 0) & ~p.sliding)
    if len(gi) == 0:
        return 0
    g = p.grid[gi]
    sample = np.linspace(0, len(g) - 1, min(len(g), 64)).astype(int)
    if not trig_model_holds(con_at, g[sample], ti[sample]):
        return 0
    A, B, C = trig_coefficients(con_at, g, ti)
    R = np.hypot(A, B)
    has = np.abs(C) * (1 + 1e-12) < R
    if not has.any():
        return 0
    gi, ti, A, B, C, R = (x[has] for x in (gi, ti, A, B, C, R))
    rising, falling = circle_roots(A, B, C, R)
    s0, s1 = p.surface.v_range
    period = s1 - s0
    p.roots[gi, ti, 0] = s0 + np.mod(rising - s0, period)
    p.roots[gi, ti, 1] = s0 + np.mod(falling - s0, period)
    p.count[gi, ti] = 2
    return int(len(gi))


