"""Documents a new studio project can start from (``POST /api/projects`` "template").

``TEMPLATES`` maps a template name to a function returning a fresh document (its JSON
form). ``None`` (no template) is an empty document.
"""

import numpy as np

from kinegraph.motion import CatmullRom
from kinegraph.studio.document import Document, empty_document

DRAWN = [(0.9, 0.0), (1.0, 0.15), (1.5, 0.9), (1.6, 1.5), (1.2, 2.3), (0.7, 2.8),
         (0.75, 3.3), (0.95, 3.6)]


def vase() -> Document:
    """The vase of ``examples/vase.py``: a revolved profile spinning by increments along a
    B-spline path, over a floor grid, seen by a camera."""
    outline = CatmullRom(DRAWN)(np.linspace(0, len(DRAWN) - 1, 48))
    profile = [(0.0, 0.0), *map(tuple, np.round(outline, 6)), (0.0, 3.6)]
    doc = Document("vase", fps=24, background=[[0.98, 0.96, 0.92], [0.80, 0.78, 0.74]])
    stage = doc.node("stage", id="stage")
    doc.node("ground", {"type": "grid", "size_x": 16.0, "size_y": 10.0, "nx": 8, "ny": 5},
             parent=stage, id="ground",
             material={"color": [0.85, 0.82, 0.76], "specular": 0.05})
    pot = doc.node("vase", {"type": "revolve", "profile": profile, "segments": 64},
                   parent=stage, id="vase",
                   material={"color": [0.15, 0.45, 0.75], "specular": 0.6, "shininess": 60.0})
    # 7.5°/frame for 24 frames, then 15°/frame while growing 0.5 %/frame
    doc.increments(pot, [{"frames": 24, "rotation": [0.0, 0.0, 7.5]},
                         {"frames": 24, "rotation": [0.0, 0.0, 15.0],
                          "scale": [1.005, 1.005, 1.005]}], id="spin")
    doc.path(pot, [[-6.0, -2.0, 0.0], [-3.0, 2.0, 0.0], [-0.4, 0.3, 0.0], [0.0, 0.0, 0.0],
                   [0.4, -0.3, 0.0], [3.0, -2.0, 0.0], [6.0, 2.0, 0.0]],
             start=0.0, end=2.0, id="stroll")
    doc.node("camera", kind="camera", id="camera", translation=(0.0, -17.0, 8.0),
             camera={"fov": 40.0, "target": [0.0, 0.0, 1.4]})
    return doc



TEMPLATES = {"empty": lambda: empty_document(), "vase": lambda: vase().to_json()}


def template(name: str | None) -> dict:
    """A fresh document of template ``name`` (None: empty); KeyError for unknown names."""
    return TEMPLATES[name or "empty"]()
