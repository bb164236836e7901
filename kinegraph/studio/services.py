"""The server's parts beyond the live rooms: render jobs, assets, history, evaluation.

:class:`Services` holds them for one server (one ``DIR``); :class:`StudioRooms` is
the room registry that gives every room it opens the asset store (for
``mesh_asset`` recipes) and the history counter (a snapshot every
:data:`kinegraph.studio.history.EVERY` edits).
"""

from __future__ import annotations

import logging
import signal
import threading

import anyio

from kinegraph.studio import history
from kinegraph.studio.assets import AssetStore
from kinegraph.studio.builder import Builder
from kinegraph.studio.jobs import JobRunner
from kinegraph.studio.rooms import CONTENT, Rooms

log = logging.getLogger("kinegraph.studio")


class StudioRooms(Rooms):
    """:class:`Rooms` that hands each room it opens to ``on_open(pid, room)``."""

    def __init__(self, projects, on_open, **kwargs):
        super().__init__(projects, **kwargs)
        self._on_open = on_open

    async def get(self, pid: str):
        room = await super().get(pid)
        self._on_open(pid, room)
        return room


class Services:
    """Render jobs (``jobs``), uploaded meshes (``assets``), history snapshots and a
    cached builder per project for evaluations, for the projects of ``projects``."""

    def __init__(self, projects, workers: int = 2, snapshot_every: int = history.EVERY,
                 scheduler: str | None = None):
        self.projects = projects
        self.assets = AssetStore(projects.root / "assets")
        self.jobs = JobRunner(projects.root, workers=workers, assets=self.assets.folder,
                              scheduler=scheduler)
        self.counter = history.Counter(snapshot_every)
        self.rooms: StudioRooms | None = None
        self._builders: dict[str, tuple[threading.Lock, Builder]] = {}
        self._tg = None
        self._stopping = False

    def make_rooms(self, **kwargs) -> StudioRooms:
        self.rooms = StudioRooms(self.projects, self.attach, **kwargs)
        return self.rooms

    def attach(self, pid: str, room) -> None:
        if room.builder.assets is None:
            room.builder.assets = self.assets
        self.counter.watch(pid, room.ydoc, self._due)

    # ------------------------------------------------------------ lifespan
    def start(self, tg) -> None:
        self._tg = tg
        self._stopping = False
        self._watch_signals()
        tg.start_soon(self.jobs.run)

    def stop(self) -> None:
        self._stopping = True
        self.jobs.shutdown()

    def stopping(self) -> bool:
        """Whether the server is shutting down (a SIGINT or SIGTERM came), so that
        endless responses (progress streams) end and the server can stop."""
        return self._stopping

    def _watch_signals(self) -> None:
        """Note SIGINT and SIGTERM, then pass them on to the handler in place (the
        server's, which stops it only once every response has ended)."""
        if threading.current_thread() is not threading.main_thread():
            return   # signals reach the main thread only: nothing to note here

        for sig in (signal.SIGINT, signal.SIGTERM):
            previous = signal.getsignal(sig)
            if not callable(previous):
                continue   # the default or ignored: the process ends anyway

            def noted(signum, frame, previous=previous):
                self._stopping = True   # only a flag: safe in a signal handler
                previous(signum, frame)

            signal.signal(sig, noted)

    # ------------------------------------------------------------ documents
    async def document(self, pid: str) -> dict:
        """The live document of project ``pid`` (its content, without status)."""
        room = await self.rooms.get(pid)
        doc = room.read()
        return {k: doc.get(k) or {} for k in CONTENT}

    def build(self, pid: str, doc: dict, fn):
        """``fn(builder, doc)`` with project ``pid``'s evaluation builder (its mesh cache
        kept between requests, one request at a time). Runs in a worker thread."""
        lock, builder = self._builders.setdefault(
            pid, (threading.Lock(), Builder(assets=self.assets)))
        with lock:
            return fn(builder, doc)

    # ------------------------------------------------------------ history
    async def snapshot(self, pid: str, author: str, updates: int | None = None) -> int:
        doc = await self.document(pid)
        count = self.counter.taken(pid) if updates is None else updates
        path = self.projects.require(pid)
        return await anyio.to_thread.run_sync(history.snapshot, path, doc, author, count)

    def _due(self, pid: str, count: int) -> None:
        if self._tg is not None:
            self._tg.start_soon(self._auto_snapshot, pid, count)

    async def _auto_snapshot(self, pid: str, count: int) -> None:
        try:
            await self.snapshot(pid, "auto", count)
        except Exception:  # a project deleted meanwhile: nothing to keep
            log.info("project %s: automatic snapshot skipped", pid, exc_info=True)

    async def restore(self, pid: str, sid: int, author: str) -> int:
        """Make the live document equal snapshot ``sid`` (one new edit), after a snapshot
        of the state before; the id of that snapshot."""
        path = self.projects.require(pid)
        target = await anyio.to_thread.run_sync(history.load, path, sid)
        before = await self.snapshot(pid, f"{author} (before restoring {sid})")
        room = await self.rooms.get(pid)
        history.apply_difference(room.ydoc, target)
        return before
