"""Mesh is immutable: read-only arrays, derived values cached, no attribute rebound."""

import copy
import pickle

import numpy as np
import pytest

from kinegraph.errors import GeometryError
from kinegraph.geometry import cuboid, polyhedron
from kinegraph.geometry.mesh import Mesh


def _meshes():
    box = cuboid((1.0, 2.0, 3.0))
    coloured = polyhedron([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)],
                          [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], colors="red")
    with_normals = Mesh(box.vertices, box.triangles, normals=box.vertex_normals,
                        vertex_colors=np.full((box.vertex_count, 3), 0.5))
    return [box, coloured, with_normals, Mesh(np.zeros((0, 3)), np.zeros((0, 3), int))]


def _array_properties(mesh):
    """Every public attribute of a mesh that holds arrays (tuples of arrays unpacked)."""
    for name in dir(type(mesh)):
        if name.startswith("__"):
            continue
        value = getattr(mesh, name)
        for k, a in enumerate(value if isinstance(value, tuple) else (value,)):
            if isinstance(a, np.ndarray):
                yield f"{name}[{k}]" if isinstance(value, tuple) else name, a


@pytest.mark.parametrize("mesh", _meshes(), ids=lambda m: m.name)
def test_every_array_property_is_read_only(mesh):
    seen = dict(_array_properties(mesh))
    assert {"vertices", "triangles", "normals", "face_normals", "face_areas", "bounds",
            "extents", "centroid", "edges_unique_counts[0]", "edges_unique_counts[1]"} <= set(seen)
    for name, array in seen.items():
        assert not array.flags.writeable, name
        with pytest.raises(ValueError):
            array[...] = 0


def test_derived_values_are_cached_without_an_instance_dict():
    box = cuboid((1.0, 1.0, 1.0))
    assert not hasattr(box, "__dict__")
    assert box.face_normals is box.face_normals
    assert box.edges_unique_counts is box.edges_unique_counts
    assert box.is_watertight and box.volume == pytest.approx(1.0)


def test_fields_cannot_be_rebound_or_added():
    box = cuboid((1.0, 1.0, 1.0))
    with pytest.raises(GeometryError, match="immutable.*replace"):
        box.vertices = np.zeros((8, 3))
    with pytest.raises(GeometryError, match="immutable"):
        box.colour = "red"
    renamed = box.replace(name="other")
    assert renamed.name == "other" and box.name != "other"


def test_copies_and_pickles_keep_the_mesh_and_start_a_fresh_cache():
    box = cuboid((1.0, 2.0, 3.0))
    _ = box.face_normals
    for clone in (pickle.loads(pickle.dumps(box)), copy.copy(box), copy.deepcopy(box)):
        np.testing.assert_array_equal(clone.vertices, box.vertices)
        np.testing.assert_array_equal(clone.face_normals, box.face_normals)
        assert clone.name == box.name and not clone.vertices.flags.writeable
