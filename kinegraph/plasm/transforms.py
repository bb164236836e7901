"""PLaSM's affine transforms with axis-index selection (axes count from 1).

``T([1, 2])([x, y])`` translates along x and y, ``S([3])([k])`` scales z,
``R([1, 2])(angle)`` rotates by ``angle`` radians in the plane of axes 1 and 2, from
axis 1 towards axis 2 (about z, counter-clockwise seen from +z). A single axis may be
given without brackets: ``T(3)(-5)``.

The operators make a :class:`~kinegraph.plasm.structure.Transform` (defined with
``STRUCT``, since a transform applied to a list builds a structure and a structure
nests its nodes on transforms): applied to a value it transforms it (a complex, a
Mesh, or a Node, which it wraps in a transform node); inside ``STRUCT`` it applies to
everything after it. ``T(2)(-18) @ R([1, 2])(a)`` composes (rotate first, then translate) into one
transform, as the paper's ``DEF DOF (alpha) = T:2:-18 ~ R:<1,2>:alpha``.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.structure import Transform

__all__ = ["R", "S", "T", "Transform"]


def _axes(axes, op: str, count: int | None = None) -> list[int]:
    items = [axes] if isinstance(axes, (int, np.integer)) and not isinstance(axes, bool) else axes
    if not isinstance(items, (list, tuple)) or not items:
        raise PlasmError(f"{op}: axes {axes!r} must be an axis number 1–3 or a list of them, "
                         f"e.g. {op}([1, 2])")
    out = []
    for a in items:
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)) or not 1 <= a <= 3:
            raise PlasmError(f"{op}({list(items)}): axis {a!r} is not valid; axes are 1 (x), "
                             "2 (y) or 3 (z)")
        out.append(int(a))
    if len(set(out)) != len(out):
        raise PlasmError(f"{op}({out}): an axis is repeated; name each axis once")
    if count is not None and len(out) != count:
        raise PlasmError(f"{op}({out}): expected {count} axes (the plane of the rotation), "
                         f"got {len(out)}")
    return out


def _values(values, axes: list[int], op: str) -> np.ndarray:
    label = f"{op}({axes})"
    if isinstance(values, (int, float, np.number)) and not isinstance(values, bool):
        values = [values]
    try:
        v = np.asarray(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise PlasmError(f"{label}: {values!r} is not a list of numbers") from None
    if len(v) != len(axes):
        raise PlasmError(f"{label} given {len(v)} value(s) {v.tolist()}; it needs one value per "
                         f"axis, {len(axes)} in all")
    if not np.all(np.isfinite(v)):
        raise PlasmError(f"{label}: the values {v.tolist()} must be finite numbers")
    return v


@operator
def T(axes) -> Fun:
    """Translation along the given axes: ``T([1, 2])([dx, dy])``."""
    ax = _axes(axes, "T")

    def translate(values):
        v = _values(values, ax, "T")
        m = np.eye(4)
        for a, x in zip(ax, v):
            m[a - 1, 3] = x
        return Transform(m, max(ax), "T" + ",".join(map(str, ax)))

    return Fun(translate, f"T({ax})")


@operator
def S(axes) -> Fun:
    """Scaling of the given axes about the origin: ``S([1, 2])([sx, sy])`` (non-zero factors)."""
    ax = _axes(axes, "S")

    def scale(values):
        v = _values(values, ax, "S")
        if np.any(v == 0):
            raise PlasmError(f"S({ax}): factor 0 in {v.tolist()} would flatten the object; "
                             "give non-zero factors")
        m = np.eye(4)
        for a, x in zip(ax, v):
            m[a - 1, a - 1] = x
        return Transform(m, max(ax), "S" + ",".join(map(str, ax)))

    return Fun(scale, f"S({ax})")


@operator
def R(axes) -> Fun:
    """Rotation in the plane of two axes, from the first towards the second:
    ``R([1, 2])(angle)`` (radians) rotates about z."""
    ax = _axes(axes, "R", count=2)
    i, j = ax[0] - 1, ax[1] - 1

    def rotate(angle):
        a = np.asarray(angle, dtype=object if isinstance(angle, (list, tuple)) else None)
        if isinstance(angle, (bool, np.bool_)) or a.size != 1 or isinstance(angle, (list, tuple)):
            raise PlasmError(f"R({ax}) given {angle!r}; it needs one angle in radians")
        try:
            a = float(a.reshape(-1)[0])
        except (TypeError, ValueError):
            raise PlasmError(f"R({ax}): the angle {angle!r} is not a number of radians") from None
        if not np.isfinite(a):
            raise PlasmError(f"R({ax}): the angle {a!r} must be a finite number of radians")
        c, s = np.cos(a), np.sin(a)
        m = np.eye(4)
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return Transform(m, max(ax), "R" + ",".join(map(str, ax)))

    return Fun(rotate, f"R({ax})")
