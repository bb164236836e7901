"""Rooms in-process: loading, debounced rebuilds, idle close and reopening from SQLite."""

import json

import pytest

anyio = pytest.importorskip("anyio")
pytest.importorskip("pycrdt.store")
from pycrdt import Map  # noqa: E402

from kinegraph.studio.rooms import Rooms  # noqa: E402
from kinegraph.studio.store import ProjectError, ProjectStore  # noqa: E402
from kinegraph.studio.templates import template  # noqa: E402


async def _until(condition, timeout=30.0):
    with anyio.fail_after(timeout):
        while not condition():
            await anyio.sleep(0.02)


def test_a_room_builds_closes_when_idle_and_reopens_from_its_database(tmp_path):
    store = ProjectStore(tmp_path)
    pid = store.create("vase")

    async def main():
        async with anyio.create_task_group() as tg:
            rooms = Rooms(store, idle_close=0.2)
            rooms.attach(tg)
            room = await rooms.get(pid)
            room.write(template("vase"))
            await _until(lambda: "vase" in (room.ydoc.get("nodes", type=Map).to_py() or {})
                         and room.version is not None and "vase" in _scene_nodes(store, pid))
            status = room.ydoc.get("status", type=Map).to_py()
            assert status["errors"] == {} and status["scene_version"] == room.version
            # a status write does not trigger another build
            builds = room.builder.mesh_builds
            version = room.version
            await anyio.sleep(0.3)
            assert room.version == version and room.builder.mesh_builds == builds
            rooms.release(pid)
            await _until(lambda: pid not in rooms.rooms)
            again = await rooms.get(pid)
            assert again is not room
            assert "vase" in again.ydoc.get("nodes", type=Map).to_py()
            await rooms.close_all()
            tg.cancel_scope.cancel()
    anyio.run(main)


def _scene_nodes(store, pid):
    path = store.scene_path(pid)
    if not path.is_file():
        return []
    data = path.read_bytes()
    length = int.from_bytes(data[12:16], "little")
    return [n.get("name") for n in json.loads(data[20:20 + length])["nodes"]]


def test_the_store_validates_ids_and_keeps_deleted_projects(tmp_path):
    store = ProjectStore(tmp_path)
    for bad in ("../x", "a/b", "", "x" * 65, ".hidden", None):
        with pytest.raises(ProjectError, match="project id"):
            store.db_path(bad)
    pid = store.create("one")
    store.rename(pid, "two")
    copy = store.duplicate(pid, "three")
    assert {p["name"] for p in store.list()} == {"two", "three"}
    trashed = store.trash(pid)
    assert trashed.is_file() and trashed.parent == tmp_path / "trash"
    assert [p["id"] for p in store.list()] == [copy]
    with pytest.raises(ProjectError, match="no such project"):
        store.info(pid)


def test_rebuilds_in_a_worker_process_survive_its_crash(tmp_path):
    """Builds run in a worker process; when it dies, the room says so in its status
    and the next edit builds in a fresh worker."""
    import os
    import signal

    store = ProjectStore(tmp_path)
    pid = store.create("vase")

    async def main():
        async with anyio.create_task_group() as tg:
            rooms = Rooms(store, idle_close=None, build_workers=1)
            rooms.attach(tg)
            try:
                room = await rooms.get(pid)
                doc = template("vase")
                room.write(doc)
                await _until(lambda: room.version is not None and "vase" in _scene_nodes(store, pid), 90)
                status = room.ydoc.get("status", type=Map).to_py()
                assert status["errors"] == {} and status["scene_version"] == room.version
                assert room.builder.mesh_builds == 0     # built in the worker, not here
                first = rooms.pool.worker_pids()
                assert first and os.getpid() not in first
                for p in first:
                    os.kill(p, signal.SIGKILL)
                nodes = room.ydoc.get("nodes", type=Map)
                nodes["vase"]["name"] = "crashed"
                await _until(lambda: "export" in (room.ydoc.get("status", type=Map).to_py()
                                                  .get("errors") or {}), 60)
                status = room.ydoc.get("status", type=Map).to_py()
                assert "build worker stopped" in status["errors"]["export"]
                crashed, written = status["scene_version"], store.scene_path(pid).stat().st_mtime_ns
                nodes["vase"]["name"] = "again"
                await _until(lambda: room.ydoc.get("status", type=Map).to_py()["scene_version"] != crashed,
                             90)
                status = room.ydoc.get("status", type=Map).to_py()
                assert status["errors"] == {} and status["scene_version"] == room.version
                assert store.scene_path(pid).stat().st_mtime_ns != written
                assert set(rooms.pool.worker_pids()).isdisjoint(first)
            finally:
                await rooms.close_all()
                tg.cancel_scope.cancel()
    anyio.run(main)


def test_a_room_opened_only_by_requests_is_closed_when_idle(tmp_path):
    """scene.glb, exports and samples open a room without a WebSocket client: it is
    closed once idle like a room whose clients left; using it again keeps it open."""
    store = ProjectStore(tmp_path)
    pid = store.create("vase")

    async def main():
        async with anyio.create_task_group() as tg:
            rooms = Rooms(store, idle_close=0.5)
            rooms.attach(tg)
            try:
                room = await rooms.get(pid)          # as an HTTP route does
                await _until(lambda: room.version is not None)
                for _ in range(4):                   # requests keep it in use
                    await anyio.sleep(0.2)
                    assert await rooms.get(pid) is room
                await _until(lambda: pid not in rooms.rooms, 10)
                assert await rooms.get(pid) is not room
            finally:
                await rooms.close_all()
                tg.cancel_scope.cancel()
    anyio.run(main)
