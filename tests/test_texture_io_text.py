"""Textures in the text formats: OBJ (vt + map_Kd, written and read back), VRML97
(ImageTexture + TextureCoordinate) and Open Inventor (Texture2 + TextureCoordinate2,
read by ivcat and ivinfo), each with its image file beside it."""

from __future__ import annotations

import re

import export_scenes as S
import numpy as np
import pytest
from PIL import Image
from test_texture_io import grid, photo

from kinegraph.animation import Animation
from kinegraph.errors import FormatError, SceneError
from kinegraph.geometry import cuboid
from kinegraph.geometry.meshio import load_mesh, load_obj, save_mesh
from kinegraph.io import export
from kinegraph.io.inventor import save_inventor, to_inventor
from kinegraph.io.vrml import save_vrml
from kinegraph.scene import Material, Node
from kinegraph.scene.texture import Texture


def scene() -> Animation:
    checker = Texture.checkerboard(4, 32, name="checker")   # repeat; photo() clamps
    sheet = Node("sheet", mesh=grid(), material=Material(texture=photo(), name="tiles"),
                 children=[Node("child", mesh=cuboid(0.2, name="child_box"), translation=(0, 0, 1),
                                material=Material(name="plain"))])
    other = Node("other", mesh=grid(3, name="small"), translation=(2, 0, 0),
                 material=Material(color=(0.2, 0.4, 1.0), texture=checker, name="checked"))
    return Animation(Node("root", children=[sheet, other]), duration=1.0, fps=4, camera=S.CAMERA,
                     lights=S.LIGHTS, name="textured")


def test_obj_round_trip_keeps_uvs_and_the_image(tmp_path):
    mesh = grid()
    path = save_mesh(mesh, tmp_path / "sheet.obj", textures=photo())
    text = path.read_text()
    assert text.count("\nvt ") == mesh.vertex_count and "f 1/1 2/2 7/7" in text
    mtl = (tmp_path / "sheet.mtl").read_text()
    assert "map_Kd -clamp on sheet_photo.png" in mtl and "Kd" not in mtl.replace("map_Kd", "")
    assert np.array_equal(np.asarray(Image.open(tmp_path / "sheet_photo.png").convert("RGBA")), photo().pixels)
    back, texture = load_obj(path)
    assert np.allclose(back.vertices, mesh.vertices) and np.array_equal(back.triangles, mesh.triangles)
    assert np.allclose(back.uvs, mesh.uvs, atol=1e-12)
    assert back.face_colors is None                        # an image-only material colours nothing
    assert np.array_equal(texture.pixels, photo().pixels) and texture.wrap == "clamp"
    assert load_mesh(path).has_uvs                          # the plain reader keeps the uvs too


def test_obj_seams_split_vertices(tmp_path):
    # a square whose two triangles give its shared corners different coordinates
    (tmp_path / "seam.obj").write_text(
        "mtllib seam.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvt 0.25 0.25\n"
        "usemtl tex\nf 1/1 2/2 3/3\nf 1/5 3/6 4/4\n")
    (tmp_path / "seam.mtl").write_text("newmtl tex\nKd 1 0.5 0.5\nmap_Kd -o 0.1 0.1 -s 2 2 1 pic.png\n")
    Image.new("RGB", (2, 2), (10, 20, 30)).save(tmp_path / "pic.png")
    mesh, texture = load_obj(tmp_path / "seam.obj")
    assert mesh.vertex_count == 6                          # vertices 1 and 3 got a second copy
    corners = mesh.uvs[mesh.triangles]
    assert np.allclose(corners[0], [[0, 0], [1, 0], [1, 1]])
    assert np.allclose(corners[1], [[0.5, 0.5], [0.25, 0.25], [0, 1]])
    assert np.allclose(mesh.vertices[mesh.triangles[1]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert mesh.face_colors is not None and texture.name == "pic" and texture.wrap == "repeat"
    assert texture.pixels[0, 0].tolist() == [10, 20, 30, 255]
    (tmp_path / "pic.png").unlink()
    assert load_mesh(tmp_path / "seam.obj").vertex_count == 6     # the image is not needed here
    with pytest.raises(SceneError, match="pic.png"):
        load_obj(tmp_path / "seam.obj")


def test_obj_frame_export_writes_one_material_per_texture(tmp_path):
    path = export(scene(), tmp_path / "frame.obj")
    mtl = (tmp_path / "frame.mtl").read_text()
    assert "map_Kd -clamp on frame_photo.png" in mtl and "map_Kd frame_checker.png" in mtl
    assert (tmp_path / "frame_photo.png").is_file() and (tmp_path / "frame_checker.png").is_file()
    text = path.read_text()
    assert len(re.findall(r"^usemtl ", text, re.M)) == 3   # photo, checker, the untextured box
    mesh, texture = load_obj(path)
    assert mesh.has_uvs and np.array_equal(texture.pixels, photo().pixels)


def test_obj_textures_need_uvs(tmp_path):
    with pytest.raises(FormatError, match="no texture coordinates"):
        save_mesh(cuboid(1.0, name="bare"), tmp_path / "b.obj", textures=photo())
    with pytest.raises(FormatError, match="STL keeps no images"):
        save_mesh(grid(), tmp_path / "b.stl", textures=photo())


def test_vrml_writes_image_texture_and_coordinates(tmp_path):
    path = save_vrml(scene(), tmp_path / "tex.wrl", time=0.0)
    text = path.read_text()
    textures = re.findall(r'texture ImageTexture \{ url "([^"]+)" repeatS (\w+) repeatT (\w+) \}', text)
    assert sorted(textures) == [("tex_checker.png", "TRUE", "TRUE"), ("tex_photo.png", "FALSE", "FALSE")]
    assert text.count("texCoord TextureCoordinate") == 2 and text.count("texCoordIndex") == 2
    block = text[text.index("texCoord TextureCoordinate"):]
    points = re.search(r"point \[\s*([^\]]+)\]", block).group(1)
    uv = np.array([float(x) for x in points.replace(",", " ").split()]).reshape(-1, 2)
    assert np.allclose(uv, grid().uvs, atol=1e-6)
    coord = re.search(r"coordIndex \[\s*([^\]]+)\]", text).group(1)
    tex_index = re.search(r"texCoordIndex \[\s*([^\]]+)\]", text).group(1)
    assert coord == tex_index
    for name in ("tex_checker.png", "tex_photo.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    # the child box has a plain Appearance
    assert text.count("ImageTexture") == 2
    # an independent parser (view3dscene's tovrmlx3d) reads it without a word (it does not
    # open images, so the PNGs are checked above)
    r = S.run([S.tool("tovrmlx3d"), path, "--encoding=classic"])
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert "ImageTexture" in r.stdout and "tex_photo.png" in r.stdout


def test_inventor_writes_texture2_read_by_ivcat_and_ivinfo(tmp_path):
    anim = scene()
    path = save_inventor(anim, tmp_path / "tex.iv", time=0.0)
    text = path.read_text()
    found = re.findall(r'Texture2 \{ filename "([^"]+)" wrapS (\w+) wrapT (\w+) \}', text)
    assert sorted(found) == [("tex_checker.rgb", "REPEAT", "REPEAT"), ("tex_photo.rgb", "CLAMP", "CLAMP")]
    assert text.count("TextureCoordinate2 {") == 2
    assert text.count("TextureCoordinateBinding { value PER_VERTEX_INDEXED }") == 2
    # SGI RGB (the lossless format SGI's Inventor reads), the same pixels
    assert np.array_equal(np.asarray(Image.open(tmp_path / "tex_photo.rgb").convert("RGBA")), photo().pixels)
    r = S.run([S.tool("ivcat"), "-o", "/dev/null", path])
    assert r.returncode == 0 and "error" not in r.stderr.lower(), r.stderr
    r = S.run([S.tool("ivinfo"), path])
    assert r.returncode == 0, r.stdout + r.stderr
    count = int(re.search(r"number of nodes under root is (\d+)", r.stdout).group(1))
    assert count == to_inventor(anim, time=0.0)[1]


def test_text_exporters_refuse_a_texture_without_uvs(tmp_path):
    anim = Animation(Node("n", mesh=cuboid(1.0, name="bare"), material=Material(texture=photo())),
                     duration=1.0)
    for ext in (".wrl", ".iv", ".obj"):
        with pytest.raises(SceneError, match="bare"):
            export(anim, tmp_path / f"x{ext}")


def test_view3dscene_draws_the_vrml_texture_the_right_way_up(tmp_path):
    from test_export_vrml import _screenshot, _warnings
    from test_texture_io_browser import _card

    path = save_vrml(_card(), tmp_path / "card.wrl", time=0.5)
    image, log = _screenshot(path, 0.5, tmp_path, "card")
    assert _warnings(log) == [], log
    h, w = image.shape[:2]
    # the card spans about ±82 pixels about the middle; its quadrants' middles:
    want = {"red": (0, -1, -1), "green": (1, -1, 1), "blue": (2, 1, -1), "yellow": (None, 1, 1)}
    for colour, (channel, down, right) in want.items():
        r, g, b = image[h // 2 + 40 * down, w // 2 + 40 * right]
        if channel is None:
            assert min(r, g) > b + 60, (colour, (r, g, b))
        else:
            rgb = (r, g, b)
            assert rgb[channel] > max(v for i, v in enumerate(rgb) if i != channel) + 60, (colour, rgb)
