"""Mesh files: OBJ (+MTL), STL and PLY round trips, and unreadable files."""

import numpy as np
import pytest

from kinegraph.errors import FormatError
from kinegraph.geometry import cuboid, load_mesh, polyhedron, revolve, save_mesh, sphere

PYRAMID_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0.5, 0.5, 1.0)]
PYRAMID_F = [[0, 3, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
COLOURS = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (0, 1, 1)]


@pytest.fixture
def pyramid():
    return polyhedron(PYRAMID_V, PYRAMID_F, colors=COLOURS, name="pyramid")


@pytest.mark.parametrize("ascii", [False, True])
def test_obj_round_trip_keeps_everything(tmp_path, pyramid, ascii):
    path = save_mesh(pyramid, tmp_path / "pyramid.obj", ascii=ascii)
    assert (tmp_path / "pyramid.mtl").is_file()
    back = load_mesh(path)
    assert back.name == "pyramid"
    np.testing.assert_array_equal(back.vertices, pyramid.vertices)      # full precision
    np.testing.assert_array_equal(back.triangles, pyramid.triangles)
    np.testing.assert_allclose(back.face_colors, pyramid.face_colors, atol=1e-6)
    assert back.is_watertight and back.volume == pytest.approx(1 / 3)


def test_obj_vertex_colours_normals_and_polygons(tmp_path):
    s = sphere(1.0, 12, 6)
    coloured = s.replace(vertex_colors=np.abs(s.vertices), normals=s.vertex_normals)
    back = load_mesh(save_mesh(coloured, tmp_path / "ball.obj"))
    np.testing.assert_allclose(back.vertex_colors, coloured.vertex_colors, atol=1e-6)
    assert back.is_watertight and back.volume == pytest.approx(s.volume)
    # a hand-written OBJ with a quad, negative indices and texture/normal slots
    (tmp_path / "quad.obj").write_text(
        "# a square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 -1/1\n")
    quad = load_mesh(tmp_path / "quad.obj")
    assert quad.triangle_count == 2 and quad.area == pytest.approx(1.0)


def test_obj_reads_back_explicit_normals(tmp_path):
    s = sphere(1.0, 12, 6)
    inward = s.replace(normals=-s.vertex_normals)      # not what would be derived
    back = load_mesh(save_mesh(inward, tmp_path / "ball.obj"))
    assert back.has_explicit_normals
    np.testing.assert_allclose(back.normals, inward.normals, atol=1e-12)
    # a vertex with different normals on different faces (a hard edge): derived ones
    (tmp_path / "hard.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                                       "vn 0 0 -1\nf 1//1 2//1 3//1\nf 1//2 3//2 4//2\n")
    assert not load_mesh(tmp_path / "hard.obj").has_explicit_normals


@pytest.mark.parametrize("ascii", [False, True])
def test_stl_round_trip_welds_vertices(tmp_path, ascii):
    m = revolve([(0, 0), (1, 0), (1, 2), (0, 2)], segments=32)
    back = load_mesh(save_mesh(m, tmp_path / "can.stl", ascii=ascii))
    assert back.triangle_count == m.triangle_count
    assert back.vertex_count == m.vertex_count
    assert back.is_watertight
    assert back.volume == pytest.approx(m.volume, rel=1e-6)
    if ascii:
        assert (tmp_path / "can.stl").read_bytes().startswith(b"solid")


@pytest.mark.parametrize("ascii", [False, True])
def test_ply_round_trip_keeps_face_colours(tmp_path, pyramid, ascii):
    back = load_mesh(save_mesh(pyramid, tmp_path / "pyramid.ply", ascii=ascii))
    np.testing.assert_allclose(back.vertices, pyramid.vertices, atol=1e-6)
    np.testing.assert_array_equal(back.triangles, pyramid.triangles)
    np.testing.assert_allclose(back.face_colors, pyramid.face_colors, atol=1 / 255)
    assert back.is_watertight


def test_unknown_extension_lists_the_valid_ones(tmp_path):
    with pytest.raises(FormatError) as info:
        save_mesh(cuboid(), tmp_path / "box.fbx")
    assert "'.fbx'" in str(info.value) and ".obj, .stl, .ply" in str(info.value)
    with pytest.raises(FormatError, match="no extension"):
        load_mesh(tmp_path / "box")


@pytest.mark.parametrize("name, content", [
    ("junk.stl", b"this is not an stl file"),
    ("junk.ply", b"ply\nformat nonsense\n"),
    ("junk.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 7\n"),
    ("words.obj", b"hello world\n"),
    ("badnum.obj", b"v 0 zero 0\n"),
])
def test_unreadable_files_raise_format_error_naming_them(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(FormatError) as info:
        load_mesh(path)
    assert name in str(info.value)


def test_obj_bad_index_names_the_line(tmp_path):
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n")
    with pytest.raises(FormatError) as info:
        load_mesh(tmp_path / "bad.obj")
    assert "line 5 'f 1 2 7' refers to vertex 7" in str(info.value)


def test_missing_file_and_unwritable_path(tmp_path):
    with pytest.raises(FormatError, match="no such file"):
        load_mesh(tmp_path / "absent.ply")
    with pytest.raises(FormatError, match="cannot write"):
        save_mesh(cuboid(), tmp_path / "no_dir" / "box.stl")
