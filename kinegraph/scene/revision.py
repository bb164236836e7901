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

_revision = 0


def bump() -> int:
    """Record that some scene changed; returns the new revision."""
    global _revision
    _revision += 1
    return _revision


def current() -> int:
    """The revision now (it only grows)."""
    return _revision
