"""Files in and out: glTF 2.0, VRML97, Open Inventor, OBJ/STL/PLY meshes (and video,
written by the render side). Each format has its own module; import the one you need
(``from kinegraph.io.gltf import save_gltf``) — nothing is loaded here."""
