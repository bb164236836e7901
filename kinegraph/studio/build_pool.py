"""Builds and glTF exports in worker processes, off the server's event loop and GIL.

A :class:`BuildPool` holds a few long-lived worker processes. A room's rebuild sends
the document's JSON form and the path of its ``scene.glb``; the worker builds it with
that project's :class:`~kinegraph.studio.builder.Builder` (kept in the worker, so its
mesh cache and last good meshes live on from build to build), writes the file
atomically and answers the build's errors. A project always goes to the same worker
(chosen by its id), so its builder is found there again.

A worker that dies (killed, out of memory, a crash in native code) fails the build
it was running with :class:`WorkerCrashed`; the next build of any of its projects
starts a fresh worker (with empty caches).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import json
import logging
import multiprocessing
import os
import zlib
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import anyio

from kinegraph.io.gltf import save_gltf
from kinegraph.studio.builder import Builder

log = logging.getLogger("kinegraph.studio")

# per worker process: project id → its Builder
_BUILDERS: dict = {}


class WorkerCrashed(RuntimeError):
    """The worker process building a project stopped before it answered."""


#: the name a build worker gives itself (Linux: /proc/PID/comm), to tell it from
#: the render jobs' processes
PROCESS_NAME = "kinegraph-build"


def _named() -> None:
    """Worker initializer: name the process (where the system lets it)."""
    with contextlib.suppress(OSError):
        Path("/proc/self/comm").write_text(PROCESS_NAME)


def export_scene(builder: Builder, doc: dict, glb: Path) -> dict:
    """Build ``doc`` and write its glTF to ``glb`` (atomically); the errors. Runs in a
    build worker process (or a worker thread)."""
    result = builder.build(doc)
    errors = dict(result.errors)
    try:
        save_gltf(result.animation, glb)   # atomic: the last good scene stays until a new one is whole
    except Exception as exc:  # keep the last good scene; say why on the status line
        errors["export"] = " ".join(f"glTF export failed: {exc}".split())[:500]
    return errors


def _warm() -> int:
    """A first task, so that a worker starts (and imports this module) before a build
    waits for it; its process id."""
    return os.getpid()


def _build(pid: str, doc_json: str, glb: str, assets: str | None) -> dict:
    """In the worker: build project ``pid``'s document, write ``glb``; the errors."""
    builder = _BUILDERS.get(pid)
    if builder is None:
        builder = _BUILDERS[pid] = Builder(assets=assets)
    return export_scene(builder, json.loads(doc_json), Path(glb))


def _forget(pid: str) -> None:
    """In the worker: drop a closed project's builder (its meshes)."""
    _BUILDERS.pop(pid, None)


class BuildPool:
    """``workers`` build processes (started on first use, or by :meth:`start`)."""

    def __init__(self, workers: int = 1):
        self.workers = max(1, int(workers))
        self._pools: list = [None] * self.workers
        self._context = multiprocessing.get_context("spawn")   # no fork of a threaded server

    def _slot(self, pid: str) -> int:
        return zlib.crc32(pid.encode()) % self.workers

    def _pool(self, slot: int):
        pool = self._pools[slot]
        if pool is None:
            pool = self._pools[slot] = concurrent.futures.ProcessPoolExecutor(
                max_workers=1, mp_context=self._context, initializer=_named)
            pool.submit(_warm)   # imports run while nothing waits for them
        return pool

    def start(self) -> None:
        """Start every worker now (imports take a second or two)."""
        for slot in range(self.workers):
            self._pool(slot)

    def worker_pids(self) -> list[int]:
        """The process ids of the running workers (for tests and diagnosis)."""
        out = []
        for pool in self._pools:
            procs = getattr(pool, "_processes", None) or {}
            out.extend(int(p) for p in procs)
        return out

    async def build(self, pid: str, doc: dict, glb: Path, assets=None) -> dict:
        """Build ``doc`` (a document's JSON form) of project ``pid`` into ``glb`` in
        its worker; the build's errors. Raises :class:`WorkerCrashed` when the worker
        died meanwhile (a new one starts with the next build)."""
        slot = self._slot(pid)
        text = json.dumps(doc, separators=(",", ":"), default=repr)
        folder = None if assets is None else str(getattr(assets, "folder", assets))
        try:
            future = self._pool(slot).submit(_build, pid, text, str(glb), folder)
            return await anyio.to_thread.run_sync(future.result)
        except BrokenProcessPool as exc:
            self._replace(slot)
            raise WorkerCrashed(f"the build worker stopped ({exc or 'killed'}); a new one was "
                                "started") from None

    def _replace(self, slot: int) -> None:
        pool, self._pools[slot] = self._pools[slot], None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        log.warning("build worker %d stopped; a new one starts with the next build", slot)

    def forget(self, pid: str) -> None:
        """A project's room closed: its worker drops the project's builder."""
        pool = self._pools[self._slot(pid)]
        if pool is not None:
            with contextlib.suppress(BrokenProcessPool, RuntimeError):   # a dead worker holds nothing
                pool.submit(_forget, pid)

    def shutdown(self) -> None:
        for slot, pool in enumerate(self._pools):
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)
            self._pools[slot] = None
