"""kinegraph — a programmable and interactive 3D animation system.

``import kinegraph as kg`` gives the common names; they are imported on first use so
that importing kinegraph (and starting the command line) stays fast. Subpackages
(``kinegraph.render``, ``kinegraph.plasm``, …) are imported as usual.
"""

from __future__ import annotations

import importlib
import os

# numba's OpenMP workers otherwise spin after every parallel loop and steal a core
# from the rest of the process (frames went from ~40 ms to ~200 ms under load). It
# must be set before any parallel kernel starts the thread pool, so it is set here.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS = {
    # geometry
    **{name: "kinegraph.geometry" for name in (
        "Mesh", "cuboid", "cylinder", "cone", "sphere", "torus", "disc", "grid", "revolve",
        "polyhedron", "extrude", "sweep", "parametric_surface", "truncated_cone", "union",
        "difference", "intersection", "load_mesh", "save_mesh")},
    # scene
    **{name: "kinegraph.scene" for name in (
        "Node", "Material", "Texture", "AmbientLight", "DirectionalLight", "PointLight",
        "SpotLight", "PerspectiveCamera", "OrthographicCamera", "Model", "DOF")},
    # motion
    **{name: "kinegraph.motion" for name in (
        "Polyline", "Bezier", "BSpline", "CatmullRom", "KochanekBartels", "Hermite",
        "Quaternion", "slerp", "squad", "Channel", "Key", "Increments", "FollowPath",
        "BezierTimeMap", "ArcLength", "ease_in", "ease_out", "ease_in_out", "linear",
        "smoothstep", "radians")},
    # animation
    "Animation": "kinegraph.animation",
    "Frame": "kinegraph.animation",
    "Framed": "kinegraph.animation",
    # errors
    **{name: "kinegraph.errors" for name in (
        "KinegraphError", "GeometryError", "MotionError", "SceneError", "AnimationError",
        "RenderError", "StoryboardError", "PlasmError", "ConjugateError", "FormatError",
        "ScriptError", "ExpressionError")},
    "Storyboard": "kinegraph.storyboard",
    "Timeline": "kinegraph.storyboard",
    "RenderSettings": "kinegraph.render.settings",
}

__all__ = sorted(_EXPORTS)


# names removed on purpose: asking for one explains what replaces it
_REMOVED = ("degrees", "from_degrees")


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if name in _REMOVED:
        # imported here, on the error path only: start-up speed
        from kinegraph.motion.euler import removed_name

        raise removed_name("kinegraph", name)
    if module is None:
        raise AttributeError(f"module 'kinegraph' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
