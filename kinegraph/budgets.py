"""Budgets: the most memory or time one request may ask for, checked before the work.

Every number a user gives that multiplies into memory or time — an image size, a
sampling rate, a mesh resolution, a grid, a film's length — is checked against a
budget *before* anything is allocated or computed. A request over budget is a
one-line :class:`~kinegraph.errors.KinegraphError` (of the caller's subclass) that
names the budget, the amount asked for and how to raise it; a typo (``1e9`` for
``1e3``) then costs nothing, instead of the machine's memory or an afternoon.

=================  ===============  ==================  =========================
budget             unit             default             raised by
=================  ===============  ==================  =========================
``pixels``         pixels × aa      64,000,000          ``--max-pixels``
``samples``        samples × nodes  2,000,000           ``--max-samples``
``frames``         frames           100,000             ``--max-frames``
``grid``           grid points      1,000,000           ``--max-grid``
``triangles``      triangles        10,000,000          Python only
=================  ===============  ==================  =========================

Each command takes the ``--max-…`` options of the budgets its work spends
(``render``: pixels and frames; ``still``: pixels; ``export``: samples;
``conjugate``: grid). In Python, :func:`raised` sets budgets for a ``with`` block
(any value ≥ 1: lower works too)::

    with kinegraph.budgets.raised(triangles=50_000_000):
        hull = kg.sphere(1.0, 8000, 4000)

The setting is per thread and per asyncio task (a :class:`contextvars.ContextVar`).
This module imports only :mod:`kinegraph.errors`: every layer may use it.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Iterator
from dataclasses import dataclass
from numbers import Real

from kinegraph.errors import KinegraphError


@dataclass(frozen=True)
class Budget:
    """One budget: its ``name`` (the keyword of :func:`raised`), the ``unit`` it counts,
    its default ``limit``, the command-line ``option`` that raises it (None: Python
    only) and ``why`` that size."""

    name: str
    unit: str
    limit: int
    option: str | None
    why: str


#: Samples a render draws: width × height × aa (aa = samples per pixel, 1, 4 or 16).
#: Each sample costs about 16 bytes of colour and depth buffers, so 64 million is
#: about 1 GiB — an 8000 × 8000 picture, or 4K (3840 × 2160) with aa 4.
PIXELS = Budget("pixels", "pixels × aa", 64_000_000, "--max-pixels",
                "about 16 bytes of buffers per sample: 1 GiB")

#: Sample times × scene instances an export evaluates. Each costs a scene evaluation
#: share and about 1 KB of matrices and keys: 2 million is about 2 GB, and ten
#: minutes at 30 samples/s of a 100-node scene.
SAMPLES = Budget("samples", "samples × nodes", 2_000_000, "--max-samples",
                 "about 1 KB of transforms and keys per node and sample: 2 GB")

#: Frames one film renders. Memory stays that of a few frames; this is a time budget:
#: 100,000 frames is 69 minutes at 24 fps, and a day of rendering at a second a frame.
FRAMES = Budget("frames", "frames", 100_000, "--max-frames",
                "69 minutes at 24 fps, a day at one second a frame")

#: Points of a conjugate-surface (u, t) grid. The solver scans each point at
#: ``scan`` values of the solved parameter through dozens of expressions: 1 million
#: points (1000 × 1000, 60 times the default 128 × 128) is several GB.
GRID = Budget("grid", "grid points", 1_000_000, "--max-grid",
              "each point is scanned through dozens of expressions: several GB")

#: Triangles one geometry builder (sphere, cylinder, torus, revolve, grid,
#: parametric_surface, sweep, extrude) makes. A triangle costs about 150 bytes while
#: it is built (points, indices, the sort that drops unused vertices) and more when it
#: is drawn or exported: 10 million is 1.5 GB, far past what a frame shows.
TRIANGLES = Budget("triangles", "triangles", 10_000_000, None,
                   "about 150 bytes per triangle while built: 1.5 GB")

BUDGETS = {b.name: b for b in (PIXELS, SAMPLES, FRAMES, GRID, TRIANGLES)}

# the limits set by raised(), name → limit; None: all at their defaults
_LIMITS: contextvars.ContextVar[dict | None] = contextvars.ContextVar("kinegraph_budgets", default=None)


def _budget(budget) -> Budget:
    if isinstance(budget, Budget):
        return budget
    try:
        return BUDGETS[budget]
    except (KeyError, TypeError):
        raise KinegraphError(f"budget {budget!r} is not a budget; valid: "
                             f"{', '.join(BUDGETS)}") from None


def _checked_limit(name: str, value) -> int:
    # numbers of any kind (numpy's too), but not booleans: True is no budget
    ok = (isinstance(value, Real) and not isinstance(value, bool)
          and math.isfinite(value) and value == int(value) and value >= 1)
    if not ok:
        raise KinegraphError(f"budget {name} = {value!r}: expected a whole number ≥ 1")
    return int(value)


def limit(budget) -> int:
    """The limit in force for ``budget`` (a :class:`Budget` or its name)."""
    b = _budget(budget)
    return (_LIMITS.get() or {}).get(b.name, b.limit)


@contextlib.contextmanager
def raised(**limits) -> Iterator[None]:
    """Set the budgets named (``pixels=``, ``samples=``, ``frames=``, ``grid=``,
    ``triangles=``; whole numbers ≥ 1, None leaves one as it is) inside a ``with``
    block, for this thread or task. For users who know their machine can take it."""
    new = dict(_LIMITS.get() or {})
    for name, value in limits.items():
        _budget(name)
        if value is not None:
            new[name] = _checked_limit(name, value)
    token = _LIMITS.set(new)
    try:
        yield
    finally:
        _LIMITS.reset(token)


def shown(amount) -> str:
    """``1,500,000`` for counts a person reads at a glance, ``2.4e+13`` beyond."""
    try:
        value = float(amount)
    except (TypeError, ValueError, OverflowError):
        return repr(amount)
    if math.isfinite(value) and abs(value) < 1e15:
        return f"{value:,.0f}"
    return f"{value:.3g}"


def check(budget, amount, what: str, error: type[KinegraphError] = KinegraphError) -> int:
    """``amount`` (a number of the budget's unit, possibly huge or a float) if it is
    within ``budget``; else raise ``error`` with one line naming ``what`` was asked
    for, the amount, the budget and how to raise it. Call it before allocating."""
    b = _budget(budget)
    allowed = limit(b)
    if not amount <= allowed:  # also catches nan
        asked = shown(amount)
        how = f"{b.option} N, or " if b.option else ""
        raise error(f"{what}: {asked} {b.unit} is over the {b.name} budget of {allowed:,}; "
                    f"raise it with {how}kinegraph.budgets.raised({b.name}=N) in Python")
    return int(amount)
