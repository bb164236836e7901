"""Textures of studio nodes (``material.texture``): the builder reads the picture
asset into the node's Material and builds the recipe with texture coordinates (scaled);
the glb carries the image and TEXCOORD_0; a bad texture is an error naming the node and
the field while the rest builds; a render job's frame shows the texture's colours."""

from __future__ import annotations

import asyncio
import io
import json
import time
import zipfile

import numpy as np
import pytest
from PIL import Image
from pycrdt import Map
from studio_proc import client, new_project, studio, until

import kinegraph as kg
from kinegraph.io.gltf import save_gltf
from kinegraph.studio.assets import AssetStore
from kinegraph.studio.builder import Builder
from kinegraph.studio.templates import vase

RED, YELLOW = (230, 30, 30), (240, 220, 30)
FINAL = ("done", "failed", "cancelled")


def checker_png() -> bytes:
    """A 64 × 64 PNG of 4 × 4 squares, RED at the top-left corner, and YELLOW."""
    i, j = np.indices((64, 64)) // 16
    img = np.where(((i + j) % 2 == 0)[..., None], RED, YELLOW).astype(np.uint8)
    out = io.BytesIO()
    Image.fromarray(img).save(out, format="PNG")
    return out.getvalue()


def glb_json(data: bytes) -> dict:
    length = int.from_bytes(data[12:16], "little")
    return json.loads(data[20:20 + length])


@pytest.fixture
def store(tmp_path):
    return AssetStore(tmp_path / "assets")


def textured_vase(asset, **texture) -> dict:
    doc = vase().to_json()
    doc["nodes"]["vase"]["material"]["texture"] = {"asset": asset, **texture}
    return doc


def test_a_textured_node_builds_with_scaled_uvs_and_the_glb_carries_the_image(store, tmp_path):
    asset = store.add("check.png", checker_png())["asset"]
    builder = Builder(assets=store)
    result = builder.build(textured_vase(asset, scale=[4, 2], filter="nearest", wrap="clamp"))
    assert result.errors == {}
    vase_node = result.nodes["vase"]
    texture = vase_node.material.texture
    assert (texture.wrap, texture.filter) == ("clamp", "nearest")
    assert texture.pixels[0, 0, :3].tolist() == list(RED)
    # the revolve's natural coordinates span [0, 1]; the scale multiplies them
    assert np.allclose(vase_node.mesh.uvs.max(axis=0), [4, 2])
    assert vase_node.material.color == pytest.approx((0.15, 0.45, 0.75))   # the rest kept
    # untextured nodes keep meshes without coordinates
    assert result.nodes["ground"].mesh.uvs is None
    # the same picture again: one Texture object, read once
    again = builder.build(textured_vase(asset, scale=[4, 2], filter="nearest", wrap="clamp"))
    assert again.nodes["vase"].material.texture is texture
    glb = save_gltf(result.animation, tmp_path / "scene.glb").read_bytes()
    gltf = glb_json(glb)
    assert len(gltf["images"]) == 1 and len(gltf["textures"]) == 1
    textured = [m for m in gltf["materials"] if "baseColorTexture" in m.get("pbrMetallicRoughness", {})]
    assert len(textured) == 1
    assert any("TEXCOORD_0" in p["attributes"] for m in gltf["meshes"] for p in m["primitives"])


def test_bad_textures_are_errors_naming_the_node_and_field_and_the_rest_builds(store, tmp_path):
    picture = store.add("check.png", checker_png())["asset"]
    box = kg.cuboid([1, 1, 1])
    from kinegraph.geometry.meshio import save_mesh
    mesh_asset = store.add("box.stl", save_mesh(box, tmp_path / "box.stl").read_bytes())["asset"]
    doc = textured_vase("0" * 64)
    nodes = doc["nodes"]
    nodes["ground"]["material"]["texture"] = {"asset": mesh_asset}
    nodes["bad_wrap"] = {"name": "w", "kind": "mesh", "recipe": {"type": "sphere"},
                         "material": {"texture": {"asset": picture, "wrap": "mirror"}}}
    nodes["bad_scale"] = {"name": "s", "kind": "mesh", "recipe": {"type": "cuboid"},
                          "material": {"texture": {"asset": picture, "scale": [1]}}}
    nodes["no_uvs"] = {"name": "p", "kind": "mesh", "material": {"texture": {"asset": picture}},
                       "recipe": {"type": "polyhedron", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                                  "faces": [[0, 1, 2]]}}
    nodes["group"] = {"name": "g", "kind": "group", "material": {"texture": {"asset": picture}}}
    nodes["fine"] = {"name": "f", "kind": "mesh", "recipe": {"type": "torus"},
                     "material": {"texture": {"asset": picture}}}
    result = Builder(assets=store).build(doc)
    errors = result.errors
    assert set(errors) == {"vase", "ground", "bad_wrap", "bad_scale", "no_uvs", "group"}, errors
    assert "node 'vase' material.texture.asset" in errors["vase"] and "no such asset" in errors["vase"]
    assert "node 'ground' material.texture.asset" in errors["ground"] and "is a mesh" in errors["ground"]
    assert "material.texture.wrap" in errors["bad_wrap"] and "'clamp'" in errors["bad_wrap"]
    assert "material.texture.scale" in errors["bad_scale"]
    assert "'polyhedron' recipe makes no texture coordinates" in errors["no_uvs"]
    assert "texture a mesh node" in errors["group"]
    # each is drawn untextured, with the rest of its material; the good one is textured
    assert all(result.nodes[n].material is None or result.nodes[n].material.texture is None
               for n in errors)
    assert result.nodes["vase"].material.color == pytest.approx((0.15, 0.45, 0.75))
    assert result.nodes["fine"].material.texture is not None
    # and the whole scene still exports
    gltf = glb_json(save_gltf(result.animation, tmp_path / "s.glb").read_bytes())
    assert len(gltf["images"]) == 1


def test_meshes_below_a_textured_node_get_coordinates_or_are_drawn_untextured(store, tmp_path):
    picture = store.add("check.png", checker_png())["asset"]
    doc = {"meta": {"name": "t"}, "nodes": {
        "top": {"kind": "mesh", "recipe": {"type": "cuboid"},
                "material": {"color": [1, 0, 0], "texture": {"asset": picture}}},
        "kid": {"kind": "mesh", "parent": "top", "recipe": {
            "type": "polyhedron", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]]}},
        "kid2": {"kind": "mesh", "parent": "top", "recipe": {"type": "sphere"}}}}
    result = Builder(assets=store).build(doc)
    assert list(result.errors) == ["kid"] and "drawn untextured" in result.errors["kid"]
    assert result.nodes["kid"].material.texture is None
    assert result.nodes["kid"].material.color == (1.0, 0.0, 0.0)
    # a recipe that makes coordinates is built with them and inherits the texture
    assert result.nodes["kid2"].material is None and result.nodes["kid2"].mesh.uvs is not None
    save_gltf(result.animation, tmp_path / "s.glb")   # exports (no textured mesh lacks uvs)


# ---------------------------------------------------------------- a real studio server
@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with studio(tmp_path_factory.mktemp("studio-texture")) as s:
        yield s


def status(doc, key):
    return doc.get("status", type=Map).to_py().get(key)


def colour_counts(img: np.ndarray) -> tuple[int, int]:
    """Pixels of the checkerboard's red and of its yellow (by chromaticity: lighting
    scales a colour, it does not turn blue into red or yellow)."""
    rgb = img[..., :3].astype(float) + 1.0
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    red = (r > 2.5 * g) & (r > 2.5 * b)
    yellow = (r > 2.5 * b) & (g > 2.5 * b) & (g > 0.6 * r)
    return int(red.sum()), int(yellow.sum())


def render_frame(http, pid, frame: int) -> np.ndarray:
    r = http.post(f"/api/projects/{pid}/renders",
                  json={"format": "png", "size": [96, 72], "frames": [frame, frame]})
    assert r.status_code == 201, r.text
    job = r.json()["job"]
    deadline = time.monotonic() + 120
    while (state := http.get(f"/api/renders/{job}").json())["state"] not in FINAL:
        assert time.monotonic() < deadline, state
        time.sleep(0.1)
    assert state["state"] == "done", state
    with zipfile.ZipFile(io.BytesIO(http.get(f"/api/renders/{job}/result").content)) as archive:
        return np.asarray(Image.open(io.BytesIO(archive.read(archive.namelist()[0]))).convert("RGB"))


def test_the_server_builds_textures_into_the_glb_and_the_render(server):
    pid = new_project(server, "textured", "vase")
    with server.http() as http:
        up = http.post(f"/api/projects/{pid}/assets", params={"name": "check.png"},
                       content=checker_png())
        assert up.status_code == 201 and up.json()["kind"] == "image", up.text
        asset = up.json()["asset"]
        plain = render_frame(http, pid, 24)

    async def edit():
        async with client(server, pid) as (doc, _):
            first = await until(lambda: status(doc, "scene_version"))
            nodes = doc.get("nodes", type=Map)
            material = nodes["vase"]["material"]
            # white: the texture's own colours (texture × material colour)
            nodes["vase"]["material"] = {**material, "color": [1.0, 1.0, 1.0],
                                         "texture": {"asset": asset, "scale": [2, 1]}}
            nodes["ground"]["material"] = {**nodes["ground"]["material"],
                                           "texture": {"asset": "f" * 64}}
            await until(lambda: (v := status(doc, "scene_version")) != first and v
                        and "ground" in (status(doc, "errors") or {}))
            return status(doc, "errors")

    errors = asyncio.run(edit())
    assert set(errors) == {"ground"} and "node 'ground' material.texture.asset" in errors["ground"]
    with server.http() as http:
        gltf = glb_json(http.get(f"/api/projects/{pid}/scene.glb").content)
        textured = render_frame(http, pid, 24)
    assert len(gltf["images"]) == 1
    assert any("TEXCOORD_0" in p["attributes"] for m in gltf["meshes"] for p in m["primitives"])
    # the untextured vase is one shade of blue; the textured one shows both colours
    assert colour_counts(plain) == (0, 0)
    red, yellow = colour_counts(textured)
    assert red >= 20 and yellow >= 20, (red, yellow)


def test_an_asset_is_in_use_by_its_mesh_recipes_and_its_textures():
    from kinegraph.studio.assets import nodes_using

    sha, other = "a" * 64, "b" * 64
    doc = {"nodes": {
        "vase": {"recipe": {"type": "revolve"}, "material": {"texture": {"asset": sha}}},
        "rock": {"recipe": {"type": "mesh_asset", "asset": sha}, "material": {}},
        "box": {"recipe": {"type": "mesh_asset", "asset": other}, "material": {"texture": {"asset": other}}},
        "odd": "not a node",
    }}
    assert nodes_using(doc, sha) == ["rock", "vase"]
    assert nodes_using(doc, other) == ["box"]
    assert nodes_using({"nodes": {}}, sha) == []
