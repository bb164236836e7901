"""PLaSM's vocabulary in Python (Paoluzzi, Pascucci, Vicentino, *Geometric
Programming*, ACM TOG 14(3), 1995) with the PLaSM++ animation extensions
(Bajaj, Paoluzzi et al., 1998).

``from kinegraph.plasm import *`` gives the operators under their PLaSM names:

* FL combinators (:mod:`~kinegraph.plasm.fl`): COMP (``f @ g`` is PLaSM's ``f ~ g``),
  AA, CONS, K, ID, DISTL, DISTR, TRANS, CAT, XCAT, INSR, INSL, TREE, LEN, REVERSE,
  TAIL, FIRST, LAST, LIST, AL, AR, S1…S10, SEL, IF, INTSTO, FROMTO, REPEAT (``#``),
  ADD, SUB, MUL, DIV and lifted SIN, COS, …;
* geometry: CUBOID, SIMPLEX, QUOTE/Q, INTERVALS, PROD (``*``), MKPOL, UKPOL, JOIN,
  EMBED, MAP, CIRCLE, CYLINDER, SPHERE, TORUS, TRUNCONE, BEZIER, BSPLINE,
  ROTATIONALSURFACE, SIZE, MIN, MAX, MED, ALIGN, TOP, BOTTOM, LEFT, RIGHT, UP, DOWN,
  UNION, DIFFERENCE, INTERSECTION;
* transforms T, S, R (1-based axis selection) and structures STRUCT, XSTRUCT with
  COLOR, MATERIAL, LIGHT, TEXTURE;
* animation: DEF, Behaviour, behaviour, Sampling, MOVE, ANIMATION, keyframe_times;
* the rest of pyplasm 3's vocabulary, by theme: predicates and logic
  (:mod:`~kinegraph.plasm.predicates`), more FL (:mod:`~kinegraph.plasm.sequences`),
  polymorphic arithmetic, vectors and matrices (:mod:`~kinegraph.plasm.vectors`),
  ready-made shapes (:mod:`~kinegraph.plasm.polyhedra`), cell operators
  (:mod:`~kinegraph.plasm.complexes`), affine constructions
  (:mod:`~kinegraph.plasm.affine`), curves and surfaces
  (:mod:`~kinegraph.plasm.surfaces`), colours and VIEW (:mod:`~kinegraph.plasm.views`)
  and XOR. ``from kinegraph.plasm import *`` runs programs written for pyplasm.

Values are :class:`Hpc` complexes, kinegraph Meshes and Nodes; a STRUCT is a Node the
renderer and exporters take directly, and ``hpc.mesh`` is a complex's Mesh.
"""

from kinegraph.plasm.animation import ANIMATION, MOVE, Move, keyframe_times
from kinegraph.plasm.attributes import COLOR, LIGHT, MATERIAL, TEXTURE, Attribute, lights_of
from kinegraph.plasm.behaviours import Behaviour, Sampling, behaviour
from kinegraph.plasm.booleans import DIFFERENCE, INTERSECTION, UNION
from kinegraph.plasm.curves import BEZIER, BSPLINE, ROTATIONALSURFACE
from kinegraph.plasm.fl import (
                                AA,
                                ABS,
                                ACOS,
                                ADD,
                                AL,
                                AR,
                                ASIN,
                                ATAN,
                                CAT,
                                COMP,
                                CONS,
                                COS,
                                DISTL,
                                DISTR,
                                DIV,
                                EXP,
                                FIRST,
                                FROMTO,
                                ID,
                                IF,
                                INSL,
                                INSR,
                                INTSTO,
                                LAST,
                                LEN,
                                LIST,
                                LN,
                                MUL,
                                PI,
                                REPEAT,
                                REVERSE,
                                S1,
                                S2,
                                S3,
                                S4,
                                S5,
                                S6,
                                S7,
                                S8,
                                S9,
                                S10,
                                SEL,
                                SIN,
                                SQRT,
                                SUB,
                                TAIL,
                                TAN,
                                TRANS,
                                TREE,
                                XCAT,
                                Fun,
                                K,
)
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.mapping import CIRCLE, CYLINDER, MAP, SPHERE, TORUS, TRUNCONE
from kinegraph.plasm.measure import ALIGN, BOTTOM, DOWN, LEFT, MAX, MED, MIN, RIGHT, SIZE, TOP, UP
from kinegraph.plasm.models import DEF, PlasmModel
from kinegraph.plasm.primitives import CUBOID, EMBED, INTERVALS, JOIN, MKPOL, PROD, QUOTE, SIMPLEX, UKPOL, Q
from kinegraph.plasm.structure import STRUCT, XSTRUCT
from kinegraph.plasm.transforms import R, S, T, Transform

__all__ = [
    # FL
    "Fun", "COMP", "AA", "CONS", "K", "ID", "DISTL", "DISTR", "TRANS", "CAT", "XCAT", "INSR",
    "INSL", "TREE", "LEN", "REVERSE", "TAIL", "FIRST", "LAST", "LIST", "AL", "AR", "SEL",
    "S1", "S2", "S3", "S4", "S5", "S6", "S7", "S8", "S9", "S10", "IF", "INTSTO", "FROMTO",
    "REPEAT", "ADD", "SUB", "MUL", "DIV", "SIN", "COS", "TAN", "ASIN", "ACOS", "ATAN", "SQRT",
    "EXP", "LN", "ABS", "PI",
    # geometry
    "Hpc", "CUBOID", "SIMPLEX", "QUOTE", "Q", "INTERVALS", "PROD", "MKPOL", "UKPOL", "JOIN",
    "EMBED", "MAP", "CIRCLE", "CYLINDER", "SPHERE", "TORUS", "TRUNCONE", "BEZIER", "BSPLINE",
    "ROTATIONALSURFACE", "SIZE", "MIN", "MAX", "MED", "ALIGN", "TOP", "BOTTOM", "LEFT",
    "RIGHT", "UP", "DOWN", "UNION", "DIFFERENCE", "INTERSECTION",
    # transforms and structures
    "T", "S", "R", "Transform", "STRUCT", "XSTRUCT", "COLOR", "MATERIAL", "LIGHT", "TEXTURE",
    "Attribute", "lights_of",
    # animation
    "DEF", "PlasmModel", "Behaviour", "behaviour", "Sampling", "MOVE", "Move", "ANIMATION",
    "keyframe_times",
]

# the rest of pyplasm's vocabulary, one module per theme; their __all__ lists name it
from kinegraph.plasm import affine as _affine  # noqa: E402
from kinegraph.plasm import complexes as _complexes  # noqa: E402
from kinegraph.plasm import planar as _planar  # noqa: E402
from kinegraph.plasm import polyhedra as _polyhedra  # noqa: E402
from kinegraph.plasm import predicates as _predicates  # noqa: E402
from kinegraph.plasm import sequences as _sequences  # noqa: E402
from kinegraph.plasm import surfaces as _surfaces  # noqa: E402
from kinegraph.plasm import vectors as _vectors  # noqa: E402
from kinegraph.plasm import views as _views  # noqa: E402
from kinegraph.plasm.booleans import XOR  # noqa: E402

_THEMES = (_predicates, _sequences, _vectors, _polyhedra, _complexes, _affine, _surfaces, _views, _planar)
for _module in _THEMES:
    # vectors' polymorphic ADD, PROD and DIV replace the numeric folds of fl
    globals().update({_n: getattr(_module, _n) for _n in _module.__all__})
__all__ += ["XOR"] + [n for m in _THEMES for n in m.__all__ if n not in __all__]

del _module
# pyplasm's star import also gives the math module, which its programs use (math.cos)
import math  # noqa: E402

__all__ += ["math"]
