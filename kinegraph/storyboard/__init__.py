"""Storyboards timed by the critical path method (docs/algorithms.md#critical-path-method).

``Storyboard`` holds events and segments (with durations, actors, sub-timings and
nested storyboards); ``Storyboard.schedule(mode)`` runs the critical path method and
returns a ``Timeline`` of ``ScheduledSegment``s for ``Animation`` to play.
``critical_path_method`` is the array-level solver (numba, imported on first use).
"""

from kinegraph.storyboard.cpm import MODES, CriticalPath, critical_path_method, intervals
from kinegraph.storyboard.dot import timeline_to_dot
from kinegraph.storyboard.graph import Segment, Storyboard, load_toml
from kinegraph.storyboard.timeline import EventTimes, ScheduledSegment, Timeline
from kinegraph.storyboard.toml_io import dumps_toml, save_toml

__all__ = [
    "MODES", "CriticalPath", "EventTimes", "ScheduledSegment", "Segment", "Storyboard",
    "Timeline", "critical_path_method", "dumps_toml", "intervals",
    "load_toml", "save_toml", "timeline_to_dot",
]
