"""Extents of geometric values and PLaSM's alignments.

``SIZE(i)(pol)`` is the extent along axis ``i`` (1-based; a list of axes gives a list),
``MIN``/``MAX``/``MED`` the lowest, highest and middle coordinate of the bounding box,
all in scene units. ``ALIGN(spec)([a, b])`` moves ``b`` so that, for every
``[axis, f, g]`` of ``spec``, ``f(axis)(a) == g(axis)(b)``, and returns both together.

The named alignments place the second value against the first:

========  ==================================================================
TOP       on top of ``a`` (z: max of a = min of b), centred in x and y
BOTTOM    under ``a`` (z: min of a = max of b), centred in x and y
LEFT      on the −x side of ``a``, bottoms (min z) level
RIGHT     on the +x side of ``a``, bottoms level
UP        on the +y side of ``a``, bottoms level
DOWN      on the −y side of ``a``, bottoms level
========  ==================================================================

PLaSM writes them infix (``a TOP b TOP c``); here ``TOP([a, b, c])`` folds from the
left. Two complexes of the same dimension give one complex; anything else a STRUCT.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.structure import STRUCT
from kinegraph.plasm.transforms import T
from kinegraph.plasm.values import bounds3


def _axis_list(axes, op: str):
    single = isinstance(axes, (int, np.integer)) and not isinstance(axes, bool)
    items = [axes] if single else axes
    if not isinstance(items, (list, tuple)) or not items:
        raise PlasmError(f"{op}: axis {axes!r} must be 1, 2, 3 or a list of them")
    for a in items:
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)) or not 1 <= a <= 3:
            raise PlasmError(f"{op}: axis {a!r} is not valid; axes are 1 (x), 2 (y) or 3 (z)")
    return [int(a) for a in items], single


def _measure(op: str, reduce):
    def make(axes):
        ax, single = _axis_list(axes, op)

        def apply(value):
            b = bounds3(value, op)
            out = [float(reduce(b[:, a - 1])) for a in ax]
            return out[0] if single else out

        return Fun(apply, f"{op}({axes})")

    make.__name__ = op
    return make


SIZE = _measure("SIZE", lambda lohi: lohi[1] - lohi[0])
SIZE.__doc__ = "``SIZE(i)(pol)``: extent of the bounding box along axis i (scene units)."
MIN = _measure("MIN", lambda lohi: lohi[0])
MIN.__doc__ = "``MIN(i)(pol)``: smallest coordinate along axis i."
MAX = _measure("MAX", lambda lohi: lohi[1])
MAX.__doc__ = "``MAX(i)(pol)``: largest coordinate along axis i."
MED = _measure("MED", lambda lohi: 0.5 * (lohi[0] + lohi[1]))
MED.__doc__ = "``MED(i)(pol)``: middle of the bounding box along axis i."


@operator
def ALIGN(spec) -> Fun:
    """Alignment by a list of ``[axis, f, g]`` rules (see the module docstring)."""
    if not isinstance(spec, (list, tuple)) or not spec:
        raise PlasmError("ALIGN: give a list of [axis, MIN|MAX|MED, MIN|MAX|MED] rules")
    rules = []
    for k, rule in enumerate(spec):
        if not isinstance(rule, (list, tuple)) or len(rule) != 3 or not callable(rule[1]) \
                or not callable(rule[2]):
            raise PlasmError(f"ALIGN: rule {k + 1} {rule!r} must be [axis, f, g] with f, g among "
                             "MIN, MAX, MED")
        ax, _ = _axis_list(rule[0], "ALIGN")
        rules.append((ax[0], rule[1], rule[2]))

    def align_pair(a, b):
        shift = [0.0, 0.0, 0.0]
        for axis, f, g in rules:
            shift[axis - 1] = f(axis)(a) - g(axis)(b)
        axes = [k + 1 for k in range(3) if shift[k] != 0.0] or [1]
        moved = T(axes)([shift[k - 1] for k in axes])(b)
        if isinstance(a, Hpc) and isinstance(moved, Hpc) and a.dim == moved.dim:
            return Hpc.concatenate([a, moved], name=f"{a.name}+{b.name}")
        return STRUCT([a, moved])

    def align(values):
        if not isinstance(values, (list, tuple)) or len(values) < 2:
            raise PlasmError(f"ALIGN: expected a list of at least two values to align, got {values!r:.60}")
        out = values[0]
        for b in values[1:]:
            out = align_pair(out, b)
        return out

    return Fun(align, "ALIGN")


def _named(name: str, spec) -> Fun:
    f = ALIGN(spec)
    f.name = name
    return f


TOP = _named("TOP", [[3, MAX, MIN], [1, MED, MED], [2, MED, MED]])
BOTTOM = _named("BOTTOM", [[3, MIN, MAX], [1, MED, MED], [2, MED, MED]])
LEFT = _named("LEFT", [[1, MIN, MAX], [3, MIN, MIN]])
RIGHT = _named("RIGHT", [[1, MAX, MIN], [3, MIN, MIN]])
UP = _named("UP", [[2, MAX, MIN], [3, MIN, MIN]])
DOWN = _named("DOWN", [[2, MIN, MAX], [3, MIN, MIN]])
