"""Animation: motion bound to scene targets over time, and its evaluation.

The package keeps data apart from evaluation:

* :mod:`~kinegraph.animation.binding` — :class:`Binding` (a source bound to one
  property of one target over an interval) and the :class:`Motion` protocol every
  kind of source is read through;
* :mod:`~kinegraph.animation.frame` — :class:`Frame` and :class:`DrawItem`, the
  snapshot renderers and exporters read;
* :mod:`~kinegraph.animation.plan` — which bindings are played packed
  (:func:`packable`), and the packed evaluation;
* :mod:`~kinegraph.animation.pose` — animated values turned into local matrices,
  visibility, materials and the draw list;
* :mod:`~kinegraph.animation.framing` — cameras that keep the action in frame
  (the whole film's bounds, :class:`Framed`; following a node, :class:`FollowCamera`);
* :mod:`~kinegraph.animation.look_at` — the look-at constraint (a node or the camera
  facing a node), resolved after the other motion of each pose;
* :mod:`~kinegraph.animation.animation` — the :class:`Animation` document: its scene,
  bindings, time and camera (and how edits to the scene are seen);
* :mod:`~kinegraph.animation.evaluation` — its :meth:`~Animation.evaluate` (one time →
  a Frame) and the caches kept between evaluations;
* :mod:`~kinegraph.animation.batch` — the same frames at many times at once
  (:meth:`~Animation.evaluate_many`: each binding over the whole time grid, what
  exporters sample).

Targets and properties
----------------------
=========================  ===================================================
target                      properties
=========================  ===================================================
Node (or its name/path)     ``translation`` (3), ``rotation`` (quaternion wxyz),
                            ``scale`` (3, or 1 for uniform), ``matrix`` (4×4),
                            ``increments`` (an Increments sequence, applied on
                            top of the rest transform), ``path`` (a FollowPath,
                            or a curve, followed as FollowPath(curve): sets the
                            translation, and the heading when oriented),
                            ``visible`` (bool), ``mesh`` (time-varying geometry),
                            ``material`` (a Material) or ``material.<field>``,
                            ``look_at`` (a Node, or its name/path, to face: the
                            node's −Y axis points at it, +Z kept up; replaces
                            the rotation — see :mod:`~kinegraph.animation.look_at`)
Model (or its name)         any of its DOF names, or a tuple of names bound to
                            one curve in configuration space (one coordinate each)
Material                    any field (``color``, ``opacity``, ``emissive``, …)
light (or its name)         any field (``intensity``, ``position``, ``color``, …);
                            one of ``animation.lights``
camera (or its name, or     any field (``fov``, ``position``, ``target``, …) of
``"camera"``)               the animation's camera; ``look_at`` (a node whose
                            world position the target follows)
=========================  ===================================================

A source of the wrong kind for ``path``, ``increments`` or ``visible``, a light or
camera the animation does not have, and a start or end that is not a finite number
of seconds are refused by ``bind`` itself, naming what is valid.

Sources and their clocks
------------------------
* a keyframe :class:`~kinegraph.motion.Channel`: its key times are seconds after
  ``start``; it ends with its last key (or at ``end`` if given: it holds there);
* a curve (``Bezier``, ``BSpline``, … anything with ``domain``): its domain is
  stretched over [start, end];
* ``Increments``: frame numbers (t − start)·fps; it ends after its frames;
* ``FollowPath``: its parameter runs over [0, 1] on [start, end];
* a plain function: called with the seconds since ``start`` (held within
  [0, end − start]; ``end`` defaults to the animation's duration);
* anything else: a constant.
A ``time_map`` ([0, 1] → [0, 1], e.g. an easing function or a storyboard segment's
sub-timing) reshapes the elapsed fraction of [start, end] for every kind of source.
Before its start a binding holds its first value, after its end its last. When
several bindings drive the same property, the one that started last (at or before t)
is in force — so consecutive segments (MOVE chains, storyboards) hand over cleanly.
"""

from kinegraph.animation.animation import Animation
from kinegraph.animation.binding import Binding, Motion, motion_of
from kinegraph.animation.frame import DrawItem, Frame
from kinegraph.animation.framing import FollowCamera, Framed
from kinegraph.animation.plan import packable
from kinegraph.animation.targets import NODE_PROPERTIES

__all__ = ["Animation", "Binding", "DrawItem", "FollowCamera", "Frame", "Framed", "Motion",
           "NODE_PROPERTIES", "motion_of", "packable"]
