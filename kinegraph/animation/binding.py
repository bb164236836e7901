"""Bindings: one motion source driving one property of one target over an interval.

A source is read through one protocol, :class:`Motion`: its *clock* (seconds since
the binding's start, or the elapsed fraction of [start, end]), the parameter of the
source at a local time, its value at one parameter, its values at many, its natural
length and its key times. :func:`motion_of` picks the adapter by what the source
offers (duck typing keeps the motion module free to grow new curve classes):

* a keyframe :class:`~kinegraph.motion.Channel` — seconds; it ends with its last key;
* a curve (``Bezier``, ``BSpline``, … anything with ``domain``) — fraction, stretched
  over the curve's domain;
* ``Increments`` — fraction, turned into frame numbers; it ends after its frames;
* ``FollowPath`` — fraction, its own [0, 1] parameter;
* a plain function — seconds;
* anything else — a constant (:class:`ConstantMotion`).

Exporters and samplers ask the binding (:meth:`Binding.value_at`,
:meth:`Binding.values_at`) or test the adapter's class (``isinstance(b.motion,
ChannelMotion)``), never a string label.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinegraph.errors import AnimationError
from kinegraph.scene.material import Material
from kinegraph.scene.node import Node

SECONDS, FRACTION = "seconds", "fraction"


class Motion(ABC):
    """How a binding reads its source: the protocol every adapter below follows.

    ``clock`` is :data:`SECONDS` (local time = seconds since the binding's start,
    held within [0, end − start]) or :data:`FRACTION` (the elapsed fraction of
    [start, end] in [0, 1], turned into the source's own parameter by
    :meth:`parameter`).
    """

    clock = FRACTION

    def __init__(self, source):
        self.source = source

    def natural_length(self, fps: float) -> float | None:
        """Seconds after its start at which the source ends by itself (None: it has
        no end of its own; the binding then runs to the animation's end)."""
        return None

    def parameter(self, u: np.ndarray) -> np.ndarray:
        """The source's own parameter for local times ``u`` (array, on the clock)."""
        return u

    @abstractmethod
    def value(self, x: float):
        """The value at one parameter."""

    @abstractmethod
    def values(self, x: np.ndarray):
        """The values at an array of parameters: an array (one row per parameter) or a
        list."""

    def key_times(self) -> tuple:
        """Seconds after the binding's start worth drawing (keys); none by default."""
        return ()


class ConstantMotion(Motion):
    """Anything that is not a function of time: the same value throughout."""

    def value(self, x):
        return self.source

    def values(self, x):
        return [self.source] * len(x)


class ChannelMotion(Motion):
    """A keyframe channel: key times are seconds after the binding's start."""

    clock = SECONDS

    def natural_length(self, fps):
        return float(np.max(self.source.times))

    def value(self, x):
        return np.asarray(self.source(np.array([x], dtype=np.float64)))[0]

    def values(self, x):
        return np.asarray(self.source(x))

    def key_times(self):
        return tuple(float(t) for t in np.atleast_1d(self.source.times))


class CurveMotion(Motion):
    """A parametric curve: its domain is stretched over [start, end]."""

    def parameter(self, u):
        u0, u1 = self.source.domain
        return u0 + (u1 - u0) * u

    def value(self, x):
        return np.asarray(self.source(np.array([x], dtype=np.float64)))[0]

    def values(self, x):
        return np.asarray(self.source(x))


class _DictMotion(Motion):
    """A source whose ``evaluate`` gives a dict of arrays (translation, rotation, …)."""

    def value(self, x):
        out = self.source.evaluate(np.array([x], dtype=np.float64))
        return {k: np.asarray(v)[0] for k, v in out.items()}

    def values(self, x):
        out = self.source.evaluate(x)
        return [{k: np.asarray(v)[i] for k, v in out.items()} for i in range(len(x))]


class IncrementsMotion(_DictMotion):
    """Increments: frame numbers (elapsed fraction × frame count)."""

    def natural_length(self, fps):
        return self.source.frame_count / fps

    def parameter(self, u):
        return u * self.source.frame_count


class PathMotion(_DictMotion):
    """A FollowPath: its parameter runs over [0, 1] on [start, end]."""


class FunctionMotion(Motion):
    """A plain function of the seconds since the binding's start."""

    clock = SECONDS

    def value(self, x):
        return self.source(float(x))

    def values(self, x):
        return [self.source(float(v)) for v in x]


def motion_of(source) -> Motion:
    """The :class:`Motion` adapter for a source, chosen by what it offers."""
    if isinstance(source, Motion):
        return source
    if hasattr(source, "frame_count") and hasattr(source, "evaluate"):
        return IncrementsMotion(source)
    if hasattr(source, "curve") and hasattr(source, "evaluate"):
        return PathMotion(source)
    if hasattr(source, "times") and hasattr(source, "values") and callable(source):
        return ChannelMotion(source)
    if hasattr(source, "domain") and callable(source):
        return CurveMotion(source)
    # scene objects are values, not functions of time (a Material given as a constant)
    if callable(source) and not isinstance(source, (Node, Material)):
        return FunctionMotion(source)
    return ConstantMotion(source)


@dataclass
class Binding:
    """One motion source driving one property of one target from ``start`` to
    ``end`` (seconds). ``segment`` labels the storyboard segment or actor it
    belongs to (exporters make one clip per label). ``motion`` is the source's
    :class:`Motion` adapter."""

    target: Any
    prop: str
    source: Any
    start: float = 0.0
    end: float | None = None
    time_map: Callable | None = None
    segment: str | None = None
    fps: float = 24.0
    motion: Motion = field(init=False, repr=False)
    paths: tuple = field(init=False, default=())  # instance paths of a Node target

    def __post_init__(self):
        self.motion = motion_of(self.source)
        self.start = float(self.start)
        if self.end is None:
            self.end = self.natural_end()
        if self.end is not None:
            self.end = float(self.end)
            if self.end < self.start:
                raise AnimationError(f"binding of {label(self.target)}.{self.prop}: end {self.end} "
                                     f"is before start {self.start}; expected end ≥ start")

    def natural_end(self) -> float | None:
        """When the source ends by itself (seconds), or None."""
        length = self.motion.natural_length(self.fps)
        return None if length is None else self.start + length

    def local(self, t: np.ndarray, duration: float) -> np.ndarray:
        """The source's own parameter at absolute times ``t`` (array, seconds)."""
        t = np.asarray(t, dtype=np.float64)
        end = self.end if self.end is not None else max(duration, self.start)
        span = end - self.start
        if self.motion.clock == SECONDS:
            # seconds since start, held at both ends; a time map reshapes them in between
            local = np.clip(t - self.start, 0.0, span)
            if self.time_map is not None and span > 0:
                local = span * np.asarray(self.time_map(local / span), dtype=np.float64)
            return local
        u = np.clip((t - self.start) / span, 0.0, 1.0) if span > 0 else (t >= self.start).astype(float)
        if self.time_map is not None:
            u = np.asarray(self.time_map(u), dtype=np.float64)
        return self.motion.parameter(u)

    def value_at(self, t: float, duration: float):
        """The source's value at absolute time ``t`` (seconds)."""
        if isinstance(self.motion, ConstantMotion):  # no clock to read
            return self.source
        return self.motion.value(float(self.local(np.array([t]), duration)[0]))

    def values_at(self, times, duration: float):
        """The source's values at an array of absolute times (seconds): an array with
        one row per time for numeric sources, else a list."""
        times = np.atleast_1d(np.asarray(times, dtype=np.float64))
        if isinstance(self.motion, ConstantMotion):
            return [self.source] * len(times)
        return self.motion.values(self.local(times, duration))


def label(target) -> str:
    """A target as people read it in messages: its quoted name, else its type."""
    name = getattr(target, "name", None)
    return repr(name) if name is not None else type(target).__name__
