"""Files in and out: glTF 2.0, VRML97, Open Inventor, OBJ/STL/PLY meshes (and video,
written by the render side). Each format has its own module; import the one you need
(``from kinegraph.io.gltf import save_gltf``) — nothing is loaded here.

:func:`export` picks the writer by the file's extension (the table is
:data:`kinegraph.io.formats.FORMATS`). Every writer is atomic: an existing file is
replaced only by a complete one (:mod:`kinegraph.io.atomic`).
"""


def export(animation_or_scene, path, **options):
    """Write an Animation or a scene to ``path`` in the format of its extension:
    .glb, .gltf, .wrl, .iv, .obj, .stl or .ply. Options: ``time`` (seconds: a still),
    ``samples`` (per second, for sampled motion), ``ascii`` (text STL/PLY). See
    :func:`kinegraph.io.formats.export`."""
    from kinegraph.io.formats import export as _export  # the writers load on first use: start-up speed

    return _export(animation_or_scene, path, **options)
