"""Sandbox limits of one PLaSM evaluation, each with its own error.

A program can only call the standard library (no files, network, Python ``eval`` or
``import``: the language has no syntax for them and the library holds no such
function). What it can still do is compute for long or allocate much; these limits
stop that with a :class:`~kinegraph.plasm.lang.errors.PlasmError` naming the limit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass


@dataclass(frozen=True)
class Limits:
    """``max_steps``: AST nodes evaluated; ``timeout``: wall-clock seconds (None: no
    limit); ``max_depth``: nested function applications (PLaSM recursion);
    ``max_items``: elements of one sequence (``#:n``, ``a..b``, a library result)
    and the counts given to library generators (the grain n of ``CIRCLE:r:n``);
    ``max_cells``: vertices or cells of one polyhedral complex or mesh;
    ``max_source``: characters of a program; ``max_dim``: the dimension of a
    complex (``CUBOID:<#:40:1>`` would have 2⁴⁰ vertices)."""

    max_steps: int = 20_000_000
    timeout: float | None = None
    max_depth: int = 400
    max_items: int = 1_000_000
    max_cells: int = 2_000_000
    max_source: int = 1_000_000
    max_dim: int = 6


class Budget:
    """The running count of one evaluation against its :class:`Limits`."""

    __slots__ = ("limits", "steps", "depth", "deadline")

    def __init__(self, limits: Limits):
        self.limits = limits
        self.steps = 0
        self.depth = 0
        self.deadline = None if limits.timeout is None else time.monotonic() + float(limits.timeout)

    def step(self) -> str | None:
        """Count one step; the text of the limit passed, or None."""
        self.steps += 1
        if self.steps > self.limits.max_steps:
            return (f"the program took more than {self.limits.max_steps:,} evaluation steps "
                    "(max_steps); it may not terminate, or raise the limit")
        if self.deadline is not None and not self.steps & 255 and time.monotonic() > self.deadline:
            return (f"the program ran longer than its time budget of {self.limits.timeout:g} s "
                    "(timeout)")
        return None

    def over_time(self) -> str | None:
        if self.deadline is not None and time.monotonic() > self.deadline:
            return (f"the program ran longer than its time budget of {self.limits.timeout:g} s "
                    "(timeout)")
        return None
