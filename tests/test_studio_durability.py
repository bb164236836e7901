"""Durability of the studio's documents: an update is committed to SQLite before any
client hears of it, so a server killed with SIGKILL loses nothing a client has seen;
clients that outlive a server restart reconnect, merge, and lose nothing either."""

import asyncio
import contextlib

import anyio
import pytest
from pycrdt import Doc, Map, create_sync_message, create_update_message, handle_sync_message
from studio_proc import (
    Studio,
    client,
    doc_of_received,
    new_project,
    node_ids,
    stored_document,
    until,
)

from kinegraph.studio.relay import CommitFirstRoom

CLIENTS = 5


class _GateStore:
    """A stand-in YStore whose writes wait for ``gate``: what the room relays meanwhile
    was relayed before its commit."""

    def __init__(self):
        self.started = anyio.Event()
        self.started.set()
        self.start_lock = anyio.Lock()
        self.gate = anyio.Event()
        self.writes = []

    async def write(self, data):
        self.writes.append(data)
        await self.gate.wait()


class _Pipe:
    """An in-memory client channel: ``inbox`` feeds the room, ``sent`` is what it got."""

    def __init__(self, name):
        self.path = name
        self.to_room, self.inbox = anyio.create_memory_object_stream(100)
        self.sent = []

    def __aiter__(self):
        return self

    async def __anext__(self):
        try:
            return await self.inbox.receive()
        except anyio.EndOfStream:
            raise StopAsyncIteration from None

    async def send(self, message):
        self.sent.append(bytes(message))


def test_a_room_relays_an_update_only_after_its_store_committed_it():
    async def main():
        store = _GateStore()
        room = CommitFirstRoom(store, "gate")
        room.ready = True
        a, b = _Pipe("a"), _Pipe("b")
        async with room, anyio.create_task_group() as tg:
            await room.ydoc_observed.wait()
            tg.start_soon(room.serve, a)
            tg.start_soon(room.serve, b)
            await _wait(lambda: a.sent and b.sent)     # each got the server's sync step 1
            edit = Doc()
            edit["nodes"] = nodes = Map()
            nodes["n1"] = Map({"kind": "group"})
            await a.to_room.send(create_update_message(edit.get_update()))
            await _wait(lambda: store.writes)
            # b asks for the whole state meanwhile: the reply waits for the commit too
            await b.to_room.send(create_sync_message(Doc()))
            await anyio.sleep(0.2)
            assert len(b.sent) == 1 and len(a.sent) == 1, "relayed before the commit"
            store.gate.set()
            await _wait(lambda: len(b.sent) >= 3 and len(a.sent) >= 2)
            replica = Doc()
            for message in b.sent[1:]:
                handle_sync_message(message[1:], replica)
            assert set(replica.get("nodes", type=Map).to_py()) == {"n1"}
            assert room.committed == room.applied == 1
            await a.to_room.aclose()
            await b.to_room.aclose()
    anyio.run(main)


async def _wait(condition, timeout=10.0):
    with anyio.fail_after(timeout):
        while not condition():
            await anyio.sleep(0.01)


async def _stream(doc: Doc, who: int, period=0.01):
    """Write a new node every ``period`` seconds and move the previous one, until
    cancelled."""
    nodes = doc.get("nodes", type=Map)
    n = 0
    while True:
        nodes[f"c{who}-{n:05d}"] = Map({"name": f"c{who}-{n}", "kind": "group"})
        if n:
            nodes[f"c{who}-{n - 1:05d}"]["translation"] = [float(n), 0.0, 0.0]
        n += 1
        await asyncio.sleep(period)


def test_sigkill_mid_stream_loses_nothing_any_client_had_received(tmp_path):
    folder = tmp_path / "projects"
    server = Studio(folder)
    channels = []
    try:
        pid = new_project(server, "durable")

        async def one(who, ready):
            with contextlib.suppress(Exception):
                async with client(server, pid) as (doc, channel):
                    channels.append(channel)
                    ready.release()
                    await _stream(doc, who)   # writes on after the kill, until cancelled

        async def main():
            ready = asyncio.Semaphore(0)
            tasks = [asyncio.create_task(one(i, ready)) for i in range(CLIENTS)]
            for _ in range(CLIENTS):
                await asyncio.wait_for(ready.acquire(), 60)
            await asyncio.sleep(1.5)           # mid-stream: every client is still writing
            server.kill()
            for task in tasks:                 # the clients die with it
                task.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)

        asyncio.run(main())
    finally:
        server.kill()
    seen = [doc_of_received(c.received) for c in channels]
    heard = set().union(*(node_ids(d) for d in seen))
    assert len(channels) == CLIENTS
    # the stream was really under way: clients had heard of each other's edits
    assert len(heard) > 30 and len({n.split("-")[0] for n in heard}) == CLIENTS
    with contextlib.closing(_Restarted(folder)) as again:
        stored = stored_document(again.server, pid)["nodes"]
    assert heard <= set(stored), f"lost {len(heard - set(stored))} relayed nodes"
    for replica in seen:   # every field a client had received is stored as received
        for nid, node in replica.get("nodes", type=Map).to_py().items():
            assert {k: stored[nid].get(k) for k in node} == node


class _Restarted:
    def __init__(self, folder, **kwargs):
        self.server = Studio(folder, **kwargs)

    def close(self):
        self.server.stop()


def test_live_clients_reconnect_after_a_restart_and_nothing_is_lost(tmp_path):
    folder = tmp_path / "projects"
    server = Studio(folder)
    port = server.port
    docs = [Doc() for _ in range(CLIENTS)]
    written = [0] * CLIENTS
    try:
        pid = new_project(server, "reconnect")

        async def session(who):
            """Connect and stream a node every 10 ms until the connection ends."""
            with contextlib.suppress(Exception):
                async with client(server, pid, docs[who]) as (doc, channel):
                    nodes = doc.get("nodes", type=Map)
                    while channel.ws.state.name == "OPEN":
                        n = written[who]
                        nodes[f"c{who}-{n:05d}"] = Map({"name": f"c{who}-{n}", "kind": "group"})
                        written[who] = n + 1
                        await asyncio.sleep(0.01)

        async def main():
            nonlocal server
            tasks = [asyncio.create_task(session(i)) for i in range(CLIENTS)]
            await until(lambda: all(written), 60)
            await asyncio.sleep(1.0)
            server.kill()                     # the clients live on and keep editing offline
            await asyncio.wait_for(asyncio.gather(*tasks), 30)
            for who, doc in enumerate(docs):
                nodes = doc.get("nodes", type=Map)
                for _ in range(5):
                    n = written[who]
                    nodes[f"c{who}-{n:05d}"] = Map({"name": "offline", "kind": "group"})
                    written[who] = n + 1
            server = Studio(folder, port=port)   # the same address: the clients reconnect
            expected = {f"c{w}-{n:05d}" for w in range(CLIENTS) for n in range(written[w])}
            async with contextlib.AsyncExitStack() as stack:
                for doc in docs:
                    await stack.enter_async_context(client(server, pid, doc))
                await until(lambda: all(node_ids(d) == expected for d in docs), 60)

            return expected

        expected = asyncio.run(main())
        assert len(expected) > 5 * CLIENTS + 30
        server.stop()
        with contextlib.closing(_Restarted(folder)) as again:
            assert set(stored_document(again.server, pid)["nodes"]) == expected
    finally:
        server.kill()


if __name__ == "__main__":   # pragma: no cover
    pytest.main([__file__, "-q"])
