"""The scene revision: one process-wide counter that every change to a scene bumps.

The rule, for every scene object:

* :class:`~kinegraph.scene.Node` and :class:`~kinegraph.scene.Model` are mutable:
  each property setter, and ``Node.add`` / ``Node.remove``, calls :func:`bump`
  (constructors do not: a node nobody holds yet cannot be in any cache);
* :class:`~kinegraph.scene.Material`, the lights and the cameras are immutable
  values: change one by handing its holder a new one (``node.material =
  m.with_(color=…)``, ``animation.lights = …``, ``animation.camera = …``).

Whatever caches something derived from a scene (an Animation's instance table and
packed plan) remembers the revision it was made at and rebuilds when
:func:`current` differs. One counter for everything over-invalidates — a change to
an unrelated scene costs the next evaluation one rebuild — which is cheap next to
the bug it rules out: a cached pose that no longer matches the scene.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

_revision = 0
_lock = threading.Lock()
_local = threading.local()   # .quiet: depth of quiet() blocks on this thread


def bump() -> int:
    """Record that some scene changed; returns the new revision. Inside :func:`quiet`
    (on the same thread) nothing is recorded."""
    global _revision
    if getattr(_local, "quiet", 0):
        return _revision
    with _lock:   # edits from several threads each count
        _revision += 1
        return _revision


@contextmanager
def quiet() -> Iterator[None]:
    """Edits made on this thread inside the block are not changes to any cached scene:
    a Model's generating function builds fresh nodes and may set their properties,
    and that must not make every evaluation re-plan. Edits from other threads still
    count. (A generating function should only edit the nodes it builds.)"""
    _local.quiet = getattr(_local, "quiet", 0) + 1
    try:
        yield
    finally:
        _local.quiet -= 1


def current() -> int:
    """The revision now (it only grows)."""
    return _revision
