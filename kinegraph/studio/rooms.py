"""Rooms: one live Yjs document per open project, persisted and rebuilt on change.

A :class:`ProjectRoom` is a ``pycrdt-websocket`` YRoom whose updates are persisted by
``pycrdt-store``'s SQLiteYStore in the project's database, each committed before it
is relayed to the other clients (:mod:`kinegraph.studio.relay`). Every change to the
document schedules a rebuild, debounced (at most one per ``debounce`` seconds): the
document is built into a Scene + Animation and exported to glTF off the event loop
(in a worker process of a :class:`~kinegraph.studio.build_pool.BuildPool`, so that
relaying never waits for an export's GIL; or in a worker thread without one), then
``status.scene_version`` (a hash of the document that was built) and
``status.errors`` are written back into the document, so every client sees them.
Status writes do not trigger rebuilds: a build is skipped when the document
(without ``status``) is unchanged. One rebuild per room runs at a time; edits that
arrive meanwhile are coalesced into the next one, which reads the newest document.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import sqlite3
import time
from pathlib import Path

import anyio
from pycrdt import Map
from pycrdt.store import SQLiteYStore, YDocNotFound

from kinegraph.studio import ydoc as Y
from kinegraph.studio.build_pool import BuildPool, WorkerCrashed, export_scene
from kinegraph.studio.builder import Builder
from kinegraph.studio.relay import CommitFirstRoom
from kinegraph.studio.schema import TOP_LEVEL
from kinegraph.studio.store import ProjectStore

log = logging.getLogger("kinegraph.studio")
CONTENT = tuple(k for k in TOP_LEVEL if k != "status")
SERVER_ORIGIN = "kinegraph-server"


def document_version(doc: dict) -> str:
    """The scene version of a document: 16 hex digits of the hash of its content."""
    data = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=repr)
    return hashlib.sha256(data.encode()).hexdigest()[:16]


CHECKPOINT_EVERY = 200   # commits between WAL checkpoints (about 1 MB of WAL at most)


class _ProjectYStore(SQLiteYStore):
    """The updates of one project, in that project's database (WAL mode)."""

    def __init__(self, db_path: Path):
        super().__init__("project", log=log)
        self.db_path = str(db_path)  # read by SQLiteYStore as an attribute
        self._writer: sqlite3.Connection | None = None   # see write
        self._commits = 0

    async def _init_db(self):
        await super()._init_db()
        # In WAL mode, NORMAL makes a commit durable against a crash or kill of the
        # server (the commit is in the WAL file when it returns) without an fsync per
        # commit (4–10 ms each here); only an OS crash or power loss can lose the last
        # commits. The database stays consistent either way.
        await self._db.execute("PRAGMA synchronous=NORMAL")

    async def write(self, data: bytes) -> None:
        """Store an update: one row of pycrdt-store's ``yupdates`` table, inserted and
        committed at once through a connection of its own. (The library's write takes
        several worker-thread round trips per update — its cursor, its squash and size
        checks, its insert, its commit — and rebuilds a checkpoint every 100 writes on
        the event loop; each round trip waits for a core on a busy machine, and the
        relay waits for the commit. Its reads ignore checkpoints, and this store sets
        no squashing or size limit, so the row is all it would keep.)"""
        if self.db_initialized is None:
            raise RuntimeError("YStore not started")
        await self.db_initialized.wait()
        metadata = await self.get_metadata()
        async with self.lock:
            # on the event loop: in WAL mode with synchronous=NORMAL a commit is one
            # append to the WAL file, no fsync (a fraction of a millisecond), while a
            # hop to a worker thread and back waits for a core twice on a busy machine
            self._insert(data, metadata, time.time())
        self._commits += 1
        if self._commits % CHECKPOINT_EVERY == 0 and self._task_group is not None:
            # WAL checkpoints (they fsync) run beside the commits, never inside one
            self._task_group.start_soon(anyio.to_thread.run_sync, self._checkpoint)

    def _insert(self, data: bytes, metadata: bytes, stamp: float) -> None:
        if self._writer is None:
            # the other writers of a project database (its metadata, assets, history)
            # hold its lock for milliseconds; a longer wait fails the commit, which the
            # room retries with pauses that do not block the event loop
            self._writer = sqlite3.connect(self.db_path, timeout=2.0, check_same_thread=False)
            self._writer.execute("PRAGMA synchronous=NORMAL")
            self._writer.execute("PRAGMA wal_autocheckpoint=0")   # see _checkpoint
        with self._writer:   # one transaction, committed on leaving
            self._writer.execute("INSERT INTO yupdates VALUES (?, ?, ?, ?)",
                                 (self.path, data, metadata, stamp))

    def _checkpoint(self) -> None:
        """Copy the WAL into the database as far as readers allow (PASSIVE: writers go
        on meanwhile), on a connection of its own."""
        try:
            db = sqlite3.connect(self.db_path, timeout=30)
            try:
                db.execute("PRAGMA wal_checkpoint(PASSIVE)")
            finally:
                db.close()
        except sqlite3.Error as exc:   # the next one catches up
            log.warning("project database %s: WAL checkpoint failed: %s", self.db_path, exc)

    async def stop(self) -> None:
        await super().stop()
        if self._writer is not None:
            await anyio.to_thread.run_sync(self._writer.close)
            self._writer = None


class ProjectRoom:
    """One open project: ``room`` (its YRoom), ``store`` (its YStore), a mesh
    ``builder`` (used in this process when there is no ``pool``; its ``assets`` are
    passed to the pool's worker), and the ``version`` of the last scene exported."""

    def __init__(self, pid: str, projects: ProjectStore, debounce: float, pool: BuildPool | None = None):
        self.pid = pid
        self.projects = projects
        self.debounce = debounce
        self.store = _ProjectYStore(projects.require(pid))
        # commits each update to the store before relaying it, and screens what comes in
        self.room = CommitFirstRoom(self.store, pid)
        self.builder = Builder()
        self.pool = pool
        self.version: str | None = None
        self.last_used = time.monotonic()
        self.idle_watch = False     # a task waits to close the room once it is idle
        self.building = False
        self.built = anyio.Event()  # set after the first export
        self._dirty = anyio.Event()
        self._subscription = None

    @property
    def ydoc(self):
        return self.room.ydoc

    async def open(self, tg) -> None:
        await tg.start(self.store.start)
        with contextlib.suppress(YDocNotFound):   # a new project: nothing stored yet
            await self.store.apply_updates(self.ydoc)
        for top in TOP_LEVEL:  # every client sees the same top-level maps
            self.ydoc.get(top, type=Map)
        self.room.ready = True
        await tg.start(self.room.start)
        self._subscription = self.ydoc.observe(lambda event: self._dirty.set())
        self._dirty.set()
        self._scope = anyio.CancelScope()
        tg.start_soon(self._rebuild_loop)

    def read(self) -> dict:
        """The document's JSON form."""
        return Y.read(self.ydoc)

    def write(self, doc: dict, keys=CONTENT) -> None:
        Y.write(self.ydoc, doc, keys)

    async def _rebuild_loop(self) -> None:
        with self._scope:
            while True:
                await self._dirty.wait()
                self._dirty = anyio.Event()
                await anyio.sleep(self.debounce)  # coalesce a burst of edits into one build
                self.building = True
                try:
                    await self._rebuild()
                except Exception:  # never let one project's build take the server down
                    log.exception("project %s: rebuild failed", self.pid)
                finally:   # a room is in use while it builds: idle from the end on
                    self.building = False
                    self.last_used = time.monotonic()

    async def _rebuild(self) -> None:
        doc = Y.read(self.ydoc, CONTENT)
        version = document_version(doc)
        if version == self.version:
            return
        glb = self.projects.scene_path(self.pid)
        if self.pool is None:
            errors = await anyio.to_thread.run_sync(export_scene, self.builder, doc, glb)
        else:
            try:
                errors = await self.pool.build(self.pid, doc, glb, self.builder.assets)
            except WorkerCrashed as exc:   # the last good scene stays; say why
                log.error("project %s: %s", self.pid, exc)
                errors = {"export": str(exc)}
        self.version = version
        with self.ydoc.transaction(origin=SERVER_ORIGIN):
            status = self.ydoc.get("status", type=Map)
            status["errors"] = errors
            status["scene_version"] = version
        try:
            await anyio.to_thread.run_sync(self.projects.touch, self.pid)
        except Exception as exc:  # the project was deleted meanwhile
            log.info("project %s: %s", self.pid, exc)
        self.built.set()

    async def flush(self) -> None:
        """Write the whole document state to the store (awaited, unlike the room's
        per-update writes), so nothing is lost when the room stops."""
        await self.store.encode_state_as_update(self.ydoc)

    async def close(self) -> None:
        """Flush, disconnect the clients (they reconnect to a fresh room) and stop."""
        stats = self.room.relay_stats()
        if stats is not None:   # shown when asked for (benchmarks/studio_bench.py does)
            (log.warning if os.environ.get("KINEGRAPH_RELAY_STATS") else log.info)(
                "project %s: %s", self.pid, stats)
        try:
            await self.flush()
            for channel in list(self.room.clients):
                closer = getattr(channel, "close", None)
                if closer is not None:
                    await closer()
        finally:
            self._scope.cancel()
            if self._subscription is not None:
                self.ydoc.unobserve(self._subscription)
            await self.room.stop()
            await self.store.stop()


class Rooms:
    """The open projects of a server. :meth:`attach` a task group first (the server's
    lifespan's). A room stays open while clients are connected; ``idle_close``
    seconds after the last one left (and no request used it) it is flushed and closed,
    and opened again from its database when needed. With ``build_workers`` > 0 the
    rebuilds run in that many worker processes (:class:`BuildPool`); with 0 in worker
    threads of this process."""

    def __init__(self, projects: ProjectStore, debounce: float = 0.05,
                 idle_close: float | None = 300.0, build_workers: int = 0):
        self.projects = projects
        self.pool = BuildPool(build_workers) if build_workers > 0 else None
        self.debounce = debounce
        self.idle_close = idle_close
        self.rooms: dict[str, ProjectRoom] = {}
        self._locks: dict[str, anyio.Lock] = {}
        self._tg = None

    def attach(self, tg) -> None:
        self._tg = tg

    async def get(self, pid: str) -> ProjectRoom:
        """The open room of project ``pid`` (opened and loaded on first use)."""
        lock = self._locks.setdefault(pid, anyio.Lock())
        async with lock:
            room = self.rooms.get(pid)
            if room is None:
                # a damaged database is a ProjectError here, not a failure inside the room
                await anyio.to_thread.run_sync(self.projects.check_database, pid)
                room = ProjectRoom(pid, self.projects, self.debounce, self.pool)
                # each room gets its own task group, so that one failing room is alone
                await room.open(self._tg)
                self.rooms[pid] = room
            room.last_used = time.monotonic()
        # a room opened by HTTP requests alone (scene.glb, exports, samples) has no
        # client to release it: it is closed once idle like one whose clients left
        self._watch_idle(pid, room)
        return room

    def release(self, pid: str) -> None:
        """A client of ``pid`` left: close the room once it has been idle long enough."""
        room = self.rooms.get(pid)
        if room is not None:
            room.last_used = time.monotonic()
            self._watch_idle(pid, room)

    def _watch_idle(self, pid: str, room: ProjectRoom) -> None:
        """Close ``room`` once it has no clients and ``idle_close`` seconds passed
        since it was last used (one waiting task per room)."""
        if self.idle_close is not None and not room.room.clients and not room.idle_watch:
            room.idle_watch = True
            self._tg.start_soon(self._close_if_idle, pid, room)

    async def _close_if_idle(self, pid: str, room: ProjectRoom) -> None:
        try:
            while True:
                wait = room.last_used + self.idle_close - time.monotonic()
                if wait > 0:
                    await anyio.sleep(wait)
                    continue
                async with self._locks.setdefault(pid, anyio.Lock()):
                    if self.rooms.get(pid) is not room or room.room.clients:
                        return   # closed meanwhile, or a client came: it releases it later
                    if room.building or time.monotonic() - room.last_used < self.idle_close:
                        if room.building:
                            room.last_used = time.monotonic()
                        continue   # in use again (or building) while the lock was awaited
                    del self.rooms[pid]
                    if self.pool is not None:
                        self.pool.forget(pid)
                    try:
                        await room.close()
                    except Exception:
                        log.exception("project %s: closing its idle room failed", pid)
                    return
        finally:
            room.idle_watch = False

    async def close(self, pid: str) -> None:
        lock = self._locks.setdefault(pid, anyio.Lock())
        async with lock:
            room = self.rooms.pop(pid, None)
            if room is not None:
                if self.pool is not None:
                    self.pool.forget(pid)
                await room.close()

    async def close_all(self) -> None:
        for pid in list(self.rooms):
            try:
                await self.close(pid)
            except Exception:
                log.exception("project %s: closing its room failed", pid)
        if self.pool is not None:   # its workers stop (a later build starts new ones)
            await anyio.to_thread.run_sync(self.pool.shutdown)
