"""Textures in glTF files: TEXCOORD_0, baseColorTexture with its sampler and image
(embedded in a .glb, a file beside a .gltf), checked by the Khronos validator, and read
back to the same coordinates and pixels."""

from __future__ import annotations

import json

import export_scenes as S
import numpy as np
import pytest
from test_export_gltf import validate

from kinegraph.animation import Animation
from kinegraph.errors import FormatError, SceneError
from kinegraph.geometry import cuboid
from kinegraph.geometry.mesh import Mesh
from kinegraph.io.gltf import load_gltf, read_gltf, save_gltf, to_gltf
from kinegraph.scene import Material, Node
from kinegraph.scene.texture import Texture


def grid(n: int = 5, name: str = "sheet") -> Mesh:
    """An n × n sheet in z = 0 with uvs = (x, y) over [0, 1]², slightly off the grid so
    no coordinate is a round number."""
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    i = np.arange(n - 1)
    a = (i[:, None] * n + i[None, :]).ravel()
    tri = np.concatenate([np.column_stack([a, a + 1, a + n + 1]), np.column_stack([a, a + n + 1, a + n])])
    uv = v[:, :2] * 0.97 + 0.013
    return Mesh(v, tri, uvs=uv, name=name)


def photo() -> Texture:
    """A small non-square image with distinct texels and some transparency."""
    rng = np.random.default_rng(3)
    pixels = rng.integers(0, 256, size=(6, 10, 4), dtype=np.uint8)
    pixels[..., 3] = 255
    pixels[0, 0, 3] = 128
    return Texture(pixels, wrap="clamp", filter="nearest", name="photo")


def textured_scene() -> Animation:
    checker = Texture.checkerboard(4, 32, name="checker")
    box = cuboid(1.0, name="box")
    box = box.replace(uvs=box.vertices[:, :2] + 0.25 * box.vertices[:, 2:])   # any coordinates
    sheet = Node("sheet", mesh=grid(), material=Material(color=(1, 0.9, 0.8), texture=photo(), name="tiles"))
    left = Node("left", mesh=box, material=Material(texture=checker, name="checked"), translation=(2, 0, 0))
    # the same image on a second material and a flat one: one image, two materials
    right = Node("right", mesh=box, translation=(-2, 0, 0),
                 material=Material(color=(0.5, 0.5, 1), texture=checker, flat=True, name="blue_check"))
    plain = Node("plain", mesh=cuboid(0.3, name="plain"), translation=(0, 2, 0))
    root = Node("textured", children=[sheet, left, right, plain])
    return Animation(root, duration=1.0, fps=4, camera=S.CAMERA, lights=S.LIGHTS, name="textured")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("texgltf")
    anim = textured_scene()
    return anim, save_gltf(anim, folder / "tex.glb"), save_gltf(anim, folder / "tex.gltf")


def test_validator_reports_nothing_on_textured_files(files):
    _, glb, gltf = files
    for path in (glb, gltf):
        report = validate(path)
        issues = report["issues"]
        messages = [f"{m['code']}: {m['message']} at {m.get('pointer')}" for m in issues["messages"]]
        assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, (path.name, messages)
        assert report["info"]["hasTextures"] is True and report["info"]["maxUVs"] == 1


def test_document_holds_one_image_per_texture_and_the_samplers(files):
    doc, blob = to_gltf(files[0])
    assert len(doc["images"]) == 2 and len(doc["textures"]) == 2
    assert all(i["mimeType"] == "image/png" and "bufferView" in i for i in doc["images"])
    samplers = {doc["textures"][i]["name"]: doc["samplers"][t["sampler"]]
                for i, t in enumerate(doc["textures"])}
    assert samplers["photo"] == {"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}
    assert samplers["checker"] == {"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}
    used = [m["pbrMetallicRoughness"].get("baseColorTexture") for m in doc["materials"]]
    assert sum(u is not None for u in used) == 3                # tiles, checked, blue_check
    assert all("texture" not in m["extras"]["kinegraph"] for m in doc["materials"])
    # the photo has a translucent texel: its material blends; the checkerboard's do not
    modes = {m["name"]: m.get("alphaMode", "OPAQUE") for m in doc["materials"]}
    assert modes["tiles"] == "BLEND" and modes["checked"] == "OPAQUE"
    # the image bytes are a PNG inside the binary chunk
    view = doc["bufferViews"][doc["images"][0]["bufferView"]]
    assert blob[view["byteOffset"]:view["byteOffset"] + 8] == b"\x89PNG\r\n\x1a\n"
    # TEXCOORD_0 holds v turned over (glTF's v points down)
    sheet = next(m for m in doc["meshes"] if m["name"] == "sheet")
    from kinegraph.io.gltf import _accessor

    uv = _accessor(doc, [blob], sheet["primitives"][0]["attributes"]["TEXCOORD_0"])
    want = grid().uvs
    assert np.allclose(uv[:, 0], want[:, 0], atol=1e-6) and np.allclose(uv[:, 1], 1 - want[:, 1], atol=1e-6)


def test_gltf_writes_images_beside_it(files):
    _, _, gltf = files
    doc = json.loads(gltf.read_text())
    uris = sorted(i["uri"] for i in doc["images"])
    assert uris == ["tex_checker.png", "tex_photo.png"]
    assert all((gltf.parent / u).read_bytes()[:4] == b"\x89PNG" for u in uris)


@pytest.mark.parametrize("which", [1, 2])
def test_round_trip_keeps_uvs_pixels_and_sampler(files, which):
    anim = files[0]
    back = load_gltf(files[which])
    frame = back.evaluate(0.0)
    by_name = {p.rsplit("/", 1)[-1]: (mesh, mat) for p, mesh, mat in zip(frame.paths, frame.meshes,
                                                                          frame.materials)}
    mesh, mat = by_name["sheet"]
    assert np.allclose(mesh.uvs, grid().uvs, atol=1e-6)
    assert np.array_equal(mat.texture.pixels, photo().pixels)
    assert (mat.texture.wrap, mat.texture.filter) == ("clamp", "nearest")
    assert mat.color == pytest.approx((1, 0.9, 0.8))
    _, checked = by_name["left"]
    _, blue = by_name["right"]
    assert checked.texture.key == blue.texture.key == Texture.checkerboard(4, 32).key
    assert by_name["plain"][1] is None or by_name["plain"][1].texture is None
    # flat shading writes a vertex per corner: the uvs follow the corners
    flat_mesh = by_name["right"][0]
    box = cuboid(1.0)
    want = (box.vertices[:, :2] + 0.25 * box.vertices[:, 2:])[box.triangles.reshape(-1)]
    assert flat_mesh.vertex_count == 3 * box.triangle_count
    assert np.allclose(flat_mesh.uvs, want, atol=1e-6)
    assert anim.duration == back.duration


def test_jpeg_source_stays_jpeg(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(1)
    Image.fromarray(rng.integers(0, 256, (8, 8, 3), dtype=np.uint8)).save(tmp_path / "grain.jpg", quality=90)
    texture = Texture(tmp_path / "grain.jpg")
    anim = Animation(Node("n", mesh=grid(), material=Material(texture=texture)), duration=1.0)
    doc, blob = to_gltf(anim)
    assert doc["images"][0]["mimeType"] == "image/jpeg"
    path = save_gltf(anim, tmp_path / "j.glb")
    back = load_gltf(path).evaluate(0).materials[0]
    assert np.array_equal(back.texture.pixels, texture.pixels)
    report = validate(path)["issues"]
    assert report["numErrors"] == 0 and report["numWarnings"] == 0


def test_data_uri_images_are_read(tmp_path):
    import base64

    anim = Animation(Node("n", mesh=grid(), material=Material(texture=photo())), duration=1.0)
    path = save_gltf(anim, tmp_path / "d.gltf")
    doc = json.loads(path.read_text())
    image = doc["images"][0]
    image["uri"] = "data:image/png;base64," + base64.b64encode((tmp_path / image["uri"]).read_bytes()).decode()
    (tmp_path / "d_photo.png").unlink()
    path.write_text(json.dumps(doc))
    back = load_gltf(path).evaluate(0).materials[0]
    assert np.array_equal(back.texture.pixels, photo().pixels)


def test_textured_material_without_uvs_is_an_error(tmp_path):
    anim = Animation(Node("n", mesh=cuboid(1.0, name="bare"), material=Material(texture=photo(), name="m")),
                     duration=1.0)
    with pytest.raises(SceneError, match="bare.*no texture coordinates"):
        save_gltf(anim, tmp_path / "x.glb")


def test_missing_or_damaged_image_names_it(tmp_path):
    anim = Animation(Node("n", mesh=grid(), material=Material(texture=photo())), duration=1.0)
    path = save_gltf(anim, tmp_path / "m.gltf")
    (tmp_path / "m_photo.png").unlink()
    with pytest.raises(FormatError, match="m_photo.png"):
        load_gltf(path)
    (tmp_path / "m_photo.png").write_bytes(b"not a png")
    with pytest.raises(FormatError, match="not a readable PNG or JPEG"):
        load_gltf(path)
    doc, _ = read_gltf(path)
    assert doc["textures"][0]["source"] == 0


def test_equal_shapes_with_other_coordinates_stay_apart():
    sheet = grid()
    turned = sheet.replace(uvs=sheet.uvs[:, ::-1])
    mat = Material(texture=photo())
    root = Node("r", children=[Node("a", mesh=sheet, material=mat), Node("b", mesh=turned, material=mat),
                               Node("c", mesh=sheet, material=mat)])
    doc, _ = to_gltf(Animation(root, duration=1.0))
    assert len(doc["meshes"]) == 2 and len(doc["images"]) == 1
