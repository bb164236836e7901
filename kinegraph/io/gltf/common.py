"""Constants and small conversions the glTF writer and reader share."""

from __future__ import annotations

import numpy as np

UP_NODE = "kinegraph_z_up"
# −90° about X (x, y, z, w): Z-up scene coordinates → Y-up glTF coordinates
Z_TO_Y = np.array([-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])


def xyzw(q) -> list:
    """A kinegraph quaternion (w, x, y, z) as glTF's [x, y, z, w] list of floats."""
    q = np.asarray(q, dtype=np.float64)
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]
