"""glTF 2.0 export (.glb, .gltf + .bin) and import back into an Animation.

:mod:`~kinegraph.io.gltf.write` builds and writes the document, :mod:`~kinegraph.io.gltf.read` reads
one back; this package re-exports their public names.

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
* **Materials** (Phong → metallic-roughness): ``baseColorFactor`` = colour and
  opacity; ``metallicFactor`` = 0 (kinegraph materials are dielectric);
  ``roughnessFactor`` = (2 / (shininess + 2))^¼ — the Blinn–Phong exponent n matches a
  microfacet width α² = 2/(n + 2), and glTF's roughness is √α; ``emissiveFactor`` =
  emissive clipped to [0, 1]; ``alphaMode`` BLEND when opacity < 1. Flat shading is kept
  by giving every triangle its own three vertices with the face normal. The Phong
  terms ride along in ``extras.kinegraph`` for the importer.
* **Lights**: ``KHR_lights_punctual`` (directional, point, spot; intensity copied as is,
  spot inner cone = angle·(1 − blend)); ambient light has no glTF form and is kept only
  in ``scene.extras.kinegraph.ambient``.
* **Animation**: a node's translation/rotation/scale keyframe channel is written with
  its own keys (LINEAR or STEP); a cubic Hermite / Catmull–Rom / TCB curve on
  translation or scale as CUBICSPLINE; everything else (curves, increments, paths,
  functions, Model DOFs) is sampled (``samples`` per second) into LINEAR keys.
  Time-varying geometry is a set of morph targets (one per sample after the first)
  when the topology stays the same, otherwise a flipbook: one child node per distinct
  mesh, switched by STEP scale keys (1 shown, 0 hidden). One glTF animation ``film``
  covers the whole animation; one more per storyboard segment/actor label holds the
  keys inside that segment, its times counted from the segment's start.
"""

from kinegraph.io.gltf.common import UP_NODE
from kinegraph.io.gltf.read import MorphedMesh, load_gltf, read_gltf, sampler_channel
from kinegraph.io.gltf.read import _accessor  # noqa: F401  (private; tests read written buffers)
from kinegraph.io.gltf.write import save_gltf, to_gltf

__all__ = ["UP_NODE", "MorphedMesh", "load_gltf", "read_gltf", "sampler_channel", "save_gltf", "to_gltf"]
