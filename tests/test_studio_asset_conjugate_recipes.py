"""The ``mesh_asset`` and ``conjugate`` recipes of studio documents, built without a
server."""

import tomllib
from pathlib import Path

import numpy as np

from kinegraph.geometry import cuboid
from kinegraph.geometry.meshio import save_mesh
from kinegraph.studio import Builder, build
from kinegraph.studio.assets import AssetStore
from kinegraph.studio.document import empty_document

EXAMPLES = Path(__file__).parent.parent / "examples" / "conjugate"


def one_node(recipe) -> dict:
    doc = empty_document()
    doc["nodes"]["a"] = {"kind": "mesh", "recipe": recipe}
    return doc


def test_a_mesh_asset_builds_the_uploaded_mesh(tmp_path):
    source = save_mesh(cuboid([1.0, 2.0, 3.0]), tmp_path / "box.stl")
    store = AssetStore(tmp_path / "assets")
    info = store.add("box.stl", source.read_bytes())
    assert info["format"] == "stl" and info["faces"] == 12
    result = Builder(assets=store).build(one_node({"type": "mesh_asset", "asset": info["asset"]}))
    assert result.errors == {}
    np.testing.assert_allclose(np.ptp(result.nodes["a"].mesh.vertices, axis=0), [1, 2, 3])
    # the folder works as well as the store
    assert Builder(assets=tmp_path / "assets").build(
        one_node({"type": "mesh_asset", "asset": info["asset"]})).errors == {}


def test_a_missing_asset_is_a_status_error_naming_the_hash(tmp_path):
    missing = "ab" * 32
    for assets in (None, AssetStore(tmp_path)):
        result = Builder(assets=assets).build(one_node({"type": "mesh_asset", "asset": missing}))
        assert missing in result.errors["a"] and result.nodes["a"].mesh is None
    result = Builder(assets=tmp_path).build(one_node({"type": "mesh_asset", "asset": "../x"}))
    assert "SHA-256" in result.errors["a"]


def test_a_conjugate_recipe_builds_the_envelope_of_a_problem():
    problem = tomllib.loads((EXAMPLES / "disc_cam.toml").read_text())
    problem["grid"] = {"v": 3.0, "t": 61.0}   # Yjs numbers are doubles
    result = build(one_node({"type": "conjugate", **problem}))
    assert result.errors == {}
    mesh = result.nodes["a"].mesh
    # the cam profile: a circle of radius 50, 10 off the axis (in the xy plane)
    r = np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1])
    assert mesh.triangle_count > 0
    np.testing.assert_allclose([r.min(), r.max()], [40.0, 60.0], atol=1e-6)


def test_conjugate_recipes_are_bounded_and_checked():
    problem = tomllib.loads((EXAMPLES / "disc_cam.toml").read_text())
    problem["grid"] = {"v": 3, "t": 10**7}
    errors = build(one_node({"type": "conjugate", **problem})).errors
    assert "grid budget" in errors["a"] and "[grid]" in errors["a"]
    errors = build(one_node({"type": "conjugate", "cutter": {"type": "surface",
                                                             "x": "__import__('os')"}})).errors
    assert "cutter" in errors["a"]
