"""Errors raised by kinegraph.

Every error is a :class:`KinegraphError`. Its message names the offending item and
says what would be valid, so that the command line can print it as one line and a
server can send it back to its client unchanged.
"""


class KinegraphError(Exception):
    """Base class of every error kinegraph raises on bad input."""

    def one_line(self) -> str:
        """The message folded onto one line (for the CLI and server replies)."""
        return " ".join(str(self).split())


class GeometryError(KinegraphError):
    """Bad geometry input: a degenerate profile, a face index out of range, NaNs."""


class MotionError(KinegraphError):
    """Bad motion input: keys out of order, a non-monotone time map, a bad curve."""


class SceneError(KinegraphError):
    """Bad scene input: an unknown node, a DOF out of range, a cyclic node graph."""


class AnimationError(KinegraphError):
    """Bad animation input: an unknown target, a time outside the animation."""


class RenderError(KinegraphError):
    """Bad render input: a zero size, an unknown shading mode or backend."""


class FarmError(RenderError):
    """A render farm (a Dask cluster) that cannot be used: Dask missing, a scheduler
    that does not answer, workers with other package versions, a lost cluster."""


class StoryboardError(KinegraphError):
    """Bad storyboard: several sources or sinks, a cycle, a missing duration."""


class PlasmError(KinegraphError):
    """A PLaSM operator given a wrong argument."""


class ConjugateError(KinegraphError):
    """Bad conjugate-surface problem: an inconsistent cutter, unknown symbols."""


class ExpressionError(KinegraphError):
    """An expression (from a file or a client) outside the restricted grammar, too
    large, or without a value."""


class FormatError(KinegraphError):
    """A file that cannot be written or read in the requested format."""


class ScriptError(KinegraphError):
    """A user script that fails to load or does not define what was asked for."""
