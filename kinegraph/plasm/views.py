"""pyplasm's colours, properties and views.

* The colour constants are RGBA lists in [0, 1] with pyplasm's values (its ORANGE
  is [1, 0.5, 1, 1]); ``COLOR(RED)(pol)`` colours a value, ``HEX("#ff8800")`` makes
  the COLOR of a hex string.
* ``VIEW(obj)`` returns obj and keeps it in :data:`VIEWED`. In a script run by
  ``kinegraph still|render|preview|export``, the first VIEW also defines the
  script's ``animation`` (when it has none) as a still of everything VIEWed, so a
  pyplasm program shows what it views. Elsewhere, ``KINEGRAPH_VIEW=picture.png``
  renders each VIEW to that file.
* ``PRINTPOL`` prints a complex's summary; ``SETPROPERTY`` is accepted and leaves
  the value as it is.
* ``DEFAULT_TOLERANCE``, ``DEFAULT_MAX_NUM_SPLIT`` and ``DEFAULT_USE_OCTREE_PLANES``
  are pyplasm's settings of its BSP booleans, kept as values for programs that
  read them; kinegraph's booleans (manifold3d) do not use them.
"""

from __future__ import annotations

import os
import sys

from kinegraph.errors import PlasmError
from kinegraph.plasm.attributes import COLOR
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.structure import STRUCT

__all__ = [
    "BLACK", "BLUE", "BROWN", "CYAN", "DEFAULT_MAX_NUM_SPLIT", "DEFAULT_TOLERANCE",
    "DEFAULT_USE_OCTREE_PLANES", "GRAY", "GREEN", "HEX", "MAGENTA", "ORANGE", "PRINTPOL",
    "PURPLE", "RED", "SETPROPERTY", "VIEW", "VIEWED", "WHITE", "YELLOW",
]

GRAY = [0.5, 0.5, 0.5, 1.0]
GREEN = [0.0, 1.0, 0.0, 1.0]
BLACK = [0.0, 0.0, 0.0, 1.0]
BLUE = [0.0, 0.0, 1.0, 1.0]
BROWN = [0.6, 0.2, 0.2, 1.0]
CYAN = [0.0, 1.0, 1.0, 1.0]
MAGENTA = [1.0, 0.0, 1.0, 1.0]
ORANGE = [1.0, 0.5, 1.0, 1.0]
PURPLE = [0.5, 0.0, 0.5, 1.0]
WHITE = [1.0, 1.0, 1.0, 1.0]
RED = [1.0, 0.0, 0.0, 1.0]
YELLOW = [1.0, 1.0, 0.0, 1.0]

DEFAULT_TOLERANCE = 1e-6
DEFAULT_MAX_NUM_SPLIT = 10
DEFAULT_USE_OCTREE_PLANES = True


def HEX(color: str, alpha: float = 1):
    """``HEX("#rrggbb")``: the COLOR of a hex colour (``#rgb`` too)."""
    text = str(color).lstrip("#")
    if len(text) not in (3, 6) or any(c not in "0123456789abcdefABCDEF" for c in text):
        raise PlasmError(f"HEX: {color!r} is not a hex colour; give '#rrggbb' or '#rgb'")
    step = len(text) // 3
    rgb = [int(text[i:i + step], 16) / (16 ** step - 1) for i in range(0, len(text), step)]
    return COLOR(rgb + [alpha])


@operator
def SETPROPERTY(prop):
    """``SETPROPERTY([name, value])(pol)``: pol itself (pyplasm sets a renderer property;
    kinegraph scenes carry colours and materials instead, see COLOR and MATERIAL)."""
    name, _ = prop
    return Fun(lambda pol: pol, f"SETPROPERTY({name!r})")


@operator
def PRINTPOL(pol):
    """Print a one-line summary of a geometric value and return it."""
    print(repr(pol))
    sys.stdout.flush()
    return pol


VIEWED: list = []
"""Every value VIEW was given, in order."""


def _scene(values):
    return STRUCT(list(values))


def VIEW(obj, Background=True):  # noqa: N803 - pyplasm's keyword name
    """Show a value (see the module docstring) and return it."""
    from kinegraph.animation import Animation  # imported on first use: start-up speed

    VIEWED.append(obj)
    names = sys._getframe(1).f_globals
    script = names.get("__name__") == "__kinegraph_script__"
    if script and ("animation" not in names or names["animation"] is names.get("__plasm_view__")):
        shown = names.setdefault("__plasm_viewed__", [])  # this script's views only
        shown.append(obj)
        names["animation"] = names["__plasm_view__"] = Animation(_scene(shown), duration=1.0)
    target = os.environ.get("KINEGRAPH_VIEW")
    if target and not script:
        from kinegraph.render.film import render_still  # imported on first use: start-up speed

        render_still(Animation(_scene([obj]), duration=1.0), 0.0, target)
    return obj

