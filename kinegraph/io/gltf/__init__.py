"""glTF 2.0 export (.glb, .gltf + .bin) and import back into an Animation.

:mod:`~kinegraph.io.gltf.write` builds and writes the document (its buffer, meshes, animation
channels and lights in :mod:`~kinegraph.io.gltf.write_buffer`, :mod:`~kinegraph.io.gltf.write_meshes`,
:mod:`~kinegraph.io.gltf.write_animations` and :mod:`~kinegraph.io.gltf.write_lights`),
:mod:`~kinegraph.io.gltf.read` reads one back (the file's buffers, meshes and samplers in
:mod:`~kinegraph.io.gltf.read_buffers`, :mod:`~kinegraph.io.gltf.read_meshes` and
:mod:`~kinegraph.io.gltf.read_animation`); this package re-exports their public names.

Conventions
-----------
* **Units**: one scene unit is one metre, as glTF prescribes; seconds for key times.
* **Up axis**: kinegraph is Z-up, glTF Y-up. The export adds one root node,
  ``kinegraph_z_up``, rotated −90° about X, holding the scene, the camera and the
  lights unchanged; the import drops that node again (and rotates any other file's
  roots by +90° about X), so world transforms survive a round trip.
* **Hierarchy**: one glTF node per instance path. A kinegraph node under several
  parents becomes several glTF nodes sharing one glTF mesh (glTF nodes may have only
  one parent, so instancing shares the mesh, never copies it).
* **Look** (:mod:`~kinegraph.io.gltf.look`): kinegraph shades display values, glTF
  viewers linear light, so colours are decoded from sRGB, a material's diffuse weight
  is folded into ``baseColorFactor``, ``roughnessFactor`` = (2 / (shininess + 2))^¼,
  ``metallicFactor`` = 0, ``alphaMode`` BLEND when opacity < 1, ``doubleSided`` on
  open surfaces (kinegraph draws both sides). Flat shading is kept by giving every
  triangle its own three vertices with the face normal. Lights are
  ``KHR_lights_punctual`` (directional, point, spot; spot inner cone =
  angle·(1 − blend)) with photometric intensities fitted so that a viewer's shading
  matches kinegraph's over the surfaces the camera sees; the ambient light, which glTF
  lacks, is ``scene.extras.kinegraph.ambient_light`` for players that add one.
  kinegraph's own material, light and ambient values ride along in the extras for the
  importer. Textures (:mod:`~kinegraph.io.gltf.images`): ``TEXCOORD_0`` with v
  turned over, ``baseColorTexture`` with its sampler, one image per distinct texture
  (inside a .glb, beside a .gltf). docs/formats.md gives the whole mapping.
* **Animation**: a node's translation/rotation/scale keyframe channel is written with
  its own keys (LINEAR or STEP); a cubic Hermite / Catmull–Rom / TCB curve on
  translation or scale as CUBICSPLINE; everything else (curves, increments, paths,
  functions, Model DOFs) is sampled (``samples`` per second) into LINEAR keys.
  Time-varying geometry is a set of morph targets (one per sample after the first)
  when the topology stays the same, otherwise a flipbook: one child node per distinct
  mesh, switched by STEP scale keys (1 shown, 0 hidden). A light whose position or
  direction is animated (a lamp's bulb following its head) is on a node with sampled
  translation and rotation keys. One glTF animation ``film``
  covers the whole animation; one more per storyboard segment/actor label holds the
  keys inside that segment, its times counted from the segment's start (every clip
  starts at 0; ``scene.extras.kinegraph.segments`` gives each segment's start and end
  in the film, for a player that schedules the clips).
"""

from kinegraph.io.gltf.common import UP_NODE
from kinegraph.io.gltf.read import load_gltf
from kinegraph.io.gltf.read_animation import MorphedMesh, sampler_channel
from kinegraph.io.gltf.read_buffers import (
    _accessor,  # noqa: F401  (private; tests read written buffers)
    read_gltf,
)
from kinegraph.io.gltf.write import save_gltf, to_gltf

__all__ = ["UP_NODE", "MorphedMesh", "load_gltf", "read_gltf", "sampler_channel", "save_gltf", "to_gltf"]
