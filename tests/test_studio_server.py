"""The studio server, end to end: a real `kinegraph studio` process on loopback, real
Yjs clients (pycrdt's Provider over a WebSocket), real HTTP."""

import asyncio
import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import websockets
from pycrdt import Doc, Map, Provider
from studio_proc import RecordingChannel, Studio, studio
from websockets.asyncio.client import connect

ROOT = Path(__file__).parent.parent


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with studio(tmp_path_factory.mktemp("studio")) as s:
        yield s


@contextlib.asynccontextmanager
async def client(server, pid, **kwargs):
    """A synced Yjs client of project ``pid``: yields its Doc."""
    path = f"/yjs/{pid}"
    async with connect(f"ws://127.0.0.1:{server.port}{path}", **kwargs) as ws:
        doc = Doc()
        async with Provider(doc, RecordingChannel(ws, path)) as provider:
            await asyncio.wait_for(provider.synced.wait(), 20)
            yield doc


async def until(condition, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        await asyncio.sleep(0.05)
    raise AssertionError("condition not met in time")


def new_project(server, name="p", template=None) -> str:
    with server.http() as http:
        r = http.post("/api/projects", json={"name": name, "template": template})
        assert r.status_code == 201, r.text
        return r.json()["id"]


def mesh_node(recipe):
    return Map({"name": "box", "kind": "mesh", "parent": None, "recipe": recipe,
                "translation": [0.0, 0.0, 0.0]})


def status(doc, key):
    return doc.get("status", type=Map).to_py().get(key)


def glb_json(data: bytes) -> dict:
    length = int.from_bytes(data[12:16], "little")
    return json.loads(data[20:20 + length])


def test_two_clients_converge_and_an_edit_rebuilds_the_scene(server):
    pid = new_project(server)

    async def main():
        async with client(server, pid) as a, client(server, pid) as b:
            first = await until(lambda: status(b, "scene_version"))
            a.get("nodes", type=Map)["box1"] = mesh_node({"type": "cuboid", "size": [1, 2, 3]})
            await until(lambda: "box1" in b.get("nodes", type=Map).to_py())
            # concurrent edits of two fields of one node merge
            a.get("nodes", type=Map)["box1"]["translation"] = [5.0, 0.0, 0.0]
            b.get("nodes", type=Map)["box1"]["name"] = "renamed"
            for doc in (a, b):
                await until(lambda d=doc: d.get("nodes", type=Map).to_py()["box1"].get("name")
                            == "renamed" and d.get("nodes", type=Map).to_py()["box1"]
                            ["translation"] == [5.0, 0.0, 0.0])
            second = await until(lambda: (v := status(b, "scene_version")) != first and v)
            with server.http() as http:
                r = http.get(f"/api/projects/{pid}/scene.glb")
            assert r.status_code == 200 and r.content[:4] == b"glTF"
            names = [n.get("name") for n in glb_json(r.content)["nodes"]]
            assert "box1" in names
            # a bad recipe: an error for that node in the status, seen by the other client
            a.get("nodes", type=Map)["box1"]["recipe"] = {"type": "sphere", "radius": -2}
            errors = await until(lambda: (status(b, "errors") or {}).get("box1"))
            assert "radius" in errors
            assert status(b, "scene_version") != second
    asyncio.run(main())


def test_documents_survive_a_restart_and_round_trip_as_kgproj(tmp_path):
    with studio(tmp_path) as s:
        pid = new_project(s, "keep", "vase")

        async def edit():
            async with client(s, pid) as a:
                a.get("nodes", type=Map)["extra"] = mesh_node({"type": "torus"})
                await until(lambda: (status(a, "errors") is not None
                                     and "extra" in json.dumps(glb_nodes(s, pid))))
        asyncio.run(edit())
        assert s.stop() == 0
        assert "stopped" in s.output()
    with studio(tmp_path) as s:
        with s.http() as http:
            listed = http.get("/api/projects").json()
            assert [p["name"] for p in listed] == ["keep"]
            kgproj = http.get(f"/api/projects/{pid}/project.kgproj")
        doc = json.loads(kgproj.text)
        assert {"extra", "vase", "ground"} <= set(doc["nodes"])

        async def read():
            async with client(s, pid) as b:
                assert "extra" in b.get("nodes", type=Map).to_py()
        asyncio.run(read())
        with s.http() as http:
            r = http.post("/api/projects/import?name=again", content=kgproj.content)
            assert r.status_code == 201
            again = r.json()["id"]
            assert "extra" in json.dumps(glb_nodes(s, again))


def glb_nodes(server, pid):
    with server.http() as http:
        r = http.get(f"/api/projects/{pid}/scene.glb")
    return [n.get("name") for n in glb_json(r.content)["nodes"]] if r.status_code == 200 else []


def test_rename_duplicate_delete(server, tmp_path):
    pid = new_project(server, "first", "vase")
    with server.http() as http:
        r = http.patch(f"/api/projects/{pid}", json={"name": "second"})
        assert r.status_code == 200 and r.json()["name"] == "second"
        dup = http.post(f"/api/projects/{pid}/duplicate", json={})
        assert dup.status_code == 201
        dup_id = dup.json()["id"]
        names = {p["id"]: p["name"] for p in http.get("/api/projects").json()}
        assert names[pid] == "second" and names[dup_id] == "second copy"
        assert "vase" in glb_nodes(server, dup_id)
        doc = json.loads(http.get(f"/api/projects/{dup_id}/project.kgproj").text)
        assert doc["meta"]["name"] == "second copy"
        assert http.delete(f"/api/projects/{pid}").status_code == 200
        assert pid not in {p["id"] for p in http.get("/api/projects").json()}
        assert http.get(f"/api/projects/{pid}").status_code == 404
    trash = Path(server.proc.args[4]) / "trash"
    assert any(f.name.startswith(pid) for f in trash.iterdir())


@pytest.mark.parametrize("method, url, body, status_code, field", [
    ("POST", "/api/projects", b"{not json", 400, "not JSON"),
    ("POST", "/api/projects", b"[1, 2]", 400, "JSON object"),
    ("POST", "/api/projects", b'{"name": "x", "template": "teapot"}', 400, "template"),
    ("POST", "/api/projects", b'{"name": ""}', 400, "name"),
    ("GET", "/api/projects/no_such/scene.glb", b"", 404, "no such project"),
    ("GET", "/api/projects/bad%20id!/scene.glb", b"", 400, "project id"),
    ("POST", "/api/projects/import", b'{"meta": {"schema_version": 7}}', 400, "newer"),
    ("POST", "/api/projects/import", b"\x00\xff", 400, "not a JSON project"),
    ("GET", "/api/no/such/route", b"", 404, "no such route"),
    ("PUT", "/api/projects", b"{}", 405, "method PUT not allowed"),
])
def test_bad_requests_get_one_line_errors(server, method, url, body, status_code, field):
    with server.http() as http:
        r = http.request(method, url, content=body)
    assert r.status_code == status_code
    message = r.json()["error"]
    assert field in message and "\n" not in message


def test_path_traversal_is_not_a_project(server):
    with server.http() as http:
        for url in ("/api/projects/..%2F..%2Fetc/scene.glb", "/api/projects/%2e%2e/project.kgproj"):
            assert http.get(url).status_code in (400, 404)


def test_foreign_origins_are_refused(server):
    pid = new_project(server)

    async def main():
        with pytest.raises(websockets.InvalidStatus):
            async with client(server, pid, origin="http://evil.example"):
                pass
        async with client(server, pid, origin=f"http://127.0.0.1:{server.port}") as doc:
            assert doc.get("meta", type=Map).to_py()["name"] == "p"
    asyncio.run(main())
    with server.http() as http:
        r = http.post("/api/projects", json={"name": "x"}, headers={"Origin": "http://evil.example"})
    assert r.status_code == 403


def test_garbage_on_a_websocket_leaves_the_server_and_other_rooms_alive(server):
    good, bad = new_project(server, "good"), new_project(server, "bad")

    async def main():
        async with client(server, good) as a, client(server, good) as b:
            for junk in (b"", b"\xff\xfe", b"\x00\x02" + os.urandom(300),
                         b"\x00\x00\xff\xff\xff\xff\xff", b"\x01" + os.urandom(50), os.urandom(2000)):
                with contextlib.suppress(websockets.ConnectionClosed):
                    async with connect(f"ws://127.0.0.1:{server.port}/yjs/{bad}") as ws:
                        await ws.send(junk)
                        await ws.send("text is not Yjs")
                        await asyncio.sleep(0.05)
            with contextlib.suppress(websockets.ConnectionClosed):  # over the size limit
                async with connect(f"ws://127.0.0.1:{server.port}/yjs/{bad}",
                                   max_size=None) as ws:
                    await ws.send(b"\x00\x02" + bytes(9 * 1024 * 1024))
                    await asyncio.wait_for(ws.wait_closed(), 20)
            a.get("nodes", type=Map)["after"] = mesh_node({"type": "cone"})
            await until(lambda: "after" in b.get("nodes", type=Map).to_py())
        async with client(server, bad) as c:  # the room that got the garbage still works
            c.get("nodes", type=Map)["ok"] = mesh_node({"type": "disc"})
            await until(lambda: "ok" in json.dumps(glb_nodes(server, bad)))
    asyncio.run(main())
    assert server.proc.poll() is None


def test_a_token_is_required_when_given(tmp_path):
    with studio(tmp_path, "--token", "s3cret") as s:
        with s.http() as http:
            assert http.get("/api/projects").status_code == 401
            assert http.get("/api/projects", headers={"Authorization": "Bearer nope"}).status_code == 401
            assert http.get("/api/projects", headers={"Authorization": "Bearer s3cret"}).status_code == 200
            page = http.get("/?token=s3cret")
            assert page.status_code == 200 and "HttpOnly" in page.headers["set-cookie"]
            assert http.get("/api/projects").status_code == 200  # the cookie now carries it
        with s.http(headers={"X-Kinegraph-Token": "s3cret"}) as http:
            pid = http.post("/api/projects", json={"name": "t"}).json()["id"]

        async def main():
            with pytest.raises(websockets.InvalidStatus):
                async with client(s, pid):
                    pass
            async with client(s, pid, additional_headers={"Authorization": "Bearer s3cret"}) as d:
                assert d.get("meta", type=Map).to_py()["name"] == "t"
        asyncio.run(main())


def test_off_loopback_without_a_token_is_refused(tmp_path):
    r = subprocess.run([sys.executable, "-m", "kinegraph", "studio", str(tmp_path), "--host",
                        "0.0.0.0"], check=False, env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "--token" in r.stderr


def test_a_busy_port_is_a_one_line_error(server, tmp_path):
    r = subprocess.run([sys.executable, "-m", "kinegraph", "studio", str(tmp_path), "--port",
                        str(server.port)], check=False, env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--port" in r.stderr


def test_sigint_with_a_client_connected_stops_cleanly_and_keeps_the_last_edit(tmp_path):
    s = Studio(tmp_path)
    try:
        pid = new_project(s, "x")

        async def main():
            async with client(s, pid) as doc:
                doc.get("nodes", type=Map)["last"] = mesh_node({"type": "cuboid"})
                await asyncio.sleep(0.3)  # the update reaches the server, not the build
                s.proc.send_signal(signal.SIGINT)
                return await asyncio.to_thread(s.proc.wait, 20)
        with contextlib.suppress(websockets.ConnectionClosed):
            assert asyncio.run(main()) == 0
        assert s.proc.returncode == 0
    finally:
        s.stop()
    with studio(tmp_path) as again:
        with again.http() as http:
            doc = json.loads(http.get(f"/api/projects/{pid}/project.kgproj").text)
        assert "last" in doc["nodes"]


def test_deleting_a_project_disconnects_its_clients(server):
    pid = new_project(server, "doomed")

    async def main():
        async with connect(f"ws://127.0.0.1:{server.port}/yjs/{pid}") as ws:
            await asyncio.wait_for(ws.recv(), 20)  # the server's sync step 1
            with server.http() as http:
                assert (await asyncio.to_thread(http.delete, f"/api/projects/{pid}")).status_code == 200
            await asyncio.wait_for(ws.wait_closed(), 20)
        with pytest.raises(websockets.InvalidStatus):  # no such project any more
            async with connect(f"ws://127.0.0.1:{server.port}/yjs/{pid}"):
                pass
    asyncio.run(main())
