"""Key-based cubic splines: Hermite, Catmull–Rom and Kochanek–Bartels (TCB).

All three are piecewise cubic Hermite curves through their keys; they differ only in
how the tangents at the keys are chosen. Each segment i runs from key i to key i+1 and
uses the *outgoing* tangent of key i and the *incoming* tangent of key i+1 (equal for
Hermite and Catmull–Rom, different for Kochanek–Bartels with continuity or bias).

Domains: keys sit at parameters 0, 1, …, n−1 unless strictly increasing ``times`` are
given, in which case key i sits at ``times[i]`` and the domain is (times[0],
times[-1]). The end keys get tangents from phantom keys mirrored through the end
points (P₋₁ = 2P₀ − P₁), so a two-key spline is a straight segment.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_points, as_times, per_key
from kinegraph.motion.curves import Curve, segment_index


def hermite_basis(s: np.ndarray, order: int) -> tuple[np.ndarray, ...]:
    """Cubic Hermite basis (h00, h10, h01, h11) at local s in [0, 1], or its derivative."""
    if order == 0:
        s2, s3 = s * s, s * s * s
        return 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
    if order == 1:
        s2 = s * s
        return 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
    return 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2


class PiecewiseCubic(Curve):
    """Cubic Hermite segments between keys, with tangents per segment end.

    ``out_tangents[i]`` and ``in_tangents[i]`` are derivatives with respect to the
    *local* segment parameter s ∈ [0, 1] (that is, already multiplied by the segment's
    duration): segment i uses out_tangents[i] at its start and in_tangents[i+1] at its
    end. This is the engine behind :class:`Hermite`, :class:`CatmullRom` and
    :class:`KochanekBartels`.
    """

    def __init__(self, times: np.ndarray, points: np.ndarray, out_tangents: np.ndarray,
                 in_tangents: np.ndarray):
        self.times = times
        self.points = points
        self.out_tangents = out_tangents
        self.in_tangents = in_tangents
        self.dim = points.shape[1]
        self.domain = (float(times[0]), float(times[-1]))

    @property
    def breakpoints(self) -> np.ndarray:
        return self.times.copy()

    def _evaluate(self, u, order):
        i = segment_index(self.times, u)
        h = self.times[i + 1] - self.times[i]
        s = (u - self.times[i]) / h
        b00, b10, b01, b11 = (b[:, None] for b in hermite_basis(s, order))
        value = (b00 * self.points[i] + b10 * self.out_tangents[i]
                 + b01 * self.points[i + 1] + b11 * self.in_tangents[i + 1])
        # d/du = (1/h) d/ds for each derivative order
        return value / h[:, None] ** order


def _key_times(times, count: int, what: str) -> np.ndarray:
    return np.arange(count, dtype=np.float64) if times is None else as_times(times, count,
                                                                              what)


def _with_phantoms(points: np.ndarray) -> np.ndarray:
    """Keys padded with mirrored phantom keys at both ends → (n+2, dim)."""
    return np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])


class Hermite(PiecewiseCubic):
    """Cubic Hermite spline through ``points`` with the given ``tangents``.

    ``points`` and ``tangents`` are (n, dim), n ≥ 2; ``tangents[i]`` is the derivative
    d curve / du at key i, in units per unit of parameter (per second when ``times``
    are seconds). Keys sit at 0..n−1 or at ``times``.
    """

    def __init__(self, points, tangents, times=None):
        pts = as_points(points, "Hermite points", min_count=2)
        tan = as_points(tangents, "Hermite tangents")
        if tan.shape != pts.shape:
            raise MotionError(f"Hermite: tangents have shape {tan.shape} but points have "
                              f"{pts.shape}; give one tangent per point")
        t = _key_times(times, pts.shape[0], "Hermite times")
        self.tangents = tan
        h = np.diff(t)
        # local tangents = global derivative × segment duration; the last key's
        # outgoing and the first key's incoming tangents are never used
        out_local = np.vstack([tan[:-1] * h[:, None], tan[-1:]])
        in_local = np.vstack([tan[:1], tan[1:] * h[:, None]])
        super().__init__(t, pts, out_local, in_local)


class CatmullRom(PiecewiseCubic):
    """Catmull–Rom spline that passes through every key.

    ``alpha`` sets the knot spacing used to shape the segments: 0 uniform (the
    classic spline, tangent (P_{i+1} − P_{i−1}) / 2), 0.5 centripetal (default; no
    cusps or self-intersections within a segment), 1 chordal. Whatever alpha, key i
    sits at parameter i (or ``times[i]``): alpha changes the shape, not the timing.
    The curve is C1 in its knot parametrization; in the key parametrization used here
    the speed may change across a key when alpha > 0 (the direction does not). Use
    :class:`ArcLength` for an even pace.
    """

    def __init__(self, points, alpha: float = 0.5, times=None):
        pts = as_points(points, "CatmullRom points", min_count=2)
        given = alpha
        try:
            alpha = float(alpha)
        except (TypeError, ValueError, OverflowError):
            alpha = float("nan")
        if not 0.0 <= alpha <= 1.0:
            raise MotionError(f"CatmullRom alpha {given!r} must be in [0, 1] (0 uniform, "
                              "0.5 centripetal, 1 chordal)")
        self.alpha = alpha
        t = _key_times(times, pts.shape[0], "CatmullRom times")
        ext = _with_phantoms(pts)
        chords = np.linalg.norm(np.diff(ext, axis=0), axis=1)
        if np.any(chords[1:-1] == 0.0):
            i = int(np.flatnonzero(chords[1:-1] == 0.0)[0])
            raise MotionError(f"CatmullRom: keys {i} and {i + 1} are the same point "
                              f"{pts[i].tolist()}; consecutive keys must differ")
        # knot intervals d_j between ext[j] and ext[j+1] (j = 0..n), in the alpha metric
        d = chords ** alpha
        p_prev, p_here, p_next = ext[:-2], ext[1:-1], ext[2:]
        d_prev, d_next = d[:-1, None], d[1:, None]
        # derivative at each key w.r.t. the non-uniform knot parameter
        tangent = ((p_here - p_prev) / d_prev - (p_next - p_prev) / (d_prev + d_next)
                   + (p_next - p_here) / d_next)
        # segment i spans knot length d[i+1]; scale to the local parameter s ∈ [0, 1]
        seg = d[1:-1, None]
        out_local = np.vstack([tangent[:-1] * seg, tangent[-1:]])
        in_local = np.vstack([tangent[:1], tangent[1:] * seg])
        super().__init__(t, pts, out_local, in_local)


def tcb_tangents(points: np.ndarray, times: np.ndarray, tension: np.ndarray,
                 continuity: np.ndarray, bias: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kochanek–Bartels (out, in) tangents per key in local segment units → 2 × (n, dim).

    With keys unevenly spaced in time the tangents are rescaled by 2·h/(h_prev + h_next)
    (Kochanek & Bartels 1984) so that speed stays continuous across a key.
    """
    ext = _with_phantoms(points)
    back = ext[1:-1] - ext[:-2]      # P_i − P_{i−1}
    ahead = ext[2:] - ext[1:-1]      # P_{i+1} − P_i
    t, c, b = (x[:, None] for x in (tension, continuity, bias))
    out_t = ((1 - t) * (1 + c) * (1 + b) / 2 * back + (1 - t) * (1 - c) * (1 - b) / 2 * ahead)
    in_t = ((1 - t) * (1 - c) * (1 + b) / 2 * back + (1 - t) * (1 + c) * (1 - b) / 2 * ahead)
    h = np.diff(times)
    h_prev = np.concatenate([h[:1], h])   # mirrored phantoms have the neighbour's spacing
    h_next = np.concatenate([h, h[-1:]])
    out_t = out_t * (2 * h_next / (h_prev + h_next))[:, None]
    in_t = in_t * (2 * h_prev / (h_prev + h_next))[:, None]
    return out_t, in_t


class KochanekBartels(PiecewiseCubic):
    """Kochanek–Bartels (TCB) spline through ``points``.

    ``tension``, ``continuity`` and ``bias`` are numbers in [−1, 1], one for all keys
    or one per key. All zero gives the uniform Catmull–Rom spline (alpha = 0).
    Tension > 0 tightens the curve at a key, continuity ≠ 0 makes a corner, bias > 0
    overshoots along the incoming direction. Keys at 0..n−1 or at ``times``.
    """

    def __init__(self, points, tension=0.0, continuity=0.0, bias=0.0, times=None):
        pts = as_points(points, "KochanekBartels points", min_count=2)
        n = pts.shape[0]
        t = _key_times(times, n, "KochanekBartels times")
        params = {}
        for name, value in (("tension", tension), ("continuity", continuity),
                            ("bias", bias)):
            array = per_key(value, n, f"KochanekBartels {name}")
            if np.any(np.abs(array) > 1):
                i = int(np.flatnonzero(np.abs(array) > 1)[0])
                raise MotionError(f"KochanekBartels {name} of key {i} is {array[i]:g}; "
                                  "it must lie in [-1, 1]")
            params[name] = array
        self.tension, self.continuity, self.bias = (params["tension"],
                                                    params["continuity"], params["bias"])
        out_t, in_t = tcb_tangents(pts, t, self.tension, self.continuity, self.bias)
        super().__init__(t, pts, out_t, in_t)
