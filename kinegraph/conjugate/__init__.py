"""Conjugate surfaces: the surface a moving cutter generates.

``symbolic`` holds the problem (cutter surface, motions); ``derivation`` derives the
condition of contact with SymPy and compiles it;
``cutter`` holds the nine-parameter generic cutter; ``envelope`` (a package) solves
and meshes the envelope on whole (u, t) grids, with ``roots`` (bracket refinement
and closed forms on circles) and ``folds`` (where two contact points merge);
``meshing`` welds and orients; ``cams`` the cam case studies, ``barrel`` the barrel
cam's closed form, boundary curves and grooved drum; ``inverse`` the tool path of a
ball cutter that generates a given surface of revolution;
``curves`` turns kinegraph motion curves into piecewise motions; ``animate``
films the generation; ``machining`` cuts the swept volume out of a blank;
``problem`` reads TOML problem files. Names are imported on
first use.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Motion": "symbolic", "Surface": "symbolic", "derive": "derivation",
    "GenericCutter": "cutter",
    "solve_envelope": "envelope", "EnvelopeResult": "envelope", "EnvelopeOptions": "envelope",
    "LiftLaw": "cams", "LiftSegment": "cams", "disc_cam": "cams", "eccentric_cam": "cams",
    "barrel_cam": "cams", "disc_cam_closed_form": "cams",
    "Problem": "problem", "load_problem": "problem",
    "PiecewiseMotion": "curves",
    "animate_generation": "animate", "animate_cam": "animate",
    "animate_cutting": "animate",
    "cut": "machining", "machine": "machining", "MachinedPart": "machining",
    "cuboid_blank": "machining", "cylinder_blank": "machining",
    "ball_path_over_revolution": "inverse",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'kinegraph.conjugate' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"kinegraph.conjugate.{module}"), name)
    globals()[name] = value
    return value
