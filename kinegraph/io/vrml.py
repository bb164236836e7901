"""VRML97 export (``.wrl``) with the animation as VRML's own nodes, and PLaSM++'s
per-segment ``.motion`` files.

What is written
---------------
* ``#VRML V2.0 utf8``; one ``Transform`` per scene node, inside a root Transform
  rotated −90° about X (VRML is Y-up, kinegraph Z-up). A node under several parents
  is written once as ``DEF name Transform {…}`` and then ``USE name`` (animation of a
  shared node is shared too, as in kinegraph). Nodes built by a Model are written per
  instance.
* Meshes as ``Shape { Appearance { Material } IndexedFaceSet }``: ``diffuseColor`` =
  colour, ``ambientIntensity`` = ambient, ``specularColor`` = specular·white,
  ``shininess`` = exponent/128, ``transparency`` = 1 − opacity, ``emissiveColor``;
  face colours as ``Color`` with ``colorPerVertex FALSE``; smooth meshes carry their
  vertex normals, flat ones ``creaseAngle 0``; open meshes are ``solid FALSE``.
  A textured material adds ``texture ImageTexture { url "<stem>_<texture>.png" repeatS
  repeatT }`` (FALSE for a clamped texture) to the Appearance, the image written
  beside the .wrl, and the mesh's uvs as ``texCoord TextureCoordinate`` with a
  ``texCoordIndex`` equal to the ``coordIndex`` (VRML's (0, 0) is the image's
  bottom-left corner, as kinegraph's). VRML browsers show an RGB texture in place of
  ``diffuseColor`` (they do not multiply the two, as kinegraph does).
* Lights: DirectionalLight, PointLight, SpotLight (VRML intensities are clipped to
  [0, 1]); kinegraph's ambient light becomes a DirectionalLight of intensity 0 whose
  ``ambientIntensity`` carries it. The camera is a ``Viewpoint``; ``Background``.
* Animation: ``DEF CLOCK TimeSensor { cycleInterval <duration> loop TRUE }`` driving,
  through ROUTEs, a PositionInterpolator per animated translation or scale, an
  OrientationInterpolator per rotation, a CoordinateInterpolator per mesh whose
  vertices move (same topology), and a ScalarInterpolator per Model DOF (its values,
  for scripts that read them). Keyframe channels keep their keys (STEP as repeated
  keys); other motion is sampled. A mesh whose topology changes is a flipbook: one
  Transform per distinct mesh, its scale switched between 1 and 0.

Motion files
------------
One text file per storyboard segment (``<stem>.<segment>.motion``; ``<stem>.film.motion``
when the animation has no segments), the PLaSM++ paper's motion files::

    # kinegraph motion 1
    # animation arm
    # segment lift 0 1
    # samples 13
    time upper.rotation.w upper.rotation.x upper.rotation.y upper.rotation.z
    0 1 0 0 0
    ...

Lines starting with ``#`` are comments; then a header line of column names and one
line per sample: the absolute time in seconds followed by the values of everything a
binding of that segment drives — a Model DOF as ``model.dof``, a node property as
``node.prop.component`` (x y z for vectors, w x y z for rotations), numbers in the
units of the property (radians, scene units, seconds).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.io._text import (
    Names,
    axis_angle,
    continuous_axis_angle,
    num,
    output_path,
    quoted,
    rows,
    unit_normals,
    vec,
    write_text,
)
from kinegraph.io.atomic import atomic_path
from kinegraph.io.sampling import Sampled, decompose_many, direct_tracks, mesh_key, sample, sample_times
from kinegraph.io.texture_files import TextureFiles
from kinegraph.scene.lights import AmbientLight, DirectionalLight, PointLight, SpotLight

# names this writer DEFs itself, and VRML97's keywords: no scene node may take them
_RESERVED = ("CLOCK", "CAMERA", "kinegraph_z_up", "DEF", "USE", "ROUTE", "TO", "IS", "PROTO",
             "EXTERNPROTO", "TRUE", "FALSE", "NULL", "eventIn", "eventOut", "exposedField", "field")


def _step_keys(times, values):
    """Keys that hold each value until the next key (VRML interpolators are linear:
    a repeated key time makes the jump)."""
    t = np.repeat(np.asarray(times, dtype=np.float64), 2)[1:]
    v = np.repeat(np.asarray(values), 2, axis=0)[:-1]
    return t, v


class _Writer:
    def __init__(self, sampled: Sampled, animate: bool, images: TextureFiles):
        self.s = sampled
        self.images = images               # the texture files beside the .wrl
        self.animate = animate and len(sampled.times) > 1
        self.names = Names(_RESERVED)
        self.defs: dict[int, str] = {}     # id(Node) → DEF name of a shared node
        self.interps: list[str] = []
        self.routes: list[str] = []
        self.direct = direct_tracks(sampled.animation) if self.animate else {}
        self.duration = max(sampled.duration, 1e-6)

    # ------------------------------------------------------------ animation
    def interpolator(self, kind: str, target: str, field: str, times, values, step=False):
        if step:
            times, values = _step_keys(times, values)
        name = self.names(f"{target}_{field}")
        keys = np.clip(np.asarray(times) / self.duration, 0.0, 1.0)
        self.interps.append(f"DEF {name} {kind} {{\n key [ {' '.join(num(k) for k in keys)} ]\n"
                            f" keyValue [\n{rows(values)} ]\n}}")
        self.routes.append(f"ROUTE CLOCK.fraction_changed TO {name}.set_fraction")
        self.routes.append(f"ROUTE {name}.value_changed TO {target}.set_{field}")

    def transform_motion(self, n, defname: str):
        if not self.animate:
            return
        present = n.scale.any(axis=1)
        for prop, field, kind in (("translation", "translation", "PositionInterpolator"),
                                  ("rotation", "rotation", "OrientationInterpolator"),
                                  ("scale", "scale", "PositionInterpolator")):
            track = self.direct.get((id(n.node), prop)) if not n.in_model else None
            if track is not None and track.interpolation in ("LINEAR", "STEP") and present.all():
                values = track.values if prop != "rotation" else continuous_axis_angle(track.values)
                self.interpolator(kind, defname, field, track.times, values,
                                  step=track.interpolation == "STEP")
            elif n.animated(prop):
                values = getattr(n, prop)
                if prop == "rotation":
                    values = continuous_axis_angle(values)
                self.interpolator(kind, defname, field, self.s.times, values,
                                  step=prop == "scale" and not present.all())

    # ---------------------------------------------------------------- shapes
    def appearance(self, mat) -> str:
        if mat is None:
            return "Appearance { material Material { } }"
        color = np.clip(mat.color, 0, 1)
        texture = ""
        if mat.texture is not None:
            repeat = "TRUE" if mat.texture.wrap == "repeat" else "FALSE"
            texture = (f" texture ImageTexture {{ url {quoted(self.images.name(mat.texture))} "
                       f"repeatS {repeat} repeatT {repeat} }}")
        return ("Appearance { material Material { "
                f"diffuseColor {vec(color)} ambientIntensity {num(min(mat.ambient, 1.0))} "
                f"specularColor {vec(np.clip([mat.specular] * 3, 0, 1))} "
                f"shininess {num(np.clip(mat.shininess / 128.0, 0.0, 1.0))} "
                f"transparency {num(1.0 - mat.opacity)} emissiveColor {vec(np.clip(mat.emissive, 0, 1))} }}"
                f"{texture} }}")

    def shape(self, mesh, mat, coord_def: str | None = None) -> str:
        tri = mesh.triangles
        index = ",\n".join(", ".join(f"{a} {b} {c} -1" for a, b, c in tri[i:i + 8])
                           for i in range(0, len(tri), 8))
        coord = f"DEF {coord_def} Coordinate" if coord_def else "Coordinate"
        parts = [f"coord {coord} {{ point [\n{rows(mesh.vertices)} ] }}", f"coordIndex [\n{index} ]"]
        if mat is not None:
            mat.check_uvs(mesh)
        if mat is not None and mat.texture is not None:
            # uvs are per vertex: each corner's coordinate has the vertex's index
            parts.append(f"texCoord TextureCoordinate {{ point [\n{rows(mesh.uvs)} ] }}")
            parts.append(f"texCoordIndex [\n{index} ]")
        flat = bool(mat is not None and mat.flat)
        if flat:
            parts.append("creaseAngle 0")
        elif coord_def is None:
            parts.append(f"normal Normal {{ vector [\n{rows(unit_normals(mesh))} ] }}")
        else:
            parts.append("creaseAngle 1.2")  # moving vertices: let the browser re-derive normals
        if mesh.face_colors is not None:
            parts.append(f"color Color {{ color [\n{rows(np.clip(mesh.face_colors, 0, 1))} ] }}")
            parts.append("colorPerVertex FALSE")
        elif mesh.vertex_colors is not None:
            parts.append(f"color Color {{ color [\n{rows(np.clip(mesh.vertex_colors, 0, 1))} ] }}")
        parts.append(f"solid {'TRUE' if mesh.is_watertight else 'FALSE'}")
        body = "\n".join(parts)
        return f"Shape {{\n appearance {self.appearance(mat)}\n geometry IndexedFaceSet {{\n{body}\n }}\n}}"

    def geometry(self, n, defname: str) -> list[str]:
        kind = n.geometry
        if kind == "none":
            return []
        if kind == "static" or not self.animate:
            mesh = next(m for m in n.meshes if m is not None)
            return [self.shape(mesh, n.material)]
        if kind == "morph":
            coord = self.names(f"{defname}_coord")
            out = [self.shape(n.meshes[0], n.material, coord_def=coord)]
            values = np.concatenate([np.asarray(m.vertices) for m in n.meshes])
            name = self.names(f"{defname}_morph")
            keys = np.clip(self.s.times / self.duration, 0, 1)
            self.interps.append(f"DEF {name} CoordinateInterpolator {{\n key [ {' '.join(num(k) for k in keys)} ]\n"
                                f" keyValue [\n{rows(values)} ]\n}}")
            self.routes.append(f"ROUTE CLOCK.fraction_changed TO {name}.set_fraction")
            self.routes.append(f"ROUTE {name}.value_changed TO {coord}.set_point")
            return out
        # flipbook: one Transform per distinct mesh, scale switched 1 ↔ 0
        keys = [None if m is None else mesh_key(m) for m in n.meshes]
        distinct = {}
        for k, m in zip(keys, n.meshes):
            if k is not None and k not in distinct:
                distinct[k] = m
        out = []
        for j, (k, m) in enumerate(distinct.items()):
            shown = np.array([kk == k for kk in keys], dtype=np.float64)
            name = self.names(f"{defname}_shape{j}")
            scale = "1 1 1" if shown[0] else "0 0 0"
            out.append(f"DEF {name} Transform {{ scale {scale} children [\n{self.shape(m, n.material)}\n] }}")
            self.interpolator("PositionInterpolator", name, "scale", self.s.times,
                              np.repeat(shown[:, None], 3, axis=1), step=True)
        return out

    # ------------------------------------------------------------ hierarchy
    def node(self, i: int) -> str:
        n = self.s.nodes[i]
        share = n.shared and not n.in_model and n.node is not None
        if share and id(n.node) in self.defs:
            return f"USE {self.defs[id(n.node)]}"
        defname = self.names(n.name)
        if share:
            self.defs[id(n.node)] = defname
        rot = axis_angle(n.rotation[:1])[0]
        fields = []
        if np.any(n.translation[0] != 0):
            fields.append(f"translation {vec(n.translation[0])}")
        if rot[3] != 0:
            fields.append(f"rotation {vec(rot)}")
        if np.any(n.scale[0] != 1):
            fields.append(f"scale {vec(n.scale[0])}")
        self.transform_motion(n, defname)
        children = self.geometry(n, defname) + [self.node(c) for c in n.children]
        body = "\n".join(children)
        return f"DEF {defname} Transform {{ {' '.join(fields)}\n children [\n{body}\n ]\n}}"

    def lights(self) -> list[str]:
        out = []
        for light in (self.s.lights[0] if self.s.lights else ()):
            color = vec(np.clip(light.color, 0, 1))
            level = num(min(light.intensity, 1.0))
            if isinstance(light, AmbientLight):
                out.append(f"DirectionalLight {{ intensity 0 ambientIntensity {level} color {color} }}")
            elif isinstance(light, DirectionalLight):
                out.append(f"DirectionalLight {{ direction {vec(light.direction)} intensity {level} color {color} }}")
            elif isinstance(light, PointLight):
                out.append(f"PointLight {{ location {vec(light.position)} intensity {level} color {color} "
                           f"attenuation {vec(light.attenuation)} radius 1000 }}")
            elif isinstance(light, SpotLight):
                out.append(f"SpotLight {{ location {vec(light.position)} direction {vec(light.direction)} "
                           f"intensity {level} color {color} attenuation {vec(light.attenuation)} radius 1000 "
                           f"cutOffAngle {num(light.angle)} beamWidth {num(light.angle * (1 - light.blend))} }}")
        return out

    def viewpoint(self) -> list[str]:
        cams = self.s.cameras
        if not cams or cams[0] is None:
            return []
        cam = cams[0]
        t, q, _ = decompose_many(np.array([c.world_matrix for c in cams]))
        fov = float(getattr(cam, "fov", np.radians(45.0)))
        out = [f"DEF CAMERA Viewpoint {{ position {vec(t[0])} orientation {vec(axis_angle(q[:1])[0])} "
               f"fieldOfView {num(fov)} description {quoted(cam.name)} }}"]
        if self.animate and np.ptp(t, axis=0).max() > 1e-9:
            self.interpolator("PositionInterpolator", "CAMERA", "position", self.s.times, t)
        if self.animate and np.ptp(q, axis=0).max() > 1e-9:
            self.interpolator("OrientationInterpolator", "CAMERA", "orientation", self.s.times,
                              continuous_axis_angle(q))
        return out

    def dofs(self):
        if not self.animate:
            return
        keys = np.clip(self.s.times / self.duration, 0, 1)
        for key, values in self.s.dofs().items():
            name = self.names(key.replace(".", "_"))
            self.interps.append(f"DEF {name} ScalarInterpolator {{\n key [ {' '.join(num(k) for k in keys)} ]\n"
                                f" keyValue [ {' '.join(num(v) for v in values)} ]\n}}")
            self.routes.append(f"ROUTE CLOCK.fraction_changed TO {name}.set_fraction")

    def write(self) -> str:
        anim = self.s.animation
        bg = anim.background
        sky = np.asarray(bg[0] if np.ndim(bg) == 2 else bg, dtype=np.float64).reshape(-1)[:3]
        scene = [self.node(r) for r in range(len(self.s.nodes)) if self.s.nodes[r].parent < 0]
        inner = self.viewpoint() + self.lights() + scene
        self.dofs()
        head = [
            "#VRML V2.0 utf8",
            f"# written by kinegraph: animation {anim.name!r}, {self.s.duration:g} s, Z-up scene "
            "rotated to VRML's Y-up at the root; units: metres, seconds, radians",
            f"WorldInfo {{ title {quoted(anim.name)} }}",
            "NavigationInfo { headlight FALSE type [ \"EXAMINE\", \"ANY\" ] }",
            f"Background {{ skyColor [ {vec(np.clip(sky, 0, 1))} ] }}",
            "DEF kinegraph_z_up Transform { rotation 1 0 0 -1.5707963267948966\n children [\n"
            + "\n".join(inner) + "\n ]\n}",
        ]
        if self.animate and (self.interps or self.routes):
            head.append(f"DEF CLOCK TimeSensor {{ cycleInterval {num(self.duration)} loop TRUE }}")
            head += self.interps + self.routes
        return "\n".join(head) + "\n"


def to_vrml(animation, samples: float | None = None, time: float | None = None) -> str:
    """The VRML97 text of an Animation (a still at ``time`` when given). Texture
    images are named ``<animation name>_<texture name>.png``; :func:`save_vrml`
    names them after the file and writes them."""
    return _vrml(animation, samples, time, TextureFiles(animation.name))


def _vrml(animation, samples, time, images: TextureFiles) -> str:
    sampled = sample(animation, times=[float(time)]) if time is not None else sample(animation, samples)
    return _Writer(sampled, animate=time is None, images=images).write()


def save_vrml(animation, path, samples: float | None = None, time: float | None = None,
              motion_files: bool = True) -> Path:
    """Write a ``.wrl`` file (and, for an animated export, the ``.motion`` files beside
    it, see :func:`save_motion_files`; and the texture images)."""
    path = output_path(path, (".wrl",), "a VRML97 file")
    images = TextureFiles(path.stem)
    text = _vrml(animation, samples, time, images)
    # atomic: the .wrl and its .motion files replace the old ones together, when whole
    with atomic_path(path, sidecars=True, make_folder=False) as staged:
        write_text(staged, text)
        images.write(staged.parent)
        if motion_files and time is None:
            save_motion_files(animation, staged, samples)
    return path


# --------------------------------------------------------------- motion files
def _flat_value(value) -> list[tuple[str, float]] | None:
    """A property value as (component suffix, number) pairs; None when not numeric."""
    if isinstance(value, dict):
        out = []
        for k, v in value.items():
            sub = _flat_value(v)
            if sub is None:
                return None
            out += [(f".{k}{s}", x) for s, x in sub]
        return out
    if isinstance(value, (bool, np.bool_)):
        return [("", float(value))]
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        return None
    if a.size == 1:
        return [("", float(a[0]))]
    names = "wxyz" if a.size == 4 else "xyz" if a.size == 3 else None
    return [(f".{names[i]}" if names else f".{i}", float(x)) for i, x in enumerate(a)]


def _binding_values(bind, times: np.ndarray, duration: float) -> list:
    """A binding's source values at many times, one entry per time (numeric sources
    are evaluated on the whole array at once)."""
    values = bind.values_at(times, duration)
    if isinstance(values, np.ndarray):
        return list(values.reshape(len(times), -1))
    return list(values)


def motion_tables(animation, samples: float | None = None) -> dict[str, tuple[list[str], np.ndarray]]:
    """segment label → (column names, (S, 1 + C) table whose first column is time)."""
    times = sample_times(animation, samples)
    segments = animation.segments or {"film": (0.0, animation.duration)}
    labelled = bool(animation.segments)
    tables = {}
    for label, (a, b) in segments.items():
        ts = times[(times >= a - 1e-9) & (times <= b + 1e-9)]
        if len(ts) == 0:
            ts = np.array([a, b])
        columns, data = [], []
        for bind in animation.bindings:
            if labelled and bind.segment != label:
                continue
            name = getattr(bind.target, "name", None) or str(bind.target)
            per_time = [_flat_value(v) for v in _binding_values(bind, ts, animation.duration)]
            if any(r is None for r in per_time) or not per_time[0]:
                continue
            for j, (suffix, _) in enumerate(per_time[0]):
                columns.append(f"{name}.{bind.prop}{suffix}")
                data.append([r[j][1] if j < len(r) else np.nan for r in per_time])
        table = np.column_stack([ts] + [np.asarray(d) for d in data]) if data else ts[:, None]
        tables[label] = (columns, table)
    return tables


def save_motion_files(animation, path, samples: float | None = None) -> list[Path]:
    """One ``<stem>.<segment>.motion`` file per segment beside ``path`` (format in the
    module docstring); returns their paths."""
    path = Path(path)
    out = []
    for label, (columns, table) in motion_tables(animation, samples).items():
        safe = re.sub(r"[^A-Za-z0-9_.-]", "_", label)
        target = path.with_name(f"{path.stem}.{safe}.motion")
        a, b = animation.segments.get(label, (0.0, animation.duration))
        lines = ["# kinegraph motion 1", f"# animation {animation.name}", f"# segment {label} {a:g} {b:g}",
                 f"# samples {len(table)}", " ".join(["time"] + [c.replace(" ", "_") for c in columns])]
        lines += [" ".join(f"{x:.9g}" for x in row) for row in table]
        write_text(target, "\n".join(lines) + "\n")
        out.append(target)
    return out


def load_motion_file(path) -> tuple[dict, list[str], np.ndarray]:
    """Read a ``.motion`` file: (header fields, column names, table with time first)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise FormatError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    header, names, table_rows = {}, None, []
    for number, line in enumerate(text, 1):
        if line.startswith("#"):
            parts = line[1:].split()
            if len(parts) >= 2:
                header[parts[0]] = parts[1:]
            continue
        if not line.strip():
            continue
        if names is None:
            names = line.split()
            if names[0] != "time":
                raise FormatError(f"{path}:{number}: expected the column header line starting "
                                  f"with 'time', got {line[:40]!r}")
            continue
        try:
            row = [float(x) for x in line.split()]
        except ValueError:
            raise FormatError(f"{path}:{number}: expected numbers, got {line[:40]!r}") from None
        if len(row) != len(names):
            raise FormatError(f"{path}:{number}: {len(row)} numbers for {len(names)} columns")
        table_rows.append(row)
    if names is None:
        raise FormatError(f"{path}: no column header; not a kinegraph .motion file")
    return header, names[1:], np.asarray(table_rows, dtype=np.float64).reshape(-1, len(names))
