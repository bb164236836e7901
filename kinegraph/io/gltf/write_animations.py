"""glTF export of animation channels: the parts of :class:`ChannelsMixin`, which the
document writer (:mod:`~kinegraph.io.gltf.write`) inherits. Key times in seconds,
counted from the start of the film or of a segment's clip."""

from __future__ import annotations

import numpy as np


class ChannelsMixin:
    """The animation channels of the document writer, gathered per clip and written as
    glTF animations: uses its ``s`` (the samples), ``animate``, ``members``,
    ``channels``, ``doc`` and ``buf``."""

    def sampled_channel(self, gnode: int, path: str, values: np.ndarray, interp="LINEAR", owner=None):
        """The film channel for per-sample values (S, dim), and a channel in each
        segment clip whose bindings move ``owner`` (an instance path, or "camera"),
        holding the samples inside the segment with times counted from its start."""
        if not self.animate:
            return
        times = self.s.times
        self.channels["film"].append((gnode, path, times, values, interp))
        for label, (a, b) in self.s.segments.items():
            if owner not in self.members.get(label, ()):
                continue
            m = (times >= a - 1e-9) & (times <= b + 1e-9)
            if m.any():
                self.channels[label].append((gnode, path, times[m] - a, values[m], interp))

    def direct_channel(self, gnode: int, path: str, track):
        self.channels["film"].append((gnode, path, track.times, track.values, track.interpolation))
        if track.segment in self.s.segments:
            a = self.s.segments[track.segment][0]
            self.channels[track.segment].append((gnode, path, track.times - a, track.values,
                                                 track.interpolation))

    def write_animations(self):
        anims = []
        for label, chans in self.channels.items():
            if not chans:
                continue
            samplers, channels = [], []
            inputs: dict = {}
            for gnode, path, times, values, interp in chans:
                tkey = (np.asarray(times, dtype=np.float32).tobytes())
                if tkey not in inputs:
                    inputs[tkey] = self.buf.add(np.asarray(times).reshape(-1), minmax=True)
                vals = np.asarray(values, dtype=np.float64)
                if path == "rotation":
                    vals = vals[..., [1, 2, 3, 0]]
                    vals = vals / np.linalg.norm(vals, axis=-1, keepdims=True) if interp != "CUBICSPLINE" \
                        else vals
                if path == "weights":
                    out = vals.reshape(-1)
                else:
                    out = vals.reshape(-1, vals.shape[-1])
                samplers.append({"input": inputs[tkey], "output": self.buf.add(out),
                                 "interpolation": interp})
                channels.append({"sampler": len(samplers) - 1, "target": {"node": gnode, "path": path}})
            anims.append({"name": label, "samplers": samplers, "channels": channels})
        if anims:
            self.doc["animations"] = anims
