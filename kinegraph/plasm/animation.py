"""PLaSM++ animation segments: MOVE and ANIMATION.

* ``MOVE(model, behaviour)`` is one animation segment: a parametric model
  (:mod:`kinegraph.plasm.models`) and the sampled configurations it passes through
  with their times (:mod:`kinegraph.plasm.behaviours`); engines interpolate
  linearly between samples.
* ``ANIMATION([moves], timeline)`` binds every DOF of every MOVE to a linear
  :class:`~kinegraph.motion.channel.Channel` of its samples and returns a kinegraph
  :class:`~kinegraph.animation.Animation`, each binding labelled with its segment
  (exporters make one clip per label).

Times are seconds. Without a timeline a MOVE plays at the times of its behaviour;
with a storyboard :class:`~kinegraph.storyboard.Timeline`, the behaviour's time span
is mapped onto its scheduled segment's interval through the segment's sub-timing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph.animation import Animation
from kinegraph.errors import PlasmError
from kinegraph.motion.channel import Channel
from kinegraph.plasm.attributes import lights_of
from kinegraph.plasm.behaviours import Behaviour
from kinegraph.plasm.structure import STRUCT, XSTRUCT
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node
from kinegraph.storyboard.subtiming import check_subtiming


@dataclass(frozen=True, eq=False)
class Move:
    """One animation segment: a model and the behaviour it follows (see :func:`MOVE`)."""

    model: Model
    behaviour: Behaviour
    name: str | None = None

    @property
    def times(self) -> np.ndarray:
        """Sample times (s) of the behaviour."""
        return self.behaviour.times

    @property
    def configurations(self) -> np.ndarray:
        """(n, d) DOF values, one row per sample, in the model's DOF order."""
        return self.behaviour.configurations

    def nodes(self) -> list:
        """The model built at every sample (the MOVE's key-frames)."""
        return [self.model.build(*row) for row in self.configurations]

    def superimposition(self):
        """All key-frames in one structure (PLaSM's static animation, a superimposition)."""
        return STRUCT(self.nodes(), name=f"{self.model.name}_samples")


def MOVE(model, behaviour=None, name: str | None = None):
    """``MOVE(model, behaviour)`` (or curried ``MOVE(model)(behaviour)``): the segment in
    which ``model`` follows ``behaviour``; the behaviour's d configuration values are
    the model's DOFs in order, each sample checked against the DOF ranges."""
    if not isinstance(model, Model):
        raise PlasmError(f"MOVE: the model is {model!r:.60}, a {type(model).__name__}; expected a "
                         "parametric model made with DEF (or a kinegraph Model)")
    if behaviour is None:
        return lambda b, name=name: MOVE(model, b, name)
    if not isinstance(behaviour, Behaviour):
        behaviour = Behaviour(behaviour)
    if behaviour.dim != len(model.dofs):
        raise PlasmError(f"MOVE: behaviour {behaviour.name!r} has {behaviour.dim} configuration "
                         f"value(s) per sample but model {model.name!r} has {len(model.dofs)} DOFs "
                         f"({', '.join(model.dof_names)}); give [t, {', '.join(model.dof_names)}]")
    q = behaviour.configurations
    for j, d in enumerate(model.dofs):
        lo, hi = d.range
        out = np.flatnonzero((q[:, j] < lo) | (q[:, j] > hi))
        if out.size:
            k = int(out[0])
            raise PlasmError(f"MOVE: sample {k} of behaviour {behaviour.name!r} gives DOF "
                             f"{d.name!r} of model {model.name!r} the value {q[k, j]:g}, outside its "
                             f"range [{lo:g}, {hi:g}]")
    return Move(model, behaviour, name)


# ------------------------------------------------------------------ ANIMATION
def _segment_for(moves, timeline):
    """Pair each MOVE with a scheduled segment: by name when the MOVE has one that the
    timeline knows, otherwise in order among the segments with a duration."""
    if timeline is None:
        return [None] * len(moves)
    leaves = timeline.flatten()
    by_name = {s.name: s for s in leaves}
    free = [s for s in leaves if s.duration > 0]
    used_names = {m.name for m in moves if m.name in by_name}
    free = [s for s in free if s.name not in used_names]
    out, k = [], 0
    for m in moves:
        if m.name in by_name:
            out.append(by_name[m.name])
            continue
        if m.name is not None and _names_segments(moves, by_name):
            # some MOVEs are matched by name, so a name that matches nothing is a slip
            raise PlasmError(f"ANIMATION: MOVE {m.name!r} names no segment of the timeline; "
                             f"its segments are {', '.join(sorted(by_name))}")
        if k >= len(free):
            raise PlasmError(f"ANIMATION: {len(moves)} MOVEs but the timeline has only "
                             f"{len(leaves)} segments with a duration ({', '.join(s.name for s in leaves)}); "
                             "name each MOVE after its segment or give one MOVE per segment")
        out.append(free[k])
        k += 1
    return out


def _names_segments(moves, by_name) -> bool:
    """True when at least one MOVE is matched to its segment by name."""
    return any(m.name in by_name for m in moves)


def _time_fraction(time_map, u: np.ndarray) -> np.ndarray:
    """Fractions s of a segment's interval at which its behaviour reaches the
    parameters ``u``, linear without a sub-timing.

    The sub-timing (a callable map, or its Bézier control values) follows the
    storyboard's convention, ``u = B(s)`` (the convention of ``Animation.bind``'s
    ``time_map`` and of ``ScheduledSegment.local_time``), so a sample's time is
    ``s = B⁻¹(u)``: with [0, 0.1, 0.6, 1] the segment starts slowly, as the paper
    says of its segment 7→8. B is monotone; it is inverted on a dense table.
    """
    if time_map is None:
        return u
    if not callable(time_map):
        time_map = check_subtiming(time_map, "ANIMATION: the segment's")
    s = np.linspace(0.0, 1.0, 4097)
    b = np.maximum.accumulate(np.asarray(time_map(s), dtype=np.float64))
    return np.interp(u, b, s)


def _keys(move: Move, segment) -> tuple[float, np.ndarray, np.ndarray]:
    """(start, key times after start, configurations) of a MOVE's samples, seconds."""
    times, q = move.times, move.configurations
    if segment is None:
        return float(times[0]), times - times[0], q
    span = segment.end - segment.start
    if span <= 0:  # an instantaneous segment: the model jumps to its last sample
        return float(segment.start), np.zeros(1), q[-1:]
    local = _time_fraction(segment.time_map, move.behaviour.parameters) * span
    # a flat stretch of a sub-timing could repeat a time: keep keys strictly increasing
    local = np.maximum.accumulate(local)
    keep = np.concatenate([[True], np.diff(local) > 1e-12 * max(span, 1.0)])
    return float(segment.start), local[keep], q[keep]


def ANIMATION(moves, timeline=None, *, fps: float = 24.0, static=(), camera=None, lights=None,
              background=(1.0, 1.0, 1.0), name: str = "animation"):
    """A kinegraph :class:`~kinegraph.animation.Animation` playing the MOVEs.

    ``timeline`` is a scheduled storyboard (``Storyboard.schedule()``); each MOVE
    plays in its segment (matched by the MOVE's name, else in order). ``static`` is
    background geometry (values STRUCT accepts). Lights placed by XSTRUCT LIGHT nodes
    are used when ``lights`` is not given. Every binding is labelled with the
    segment's name (or the MOVE's, or ``"<model> <k>"``) for exporters.
    """
    moves = list(moves) if isinstance(moves, (list, tuple)) else [moves]
    if not moves:
        raise PlasmError("ANIMATION: the list of MOVEs is empty; give at least one MOVE(model, behaviour)")
    for k, m in enumerate(moves):
        if not isinstance(m, Move):
            raise PlasmError(f"ANIMATION: item {k + 1} is {m!r:.60}, not a MOVE; build segments with "
                             "MOVE(model, behaviour)")
    models: dict[int, Model] = {}
    for m in moves:
        models.setdefault(id(m.model), m.model)
    root = Node(name)
    if static:
        root.add(XSTRUCT(list(static), name="background"))
    root.add(*models.values())
    if lights is None:
        lights = lights_of(root) or None
    anim = Animation(root, fps=fps, camera=camera, lights=lights, background=background, name=name)
    counts: dict[str, int] = {}
    for m, segment in zip(moves, _segment_for(moves, timeline)):
        counts[m.model.name] = counts.get(m.model.name, 0) + 1
        label = segment.name if segment is not None else (m.name or f"{m.model.name} {counts[m.model.name]}")
        start, times, rows = _keys(m, segment)
        for j, dof in enumerate(m.model.dofs):
            channel = Channel(times, rows[:, j], "linear", name=f"{label}:{dof.name}")
            anim.bind(m.model, dof.name, channel, start=start, segment=label)
    return anim


def keyframe_times(animation) -> list[float]:
    """The key-frames ``kinegraph still --superimpose`` draws together: for an
    animation of MOVE segments, their start and end times (s) — see
    :meth:`kinegraph.animation.Animation.key_times`."""
    return animation.key_times()
