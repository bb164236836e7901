"""Open Inventor export (``.iv``, ``#Inventor V2.1 ascii``), animated with engines.

What is written
---------------
* One ``Separator`` per scene node holding a ``Transform`` (translation, rotation as
  axis + angle, scaleFactor), then its shape — ``Material``, ``ShapeHints``,
  ``Coordinate3``, ``Normal`` (smooth meshes), ``IndexedFaceSet`` — then its children.
  A node under several parents is ``DEF``'d once and ``USE``'d after. Coordinates stay
  Z-up (Inventor has no fixed up axis; the camera says which way is up).
* Materials: ``diffuseColor`` = colour, ``ambientColor`` = colour·ambient,
  ``specularColor`` = specular·white, ``shininess`` = exponent/128, ``transparency`` =
  1 − opacity, ``emissiveColor``; face colours as a diffuse list with
  ``MaterialBinding PER_FACE``. Flat materials get ``creaseAngle 0`` and no normals.
  A textured material adds ``Texture2 { filename "<stem>_<texture>.rgb" wrapS wrapT }``
  (REPEAT or CLAMP; the image written beside the .iv as SGI RGB, which SGI's Inventor
  reads and PNG it does not, or as its JPEG source; Inventor modulates it by the
  material colour, as kinegraph does), the mesh's uvs as ``TextureCoordinate2`` and
  ``TextureCoordinateBinding PER_VERTEX_INDEXED`` (indexed by the ``coordIndex``),
  all in a Separator of their own so that the texture does not reach the children.
* Lights: DirectionalLight, PointLight, SpotLight; the ambient light becomes the
  ``Environment`` node's ambient intensity. The camera: ``PerspectiveCamera``
  (heightAngle = fov) or ``OrthographicCamera`` (height).
* Animation (unless a still is asked for): the motion is sampled on a uniform grid of
  N + 1 times over the duration; one ``Calculator`` fed by an ``ElapsedTime`` engine
  computes the sample index ``floor(fmod(t, duration)·N/duration + ½)``, and every
  animated field is connected to a ``SelectOne`` engine choosing that sample's value
  (translation, rotation, scaleFactor, camera position/orientation). Time-varying
  geometry is a ``Switch`` whose ``whichChild`` is that index, one shape per sample
  (equal consecutive shapes are shared with DEF/USE). Inventor's engines hold values
  between samples (no interpolation): the sample rate sets the smoothness. The
  ``.motion`` files of :mod:`kinegraph.io.vrml` are written beside the ``.iv`` too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinegraph import validate
from kinegraph.errors import FormatError
from kinegraph.io._text import (
    Names,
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
from kinegraph.io.sampling import Sampled, decompose_many, mesh_key, sample
from kinegraph.io.texture_files import TextureFiles
from kinegraph.io.vrml import save_motion_files
from kinegraph.scene.camera import OrthographicCamera
from kinegraph.scene.lights import AmbientLight, DirectionalLight, PointLight, SpotLight

CLOCK = "KINEGRAPH_SAMPLE"


class _Writer:
    def __init__(self, sampled: Sampled, animate: bool, images: TextureFiles):
        self.s = sampled
        self.images = images            # the texture files beside the .iv
        self.animate = animate and len(sampled.times) > 1
        self.count = 0                  # nodes as ivinfo counts them (USE counts again)
        self.defs: dict[int, tuple[str, int]] = {}
        self.shape_defs: dict[str, tuple[str, int]] = {}
        self.name = Names((CLOCK, "DEF", "USE"))  # unique DEF names
        self.clock_written = False
        n = len(sampled.times) - 1
        self.expression = (f"oa = floor(fmod(a, {num(sampled.duration)}) * {n} / {num(sampled.duration)} + 0.5)"
                           if n > 0 else "oa = 0")

    def clock(self) -> str:
        """The sample-index output: defined at its first use, USE'd after."""
        if not self.clock_written:
            self.clock_written = True
            return (f"DEF {CLOCK} Calculator {{ a 0 = ElapsedTime {{ }} . timeOut "
                    f"expression \"{self.expression}\" }} . oa")
        return f"USE {CLOCK} . oa"

    def animated_field(self, field: str, kind: str, values: np.ndarray) -> str:
        first = vec(values[0])
        if not self.animate or np.ptp(values, axis=0).max() <= 1e-9:
            return f"{field} {first}"
        return (f"{field} {first} = SelectOne {{ type \"{kind}\" input [\n{rows(values)} ]\n"
                f" index 0 = {self.clock()} }} . output")

    # ---------------------------------------------------------------- shapes
    def material(self, mat, mesh) -> list[str]:
        out = []
        if mesh.face_colors is not None or mesh.vertex_colors is not None:
            colors = mesh.face_colors if mesh.face_colors is not None else mesh.vertex_colors
            out.append(f"Material {{ diffuseColor [\n{rows(np.clip(colors, 0, 1))} ] }}")
            binding = "PER_FACE" if mesh.face_colors is not None else "PER_VERTEX_INDEXED"
            out.append(f"MaterialBinding {{ value {binding} }}")
            self.count += 2
        if mat is not None:
            c = np.clip(np.asarray(mat.color), 0, 1)
            fields = (f"ambientColor {vec(np.clip(c * mat.ambient, 0, 1))} specularColor "
                      f"{vec(np.clip([mat.specular] * 3, 0, 1))} emissiveColor {vec(np.clip(mat.emissive, 0, 1))} "
                      f"shininess {num(np.clip(mat.shininess / 128.0, 0, 1))} transparency {num(1 - mat.opacity)}")
            if not out:
                fields = f"diffuseColor {vec(c)} " + fields
                out.append(f"Material {{ {fields} }}")
                self.count += 1
            else:
                out[0] = out[0][:-1] + fields + " }"
        return out

    def shape(self, mesh, mat) -> list[str]:
        flat = bool(mat is not None and mat.flat)
        if mat is not None:
            mat.check_uvs(mesh)
        textured = mat is not None and mat.texture is not None
        if textured:
            self.count += 1   # the shape's own Separator
        out = self.material(mat, mesh)
        if textured:
            wrap = "REPEAT" if mat.texture.wrap == "repeat" else "CLAMP"
            out.append(f"Texture2 {{ filename {quoted(self.images.name(mat.texture))} "
                       f"wrapS {wrap} wrapT {wrap} }}")
            out.append(f"TextureCoordinate2 {{ point [\n{rows(mesh.uvs)} ] }}")
            out.append("TextureCoordinateBinding { value PER_VERTEX_INDEXED }")
            self.count += 3
        solid = "SOLID" if mesh.is_watertight else "UNKNOWN_SHAPE_TYPE"
        out.append(f"ShapeHints {{ vertexOrdering COUNTERCLOCKWISE shapeType {solid} faceType CONVEX "
                   f"creaseAngle {'0' if flat else '0.5'} }}")
        out.append(f"Coordinate3 {{ point [\n{rows(mesh.vertices)} ] }}")
        self.count += 2
        if not flat:
            out.append(f"Normal {{ vector [\n{rows(unit_normals(mesh))} ] }}")
            out.append("NormalBinding { value PER_VERTEX_INDEXED }")
            self.count += 2
        tri = mesh.triangles
        index = ",\n".join(", ".join(f"{a}, {b}, {c}, -1" for a, b, c in tri[i:i + 6])
                           for i in range(0, len(tri), 6))
        out.append(f"IndexedFaceSet {{ coordIndex [\n{index} ] }}")
        self.count += 1
        if textured:
            return ["Separator {\n" + "\n".join(out) + "\n}"]
        return out

    def geometry(self, n, base: str) -> list[str]:
        kind = n.geometry
        if kind == "none":
            return []
        if kind == "static" or not self.animate:
            mesh = next((m for m in n.meshes if m is not None), None)
            return self.shape(mesh, n.material) if mesh is not None else []
        # time-varying: a Switch with one child per sample
        children = []
        self.count += 1  # the Switch
        for m in n.meshes:
            if m is None:
                children.append("Group { }")  # nothing drawn at this sample
                self.count += 1
                continue
            key = mesh_key(m)
            if key in self.shape_defs:
                name, size = self.shape_defs[key]
                children.append(f"USE {name}")
                self.count += size
                continue
            name = self.name(f"{base}_shape")
            before = self.count
            self.count += 1
            body = "\n".join(self.shape(m, n.material))
            self.shape_defs[key] = (name, self.count - before)
            children.append(f"DEF {name} Separator {{\n{body}\n}}")
        return [f"Switch {{ whichChild 0 = {self.clock()}\n" + "\n".join(children) + "\n}"]

    # ------------------------------------------------------------ hierarchy
    def node(self, i: int) -> str:
        n = self.s.nodes[i]
        share = n.shared and not n.in_model and n.node is not None
        if share and id(n.node) in self.defs:
            name, size = self.defs[id(n.node)]
            self.count += size
            return f"USE {name}"
        name = self.name(n.name)
        before = self.count
        self.count += 2  # Separator and Transform
        rot = continuous_axis_angle(n.rotation)
        transform = ("Transform {\n " + self.animated_field("translation", "MFVec3f", n.translation) + "\n "
                     + self.animated_field("rotation", "MFRotation", rot) + "\n "
                     + self.animated_field("scaleFactor", "MFVec3f", n.scale) + "\n}")
        parts = [transform] + self.geometry(n, name) + [self.node(c) for c in n.children]
        if share:
            self.defs[id(n.node)] = (name, self.count - before)
        return f"DEF {name} Separator {{\n" + "\n".join(parts) + "\n}"

    def camera(self) -> list[str]:
        cams = self.s.cameras
        if not cams or cams[0] is None:
            return []
        cam = cams[0]
        t, q, _ = decompose_many(np.array([c.world_matrix for c in cams]))
        rot = continuous_axis_angle(q)
        kind = "OrthographicCamera" if isinstance(cam, OrthographicCamera) else "PerspectiveCamera"
        size = f"height {num(cam.height)}" if kind == "OrthographicCamera" else f"heightAngle {num(cam.fov)}"
        self.count += 1
        return [f"{kind} {{\n {self.animated_field('position', 'MFVec3f', t)}\n "
                f"{self.animated_field('orientation', 'MFRotation', rot)}\n {size} "
                f"nearDistance {num(cam.near)} farDistance {num(cam.far)} aspectRatio 1.3333333 }}"]

    def lights(self) -> list[str]:
        out = []
        ambient = 0.0
        for light in (self.s.lights[0] if self.s.lights else ()):
            color = vec(np.clip(light.color, 0, 1))
            level = num(min(light.intensity, 1.0))
            if isinstance(light, AmbientLight):
                ambient += light.intensity
                continue
            if isinstance(light, DirectionalLight):
                out.append(f"DirectionalLight {{ direction {vec(light.direction)} intensity {level} color {color} }}")
            elif isinstance(light, PointLight):
                out.append(f"PointLight {{ location {vec(light.position)} intensity {level} color {color} }}")
            elif isinstance(light, SpotLight):
                out.append(f"SpotLight {{ location {vec(light.position)} direction {vec(light.direction)} "
                           f"intensity {level} color {color} cutOffAngle {num(light.angle)} "
                           f"dropOffRate {num(min(light.blend, 1.0))} }}")
            self.count += 1
        out.insert(0, f"Environment {{ ambientIntensity {num(min(ambient, 1.0))} ambientColor 1 1 1 }}")
        self.count += 1
        return out

    def write(self) -> str:
        self.count = 1  # the root Separator
        body = self.camera() + self.lights()
        body += [self.node(r) for r in range(len(self.s.nodes)) if self.s.nodes[r].parent < 0]
        anim = self.s.animation
        info = (f"kinegraph: animation {anim.name}, {self.s.duration:g} s, Z-up, metres; "
                f"{len(self.s.times)} samples" if self.animate else f"kinegraph: {anim.name} at t = "
                f"{self.s.times[0]:g} s, Z-up, metres")
        self.count += 1
        return ("#Inventor V2.1 ascii\n\nSeparator {\nInfo { string " + quoted(info) + " }\n"
                + "\n".join(body) + "\n}\n")


def _uniform_times(animation, samples):
    rate = animation.fps if samples is None else validate.positive(
        samples, "samples", FormatError, kind="number of samples per second")
    n = max(1, int(np.ceil(animation.duration * rate - 1e-9)))
    return np.linspace(0.0, animation.duration, n + 1)


def to_inventor(animation, samples: float | None = None, time: float | None = None) -> tuple[str, int]:
    """The .iv text of an Animation and the number of nodes under its root (as
    ``ivinfo`` counts them: a USE counts its subtree again, engines do not count).
    Texture images are named ``<animation name>_<texture name>.rgb``;
    :func:`save_inventor` names them after the file and writes them."""
    return _inventor(animation, samples, time, TextureFiles(animation.name, lossless="rgb"))


def _inventor(animation, samples, time, images: TextureFiles) -> tuple[str, int]:
    times = [float(time)] if time is not None else _uniform_times(animation, samples)
    w = _Writer(sample(animation, times=times), animate=time is None, images=images)
    text = w.write()
    return text, w.count


def save_inventor(animation, path, samples: float | None = None, time: float | None = None,
                  motion_files: bool = True) -> Path:
    """Write an ``.iv`` file (a still at ``time`` when given; otherwise animated by
    engines, with the ``.motion`` files beside it)."""
    path = output_path(path, (".iv",), "an Open Inventor file")
    images = TextureFiles(path.stem, lossless="rgb")
    text, _ = _inventor(animation, samples, time, images)
    # atomic: the .iv and its .motion files replace the old ones together, when whole
    with atomic_path(path, sidecars=True, make_folder=False) as staged:
        write_text(staged, text)
        images.write(staged.parent)
        if motion_files and time is None:
            save_motion_files(animation, staged, samples)
    return path
