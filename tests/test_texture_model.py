"""The texture data model: Mesh.uvs through every mesh operation, Texture, Material.texture."""

import pickle

import numpy as np
import pytest
from PIL import Image

import kinegraph as kg
from kinegraph.errors import GeometryError, SceneError
from kinegraph.geometry.mesh import Mesh, merge

QUAD_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
QUAD_T = [(0, 1, 2), (0, 2, 3)]
QUAD_UV = [(0, 0), (1, 0), (1, 1), (0, 1)]


def quad(**kw):
    return Mesh(QUAD_V, QUAD_T, uvs=QUAD_UV, name="quad", **kw)


# ------------------------------------------------------------------ Mesh.uvs
def test_uvs_are_read_only_and_validated():
    m = quad()
    assert m.has_uvs and m.uvs.shape == (4, 2) and m.uvs.dtype == np.float64
    with pytest.raises(ValueError):
        m.uvs[0, 0] = 5
    assert not Mesh(QUAD_V, QUAD_T).has_uvs
    with pytest.raises(GeometryError, match=r"mesh 'bad': uvs have shape \(3, 2\); expected \(4, 2\)"):
        Mesh(QUAD_V, QUAD_T, uvs=QUAD_UV[:3], name="bad")
    with pytest.raises(GeometryError, match="'bad': uvs contain non-finite"):
        Mesh(QUAD_V, QUAD_T, uvs=[(0, 0), (1, 0), (np.nan, 1), (0, 1)], name="bad")
    with pytest.raises(GeometryError, match="'bad': uvs"):
        Mesh(QUAD_V, QUAD_T, uvs=[(0, 0, 0)] * 4, name="bad")


def test_uvs_survive_replace_transform_and_flip():
    m = quad()
    assert np.array_equal(m.replace(name="x").uvs, QUAD_UV)
    assert m.replace(uvs=None).uvs is None
    for out in (m.translated((1, 2, 3)), m.scaled(2), m.scaled((-1, 1, 1)),
                m.transformed(np.diag([1, 1, -1, 1])), m.flipped(), m.with_color((1, 0, 0))):
        assert np.array_equal(out.uvs, QUAD_UV)
    # mirroring reverses the winding but keeps each vertex's uv
    mirrored = m.scaled((-1, 1, 1))
    assert np.array_equal(mirrored.triangles, m.triangles[:, ::-1])


def test_merge_fills_missing_uvs_with_zeros():
    m, plain = quad(), Mesh(QUAD_V, QUAD_T)
    both = m.merged(plain)
    assert both.uvs.shape == (8, 2)
    assert np.array_equal(both.uvs[:4], QUAD_UV) and np.all(both.uvs[4:] == 0)
    assert plain.merged(plain).uvs is None
    assert merge([plain, m]).uvs[4:].tolist() == [list(p) for p in QUAD_UV]


def test_welded_keeps_texture_seams():
    # two quads sharing an edge in space, but with different uvs on one of its ends
    v = QUAD_V + [(1, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0)]
    t = QUAD_T + [(4, 5, 6), (4, 6, 7)]
    uv = QUAD_UV + [(1, 0), (2, 0), (2, 1), (0.5, 1)]
    welded = Mesh(v, t, uvs=uv).welded()
    # vertex 4 (1, 0) agrees in uv with vertex 1 and merges; vertex 7 does not
    assert welded.vertex_count == 7
    assert welded.uvs.shape == (7, 2)
    assert Mesh(v, t).welded().vertex_count == 6


def test_uvs_pickle_and_trimesh_round_trip():
    m = quad()
    back = pickle.loads(pickle.dumps(m))
    assert np.array_equal(back.uvs, QUAD_UV) and not back.uvs.flags.writeable
    tm = m.to_trimesh()
    assert np.allclose(tm.visual.uv, QUAD_UV)
    again = Mesh.from_trimesh(tm, name="q")
    assert np.array_equal(again.uvs, QUAD_UV)
    assert Mesh.from_trimesh(Mesh(QUAD_V, QUAD_T).to_trimesh()).uvs is None


# ------------------------------------------------------------------- Texture
def test_texture_from_png_and_jpeg_files(tmp_path):
    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[0, :] = (255, 0, 0)      # top row red
    rgb[-1, :] = (0, 0, 255)     # bottom row blue
    Image.fromarray(rgb).save(tmp_path / "a.png")
    tex = kg.Texture(tmp_path / "a.png")
    assert tex.pixels.shape == (4, 6, 4) and tex.name == "a"
    assert tex.pixels[0, 0].tolist() == [255, 0, 0, 255]
    assert tex.pixels[-1, 0].tolist() == [0, 0, 255, 255]
    assert tex.source_path == tmp_path / "a.png"
    assert not tex.pixels.flags.writeable
    big = np.repeat(np.repeat(rgb, 8, axis=0), 8, axis=1)
    Image.fromarray(big).save(tmp_path / "b.jpg", quality=95)
    jpeg = kg.Texture(str(tmp_path / "b.jpg"), wrap="clamp", filter="linear")
    assert jpeg.pixels.shape == (32, 48, 4)
    assert abs(int(jpeg.pixels[0, 20, 0]) - 255) < 12 and jpeg.pixels[-1, 20, 2] > 240
    # png_bytes decodes to the same pixels
    from io import BytesIO
    assert np.array_equal(np.asarray(Image.open(BytesIO(tex.png_bytes())).convert("RGBA")),
                          tex.pixels)


def test_texture_errors(tmp_path):
    with pytest.raises(SceneError, match=r"'nope.png' does not exist; expected a PNG or JPEG"):
        kg.Texture("nope.png")
    (tmp_path / "junk.png").write_bytes(b"not an image")
    with pytest.raises(SceneError, match="cannot read image file .*junk.png.*PNG or JPEG"):
        kg.Texture(tmp_path / "junk.png")
    Image.new("RGB", (2, 2)).save(tmp_path / "a.bmp")
    with pytest.raises(SceneError, match="BMP image; expected a PNG or JPEG"):
        kg.Texture(tmp_path / "a.bmp")
    with pytest.raises(SceneError, match=r"shape \(2, 2, 2\)"):
        kg.Texture(np.zeros((2, 2, 2), np.uint8))
    with pytest.raises(SceneError, match="dtype float64"):
        kg.Texture(np.zeros((2, 2, 3)))
    with pytest.raises(SceneError, match="wrap = 'mirror'; expected one of repeat, clamp"):
        kg.Texture(np.zeros((2, 2, 3), np.uint8), wrap="mirror")
    with pytest.raises(SceneError, match="filter = 'cubic'"):
        kg.Texture(np.zeros((2, 2, 3), np.uint8), filter="cubic")
    with pytest.raises(SceneError, match="immutable"):
        kg.Texture.checkerboard().wrap = "clamp"
    with pytest.raises(SceneError, match="multiple of squares"):
        kg.Texture.checkerboard(squares=3, size=8)
    with pytest.raises(SceneError, match="has no property 'size'"):
        kg.Texture.checkerboard().with_(size=3)


def test_checkerboard_layout():
    tex = kg.Texture.checkerboard(squares=2, size=4, colors=("red", (0, 0, 1)))
    p = tex.pixels[..., :3]
    # bottom-left (u, v ≈ 0: last row, first column) is the first colour
    assert p[-1, 0].tolist() == [255, 0, 0]
    assert p[-1, 3].tolist() == [0, 0, 255] and p[0, 0].tolist() == [0, 0, 255]
    assert p[0, 3].tolist() == [255, 0, 0]
    assert np.array_equal(p[2:, :2], np.broadcast_to([255, 0, 0], (2, 2, 3)))


def test_key_is_stable_and_tells_textures_apart():
    a, b = kg.Texture.checkerboard(), kg.Texture.checkerboard()
    assert a.key == b.key and len(a.key) == 64 and a == b and hash(a) == hash(b)
    assert a.key != a.with_(wrap="clamp").key != a.with_(filter="nearest").key
    assert a.key != kg.Texture.checkerboard(squares=4).key
    assert a.with_(name="other").key == a.key       # the name is not the image
    # the same pixels from an array give the same key
    assert kg.Texture(np.array(a.pixels), name="checkerboard").key == a.key


def test_texture_and_material_pickle():
    tex = kg.Texture.checkerboard(squares=4, size=16, wrap="clamp", filter="nearest")
    mat = kg.Material(color=(1, 0.5, 1), texture=tex, name="checks")
    back = pickle.loads(pickle.dumps(mat))
    assert back == mat and back.texture.key == tex.key
    assert back.texture.wrap == "clamp" and back.texture.filter == "nearest"
    assert not back.texture.pixels.flags.writeable
    assert hash(back) == hash(mat)


def test_material_texture_checks():
    with pytest.raises(SceneError, match="material 'm' texture = str; expected a kinegraph Texture"):
        kg.Material(texture="a.png", name="m")
    mat = kg.Material(texture=kg.Texture.checkerboard(), name="checks")
    mat.check_uvs(quad())
    with pytest.raises(SceneError, match="mesh 'plain' with textured material 'checks' has no "
                                         "texture coordinates; build it with a builder"):
        mat.check_uvs(Mesh(QUAD_V, QUAD_T, name="plain"))
    kg.Material().check_uvs(Mesh(QUAD_V, QUAD_T))
    assert kg.Material().with_(texture=mat.texture).texture is mat.texture
