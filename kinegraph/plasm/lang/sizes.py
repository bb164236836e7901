"""Sizes a program asks for, measured before anything is built.

``COUNT_FUNCTIONS`` take counts (the grain n of ``CIRCLE:r:n``), checked against
max_items and max_cells; ``DIMENSION_FUNCTIONS`` fix a dimension (a d-cube has 2^d
vertices), checked against max_dim; :func:`deep_count` measures a sequence whose
parts may be shared.
"""

from __future__ import annotations

import numpy as np

from kinegraph.plasm.lang import stdlib

# library generators whose (integer) arguments are counts: checked against max_items
# before they allocate
COUNT_FUNCTIONS = frozenset({
    "CIRCLE", "CYLINDER", "SPHERE", "TORUS", "TRUNCONE", "INTERVALS", "REPEAT", "INTSTO",
    "FROMTO", "SAMPLING", "CONE", "DISK", "RING", "TUBE", "CIRCUMFERENCE", "ELLIPSE", "HELIX",
    "CROSSPOLYTOPE", "GRID", "SIMPLEXGRID", "CUBOIDGRID", "ARC", "ELLIPSOID", "PYRAMID", "PRISM", "STAR", "POLYLINE",
})
# library functions whose argument fixes a dimension (2^d vertices for a d-cube)
DIMENSION_FUNCTIONS = frozenset({"CUBOID", "SIMPLEX", "CUBE", "HEXAHEDRON", "EMBED"})


def deep_count(value, cap: int) -> int:
    """How many numbers and sequences ``value`` holds, counting a shared part each time
    it appears (its count is remembered, so sharing costs nothing to walk); stops as
    soon as the count passes ``cap``."""
    if isinstance(value, np.ndarray):
        return value.size
    if not isinstance(value, (list, tuple)):
        return 0
    memo: dict[int, int] = {}
    stack = [[value, 0, 1 + len(value)]]
    while stack:
        frame = stack[-1]
        item, k = frame[0], frame[1]
        if k < len(item):
            frame[1] = k + 1
            child = item[k]
            if isinstance(child, np.ndarray):
                frame[2] += child.size
            elif isinstance(child, (list, tuple)):
                known = memo.get(id(child))
                if known is None:
                    if len(stack) > 10_000:  # nested deeper than any geometry: count it as huge
                        return cap + 1
                    stack.append([child, 0, 1 + len(child)])
                else:
                    frame[2] += known
            if frame[2] > cap:
                return frame[2]
            continue
        stack.pop()
        memo[id(item)] = frame[2]
        if not stack:
            return frame[2]
        stack[-1][2] += frame[2]
        if stack[-1][2] > cap:
            return stack[-1][2]
    return 0


def flat_numbers(arg, depth=0):
    if stdlib.is_number(arg):
        return [arg] if stdlib.is_int(arg) or arg > 1e6 else []
    if stdlib.is_seq(arg) and depth < 2 and not isinstance(arg, np.ndarray):
        out = []
        for x in list(arg)[:64]:
            out.extend(flat_numbers(x, depth + 1))
        return out
    return []


def big(n) -> str:
    try:
        return f"{int(n):,}" if abs(n) < 1e18 else f"{float(n):.3g}"
    except (OverflowError, ValueError):
        return "infinitely many"
