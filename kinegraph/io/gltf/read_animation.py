"""glTF 2.0 import of animation: a glTF sampler as a kinegraph
:class:`~kinegraph.motion.Channel` (key times in seconds), and morph-target meshes
whose weights a Channel drives.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import FormatError, KinegraphError
from kinegraph.io.gltf.read_meshes import morphed
from kinegraph.motion import Channel


def sampler_channel(times, values, interpolation: str, rotation: bool = False, name: str = "gltf"):
    """A glTF sampler as a kinegraph :class:`~kinegraph.motion.Channel` (seconds):
    LINEAR and STEP keys as they are (slerp for rotations), CUBICSPLINE as Bézier keys
    with handles a third of each segment long — the same cubic, exactly."""
    times = np.asarray(times, dtype=np.float64).reshape(-1)
    k = len(times)
    if interpolation not in ("LINEAR", "STEP", "CUBICSPLINE"):
        raise FormatError(f"{name}: sampler interpolation {interpolation!r}; valid: LINEAR, STEP, CUBICSPLINE")
    v = np.asarray(values, dtype=np.float64)
    v = v.reshape(k, 3, -1) if interpolation == "CUBICSPLINE" else v.reshape(k, -1)
    if rotation:  # glTF x y z w → kinegraph w x y z
        v = v[..., [3, 0, 1, 2]]
    try:
        if interpolation != "CUBICSPLINE" or k < 2:
            keys = v[:, 1] if interpolation == "CUBICSPLINE" else v
            mode = "step" if interpolation == "STEP" else "linear"
            return Channel(times, keys, mode, rotation=rotation, name=name)
        h = np.diff(times)
        out_handles = [(h[i] / 3, v[i, 2] * h[i] / 3) for i in range(k - 1)] + [None]
        in_handles = [None] + [(-h[i - 1] / 3, -v[i, 0] * h[i - 1] / 3) for i in range(1, k)]
        return Channel(times, v[:, 1], "bezier", rotation=rotation, in_handles=in_handles,
                       out_handles=out_handles, name=name)
    except KinegraphError as exc:  # e.g. key times that do not increase
        raise FormatError(f"animation sampler for {name}: {exc.one_line()}") from None


class MorphedMesh:
    """A morph-target mesh as a function of seconds: base + Σ weightᵢ(t)·deltaᵢ, the
    weights given by a Channel."""

    def __init__(self, base, deltas: np.ndarray, weights):
        self.base, self.deltas, self.weights = base, deltas, weights

    def __call__(self, t):
        return morphed(self.base, self.deltas, self.weights(t))
