"""A progress bar for long loops (rendering a film): frames done, frames/s, time left.

The bar goes to stderr, so it never mixes with what a command prints on stdout. It is
shown only when stderr is a terminal — in tests, pipes, CI logs and files there is no
output at all — unless forced with ``force=True`` or the environment variable
``KINEGRAPH_PROGRESS=1`` (``KINEGRAPH_PROGRESS=0`` silences it everywhere).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")


def _enabled(force: bool | None, stream) -> bool:
    if force is not None:
        return bool(force)
    env = os.environ.get("KINEGRAPH_PROGRESS", "").strip().lower()
    if env in ("1", "true", "yes", "on"):
        return True
    if env in ("0", "false", "no", "off"):
        return False
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def _shape(stream) -> dict:
    """tqdm's size arguments: none when the terminal reports its size (tqdm then follows
    resizes); 100 × 24 when it reports 0 × 0, as a pseudo-terminal of unknown size does
    — tqdm would otherwise draw nothing at all."""
    try:
        size = os.get_terminal_size(stream.fileno())
        if size.columns > 0 and size.lines > 0:
            return {"dynamic_ncols": True}
    except (AttributeError, OSError, ValueError):
        pass
    return {"ncols": 100, "nrows": 24}


def progress(iterable: Iterable[T], total: int | None = None, label: str = "rendering",
             unit: str = "frame", force: bool | None = None, file=None) -> Iterator[T]:
    """``iterable``'s items, unchanged, while a bar shows how far it has got.

    ``total`` is the number of items expected (for the percentage and time left; taken
    from ``len(iterable)`` when it has one); ``label`` prefixes the bar; the rate is
    shown in ``unit``/s. ``force`` True/False overrides the terminal check; ``file``
    defaults to ``sys.stderr``.
    """
    stream = sys.stderr if file is None else file
    if total is None and hasattr(iterable, "__len__"):
        total = len(iterable)
    if not _enabled(force, stream):
        yield from iterable
        return
    from tqdm import tqdm  # imported only when a bar is actually drawn; start-up speed

    bar = tqdm(iterable, total=total, desc=label, unit=unit, file=stream, leave=True, smoothing=0.1,
               **_shape(stream),
               bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} "
                          "[{elapsed}<{remaining}, {rate_fmt}]" if total else None)
    try:
        yield from bar
    finally:
        bar.close()
