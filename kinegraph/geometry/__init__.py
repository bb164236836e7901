"""Geometry: the :class:`Mesh` every part of kinegraph exchanges, and its builders.

Primitives (cuboid, cylinder, cone, sphere, torus, disc, grid), volume sweeping
(:func:`revolve`), typed polyhedra (:func:`polyhedron`), extrusions and sweeps,
parametric surfaces (PLaSM's MAP), booleans (through manifold3d) and mesh files
(OBJ, STL, PLY). Z is up, lengths are scene units, angles radians.

Importing this package needs numpy only; trimesh and manifold3d are imported by the
functions that use them.
"""

from kinegraph.geometry.booleans import difference, intersection, union
from kinegraph.geometry.extrude import extrude, rotation_minimizing_frames, sweep
from kinegraph.geometry.mesh import Mesh, merge
from kinegraph.geometry.meshio import load_mesh, save_mesh
from kinegraph.geometry.parametric import parametric_surface
from kinegraph.geometry.polyhedron import polygon_of_triangle, polyhedron
from kinegraph.geometry.primitives import cone, cuboid, cylinder, disc, grid, sphere, torus, truncated_cone
from kinegraph.geometry.revolve import revolve
from kinegraph.geometry.surface_grid import grid_triangles
from kinegraph.geometry.triangulate import triangulate_polygon

__all__ = [
    "Mesh", "merge",
    "cuboid", "cylinder", "cone", "truncated_cone", "sphere", "torus", "disc", "grid",
    "grid_triangles",
    "revolve", "polyhedron", "polygon_of_triangle", "extrude", "sweep",
    "rotation_minimizing_frames", "parametric_surface", "triangulate_polygon",
    "union", "difference", "intersection", "load_mesh", "save_mesh",
]
