"""The studio's assets, history, storyboard timing and transform samples, end to end
(a real `kinegraph studio` process, real HTTP and Yjs clients), and the history
pieces alone."""

import asyncio
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from pycrdt import Doc, Map
from test_studio_server import client, glb_json, mesh_node, new_project, status, studio, until

from kinegraph.studio import history, ydoc
from kinegraph.studio.templates import template

TETRAHEDRON = b"""v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
"""


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with studio(tmp_path_factory.mktemp("studio-history")) as s:
        yield s


def import_doc(server, doc, name="imported") -> str:
    with server.http() as http:
        r = http.post(f"/api/projects/import?name={name}", content=json.dumps(doc))
        assert r.status_code == 201, r.text
        return r.json()["id"]


def kgproj(server, pid) -> dict:
    with server.http() as http:
        return json.loads(http.get(f"/api/projects/{pid}/project.kgproj").text)


# ------------------------------------------------------------------ assets
def test_uploaded_meshes_are_stored_once_and_build_as_mesh_asset(server):
    pid = new_project(server, "assets")
    with server.http() as http:
        r = http.post(f"/api/projects/{pid}/assets?name=tet.obj", content=TETRAHEDRON)
        assert r.status_code == 201, r.text
        tet = r.json()
        assert tet == {"asset": hashlib.sha256(TETRAHEDRON).hexdigest(), "name": "tet.obj",
                       "format": "obj", "kind": "mesh", "vertices": 4, "faces": 4}
        again = http.post(f"/api/projects/{pid}/assets?name=same.obj", content=TETRAHEDRON)
        assert again.status_code == 201 and again.json()["asset"] == tet["asset"]
        vase = new_project(server, "vase", "vase")
        glb = http.get(f"/api/projects/{vase}/export.glb").content   # a glTF upload too
        r = http.post(f"/api/projects/{pid}/assets?name=scene.glb", content=glb)
        assert r.status_code == 201 and r.json()["format"] == "glb"
        listed = http.get(f"/api/projects/{pid}/assets").json()
    stored = list((Path(server.proc.args[4]) / "assets").glob("*.obj"))
    assert [p.name for p in stored] == [f"{tet['asset']}.obj"]   # once, by content hash
    assert {a["asset"] for a in listed} == {tet["asset"], r.json()["asset"]}

    missing = "0" * 64

    async def main():
        async with client(server, pid) as doc:
            nodes = doc.get("nodes", type=Map)
            nodes["tet"] = mesh_node({"type": "mesh_asset", "asset": tet["asset"]})
            nodes["lost"] = mesh_node({"type": "mesh_asset", "asset": missing})
            errors = await until(lambda: "lost" in (status(doc, "errors") or {})
                                 and status(doc, "errors"))
            assert missing in errors["lost"] and "tet" not in errors
    asyncio.run(main())
    with server.http() as http:
        scene = glb_json(http.get(f"/api/projects/{pid}/scene.glb").content)
    node = next(n for n in scene["nodes"] if n.get("name") == "tet")
    assert "mesh" in node


@pytest.mark.parametrize("query, body, code, field", [
    ("", TETRAHEDRON, 400, "name"),
    ("?name=part.dwg", TETRAHEDRON, 400, "name"),
    ("?name=part.ply", b"\x00garbage\xff" * 10, 400, "part.ply"),
    ("?name=part.stl", b"", 400, "empty"),
    ("?name=big.stl", bytes(32 * 1024 * 1024 + 1), 413, "request body"),
], ids=["no name", "unknown format", "garbage", "empty", "too large"])
def test_bad_uploads_are_refused_naming_the_problem(server, query, body, code, field):
    pid = new_project(server, "uploads")
    with server.http() as http:
        r = http.post(f"/api/projects/{pid}/assets{query}", content=body)
        assert r.status_code == code and field in r.json()["error"], r.text
        assert http.get(f"/api/projects/{pid}/assets").json() == []


# ------------------------------------------------------------------ history
def test_restore_makes_the_document_equal_a_snapshot_and_keeps_the_later_state(server):
    pid = new_project(server, "history")

    async def main():
        async with client(server, pid) as doc:
            nodes = doc.get("nodes", type=Map)
            nodes["a"] = mesh_node({"type": "cuboid"})
            await until(lambda: "a" in kgproj(server, pid)["nodes"])
            with server.http() as http:
                r = http.post(f"/api/projects/{pid}/history", json={"author": "ann"})
                assert r.status_code == 201
                first = r.json()["id"]
            snapshot = kgproj(server, pid)
            nodes["b"] = mesh_node({"type": "sphere"})
            nodes["a"]["translation"] = [4.0, 0.0, 0.0]
            await until(lambda: "b" in kgproj(server, pid)["nodes"])
            later = kgproj(server, pid)
            with server.http() as http:
                r = http.post(f"/api/projects/{pid}/history/{first}/restore", json={})
                assert r.status_code == 200 and r.json()["ok"] is True
            assert kgproj(server, pid) == snapshot
            # the client sees the restore as an ordinary edit
            await until(lambda: "b" not in nodes.to_py())
            assert nodes.to_py()["a"]["translation"] == [0.0, 0.0, 0.0]
            return first, later
    first, later = asyncio.run(main())
    with server.http() as http:
        listed = http.get(f"/api/projects/{pid}/history").json()
        assert [s["id"] for s in listed] == sorted((s["id"] for s in listed), reverse=True)
        assert listed[-1]["id"] == first and listed[-1]["author"] == "ann"
        before = listed[0]
        assert "before restoring" in before["author"]
        saved = json.loads(http.get(f"/api/projects/{pid}/history/{before['id']}").text)
        assert saved["nodes"] == later["nodes"]   # the state that was replaced is kept
        preview = http.get(f"/api/projects/{pid}/history/{before['id']}/scene.glb")
        assert preview.status_code == 200 and preview.content[:4] == b"glTF"
        assert {"a", "b"} <= {n.get("name") for n in glb_json(preview.content)["nodes"]}
        assert http.get(f"/api/projects/{pid}/history/99999").status_code == 404
        assert http.get(f"/api/projects/{pid}/history/abc").status_code == 400
        assert http.post(f"/api/projects/{pid}/history", json={"author": 5}).status_code == 400


def test_a_snapshot_is_due_every_n_edits():
    doc, due = Doc(), []
    counter = history.Counter(every=3)
    counter.watch("p", doc, lambda pid, count: due.append((pid, count)))
    nodes = doc.get("nodes", type=Map)
    for k in range(7):
        nodes[f"n{k}"] = Map({"name": "x"})
    doc.get("status", type=Map)["errors"] = {}   # the server's own writes do not count
    assert due == [("p", 3), ("p", 3)]
    assert counter.taken("p") == 1 and counter.taken("p") == 0


def test_apply_difference_edits_fields_and_items():
    doc = Doc()
    target = template("luxo")
    history.apply_difference(doc, template("vase"))
    history.apply_difference(doc, target)
    expected = Doc()   # the same document written whole (Yjs numbers are doubles)
    ydoc.write(expected, target, history.CONTENT)
    assert ydoc.read(doc, history.CONTENT) == ydoc.read(expected, history.CONTENT)
    history.apply_difference(doc, template("arm"))
    assert set(doc.get("nodes", type=Map).to_py()) == set(template("arm")["nodes"])


# ------------------------------------------------------------------ evaluation
def test_storyboard_timing_of_a_document(server):
    pid = new_project(server, "luxo", "luxo")
    with server.http() as http:
        r = http.get(f"/api/projects/{pid}/storyboard")
    assert r.status_code == 200, r.text
    timing = r.json()
    assert {s["id"] for s in timing["segments"]} == set(template("luxo")["storyboard"]["segments"])
    assert timing["total"] > 0 and timing["mode"] == "average"
    assert timing["critical_path"][0] == 0
    assert all(e["earliest"] <= e["latest"] + 1e-9 and e["slack"] >= -1e-9
               for e in timing["events"])
    assert any(s["critical"] for s in timing["segments"])


def test_a_storyboard_with_a_cycle_is_400_naming_its_segments(server):
    doc = template("empty")
    doc["storyboard"]["segments"] = {"go": {"from": 0, "to": 1, "duration": 1.0},
                                     "back": {"from": 1, "to": 0, "duration": 1.0}}
    pid = import_doc(server, doc)
    with server.http() as http:
        r = http.get(f"/api/projects/{pid}/storyboard")
    assert r.status_code == 400
    assert r.json()["error"].startswith("segments back, go:") and "cycle" in r.json()["error"]


def test_samples_give_a_nodes_local_transform(server):
    pid = new_project(server, "arm", "arm")
    arm = template("arm")
    keys = arm["tracks"]["a1"]["keys"]
    with server.http() as http:
        r = http.get(f"/api/projects/{pid}/samples", params={"target": "joint1", "times": "0,20"})
        assert r.status_code == 200, r.text
        s = r.json()
        assert s["times"] == [0.0, 20.0] and s["visible"] == [True, True]
        np.testing.assert_allclose(s["translation"], [[0, -18, 0]] * 2, atol=1e-9)
        np.testing.assert_allclose(s["scale"], [[1, 1, 1]] * 2, atol=1e-9)
        for q, k in zip(s["rotation"], (keys[0], keys[-1])):
            assert abs(abs(np.dot(q, k["value"])) - 1) < 1e-9   # the same rotation
        bad = [http.get(f"/api/projects/{pid}/samples", params=p) for p in (
            {"target": "nope", "times": "0"}, {"times": "0"},
            {"target": "joint1", "times": "x"},
            {"target": "joint1", "times": ",".join(["0"] * 2001)})]
    assert [b.status_code for b in bad] == [400] * 4
    assert [b.json()["error"].split(" ")[0] for b in bad] == ["target", "target:", "times[0]",
                                                              "times:"]


def test_the_server_snapshots_every_200_edits(server):
    pid = new_project(server, "busy")

    async def main():
        async with client(server, pid) as doc:
            nodes = doc.get("nodes", type=Map)
            nodes["a"] = mesh_node({"type": "cuboid"})
            for k in range(history.EVERY):
                nodes["a"]["translation"] = [float(k), 0.0, 0.0]
            await until(lambda: kgproj(server, pid)["nodes"].get("a", {}).get("translation",
                                                                              [0])[0]
                        == history.EVERY - 1)
            with server.http() as http:
                return await until(lambda: http.get(f"/api/projects/{pid}/history").json())
    listed = asyncio.run(main())
    assert [s["author"] for s in listed] == ["auto"] and listed[0]["updates"] == history.EVERY


def test_an_asset_in_use_is_409_naming_its_nodes_and_a_free_one_is_deleted(server):
    pid = new_project(server, "delete assets")
    folder = Path(server.proc.args[4]) / "assets"
    tall = TETRAHEDRON.replace(b"v 0 0 1", b"v 0 0 3")   # a file no other test uploads
    with server.http() as http:
        tet = http.post(f"/api/projects/{pid}/assets?name=tet.obj", content=tall).json()["asset"]
        other = new_project(server, "shares it")
        assert http.post(f"/api/projects/{other}/assets?name=t.obj", content=tall).status_code == 201

    async def use(on: bool):
        async with client(server, pid) as doc:
            nodes = doc.get("nodes", type=Map)
            if on:
                nodes["pyramid"] = mesh_node({"type": "mesh_asset", "asset": tet})
            else:
                del nodes["pyramid"]
            await asyncio.sleep(0.3)
    asyncio.run(use(True))
    with server.http() as http:
        r = http.delete(f"/api/projects/{pid}/assets/{tet}")
        assert r.status_code == 409 and "'pyramid'" in r.json()["error"]
        asyncio.run(use(False))
        r = http.delete(f"/api/projects/{pid}/assets/{tet}")
        assert r.status_code == 200 and r.json() == {"deleted": tet, "file_removed": False}
        assert http.get(f"/api/projects/{pid}/assets").json() == []
        assert (folder / f"{tet}.obj").is_file()              # the other project still has it
        assert http.delete(f"/api/projects/{pid}/assets/{tet}").status_code == 404
        r = http.delete(f"/api/projects/{other}/assets/{tet}")
        assert r.status_code == 200 and r.json()["file_removed"] is True
        assert not (folder / f"{tet}.obj").exists() and not (folder / f"{tet}.json").exists()
        assert http.delete(f"/api/projects/{pid}/assets/not-a-hash").status_code == 400
