"""glTF 2.0 export: an :class:`~kinegraph.animation.Animation` as a .glb, or a .gltf with
a .bin beside it (see the package docstring for what is written and how)."""

from __future__ import annotations

import json
import struct
from pathlib import Path
from urllib.parse import quote

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.io._text import output_path
from kinegraph.io.atomic import atomic_path
from kinegraph.io.gltf.common import UP_NODE, Z_TO_Y, xyzw
from kinegraph.io.gltf.write_animations import ChannelsMixin
from kinegraph.io.gltf.write_buffer import Buffer
from kinegraph.io.gltf.write_lights import LightsMixin
from kinegraph.io.gltf.write_meshes import MeshesMixin
from kinegraph.io.sampling import (
    Sampled,
    continuous_quaternions,
    decompose_many,
    direct_tracks,
    mesh_key,
    sample,
    segment_paths,
)
from kinegraph.io.texture_files import TextureFiles
from kinegraph.scene.camera import OrthographicCamera
from kinegraph.scene.lights import AmbientLight


# ------------------------------------------------------------------ export
class _Writer(MeshesMixin, ChannelsMixin, LightsMixin):
    def __init__(self, sampled: Sampled, name: str, animate: bool = True,
                 image_files: TextureFiles | None = None):
        self.s = sampled
        # textures: one image, sampler and texture per distinct Texture.key; images in
        # the buffer, or (image_files) files beside a .gltf
        self.image_files = image_files
        self.textures: dict[str, int] = {}
        self.samplers: dict[tuple, int] = {}
        self.animate = animate
        self.doc: dict = {"asset": {"version": "2.0", "generator": "kinegraph"},
                          "scene": 0, "scenes": [{"name": name, "nodes": [0]}],
                          "nodes": [{"name": UP_NODE, "rotation": [float(x) for x in Z_TO_Y],
                                     "children": [],
                                     "extras": {"kinegraph": {"role": "z_up", "units": "m"}}}]}
        self.buf = Buffer(self.doc)
        self.members = segment_paths(sampled.animation, sampled) if animate else {}
        self.materials: dict = {}
        self.ambient_light: dict | None = None    # for the scene extras (glTF has none)
        self.meshes: dict = {}
        # per animation label: list of (gltf node, path, times, values, interpolation)
        self.channels: dict[str, list] = {"film": []}
        for label in sampled.segments:
            self.channels.setdefault(label, [])

    def node(self, entry: dict, parent: int | None) -> int:
        self.doc["nodes"].append(entry)
        i = len(self.doc["nodes"]) - 1
        parent_entry = self.doc["nodes"][0 if parent is None else parent]
        parent_entry.setdefault("children", []).append(i)
        return i

    # ------------------------------------------------------------ assembly
    def build(self):
        s = self.s
        direct = direct_tracks(s.animation) if self.animate else {}
        gnode_of: dict[int, int] = {}
        for i, n in enumerate(s.nodes):
            entry = {"name": n.name}
            t0, q0, s0 = n.translation[0], n.rotation[0], n.scale[0]
            if np.any(np.abs(t0) > 0):
                entry["translation"] = [float(x) for x in t0]
            if not np.allclose(q0, [1, 0, 0, 0], atol=0):
                entry["rotation"] = xyzw(q0 / np.linalg.norm(q0))
            if not np.allclose(s0, 1.0, atol=0):
                entry["scale"] = [float(x) for x in s0]
            kind = n.geometry
            mat = n.material
            if kind != "none" and all(m is None or m.triangle_count == 0 for m in n.meshes):
                kind = "none"  # glTF accessors may not be empty: nothing to draw, no mesh
            if kind == "static":
                entry["mesh"] = self.mesh(next(m for m in n.meshes if m is not None), mat)
            elif kind == "morph":
                # one target per distinct shape after the first; each sample shows its own
                keys = [mesh_key(m) for m in n.meshes]
                shapes = list(dict.fromkeys(keys))
                target_of = {k: j - 1 for j, k in enumerate(shapes)}       # base shape → −1
                first = {k: n.meshes[keys.index(k)] for k in shapes[1:]}
                entry["mesh"] = self.mesh(n.meshes[0], mat, morphs=list(first.values()))
            entry["extras"] = {"kinegraph": {"path": n.path}}
            for flag in ("cast_shadows", "receive_shadows"):   # written when not the default
                if not getattr(n.node, flag, True):
                    entry["extras"]["kinegraph"][flag] = False
            g = self.node(entry, gnode_of.get(n.parent) if n.parent >= 0 else None)
            gnode_of[i] = g
            present = n.scale.any(axis=1)
            for prop in ("translation", "rotation", "scale"):
                track = direct.get((id(n.node), prop)) if not n.in_model else None
                if track is not None and present.all():
                    self.direct_channel(g, prop, track)
                elif n.animated(prop):
                    values = getattr(n, prop)
                    interp = "STEP" if (prop == "scale" and not present.all()) else "LINEAR"
                    self.sampled_channel(g, prop, values, interp, owner=n.path)
            if kind == "morph":
                weights = np.zeros((len(s.times), len(shapes) - 1))
                for row, k in enumerate(keys):
                    if target_of[k] >= 0:
                        weights[row, target_of[k]] = 1.0
                self.sampled_channel(g, "weights", weights, owner=n.path)
            elif kind == "flipbook":
                self.flipbook(n, g)
        self.camera()
        self.lights()
        self.write_animations()
        ambient = [light for light in s.lights[0] if isinstance(light, AmbientLight)] if s.lights else []
        extras = {"duration": float(s.duration), "fps": float(s.animation.fps),
                  "segments": {k: list(v) for k, v in s.segments.items()}}
        if ambient:
            extras["ambient"] = [{"color": list(a.color), "intensity": a.intensity} for a in ambient]
        if self.ambient_light is not None:
            extras["ambient_light"] = [self.ambient_light]
        self.doc["scenes"][0]["extras"] = {"kinegraph": extras}

    def flipbook(self, n, g: int):
        """One child per distinct mesh, shown (scale 1) only at its samples."""
        keys = [None if m is None else mesh_key(m) for m in n.meshes]
        distinct: dict = {}
        for k, m in zip(keys, n.meshes):
            if k is not None and k not in distinct:
                distinct[k] = m
        for j, (k, m) in enumerate(distinct.items()):
            shown = np.array([kk == k for kk in keys], dtype=np.float64)
            entry = {"name": f"{n.name}#{j}", "mesh": self.mesh(m, n.material),
                     "extras": {"kinegraph": {"role": "flipbook", "path": n.path}}}
            if not shown[0]:
                entry["scale"] = [0.0, 0.0, 0.0]
            child = self.node(entry, g)
            self.sampled_channel(child, "scale", np.repeat(shown[:, None], 3, axis=1), "STEP", owner=n.path)

    def camera(self):
        s = self.s
        cams = s.cameras
        if not cams or cams[0] is None:
            return
        cam = cams[0]
        if isinstance(cam, OrthographicCamera):
            spec = {"type": "orthographic",
                    "orthographic": {"xmag": cam.height / 2, "ymag": cam.height / 2,
                                     "znear": cam.near, "zfar": cam.far}}
        else:
            spec = {"type": "perspective",
                    "perspective": {"yfov": float(cam.fov), "znear": float(cam.near), "zfar": float(cam.far)}}
        spec["name"] = cam.name
        self.doc["cameras"] = [spec]
        # a camera nothing animates is one object in every sample: one matrix for all
        placed: dict[int, np.ndarray] = {}
        for c in cams:
            if id(c) not in placed:
                placed[id(c)] = c.world_matrix
        mats = np.array([placed[id(c)] for c in cams])
        t, q, _ = decompose_many(mats)
        q = continuous_quaternions(q)
        entry = {"name": cam.name, "camera": 0, "translation": [float(x) for x in t[0]],
                 "rotation": xyzw(q[0]), "extras": {"kinegraph": {"role": "camera"}}}
        g = self.node(entry, None)
        if np.ptp(t, axis=0).max() > 1e-9:
            self.sampled_channel(g, "translation", t, owner="camera")
        if np.ptp(q, axis=0).max() > 1e-9:
            self.sampled_channel(g, "rotation", q, owner="camera")


def to_gltf(animation, samples: float | None = None, time: float | None = None) -> tuple[dict, bytes]:
    """The glTF JSON document and its binary buffer for an Animation (see the module
    docstring for what is written). ``samples``: samples per second for sampled
    motion (default the animation's fps); ``time``: only the scene at that time
    (seconds), without animations. Texture images are buffer views of the buffer."""
    return _document(animation, samples, time)


def _document(animation, samples, time, image_files: TextureFiles | None = None) -> tuple[dict, bytes]:
    if time is None:
        w = _Writer(sample(animation, samples), animation.name, image_files=image_files)
    else:
        w = _Writer(sample(animation, times=[float(time)]), animation.name, animate=False,
                    image_files=image_files)
    w.build()
    blob = w.buf.bytes()
    if blob:
        w.doc["buffers"] = [{"byteLength": len(blob)}]
    return w.doc, blob


def save_gltf(animation, path, samples: float | None = None, time: float | None = None) -> Path:
    """Write ``animation`` to ``path`` (.glb binary, or .gltf JSON with a .bin beside
    it). With ``time``, only the scene at that time is written, without animations."""
    path = output_path(path, (".glb", ".gltf"), "a glTF file")
    # a .gltf's texture images are files beside it, as its buffer is
    images = None if path.suffix.lower() == ".glb" else TextureFiles(path.stem)
    doc, blob = _document(animation, samples, time, images)
    try:
        # atomic: a .gltf and its .bin replace the old ones together, when whole
        with atomic_path(path, sidecars=True, make_folder=False) as staged:
            if path.suffix.lower() == ".glb":
                _write_glb(staged, doc, blob)
            else:
                if blob:
                    bin_path = staged.with_suffix(".bin")
                    doc["buffers"][0]["uri"] = quote(bin_path.name)  # a URI: spaces etc. escaped
                    bin_path.write_bytes(blob)
                images.write(staged.parent)
                staged.write_text(json.dumps(doc, indent=1))
    except OSError as exc:
        raise FormatError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    return path


def _write_glb(path: Path, doc: dict, blob: bytes):
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * ((-len(text)) % 4)
    parts = [struct.pack("<II", len(text), 0x4E4F534A), text]
    if blob:
        parts += [struct.pack("<II", len(blob), 0x004E4942), blob]
    body = b"".join(parts)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)))
        f.write(body)
