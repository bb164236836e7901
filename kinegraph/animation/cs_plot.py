"""A storyboard projected into a plane of the configuration space, as the PLaSM++
paper draws its Luxo storyboard.

Each model of an animation (a :class:`~kinegraph.scene.Model` whose DOFs are bound,
e.g. by PLaSM's ``ANIMATION`` of MOVEs) is a point of its configuration space, the
product of its DOF ranges; over a storyboard segment it traces an arc of its
behaviour curve there. :func:`project_storyboard` projects those arcs onto the
plane of two chosen DOFs: every segment an actor plays becomes a polyline of the
configurations it passes (sampled from the animation, sub-timing included), every
event a point where the actor stands at the event's time, and every key-frame of
the bound channels a mark on its arc. :func:`plot_projection` draws the result
with matplotlib (an optional dependency, loaded only here).

A DOF is named ``model.dof`` (that model's DOF, whichever model acts) or plain
``dof`` (the acting model's own DOF: ``x`` and ``y`` put every actor that has them
in one floor plan). Times are seconds; DOF values are in their DOFs' units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinegraph.errors import AnimationError
from kinegraph.scene.model import Model


@dataclass(frozen=True, eq=False)
class Arc:
    """One segment of one actor in the plane: ``points`` (n, 2) at ``times`` (n,)
    seconds from ``start`` to ``end``; ``key_points`` at ``key_times``, the
    key-frames of the channels that drive it."""

    segment: str
    actor: str
    model: str
    source: object
    target: object
    start: float
    end: float
    times: np.ndarray
    points: np.ndarray
    key_times: np.ndarray
    key_points: np.ndarray


@dataclass(frozen=True, eq=False)
class EventPoint:
    """Where ``actor`` is in the plane (``point``, 2 values) at ``time`` seconds, the
    moment its segment into ``event`` ends (or, for its first event, its segment out
    of it starts)."""

    event: object
    actor: str
    time: float
    point: np.ndarray


@dataclass(frozen=True, eq=False)
class CSProjection:
    """The storyboard in the plane of the DOFs ``axes`` (as given); ``units`` their
    units ("" when unnamed or when the models disagree), ``labels`` the axis labels
    with them; ``actors`` in the order they first act."""

    axes: tuple
    labels: tuple
    arcs: list
    events: list
    actors: list = field(default_factory=list)
    title: str = ""
    units: tuple = ("", "")


def _bound_models(animation) -> dict[str, Model]:
    """Models with DOF bindings, by name, in binding order."""
    out: dict[str, Model] = {}
    for b in animation.bindings:
        if isinstance(b.target, Model) and b.prop in b.target.dof_names:
            out.setdefault(b.target.name, b.target)
    return out


def dof_names(animation) -> list[str]:
    """The names :func:`project_storyboard` takes for ``animation``: ``model.dof``
    for each bound model's DOFs, then the plain names."""
    models = _bound_models(animation)
    qualified = [f"{m}.{d}" for m, model in models.items() for d in model.dof_names]
    plain = list(dict.fromkeys(d for model in models.values() for d in model.dof_names))
    return qualified + plain


def _resolve(name: str, models: dict[str, Model], acting: Model):
    """(model, DOF) that axis ``name`` means while ``acting`` acts; None when a plain
    name is not one of the acting model's DOFs."""
    if name in acting.dof_names:
        return acting, _dof(acting, name)
    model_name, dot, dof = name.rpartition(".")
    if dot and model_name in models and dof in models[model_name].dof_names:
        return models[model_name], _dof(models[model_name], dof)
    return None


def _dof(model: Model, name: str):
    return next(d for d in model.dofs if d.name == name)


def _check_axis(name, models: dict[str, Model], animation) -> str:
    valid = dof_names(animation)
    if not isinstance(name, str) or name not in valid:
        shown = ", ".join(valid) if valid else "none: no model's DOFs are bound"
        raise AnimationError(f"configuration-space axis {name!r} is not a DOF of the animation; "
                             f"valid DOFs: {shown}")
    return name


def _unit(name: str, models: dict[str, Model]) -> str:
    """The unit of axis ``name``: its DOF's, when every model using it agrees."""
    units = set()
    for model in models.values():
        found = _resolve(name, models, model)
        if found is not None:
            units.add(found[1].unit)
    return units.pop() if len(units) == 1 else ""


def _values(animation, model: Model, dof: str, times: np.ndarray) -> np.ndarray:
    return np.asarray(animation.sample(model, dof, times), dtype=np.float64).reshape(-1)


def project_storyboard(animation, timeline, x: str, y: str, samples: int = 96,
                       title: str | None = None) -> CSProjection:
    """The storyboard ``timeline`` (a scheduled :class:`~kinegraph.storyboard.Timeline`)
    that ``animation`` plays, projected into the plane of DOFs ``x`` and ``y``
    (names as :func:`dof_names` lists them).

    Each segment with DOF bindings (labelled with the segment's name, as PLaSM's
    ``ANIMATION`` labels them) gives one :class:`Arc` per bound model, sampled at
    ``samples`` even times of its interval; a plain DOF name the acting model lacks
    leaves that model's arcs out. An unknown DOF, or a plane in which nothing acts,
    is an AnimationError naming the valid DOFs.
    """
    models = _bound_models(animation)
    axes = (_check_axis(x, models, animation), _check_axis(y, models, animation))
    n = int(samples)
    if n < 2:
        raise AnimationError(f"configuration-space samples = {samples!r}: expected a whole "
                             "number ≥ 2 per segment")
    by_segment: dict[str, list] = {}
    for b in animation.bindings:
        if b.segment is not None and isinstance(b.target, Model) and b.prop in b.target.dof_names:
            by_segment.setdefault(b.segment, [])
            if b.target not in by_segment[b.segment]:
                by_segment[b.segment].append(b.target)
    arcs, actors = [], []
    for seg in sorted(timeline.flatten(), key=lambda s: (s.start, s.end)):
        for model in by_segment.get(seg.name, ()):
            found = [_resolve(a, models, model) for a in axes]
            if None in found:
                continue
            actor = seg.actor or model.name
            times = np.linspace(seg.start, seg.end, n)
            points = np.stack([_values(animation, m, d.name, times) for m, d in found], axis=1)
            keys = _key_times(animation, model, seg)
            key_points = (np.stack([_values(animation, m, d.name, keys) for m, d in found], axis=1)
                          if len(keys) else np.zeros((0, 2)))
            arcs.append(Arc(seg.name, actor, model.name, seg.source, seg.target, float(seg.start),
                            float(seg.end), times, points, keys, key_points))
            if actor not in actors:
                actors.append(actor)
    if not arcs:
        raise AnimationError(f"no segment of the storyboard moves a model with both DOFs "
                             f"{axes[0]!r} and {axes[1]!r}; valid DOFs: "
                             f"{', '.join(dof_names(animation))}")
    units = tuple(_unit(a, models) for a in axes)
    labels = tuple(f"{a} ({u})" if u else a for a, u in zip(axes, units))
    return CSProjection(axes, labels, arcs, _events(arcs), actors,
                        title if title is not None else "", units)


def _key_times(animation, model: Model, seg) -> np.ndarray:
    """Key-frame times (s) of the channels driving ``model`` in segment ``seg``."""
    found = set()
    for b in animation.bindings:
        if b.segment == seg.name and b.target is model:
            found.update(b.start + float(t) for t in b.motion.key_times())
    keys = np.array(sorted(found), dtype=np.float64)
    return keys[(keys >= seg.start - 1e-9) & (keys <= seg.end + 1e-9)]


def _events(arcs) -> list[EventPoint]:
    """One point per (actor, event): where the arc into it ends, else where the arc
    out of it starts."""
    seen: dict[tuple, EventPoint] = {}
    for arc in arcs:                          # into events first: arcs end there
        seen.setdefault((arc.actor, arc.target),
                        EventPoint(arc.target, arc.actor, arc.end, arc.points[-1].copy()))
    for arc in arcs:
        seen.setdefault((arc.actor, arc.source),
                        EventPoint(arc.source, arc.actor, arc.start, arc.points[0].copy()))
    return sorted(seen.values(), key=lambda e: (e.time, str(e.event)))


def plot_projection(projection: CSProjection, path, size=(7.5, 6.0), dpi: int = 120):
    """Draw ``projection`` into the picture file ``path`` (PNG, SVG or PDF, by its
    extension) and return ``path``: each actor's arcs in its own colour with an
    arrow along each, its key-frames as small rings, its events as numbered dots.
    ``size`` is in inches at ``dpi`` dots per inch. Needs matplotlib
    (``pip install matplotlib``, or kinegraph's ``plot`` extra)."""
    try:
        # matplotlib is optional and slow to import: loaded here only
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # start-up speed
        from matplotlib.figure import Figure  # start-up speed
    except ImportError:
        raise AnimationError("drawing the configuration space needs matplotlib, which is not "
                             "installed; pip install matplotlib (or kinegraph[plot])") from None
    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    palette = ["#d9531e", "#1f6fbf", "#2a9d4b", "#8e44ad", "#c49a00", "#17a2b8", "#e83e8c"]
    colour = {a: palette[k % len(palette)] for k, a in enumerate(projection.actors)}
    for arc in projection.arcs:
        c = colour[arc.actor]
        ax.plot(arc.points[:, 0], arc.points[:, 1], color=c, linewidth=2.0, solid_capstyle="round",
                label=arc.actor)
        if len(arc.key_points):
            ax.plot(arc.key_points[:, 0], arc.key_points[:, 1], linestyle="none", marker="o",
                    markersize=4.5, markerfacecolor="white", markeredgecolor=c, markeredgewidth=1.2)
        _arrow(ax, arc.points, c)
    at: dict[tuple, list] = {}              # events in one place share one label
    for e in projection.events:
        ax.plot([e.point[0]], [e.point[1]], marker="o", markersize=9, color=colour[e.actor],
                markeredgecolor="black", markeredgewidth=1.0, linestyle="none", zorder=5)
        key = tuple(np.round(e.point, 6))
        if str(e.event) not in at.setdefault(key, []):
            at[key].append(str(e.event))
    for (px, py), names in at.items():
        ax.annotate(", ".join(names), (px, py), xytext=(7, 6), textcoords="offset points",
                    fontsize=11, fontweight="bold", zorder=6)
    handles, names = ax.get_legend_handles_labels()
    unique = dict(zip(names, handles))                 # one entry per actor
    ax.legend(unique.values(), unique.keys(), title="actor", loc="best", frameon=True)
    ax.set_xlabel(projection.labels[0])
    ax.set_ylabel(projection.labels[1])
    if projection.units[0] and projection.units[0] == projection.units[1]:
        ax.set_aspect("equal", adjustable="datalim")   # one unit on both axes: a true plan
    ax.grid(True, color="#dddddd", linewidth=0.6)
    ax.set_title(projection.title or f"storyboard in the ({projection.axes[0]}, "
                 f"{projection.axes[1]}) plane of the configuration space")
    fig.tight_layout()
    fig.savefig(str(path))
    return path


def _arrow(ax, points: np.ndarray, colour: str) -> None:
    """An arrow head half way along a polyline, in its direction of travel."""
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = float(lengths.sum())
    if total <= 0.0:
        return
    k = int(np.searchsorted(np.cumsum(lengths), total / 2))
    k = min(k, len(points) - 2)
    ax.annotate("", xy=tuple(points[k + 1]), xytext=tuple(points[k]),
                arrowprops=dict(arrowstyle="-|>", color=colour, lw=0, mutation_scale=16))
