"""The browser's Yjs stack talks to the studio: Node runs yjs + y-websocket's
WebsocketProvider (tools/node/yclient.mjs) against a real `kinegraph studio`, next to
a Python client (pycrdt's Provider). Each reads the node the other wrote, the Python
client receives the Node client's awareness state, and the edit is stored."""

import asyncio
import json
import shutil

from pycrdt import Awareness, Doc, Map, YMessageType, read_message
from studio_proc import ROOT, client, new_project, stored_document, studio, until

YCLIENT = ROOT / "tools" / "node" / "yclient.mjs"


def _node() -> str:
    node = shutil.which("node")
    assert node, "the tool 'node' is not installed; the studio interop test needs it"
    assert (ROOT / "tools" / "node" / "node_modules" / "y-websocket").is_dir(), \
        "y-websocket is not installed: run `npm ci --prefix tools/node` (or `make node-tools`)"
    return node


def _awareness_states(messages) -> dict:
    awareness = Awareness(Doc())
    for message in messages:
        if message[0] == YMessageType.AWARENESS:
            awareness.apply_awareness_update(read_message(message[1:]), "remote")
    return awareness.states


def test_a_y_websocket_client_and_a_pycrdt_client_share_a_project(tmp_path):
    node = _node()
    with studio(tmp_path / "projects") as server:
        pid = new_project(server, "interop")

        async def main():
            async with client(server, pid) as (doc, channel):
                doc.get("nodes", type=Map)["from-python"] = Map(
                    {"name": "written by pycrdt", "kind": "group", "parent": None,
                     "translation": [4.0, 5.0, 6.0]})
                proc = await asyncio.create_subprocess_exec(
                    node, str(YCLIENT), f"ws://127.0.0.1:{server.port}/yjs", pid, "from-node",
                    "from-python", "30", stdout=asyncio.subprocess.PIPE,
                    stderr=asyncio.subprocess.PIPE)
                try:
                    out, err = await asyncio.wait_for(proc.communicate(), 60)
                finally:
                    if proc.returncode is None:
                        proc.kill()
                        await proc.wait()
                assert proc.returncode == 0, err.decode()
                seen = json.loads(out.decode().strip().splitlines()[-1])
                assert seen["name"] == "written by pycrdt" and seen["translation"] == [4, 5, 6]
                nodes = doc.get("nodes", type=Map)
                await until(lambda: "from-node" in nodes.to_py())
                assert nodes.to_py()["from-node"] == {"name": "written by y-websocket", "kind": "group",
                                                      "parent": None, "translation": [1.0, 2.0, 3.0]}
                states = [s for s in _awareness_states(channel.received).values() if s]
                assert {"user": {"name": "node client", "color": "#e4572e"}, "selection": ["from-node"],
                        "camera": {"position": [4, -6, 3], "target": [0, 0, 0.5], "up": [0, 0, 1],
                                   "fov": 40},
                        "time": 1.25, "following": None} in states

        asyncio.run(main())
        assert stored_document(server, pid)["nodes"]["from-node"]["translation"] == [1, 2, 3]
