"""Interpolation kernels of keyframe channels: step, linear/slerp, Bézier and TCB.

Each rule is written once, here, as a function on arrays of rows. A channel's keys are
turned once into a :class:`Segments` table (one row per segment between two keys);
:meth:`Segments.evaluate` then interpolates any number of (segment, time) rows in one
pass. :class:`~kinegraph.motion.channel.Channel` evaluates its own table and
:class:`~kinegraph.motion.channel.ChannelBatch` the tables of thousands of channels
laid end to end, so both give the same values bit for bit.

A segment's interpolation is the one of its first key:

``"step"``    the first key's value;
``"linear"``  the straight line between the keys (for rotations: slerp, the shortest
              arc between the quaternions);
``"bezier"``  a cubic Bézier in the (time, value) plane through the first key's
              out-handle and the second key's in-handle;
``"tcb"``     a cubic Hermite segment with Kochanek–Bartels tangents.

Rotation values of "bezier" and "tcb" segments are interpolated per component and
renormalized. At a key's time the key's own value is returned unchanged (no rounding
from a formula or a renormalization), and at or after the segment's end the second
key's value: a channel holds its last key.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kinegraph.motion.hermite import hermite_basis, tcb_tangents
from kinegraph.motion.quaternion import slerp
from kinegraph.vectors import unit_rows

INTERPOLATIONS = ("step", "linear", "bezier", "tcb")
STEP, LINEAR, BEZIER, TCB = range(4)  # codes of INTERPOLATIONS, for fast masks


def lerp(v0: np.ndarray, v1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Straight line: rows v0 (K, dim) at s = 0 to v1 at s = 1, s (K,)."""
    return v0 + s[:, None] * (v1 - v0)


def cubic_bezier(controls: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Cubic Bézier rows with control values (K, 4, dim) at parameters s (K,)
    (Bernstein form; exact at s = 0 and s = 1)."""
    r = (1.0 - s)[:, None]
    s = s[:, None]
    c0, c1, c2, c3 = (controls[:, j] for j in range(4))
    return r * r * r * c0 + 3 * r * r * s * c1 + 3 * r * s * s * c2 + s * s * s * c3


def bezier_parameter(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Bézier parameter s with x(s) = t for each row of control times x (K, 4), t (K,).

    x(s) is non-decreasing (its control times are ordered), so a Newton iteration
    kept inside a shrinking bracket [lo, hi] (bisecting whenever Newton would leave
    it) always converges, usually in a handful of steps. A row stops changing once it
    has converged, so its result does not depend on the other rows it is solved with.
    """
    # power form x(s) = a s³ + b s² + c s + d
    a = x[:, 3] - 3 * x[:, 2] + 3 * x[:, 1] - x[:, 0]
    b = 3 * x[:, 2] - 6 * x[:, 1] + 3 * x[:, 0]
    c = 3 * (x[:, 1] - x[:, 0])
    d = x[:, 0]
    span = x[:, 3] - x[:, 0]
    s = np.clip((t - d) / span, 0.0, 1.0)
    lo = np.zeros_like(s)
    hi = np.ones_like(s)
    tolerance = 1e-14 * np.maximum(np.abs(x).max(axis=1), 1.0)
    for _ in range(60):
        f = ((a * s + b) * s + c) * s + d - t
        open_ = np.abs(f) > tolerance
        if not np.any(open_):
            break
        lo = np.where(f < 0, s, lo)
        hi = np.where(f > 0, s, hi)
        slope = (3 * a * s + 2 * b) * s + c
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = s - f / slope
        inside = (slope > 0) & (newton > lo) & (newton < hi)
        s = np.where(open_, np.where(inside, newton, 0.5 * (lo + hi)), s)
    # the segment ends are exact (no iteration residue at the keys)
    s[t <= x[:, 0]] = 0.0
    s[t >= x[:, 3]] = 1.0
    return s


def hermite_segment(v0, m0, v1, m1, s: np.ndarray) -> np.ndarray:
    """Cubic Hermite rows from v0 (tangent m0) to v1 (tangent m1), tangents in units
    of the local parameter s ∈ [0, 1] (K,); all value arrays (K, dim)."""
    b00, b10, b01, b11 = (b[:, None] for b in hermite_basis(s, 0))
    return b00 * v0 + b10 * m0 + b01 * v1 + b11 * m1


def bezier_controls(times: np.ndarray, values: np.ndarray, out_handles: np.ndarray,
                    in_handles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Control times (K−1, 4) and values (K−1, 4, dim) of the Bézier segments between
    K keys, from (dt, dvalue) handle rows (K, 1 + dim).

    Handles that overlap in time would make a segment run backwards: both are shortened
    by the same factor until they just meet (as Blender does).
    """
    out_h, in_h = out_handles[:-1].copy(), in_handles[1:].copy()
    h = np.diff(times)
    reach = out_h[:, 0] - in_h[:, 0]
    with np.errstate(over="ignore", divide="ignore"):   # only where reach > h is it kept
        shrink = np.where(reach > h, h / np.where(reach > 0, reach, 1.0), 1.0)
    out_h *= shrink[:, None]
    in_h *= shrink[:, None]
    x = np.column_stack([times[:-1], times[:-1] + out_h[:, 0], times[1:] + in_h[:, 0],
                         times[1:]])
    v = np.stack([values[:-1], values[:-1] + out_h[:, 1:], values[1:] + in_h[:, 1:],
                  values[1:]], axis=1)
    return x, v


@dataclass(frozen=True)
class Segments:
    """Segments between keys, one row each, ready to interpolate.

    ``kinds`` (S,) codes of :data:`INTERPOLATIONS`; ``t0``, ``t1`` (S,) the segment's
    key times in seconds; ``v0``, ``v1`` (S, dim) its key values; ``bezier_x`` (S, 4)
    and ``bezier_v`` (S, 4, dim) its Bézier control times and values; ``tangent_out``
    and ``tangent_in`` (S, dim) its TCB tangents at t0 and t1 (per unit of the local
    parameter); ``rotation`` (S,) whether its values are quaternions (w, x, y, z).
    """

    kinds: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    v0: np.ndarray
    v1: np.ndarray
    bezier_x: np.ndarray
    bezier_v: np.ndarray
    tangent_out: np.ndarray
    tangent_in: np.ndarray
    rotation: np.ndarray

    @classmethod
    def from_keys(cls, times, values, kinds, out_handles, in_handles, tension, continuity,
                  bias, rotation: bool) -> Segments:
        """The K − 1 segments between K checked keys: times (K,), values (K, dim),
        kinds (K,) codes, handles (K, 1 + dim) as (dt, dvalue), TCB parameters (K,).

        One key gives one held segment (a step of unit length), so every channel has
        at least one row to look up.
        """
        count, dim = values.shape
        if count == 1:
            return cls(np.array([STEP]), times.copy(), times + 1.0, values.copy(),
                       values.copy(), np.zeros((1, 4)), np.zeros((1, 4, dim)),
                       np.zeros((1, dim)), np.zeros((1, dim)), np.array([bool(rotation)]))
        bezier_x, bezier_v = bezier_controls(times, values, out_handles, in_handles)
        tcb_out, tcb_in = tcb_tangents(values, times, tension, continuity, bias)
        return cls(np.asarray(kinds[:-1]), times[:-1], times[1:], values[:-1], values[1:],
                   bezier_x, bezier_v, tcb_out[:-1], tcb_in[1:],
                   np.full(count - 1, bool(rotation)))

    @classmethod
    def concatenate(cls, parts: Sequence[Segments]) -> Segments:
        """All rows of ``parts`` (of one value size), end to end."""
        return cls(*(np.concatenate([getattr(p, name) for p in parts])
                     for name in cls.__dataclass_fields__))

    def __len__(self) -> int:
        return self.kinds.shape[0]

    def evaluate(self, g: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Values (K, dim) of segments ``g`` (K,) at times ``t`` (K,) in seconds, each
        at or after its segment's start (callers clamp to the channel's first key)."""
        t0, t1 = self.t0[g], self.t1[g]
        s = (t - t0) / (t1 - t0)
        kinds = self.kinds[g]
        out = self.v0[g]  # a fresh copy: step segments and rows at a segment's start
        end = t >= t1
        inner = (s > 0) & ~end
        m = inner & (kinds == LINEAR)
        if np.any(m):
            rot = m & self.rotation[g]
            flat = m & ~rot
            if np.any(rot):
                out[rot] = slerp(self.v0[g[rot]], self.v1[g[rot]], s[rot])
            if np.any(flat):
                out[flat] = lerp(self.v0[g[flat]], self.v1[g[flat]], s[flat])
        m = inner & (kinds == BEZIER)
        if np.any(m):
            gm = g[m]
            out[m] = cubic_bezier(self.bezier_v[gm], bezier_parameter(self.bezier_x[gm], t[m]))
        m = inner & (kinds == TCB)
        if np.any(m):
            gm = g[m]
            out[m] = hermite_segment(self.v0[gm], self.tangent_out[gm], self.v1[gm],
                                     self.tangent_in[gm], s[m])
        smooth = inner & ((kinds == BEZIER) | (kinds == TCB)) & self.rotation[g]
        if np.any(smooth):
            out[smooth] = unit_rows(out[smooth])
        if np.any(end):
            out[end] = self.v1[g[end]]
        return out
