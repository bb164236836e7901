"""Render jobs: settings, a store of JSON files, and a small pool of worker processes.

Lifecycle of a job (``state``)::

    queued ──► running ──► done
       │          ├──────► failed      (the worker's error, or the server stopped)
       └──────────┴──────► cancelled   (POST …/cancel: the process is terminated)

Each job is a folder ``DIR/renders/JOB/``: ``job.json`` (the status the API
returns, rewritten atomically on every change), ``document.json`` (the document
when the job was submitted: later edits do not change a running film), the worker's
``progress.json`` / ``error.json``, and at the end ``result.mp4``, ``result.gif``
or ``result.zip`` (PNG frames). A cancelled or failed job keeps no partial result.
Jobs outlive the browser that started them; a server that restarts marks the jobs
it finds unfinished as failed ("interrupted").

:class:`JobRunner` starts at most ``workers`` processes at once (default 2; each
renders one job, so a cancel can terminate it) with the ``spawn`` method, and polls
their progress files ten times a second. :meth:`JobRunner.watch` yields a job's
status each time it changes (for the Server-Sent Events route).
"""

from __future__ import annotations

import contextlib
import json
import logging
import multiprocessing
import os
import re
import secrets
import shutil
import time
from pathlib import Path

import anyio

from kinegraph.errors import KinegraphError
from kinegraph.render.api import SHADING_MODES, check_pixels
from kinegraph.studio.assets import check_hash
from kinegraph.studio.render_worker import RESULT_NAMES, render_job

log = logging.getLogger("kinegraph.studio")
STATES = ("queued", "running", "done", "failed", "cancelled")
FINAL = ("done", "failed", "cancelled")
FORMATS = {"mp4": "video/mp4", "gif": "image/gif", "png": "application/zip"}
SETTINGS = ("size", "fps", "shading", "aa", "format", "frames", "fade_in", "fade_out", "matte")
JOB_ID = re.compile(r"[0-9a-f]{16}")
MAX_SIDE = 8192            # pixels
MAX_FADE = 100_000         # frames
POLL = 0.1                 # seconds between looks at the workers
WATCH_POLL = 0.25          # seconds between a watcher's looks at the server stopping


class JobError(KinegraphError):
    """Bad render settings, or a job that does not exist."""


class JobBusy(JobError):
    """A job that cannot be removed yet: it is queued or running."""


def _whole(value, where: str, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value) \
            or not lo <= value <= hi:
        raise JobError(f"{where} = {json.dumps(value)[:40]}: expected a whole number {lo}–{hi}")
    return int(value)


def check_settings(data: dict) -> dict:
    """The render settings of a request body, checked and with defaults filled in
    (None: the document's own size and fps). Raises JobError naming the field."""
    unknown = sorted(set(data) - set(SETTINGS))
    if unknown:
        raise JobError(f"{unknown[0][:40]}: not a render setting; valid: " + ", ".join(SETTINGS))
    fmt = data.get("format")
    if fmt not in FORMATS:
        raise JobError(f"format = {json.dumps(fmt)[:40]}: expected one of " + ", ".join(FORMATS))
    out = {"format": fmt, "size": None, "fps": None, "shading": "phong", "aa": 1,
           "frames": None, "fade_in": 0, "fade_out": 0, "matte": None}
    size = data.get("size")
    if size is not None:
        if not isinstance(size, list) or len(size) != 2:
            raise JobError(f"size = {json.dumps(size)[:40]}: expected [width, height] in pixels")
        out["size"] = [_whole(v, f"size[{i}]", 16, MAX_SIDE) for i, v in enumerate(size)]
    fps = data.get("fps")
    if fps is not None:
        if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 0 < fps <= 1000:
            raise JobError(f"fps = {json.dumps(fps)[:40]}: expected frames per second in (0, 1000]")
        out["fps"] = float(fps)
    if data.get("shading") is not None:
        if data["shading"] not in SHADING_MODES:
            raise JobError(f"shading = {json.dumps(data['shading'])[:40]}: expected one of "
                           + ", ".join(SHADING_MODES))
        out["shading"] = data["shading"]
    if data.get("aa") is not None:
        if data["aa"] not in (1, 4, 16) or isinstance(data["aa"], bool):
            raise JobError(f"aa = {json.dumps(data['aa'])[:40]}: expected 1, 4 or 16 samples per "
                           "pixel")
        out["aa"] = int(data["aa"])
    frames = data.get("frames")
    if frames is not None:
        if not isinstance(frames, list) or len(frames) != 2:
            raise JobError(f"frames = {json.dumps(frames)[:40]}: expected [first, last] frame "
                           "numbers (both included) or null for the whole film")
        first = _whole(frames[0], "frames[0]", 0, 10**7)
        last = _whole(frames[1], "frames[1]", first, 10**7)
        out["frames"] = [first, last]
    for key in ("fade_in", "fade_out"):
        if data.get(key) is not None:
            out[key] = _whole(data[key], key, 0, MAX_FADE)
    if data.get("matte") is not None:
        # the hash's form here; that it is a picture or video of the project, where the
        # project's assets are known (the submit route)
        out["matte"] = check_hash(data["matte"], "matte")
    if out["size"] is not None:
        try:   # the pixels budget, counting the supersampling, before anything starts
            check_pixels(out["size"], out["aa"], "size")
        except KinegraphError as exc:
            raise JobError(exc.one_line()) from None
    return out


def check_job_id(job) -> str:
    if not isinstance(job, str) or not JOB_ID.fullmatch(job):
        raise JobError(f"render job {str(job)[:40]!r}: no such job (ids are 16 hex digits)")
    return job


def _write_json(path: Path, data: dict) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(json.dumps(data), encoding="utf-8")
    os.replace(temporary, path)


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


class JobRunner:
    """The render jobs under ``root / "renders"``, run by at most ``workers`` processes.
    ``assets``: the folder of uploaded meshes the worker's builder reads;
    ``scheduler``: a Dask scheduler's address, whose cluster renders each job's frames
    (:mod:`kinegraph.farm`), or None to render in the job's own process."""

    def __init__(self, root, workers: int = 2, assets=None, scheduler: str | None = None):
        self.folder = Path(root) / "renders"
        self.folder.mkdir(parents=True, exist_ok=True)
        self.workers = max(1, int(workers))
        self.assets = None if assets is None else str(assets)
        self.scheduler = scheduler  # a Dask scheduler's address: jobs render on its cluster
        self.jobs: dict[str, dict] = {}
        self._processes: dict[str, multiprocessing.Process] = {}
        self._queue: list[str] = []
        self._changed: dict[str, anyio.Event] = {}
        self._context = multiprocessing.get_context("spawn")
        self._load()

    # ------------------------------------------------------------------ store
    def _load(self) -> None:
        """Read the jobs on disk; the unfinished ones were interrupted by a stop."""
        for path in sorted(self.folder.glob("*/job.json")):
            job = _read_json(path)
            if not job or not JOB_ID.fullmatch(str(job.get("job", ""))):
                continue
            if job["state"] not in FINAL:
                job.update(state="failed", error="interrupted: the server stopped before the "
                           "job finished; submit it again", eta=None)
                self._clean(path.parent)
                _write_json(path, job)
            self.jobs[job["job"]] = job

    def _save(self, job: dict) -> None:
        _write_json(self.folder / job["job"] / "job.json", job)
        event = self._changed.pop(job["job"], None)
        if event is not None:
            event.set()

    @staticmethod
    def _clean(folder: Path) -> None:
        """Remove everything but ``job.json`` and a finished result."""
        for item in folder.iterdir():
            if item.name == "job.json" or item.name in RESULT_NAMES.values() and \
                    (_read_json(folder / "job.json") or {}).get("state") == "done":
                continue
            if item.is_dir():
                shutil.rmtree(item, ignore_errors=True)
            else:
                item.unlink(missing_ok=True)

    def get(self, job: str) -> dict:
        check_job_id(job)
        if job not in self.jobs:
            raise JobError(f"render job {job!r}: no such job")
        return self.jobs[job]

    def of_project(self, pid: str) -> list[dict]:
        """A project's jobs, newest first."""
        return sorted((j for j in self.jobs.values() if j["project"] == pid),
                      key=lambda j: -j["created"])

    def result(self, job: str) -> tuple[Path, str]:
        """The result file of a finished job and its media type."""
        status = self.get(job)
        if status["state"] != "done":
            raise JobError(f"render job {job!r} is {status['state']}; its result is there when "
                           "it is done")
        fmt = status["settings"]["format"]
        return self.folder / job / RESULT_NAMES[fmt], FORMATS[fmt]

    # ------------------------------------------------------------------ submitting
    def submit(self, pid: str, doc: dict, settings: dict) -> dict:
        """A new queued job rendering ``doc`` (a document's JSON form) of project
        ``pid`` with checked ``settings`` (:func:`check_settings`)."""
        job = secrets.token_hex(8)
        folder = self.folder / job
        folder.mkdir()
        (folder / "document.json").write_text(json.dumps(doc), encoding="utf-8")
        status = {"job": job, "project": pid, "state": "queued", "frames_done": 0,
                  "frames_total": None, "fps": None, "eta": None, "error": None,
                  "created": time.time(), "settings": settings}
        self.jobs[job] = status
        self._save(status)
        self._queue.append(job)
        return status

    def cancel(self, job: str) -> dict:
        """Stop a job (a running one's process is terminated); its status."""
        status = self.get(job)
        if status["state"] in FINAL:
            return status
        process = self._processes.pop(job, None)
        if process is not None:
            process.terminate()
            process.join(5)
            if process.is_alive():
                process.kill()
                process.join()
        with contextlib.suppress(ValueError):
            self._queue.remove(job)
        status.update(state="cancelled", eta=None)
        self._clean(self.folder / job)
        self._save(status)
        return status

    def delete(self, job: str) -> dict:
        """Remove a finished, failed or cancelled job and its folder; its last status.
        A queued or running one is a JobBusy naming its state (cancel it first)."""
        status = self.get(job)
        if status["state"] not in FINAL:
            raise JobBusy(f"render job {job!r} is {status['state']}; cancel it first "
                          f"(POST /api/renders/{job}/cancel), then delete it")
        del self.jobs[job]
        self._changed.pop(job, None)
        shutil.rmtree(self.folder / job, ignore_errors=True)
        return status

    # ------------------------------------------------------------------ running
    async def run(self) -> None:
        """Start queued jobs and follow running ones, for ever (cancel the task to stop;
        then call :meth:`shutdown`)."""
        while True:
            self.step()
            await anyio.sleep(POLL)

    def step(self) -> None:
        """One look: follow the running processes, then start queued jobs."""
        for job, process in list(self._processes.items()):
            self._follow(job, process)
        while self._queue and len(self._processes) < self.workers:
            job = self._queue.pop(0)
            process = self._context.Process(target=render_job, daemon=True,
                                            args=(str(self.folder / job), self.assets,
                                                  self.scheduler),
                                            name=f"kinegraph-render-{job}")
            process.start()
            self._processes[job] = process
            status = self.jobs[job]
            status.update(state="running", started=time.time())
            self._save(status)

    def _follow(self, job: str, process) -> None:
        status = self.jobs[job]
        folder = self.folder / job
        progress = _read_json(folder / "progress.json")
        if progress and any(status.get(k) != v for k, v in progress.items()):
            status.update(progress)
            self._save(status)
        if process.is_alive():
            return
        process.join()
        del self._processes[job]
        fmt = status["settings"]["format"]
        if process.exitcode == 0 and (folder / RESULT_NAMES[fmt]).is_file():
            status.update(state="done", eta=0.0, finished=time.time())
        else:
            error = (_read_json(folder / "error.json") or {}).get("error") or \
                f"the render process ended with exit status {process.exitcode}"
            status.update(state="failed", error=error, eta=None, finished=time.time())
        self._save(status)
        self._clean(folder)

    def shutdown(self) -> None:
        """Terminate every worker; their jobs are failed ("interrupted")."""
        self._queue.clear()
        for process in list(self._processes.values()):
            process.terminate()
        for job, process in list(self._processes.items()):
            process.join(5)
            if process.is_alive():
                process.kill()
                process.join()
            status = self.jobs[job]
            status.update(state="failed", eta=None,
                          error="interrupted: the server stopped before the job finished")
            self._save(status)
            self._clean(self.folder / job)
        self._processes.clear()
        for status in self.jobs.values():
            if status["state"] == "queued":
                status.update(state="failed", error="interrupted: the server stopped before "
                              "the job started")
                self._save(status)

    async def watch(self, job: str, stopping=lambda: False, keep_alive: float = 15.0):
        """The job's status now and after each change, until a final state or until
        ``stopping()`` is true (the server is shutting down); None after
        ``keep_alive`` seconds without a change (the caller sends a keep-alive)."""
        status = self.get(job)
        last, quiet = None, 0.0
        while True:
            now = json.dumps(status, sort_keys=True)
            if now != last:
                last, quiet = now, 0.0
                yield dict(status)
            elif quiet >= keep_alive:
                quiet = 0.0
                yield None
            if status["state"] in FINAL or stopping():
                return
            event = self._changed.setdefault(job, anyio.Event())
            # woken by a change, or after a short while to look at ``stopping``
            with anyio.move_on_after(WATCH_POLL):
                await event.wait()
            quiet += WATCH_POLL
