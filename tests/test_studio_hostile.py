"""Hostile input against a real `kinegraph studio`: 2,000 malformed or hostile inputs,
generated from a fixed seed (garbage and truncated Yjs messages, messages over the
limit, unknown rooms, schema-violating documents written by a real Yjs client, hostile
recipe fields, bad HTTP requests). Each is answered with a 4xx error or dropped with a
line in the server's log; the server stays up (a health check after each batch), and a
control project is unchanged at the end. Then the limits and origins: foreign Origins,
the token and its cookie, and the message and upload limits, at and beyond each."""

import asyncio
import json
import random
from pathlib import Path

import httpx
import pytest
import websockets
from pycrdt import Array, Doc, Map, Text, create_awareness_message, create_update_message
from studio_proc import client, new_project, stored_document, studio, until
from websockets.asyncio.client import connect

from kinegraph.studio.app import MAX_JSON_BODY, MAX_MESSAGE, MAX_UPLOAD

SEED = 20261215
TOTAL = 2000


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with studio(tmp_path_factory.mktemp("hostile") / "projects") as s:
        yield s


def _healthy(server):
    assert server.alive(), server.output()[-2000:]
    with server.http() as http:
        assert http.get("/api/projects").status_code == 200


def _update_message(rng) -> bytes:
    doc = Doc()
    doc["nodes"] = nodes = Map()
    nodes[f"n{rng.randrange(10**6)}"] = Map({"kind": "group", "name": "x" * rng.randrange(40)})
    return create_update_message(doc.get_update())


def _garbage(rng, n):
    """``n`` WebSocket binary messages that no Yjs peer would send: (message, sure to
    be dropped). Mutated messages may happen to decode, so they go to a scratch room."""
    out = []
    for i in range(n):
        kind = i % 6
        if kind == 0:     # random bytes with a type byte that is neither sync nor awareness
            out.append((bytes([rng.randrange(2, 256)]) + rng.randbytes(rng.randrange(0, 64)), True))
        elif kind == 1:   # a lone byte, or nothing at all
            out.append((bytes([rng.randrange(0, 2)]) if i % 12 == 1 else b"\x00", True))
        elif kind == 2:   # a real update message cut short
            message = _update_message(rng)
            out.append((message[:rng.randrange(2, len(message) - 1)], True))
        elif kind == 3:   # a sync message of an unknown sync type, or a garbage state vector
            out.append((bytes([0, rng.choice([0, 3, 7, 200])]) + rng.randbytes(rng.randrange(1, 40)),
                        False))
        elif kind == 4:   # an awareness message that does not decode
            out.append((create_awareness_message(rng.randbytes(rng.randrange(1, 30)))[:-1], True))
        else:             # a real update with one byte changed
            message = bytearray(_update_message(rng))
            message[rng.randrange(2, len(message))] = rng.randrange(256)
            out.append((bytes(message), False))
    return out


async def _raw(server, path, **kwargs):
    return await connect(f"ws://127.0.0.1:{server.port}{path}", max_size=None, **kwargs)


async def _refused(server, path, **kwargs) -> bool:
    """True when the server refuses the WebSocket (before or right after the upgrade)."""
    try:
        ws = await _raw(server, path, **kwargs)
    except (websockets.InvalidStatus, websockets.InvalidHandshake):
        return True
    try:
        await asyncio.wait_for(ws.recv(), 20)   # an accepted client gets sync step 1
    except websockets.ConnectionClosed:
        return True
    finally:
        await ws.close()
    return False


async def _closed_after(ws, message, timeout=20) -> int | None:
    """Send ``message``; the close code if the server then closes the connection."""
    await ws.send(message)
    try:
        while True:
            await asyncio.wait_for(ws.recv(), timeout)
    except websockets.ConnectionClosed as exc:
        return exc.rcvd.code if exc.rcvd else 1006
    except TimeoutError:
        return None


def _hostile_nodes(rng, n):
    """``n`` node (and track, path, segment) edits that break the schema or carry
    hostile fields: (top-level key, item id, item) for a real Yjs client to write."""
    bad_values = ["abc", None, [], [1, 2], {"x": 1}, [float("nan")] * 3, [1e300] * 3, True,
                  "__import__('os').system('touch PWNED')", -1, 10**18]
    out = []
    for i in range(n):
        kind = i % 10
        nid = f"h{i}"
        if kind == 0:     # wrong types in the transform fields
            out.append(("nodes", nid, {"kind": "group", "translation": rng.choice(bad_values),
                                       "rotation": rng.choice(bad_values),
                                       "scale": rng.choice(bad_values)}))
        elif kind == 1:   # cycles through parents
            out.append(("nodes", nid, {"kind": "group", "parent": f"h{i + 10}"}))
            out.append(("nodes", f"h{i + 10}", {"kind": "group", "parent": nid}))
        elif kind == 2:   # instances of nothing, or of themselves
            out.append(("nodes", nid, {"kind": "instance",
                                       "instance_of": rng.choice([nid, "missing", None, 7])}))
        elif kind == 3:   # absurd sizes
            recipe = rng.choice([{"type": "grid", "nx": 10**9, "ny": 10**9},
                                 {"type": "sphere", "segments": 10**12, "rings": -5},
                                 {"type": "revolve", "profile": [[1, 0]] * 5000},
                                 {"type": "torus", "segments": float("inf")},
                                 {"type": "cuboid", "size": [0, -1, "big"]}])
            out.append(("nodes", nid, {"kind": "mesh", "recipe": recipe}))
        elif kind == 4:   # code where data belongs, and paths in names
            recipe = rng.choice([{"type": "plasm", "source": "__import__('os').system('touch PWNED')"},
                                 {"type": "mesh_asset", "asset": "../../../etc/passwd"},
                                 {"type": "conjugate", "problem": {"profile": "exec('1')"}},
                                 {"type": "../../x"}, {"type": None}, "cuboid"])
            out.append(("nodes", nid, {"kind": "mesh", "name": "../../etc/passwd", "recipe": recipe}))
        elif kind == 5:   # tracks without targets, with bad keys
            out.append(("tracks", f"t{i}", {"target": rng.choice(["missing", None, 3]),
                                            "property": rng.choice(["translation", "eval", None]),
                                            "keys": rng.choice([[], "x", [{"time": -1}],
                                                                [{"time": 1, "value": "a"}] * 3])}))
        elif kind == 6:   # paths with too few points or bad degrees
            out.append(("paths", f"p{i}", {"target": "missing", "control_points": [[0, 0, 0]],
                                           "degree": rng.choice([0, 99, "3"])}))
        elif kind == 7:   # unknown kinds and fields
            out.append(("nodes", nid, {"kind": rng.choice(["bomb", None, 5, "../x"]),
                                       "__proto__": {"polluted": True}, "material": "red"}))
        elif kind == 8:   # a storyboard with a cycle
            out.append(("storyboard", "segments", {f"s{i}": {"from": "a", "to": "b", "duration": 1},
                                                   f"s{i}b": {"from": "b", "to": "a", "duration": 1}}))
        else:             # meta out of range
            out.append(("meta", rng.choice(["fps", "duration", "width", "schema_version"]),
                        rng.choice([0, -1, 1e12, "x", None, 99])))
    return out[:n]


def _bad_requests(rng, n, control):
    """``n`` HTTP requests that must be answered with a 4xx JSON error."""
    bodies = [b"{", b"[]", b"null", b"\xff\xfe", b'{"name": 5}', b'{"name": ""}',
              b'{"name": "x", "template": "../../etc"}', b'{"name": ["x"]}', b'"str"',
              b'{"name": "\\u0000"}', b'{"name": "' + b"n" * 300 + b'"}', b'{"template": 3}']
    paths = ["../../etc/passwd", "%2e%2e%2f%2e%2e", "x" * 65, "no_such_project", "a.b", "%00"]
    out = []
    for i in range(n):
        kind = i % 6
        if kind == 0:
            out.append(("POST", "/api/projects", rng.choice(bodies)))
        elif kind == 1:
            out.append(("PATCH", f"/api/projects/{control}", rng.choice(bodies[:5] + [b"{}"])))
        elif kind == 2:
            out.append((rng.choice(["GET", "DELETE", "PATCH"]), f"/api/projects/{rng.choice(paths)}",
                        b"{}"))
        elif kind == 3:
            out.append(("GET", f"/api/projects/{rng.choice(paths)}/scene.glb", b""))
        elif kind == 4:
            out.append(("POST", "/api/projects/import?name=x",
                        rng.choice([b"", b"{", b'{"meta": {"schema_version": 99}}', b"[1]",
                                    rng.randbytes(200)])))
        else:
            out.append(("POST", f"/api/projects/{rng.choice(paths)}/duplicate", rng.choice(bodies)))
    return out


def test_two_thousand_hostile_inputs_leave_the_server_up_and_other_projects_unchanged(server):
    rng = random.Random(SEED)
    control = new_project(server, "control", "vase")
    victim = new_project(server, "victim")
    scratch = new_project(server, "scratch")
    with server.http() as http:
        assert http.get(f"/api/projects/{control}/scene.glb").status_code == 200
        control_scene = http.get(f"/api/projects/{control}/scene.glb").content
    control_doc = stored_document(server, control)
    counts = {}

    async def websocket_batches():
        async with client(server, victim) as (vdoc, _):
            vdoc.get("nodes", type=Map)["keep"] = Map({"kind": "group", "name": "keep"})
            await until(lambda: "keep" in stored_document(server, victim)["nodes"])
        before = stored_document(server, victim)
        # garbage on one connection per room: each message is dropped, the connection lives
        garbage = _garbage(rng, 1200)
        sure = [m for m, s in garbage if s]
        ws = await _raw(server, f"/yjs/{victim}")
        for message in sure:
            await ws.send(message)
        await ws.send(_update_message(random.Random(1)))   # still served after all that
        await until(lambda: len(stored_document(server, victim)["nodes"]) == 2)
        await ws.close()
        ws = await _raw(server, f"/yjs/{scratch}")
        for message in (m for m, s in garbage if not s):
            await ws.send(message)
        await ws.close()
        counts["garbage"] = len(garbage)
        _healthy(server)
        after = stored_document(server, victim)
        assert {k: v for k, v in after["nodes"].items() if k in before["nodes"]} == before["nodes"]
        # text frames and frames over the limit: the connection is closed (1003, 1009)
        for i in range(10):
            ws = await _raw(server, f"/yjs/{victim}")
            code = await _closed_after(ws, "text frame" if i < 8 else b"\x00\x02" + bytes(MAX_MESSAGE))
            assert code in (1003, 1009), code
        counts["closed"] = 10
        # unknown rooms and hostile room names are refused
        rooms = ["nope", "..", "%2e%2e", "a" * 65, "x%00", "nope/../" + control, "CON", "-"]
        for i in range(40):
            assert await _refused(server, f"/yjs/{rooms[i % len(rooms)]}{'' if i < 8 else i}")
        counts["rooms"] = 40
        _healthy(server)
        # schema-violating and hostile documents, written by a real Yjs client: the build
        # reports them in status.errors and the server goes on
        edits = _hostile_nodes(rng, 250)
        async with client(server, victim) as (vdoc, _):
            version = vdoc.get("status", type=Map).to_py().get("scene_version")
            for top, key, value in edits:
                with vdoc.transaction():
                    target = vdoc.get(top, type=Map)
                    if isinstance(value, dict) and top != "meta":
                        target[key] = Map({k: v for k, v in value.items()})
                    else:
                        target[key] = value
            # roots of the wrong Yjs type as well, from a peer that never synced
            wrong = Doc()
            wrong.get("increments", type=Array).append("boom")
            wrong.get("paths", type=Text).insert(0, "boom")
            async with await _raw(server, f"/yjs/{victim}") as raw:
                await raw.send(create_update_message(wrong.get_update()))

            def reported():
                status = vdoc.get("status", type=Map).to_py()
                return status.get("scene_version") != version and len(status.get("errors") or {}) > 20

            await until(reported, 60)
        counts["documents"] = len(edits) + 2
        _healthy(server)
        return sure

    sure = asyncio.run(websocket_batches())
    with server.http() as http:
        requests = _bad_requests(rng, TOTAL - sum(counts.values()), control)
        for method, path, body in requests:
            r = http.request(method, path, content=body,
                             headers={"content-type": "application/json"})
            assert 400 <= r.status_code < 500, (method, path, body, r.status_code, r.text)
            if r.headers["content-type"].startswith("application/json"):
                assert isinstance(r.json().get("error"), str) and "\n" not in r.json()["error"]
            else:   # a path no route matches: Starlette's own 404
                assert r.status_code in (404, 405), (method, path, r.text)
        counts["http"] = len(requests)
        _healthy(server)
        assert sum(counts.values()) == TOTAL
        # the control project is unchanged, and nothing escaped the projects folder
        assert stored_document(server, control) == control_doc
        assert http.get(f"/api/projects/{control}/scene.glb").content == control_scene
        names = {p["name"] for p in http.get("/api/projects").json()}
        assert {"control", "victim", "scratch"} <= names
    log = server.output()
    assert log.count("dropped a") >= len(sure), "a malformed message went unlogged"
    assert "Traceback" not in log, log[-3000:]
    # no hostile field ran as code (the server's working folder is this process's)
    assert not list(server.folder.parent.rglob("PWNED")) and not (Path.cwd() / "PWNED").exists()
    assert not (server.folder / "etc").exists()


def _get(server, path, **kwargs):
    with server.http() as http:
        return http.get(path, **kwargs)


def test_foreign_origins_are_refused(server):
    pid = new_project(server, "origins")

    async def main():
        assert await _refused(server, f"/yjs/{pid}", origin="http://evil.example")
        assert not await _refused(server, f"/yjs/{pid}", origin=f"http://127.0.0.1:{server.port}")
        assert not await _refused(server, f"/yjs/{pid}")   # no Origin: not a browser
    asyncio.run(main())
    with server.http() as http:
        r = http.post("/api/projects", json={"name": "x"}, headers={"origin": "http://evil.example"})
        assert r.status_code == 403 and "origin" in r.json()["error"]


def test_json_and_upload_limits_hold_at_and_beyond_the_limit(server):
    with server.http() as http:
        def padded(size, doc):
            text = json.dumps(doc)
            return text.encode() + b" " * (size - len(text))

        at = padded(MAX_JSON_BODY, {"name": "at the limit"})
        assert http.post("/api/projects", content=at).status_code == 201
        r = http.post("/api/projects", content=at + b" ")
        assert r.status_code == 413 and str(MAX_JSON_BODY) in r.json()["error"]
        doc = {"meta": {"schema_version": 1, "name": "big"}, "nodes": {}}
        at = padded(MAX_UPLOAD, doc)
        assert http.post("/api/projects/import", content=at).status_code == 201
        r = http.post("/api/projects/import", content=at + b" ")
        assert r.status_code == 413 and str(MAX_UPLOAD) in r.json()["error"]


def test_a_message_at_the_limit_is_taken_and_one_byte_more_closes_the_connection(server):
    pid = new_project(server, "limits")

    def message_of(size):
        """An update message of exactly ``size`` bytes: one node with a long name."""
        pad = size - 200
        for _ in range(20):
            doc = Doc()
            doc["nodes"] = nodes = Map()
            nodes["big"] = Map({"kind": "group", "name": "n" * pad})
            message = create_update_message(doc.get_update())
            if len(message) == size:
                return message
            pad += size - len(message)
        raise AssertionError("could not size the message")

    async def main():
        ws = await _raw(server, f"/yjs/{pid}")
        assert await _closed_after(ws, message_of(MAX_MESSAGE + 1)) == 1009
        assert "big" not in stored_document(server, pid)["nodes"]
        ws = await _raw(server, f"/yjs/{pid}")
        await ws.send(message_of(MAX_MESSAGE))
        await until(lambda: "big" in stored_document(server, pid)["nodes"], 60)
        await ws.close()
    asyncio.run(main())
    _healthy(server)


def test_with_a_token_every_request_needs_it_and_the_cookie_flow_works(tmp_path):
    with studio(tmp_path / "projects", "--token", "s3cret-token") as s:
        assert _get(s, "/api/projects").status_code == 401
        assert _get(s, "/api/projects", headers={"authorization": "Bearer wrong"}).status_code == 401
        assert _get(s, "/api/projects", headers={"authorization": "Bearer s3cret-toke"}).status_code == 401
        assert _get(s, "/api/projects", headers={"x-kinegraph-token": "s3cret-token"}).status_code == 200
        good = {"authorization": "Bearer s3cret-token"}
        pid = new_project(s, "secret", headers=good)
        with s.http() as http:
            page = http.get("/?token=s3cret-token")
            assert page.status_code == 200
            cookie = page.headers["set-cookie"]
            assert "HttpOnly" in cookie and "kinegraph_token=s3cret-token" in cookie
            assert http.get("/api/projects").status_code == 200   # the cookie alone now
        with httpx.Client(base_url=s.base, cookies={"kinegraph_token": "wrong"}) as http:
            assert http.get("/api/projects").status_code == 401

        async def main():
            assert await _refused(s, f"/yjs/{pid}")
            assert await _refused(s, f"/yjs/{pid}?token=wrong")
            assert await _refused(s, f"/yjs/{pid}", additional_headers={"cookie": "kinegraph_token=no"})
            assert not await _refused(s, f"/yjs/{pid}", additional_headers={
                "cookie": "kinegraph_token=s3cret-token"})
            assert not await _refused(s, f"/yjs/{pid}?token=s3cret-token")
        asyncio.run(main())
        assert s.alive()
