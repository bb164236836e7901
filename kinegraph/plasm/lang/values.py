"""PLaSM values in words (for error messages) and as PLaSM prints them."""

from __future__ import annotations

import numbers

import numpy as np

from kinegraph.animation import Animation
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm.animation import Move
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.lang.scope import Closure
from kinegraph.plasm.transforms import Transform
from kinegraph.plasm.values import bounds3
from kinegraph.scene.node import Node


def describe(value) -> str:
    """What a value is, in a few words: "a number (3)", "a sequence", "a function"."""
    if isinstance(value, (bool, np.bool_)):
        return f"a truth value ({'TRUE' if value else 'FALSE'})"
    if isinstance(value, numbers.Number):
        return f"a number ({format_value(value)})"
    if isinstance(value, str):
        return f"a string ('{value[:30]}')"
    if isinstance(value, (list, tuple)):
        if not value:
            return "an empty sequence"
        text = format_value(value)
        return f"a sequence {text}" if len(text) <= 40 else f"a sequence of {len(value)} items"
    if isinstance(value, np.ndarray):
        return "a sequence" if value.ndim else f"a number ({format_value(value.item())})"
    if isinstance(value, Closure):
        return f"the function `{value.name}`"
    kind = _kind(value)
    if kind:
        return kind
    if callable(value):
        return "a function"
    return f"a {type(value).__name__}"


def _kind(value) -> str:
    if isinstance(value, Hpc):
        return "a polyhedral complex"
    if isinstance(value, Mesh):
        return "a mesh"
    if isinstance(value, Node):
        return "a structure"
    if isinstance(value, Move):
        return "a MOVE"
    if isinstance(value, Animation):
        return "an animation"
    return ""


def format_number(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "TRUE" if x else "FALSE"
    if isinstance(x, numbers.Integral):
        return str(int(x))
    x = float(x)
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f"{x:.12g}"


class _Room:
    """Items left to print (shared sequences can hold more than can be shown)."""

    def __init__(self, n: int):
        self.n = n


def format_value(value, depth: int = 0, room: _Room | None = None) -> str:
    """``value`` as PLaSM writes it: ``<0, 3, 13>``, ``'text'``, a summary of geometry;
    after 10,000 items the rest is ``…``."""
    room = room or _Room(10_000)
    room.n -= 1
    if room.n < 0:
        return "…"
    if isinstance(value, (numbers.Number, np.bool_)):
        return format_number(value)
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        if depth > 20 or room.n <= 0:
            return "<…>"
        items = []
        for v in value[:1000]:
            items.append(format_value(v, depth + 1, room))
            if room.n <= 0:
                break
        if len(items) < len(value):
            items.append(f"… {len(value) - len(items)} more")
        return "<" + ", ".join(items) + ">"
    if isinstance(value, Closure):
        return f"<function {value.name}>"
    return summary(value)


def summary(value) -> str:
    if isinstance(value, Hpc):
        return (f"<polyhedral complex: dim {value.dim} in R^{value.rn}, {value.vertex_count} vertices, "
                f"{value.cell_count} cells, box {_box(value)}>")
    if isinstance(value, Mesh):
        return f"<mesh: {value.vertex_count} vertices, {value.triangle_count} triangles, box {_box(value)}>"
    if isinstance(value, Node):
        return f"<structure {value.name}: box {_box(value)}>"
    if isinstance(value, Move):
        return (f"<MOVE of {value.model.name}: {len(value.behaviour)} samples, "
                f"t = {format_number(value.times[0])}..{format_number(value.times[-1])} s>")
    if isinstance(value, Animation):
        return f"<animation {value.name}: {format_number(value.duration)} s>"
    if isinstance(value, Transform):
        return f"<transform {value.label}>"
    if callable(value):
        return f"<function {getattr(value, 'name', getattr(value, '__name__', 'fun'))}>"
    return f"<{type(value).__name__}>"


def _box(value) -> str:
    try:
        b = bounds3(value, "box")
    except Exception:  # an empty structure has no box; the summary says so
        return "empty"
    lo, hi = (format_value([round(float(c), 6) for c in row]) for row in b)
    return f"{lo}..{hi}"
