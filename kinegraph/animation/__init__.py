"""Animation: motion bound to scene targets over time, and its evaluation.

The package keeps data apart from evaluation:

* :mod:`~kinegraph.animation.binding` — :class:`Binding` (a source bound to one
  property of one target over an interval) and the :class:`Motion` protocol every
  kind of source is read through;
* :mod:`~kinegraph.animation.frame` — :class:`Frame` and :class:`DrawItem`, the
  snapshot renderers and exporters read;
* :mod:`~kinegraph.animation.plan` — which bindings are played packed
  (:func:`packable`), and the packed evaluation;
* :mod:`~kinegraph.animation.animation` — the :class:`Animation` document and its
  :meth:`~Animation.evaluate` (targets, properties and clocks are described there).
"""

from kinegraph.animation.animation import NODE_PROPERTIES, Animation
from kinegraph.animation.binding import Binding, Motion, motion_of
from kinegraph.animation.frame import DrawItem, Frame
from kinegraph.animation.plan import packable

__all__ = ["Animation", "Binding", "DrawItem", "Frame", "Motion", "NODE_PROPERTIES", "motion_of",
           "packable"]
