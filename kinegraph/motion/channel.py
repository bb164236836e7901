"""Keyframe channels: the keys of one animated property (a Blender F-curve, a glTF sampler).

A :class:`Channel` is plain data — key times (seconds), key values, an interpolation
per key and, for Bézier keys, handles — and evaluating it is a pure function of that
data and time. Each key's interpolation applies to the segment that *follows* it:

``"step"``    hold the key's value until the next key;
``"linear"``  straight line (for rotation channels: slerp, the shortest arc);
``"bezier"``  a cubic Bézier in the (time, value) plane through the key's out-handle
              and the next key's in-handle (Blender's F-curve segment);
``"tcb"``     Kochanek–Bartels with the keys' tension, continuity and bias.

Handles are (dt, dvalue) offsets from their key by default (``handles="relative"``;
dt ≥ 0 for out-handles and ≤ 0 for in-handles), or absolute (time, value) points with
``handles="absolute"``. Missing handles are automatic: one third of the neighbouring
interval in time, along the slope between the neighbours, flat at the end keys and
at local extrema (Blender's "auto clamped"), so two Bézier keys ease in and out.
Handles longer than their segment are shortened (as Blender does) so time never runs
backwards inside a segment.

Before the first key and after the last one a channel holds the end values; at a
key's time it gives that key's value exactly. The interpolation formulas live in
:mod:`kinegraph.motion.interpolants`, shared with :class:`ChannelBatch`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinegraph.errors import MotionError
from kinegraph.motion._arrays import as_params, flag, per_key
from kinegraph.motion.curves import segment_index
from kinegraph.motion.interpolants import INTERPOLATIONS, Segments
from kinegraph.motion.quaternion import align_hemisphere, quat_normalize


@dataclass(frozen=True)
class Key:
    """One keyframe: ``time`` in seconds, ``value`` a number or a vector.

    ``interpolation`` applies to the segment after this key; ``in_handle`` and
    ``out_handle`` are (dt, dvalue) offsets (or absolute points, see :class:`Channel`)
    used by "bezier" segments, None for automatic; ``tension``, ``continuity`` and
    ``bias`` (in [−1, 1]) are used by "tcb" segments.
    """

    time: float
    value: Any
    interpolation: str = "linear"
    in_handle: Any = None
    out_handle: Any = None
    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0


class Channel:
    """Keyframes of one property.

    Parameters
    ----------
    times : (K,) strictly increasing key times in seconds.
    values : (K,) numbers or (K, dim) vectors (for ``rotation=True``: (K, 4)
        quaternions w, x, y, z).
    interpolation : one of :data:`INTERPOLATIONS` for all keys, or a list per key.
    rotation : values are rotations; "linear" becomes slerp, "bezier"/"tcb" interpolate
        the components and renormalize (as Blender does for quaternion F-curves).
    in_handles, out_handles : per key (dt, dvalue) or None (automatic); see the module
        docstring. ``handles="absolute"`` reads them as (time, value) points.
    tension, continuity, bias : for "tcb" keys, one number or one per key.

    Attributes (plain data; exporters read them): ``times`` (K,), ``values`` (K, dim),
    ``interpolations`` (tuple of str per key), ``in_handles``/``out_handles``
    (K, 1 + dim: dt then dvalue, resolved), ``tension``/``continuity``/``bias`` (K,),
    ``rotation``, ``dim``, ``domain`` (first time, last time), ``name``, and
    ``segments`` (the :class:`~kinegraph.motion.interpolants.Segments` table the
    channel evaluates, derived from the rest).
    """

    def __init__(self, times, values, interpolation="linear", *, rotation: bool = False,
                 in_handles=None, out_handles=None, handles: str = "relative",
                 tension=0.0, continuity=0.0, bias=0.0, name: str = "channel"):
        self.name = str(name)
        self.rotation = flag(rotation, f"channel {self.name!r} rotation")
        self.times = self._read_times(times)
        count = self.times.shape[0]
        self.values = self._read_values(values, count)
        self.dim = self.values.shape[1]
        self.interpolations = self._read_interpolations(interpolation, count)
        self.tension = self._read_tcb("tension", tension, count)
        self.continuity = self._read_tcb("continuity", continuity, count)
        self.bias = self._read_tcb("bias", bias, count)
        if handles not in ("relative", "absolute"):
            raise MotionError(f"channel {self.name!r}: handles={handles!r}; use 'relative' "
                              "((dt, dvalue) offsets) or 'absolute' ((time, value) points)")
        auto_in, auto_out = self._auto_handles()
        self.in_handles = self._read_handles(in_handles, auto_in, handles, "in")
        self.out_handles = self._read_handles(out_handles, auto_out, handles, "out")
        for array in (self.times, self.values, self.in_handles, self.out_handles,
                      self.tension, self.continuity, self.bias):
            array.setflags(write=False)
        self.domain = (float(self.times[0]), float(self.times[-1]))
        kinds = np.array([INTERPOLATIONS.index(k) for k in self.interpolations])
        self.segments = Segments.from_keys(self.times, self.values, kinds, self.out_handles,
                                           self.in_handles, self.tension, self.continuity,
                                           self.bias, self.rotation)

    # -- construction ---------------------------------------------------------------
    @classmethod
    def from_keys(cls, keys: Sequence[Key], *, rotation: bool = False,
                  handles: str = "relative", name: str = "channel") -> Channel:
        """A channel from a list of :class:`Key` (in increasing time)."""
        keys = list(keys)
        if not keys:
            raise MotionError(f"channel {name!r}: no keys given; a channel needs at least "
                              "one Key(time, value)")
        for n, key in enumerate(keys):
            if not isinstance(key, Key):
                raise MotionError(f"channel {name!r}: item {n} is {key!r}, not a Key; build "
                                  "keys with Key(time, value, ...)")
        return cls([k.time for k in keys], [k.value for k in keys],
                   [k.interpolation for k in keys], rotation=rotation,
                   in_handles=[k.in_handle for k in keys],
                   out_handles=[k.out_handle for k in keys], handles=handles,
                   tension=[k.tension for k in keys],
                   continuity=[k.continuity for k in keys],
                   bias=[k.bias for k in keys], name=name)

    def _read_times(self, times) -> np.ndarray:
        try:
            t = np.array(times, dtype=np.float64).ravel()
        except (TypeError, ValueError, OverflowError):
            raise MotionError(f"channel {self.name!r}: key times {times!r} are not numbers; "
                              "give one time in seconds per key") from None
        if t.shape[0] == 0:
            raise MotionError(f"channel {self.name!r}: no keys given; a channel needs at "
                              "least one key")
        if not np.all(np.isfinite(t)):
            bad = int(np.flatnonzero(~np.isfinite(t))[0])
            raise MotionError(f"channel {self.name!r}: key {bad} has time {t[bad]}; key times "
                              "must be finite numbers of seconds")
        steps = np.diff(t)
        if np.any(steps == 0):
            i = int(np.flatnonzero(steps == 0)[0])
            raise MotionError(f"channel {self.name!r}: keys {i} and {i + 1} have the same time "
                              f"{t[i]:g} s; each key needs its own time")
        if np.any(steps < 0):
            i = int(np.flatnonzero(steps < 0)[0])
            raise MotionError(f"channel {self.name!r}: keys out of order: key {i + 1} "
                              f"(t = {t[i + 1]:g} s) comes after key {i} (t = {t[i]:g} s) but "
                              "is earlier; give keys in increasing time")
        return t

    def _read_values(self, values, count: int) -> np.ndarray:
        try:
            v = np.array(values, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise MotionError(f"channel {self.name!r}: key values must all be numbers or all "
                              "vectors of the same length") from None
        if v.ndim == 1:
            v = v[:, None]
        if v.ndim != 2 or v.shape[0] != count or v.shape[1] == 0:
            raise MotionError(f"channel {self.name!r}: values have shape {v.shape} for "
                              f"{count} keys; give {count} numbers or a ({count}, dim) array")
        if not np.all(np.isfinite(v)):
            bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
            raise MotionError(f"channel {self.name!r}: key {bad} has value {v[bad].tolist()}; "
                              "values must be finite")
        if self.rotation:
            if v.shape[1] != 4:
                raise MotionError(f"channel {self.name!r}: a rotation channel holds "
                                  f"quaternions (w, x, y, z); got {v.shape[1]} component(s) "
                                  "per key")
            if np.any(np.linalg.norm(v, axis=1) == 0):
                bad = int(np.flatnonzero(np.linalg.norm(v, axis=1) == 0)[0])
                raise MotionError(f"channel {self.name!r}: key {bad} is the zero quaternion, "
                                  "which is no rotation")
            v = align_hemisphere(quat_normalize(v))
        return v

    def _read_interpolations(self, interpolation, count: int) -> tuple[str, ...]:
        if isinstance(interpolation, str):
            names = [interpolation] * count
        elif isinstance(interpolation, (list, tuple)) or (
                isinstance(interpolation, np.ndarray) and interpolation.ndim == 1):
            names = list(interpolation)
        else:
            raise MotionError(f"channel {self.name!r}: interpolation {interpolation!r} is not "
                              f"a name; use one of {', '.join(INTERPOLATIONS)}, or one per key")
        if len(names) != count:
            raise MotionError(f"channel {self.name!r}: {len(names)} interpolation(s) for "
                              f"{count} keys; give one name or one per key")
        for i, name in enumerate(names):
            if not isinstance(name, str) or name not in INTERPOLATIONS:
                raise MotionError(f"channel {self.name!r}: key {i} has interpolation "
                                  f"{name!r}; use one of {', '.join(INTERPOLATIONS)}")
        return tuple(names)

    def _read_tcb(self, what: str, value, count: int) -> np.ndarray:
        array = np.array(per_key(value, count, f"channel {self.name!r} {what}"))
        if np.any(np.abs(array) > 1):
            i = int(np.flatnonzero(np.abs(array) > 1)[0])
            raise MotionError(f"channel {self.name!r}: key {i} has {what} {array[i]:g}; it "
                              "must lie in [-1, 1]")
        return array

    def _auto_handles(self) -> tuple[np.ndarray, np.ndarray]:
        """Automatic (clamped) handles → in, out arrays (K, 1 + dim)."""
        t, v = self.times, self.values
        count = t.shape[0]
        slope = np.zeros_like(v)
        if count > 2:
            back = v[1:-1] - v[:-2]
            ahead = v[2:] - v[1:-1]
            slope[1:-1] = (v[2:] - v[:-2]) / (t[2:] - t[:-2])[:, None]
            # flat at a local extremum so the curve does not overshoot the key
            slope[1:-1][back * ahead <= 0] = 0.0
        h = np.diff(t)
        dt_in = -np.concatenate([[0.0], h]) / 3.0
        dt_out = np.concatenate([h, [0.0]]) / 3.0
        if count > 1:
            dt_in[0] = -h[0] / 3.0
            dt_out[-1] = h[-1] / 3.0
        auto_in = np.column_stack([dt_in, slope * dt_in[:, None]])
        auto_out = np.column_stack([dt_out, slope * dt_out[:, None]])
        return auto_in, auto_out

    def _read_handles(self, given, auto: np.ndarray, space: str, side: str) -> np.ndarray:
        result = auto.copy()
        if given is None:
            return result
        try:
            if isinstance(given, (str, bytes, dict)):
                raise TypeError
            given = list(given)
        except TypeError:
            raise MotionError(f"channel {self.name!r}: {side}_handles = {given!r} is not a "
                              "list; give one (dt, dvalue) or None per key") from None
        count = self.times.shape[0]
        if len(given) != count:
            raise MotionError(f"channel {self.name!r}: {len(given)} {side}-handle(s) for "
                              f"{count} keys; give one per key (None for automatic)")
        for i, handle in enumerate(given):
            if handle is None:
                continue
            try:
                dt = float(handle[0])
                dv = np.array(handle[1], dtype=np.float64).ravel()
            except (TypeError, ValueError, IndexError, OverflowError, KeyError):
                raise MotionError(f"channel {self.name!r}: {side}-handle of key {i} is "
                                  f"{handle!r}; give (dt, dvalue) or None") from None
            if dv.shape[0] == 1 and self.dim > 1:
                dv = np.full(self.dim, dv[0])
            if dv.shape[0] != self.dim or not np.isfinite(dt) or not np.all(np.isfinite(dv)):
                raise MotionError(f"channel {self.name!r}: {side}-handle of key {i} is "
                                  f"{handle!r}; its value part needs {self.dim} finite "
                                  "number(s)")
            if space == "absolute":
                dt -= self.times[i]
                dv = dv - self.values[i]
            if (side == "out" and dt < 0) or (side == "in" and dt > 0):
                where = "after" if side == "out" else "before"
                raise MotionError(f"channel {self.name!r}: {side}-handle of key {i} points "
                                  f"{'backwards' if side == 'out' else 'forwards'} in time "
                                  f"(dt = {dt:g}); it must lie at or {where} its key")
            result[i] = np.concatenate([[dt], dv])
        return result

    # -- evaluation -----------------------------------------------------------------
    def __call__(self, t) -> np.ndarray:
        """Values at times t (seconds): (K,) → (K, dim), scalar → (dim,)."""
        flat, shape = as_params(t)
        if not np.all(np.isfinite(flat)):
            raise MotionError(f"channel {self.name!r}: evaluation times must be finite "
                              "seconds")
        out = self._evaluate(np.clip(flat, *self.domain))
        return out.reshape(shape + (self.dim,))

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        """Values (K, dim) at times t (K,) already clamped to the domain."""
        if self.times.shape[0] == 1:
            seg = np.zeros(t.shape[0], dtype=np.int64)  # the one held segment
        else:
            seg = segment_index(self.times, t)
        return self.segments.evaluate(seg, t)

    # -- descriptions ---------------------------------------------------------------
    @property
    def is_linear(self) -> bool:
        """True when every segment is "linear" or "step" (batch-packable)."""
        return all(kind in ("linear", "step") for kind in self.interpolations)

    @property
    def duration(self) -> float:
        return self.domain[1] - self.domain[0]

    @property
    def keys(self) -> list[Key]:
        """The keys as :class:`Key` objects (handles relative, resolved)."""
        scalar = self.dim == 1
        return [Key(float(self.times[i]),
                    float(self.values[i, 0]) if scalar else self.values[i].tolist(),
                    self.interpolations[i],
                    (float(self.in_handles[i, 0]), self.in_handles[i, 1:].tolist()),
                    (float(self.out_handles[i, 0]), self.out_handles[i, 1:].tolist()),
                    float(self.tension[i]), float(self.continuity[i]), float(self.bias[i]))
                for i in range(self.times.shape[0])]

    def to_dict(self) -> dict:
        """Plain JSON-ready data; ``Channel.from_dict`` rebuilds an equal channel."""
        return {"type": "Channel", "name": self.name, "rotation": self.rotation,
                "times": self.times.tolist(), "values": self.values.tolist(),
                "interpolations": list(self.interpolations),
                "in_handles": self.in_handles.tolist(),
                "out_handles": self.out_handles.tolist(),
                "tension": self.tension.tolist(), "continuity": self.continuity.tolist(),
                "bias": self.bias.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> Channel:
        """The channel described by :meth:`to_dict` data (handles as (dt, dv...) rows)."""
        if not isinstance(data, dict) or "times" not in data or "values" not in data:
            raise MotionError(f"Channel.from_dict: {data!r} is not channel data; it needs at "
                              "least 'times' and 'values'")

        def rows(name):
            raw = data.get(name)
            return None if raw is None else [(r[0], r[1:]) for r in raw]

        return cls(data["times"], data["values"], data.get("interpolations", "linear"),
                   rotation=bool(data.get("rotation", False)),
                   in_handles=rows("in_handles"), out_handles=rows("out_handles"),
                   tension=data.get("tension", 0.0),
                   continuity=data.get("continuity", 0.0), bias=data.get("bias", 0.0),
                   name=data.get("name", "channel"))

    def __repr__(self) -> str:
        return (f"Channel({self.name!r}, {self.times.shape[0]} keys, dim={self.dim}, "
                f"domain={self.domain})")


class ChannelBatch:
    """Many channels of one size, each evaluated at its own time, in one pass.

    Evaluating a scene means asking thousands of channels for one value each; one
    Python call per channel would cost more than the arithmetic. A batch lays the
    channels' :class:`~kinegraph.motion.interpolants.Segments` end to end and
    evaluates them together through the same kernels as :meth:`Channel.__call__`, so a
    batch gives exactly the values of its channels.
    """

    def __init__(self, channels: Sequence[Channel]):
        channels = list(channels)
        if not channels:
            raise MotionError("ChannelBatch: no channels given")
        dims = {c.dim for c in channels}
        if len(dims) != 1:
            raise MotionError(f"ChannelBatch: channels of sizes {sorted(dims)}; a batch holds "
                              "channels of one size")
        self.dim = dims.pop()
        counts = np.array([c.times.shape[0] for c in channels])
        b = len(channels)
        # all key times end to end (not a (B, most keys) table: one long channel among
        # thousands of short ones would make that table huge and every call slow)
        self.key_times = np.concatenate([c.times for c in channels])
        self.key_start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        self.key_count = counts
        kmax = int(counts.max())
        self._search_steps = kmax.bit_length()
        # channels of similar lengths: a (B, most keys) table, padded with +inf, counts
        # the keys in one comparison; it is kept only while the padding stays small
        self._table = None
        if b * kmax <= 4 * int(counts.sum()):
            self._table = np.full((b, kmax), np.inf)
            for r, c in enumerate(channels):
                self._table[r, :len(c.times)] = c.times
        self.first = np.array([c.domain[0] for c in channels])
        self.last = np.array([c.domain[1] for c in channels])
        self.segments = Segments.concatenate([c.segments for c in channels])
        self.segment_count = np.array([len(c.segments) for c in channels])
        self.offset = np.concatenate([[0], np.cumsum(self.segment_count)[:-1]])

    def __len__(self) -> int:
        return len(self.first)

    def _keys_at_or_before(self, tt: np.ndarray) -> np.ndarray:
        """How many of its keys each channel has at or before its time: one comparison
        with the padded table, or a binary search run on all channels at once (log₂
        of the most keys steps)."""
        if self._table is not None:
            return (self._table <= tt[:, None]).sum(axis=1)
        lo = np.zeros(len(tt), dtype=np.int64)
        hi = self.key_count.astype(np.int64)
        for _ in range(self._search_steps):
            mid = (lo + hi) // 2
            open_ = lo < hi
            after = self.key_times[self.key_start + np.minimum(mid, self.key_count - 1)] > tt
            lo = np.where(open_ & ~after, mid + 1, lo)
            hi = np.where(open_ & after, mid, hi)
        return lo

    def __call__(self, t) -> np.ndarray:
        """Values (B, dim) of the B channels at times ``t`` (seconds; one number for
        all, or one per channel), held at each channel's ends."""
        tt = np.clip(np.broadcast_to(np.asarray(t, dtype=np.float64), self.first.shape),
                     self.first, self.last)
        # the segment that starts at the channel's last key at or before tt (the last
        # segment from the last key on, as Channel's segment_index does)
        k = np.clip(self._keys_at_or_before(tt) - 1, 0, self.segment_count - 1)
        return self.segments.evaluate(self.offset + k, tt)
