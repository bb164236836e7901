"""The render job's worker process: one job folder in, one film out.

:func:`render_job` runs in a process of its own (started by
:class:`kinegraph.studio.jobs.JobRunner` with the ``spawn`` method, so it shares
nothing with the server's threads and can be stopped by terminating it). It reads
``job.json`` (the settings) and ``document.json`` (the document as it was when the
job was submitted) from the job folder, builds the animation with the studio's
builder, renders it with :func:`kinegraph.render.film.render_film` (over the
settings' ``matte``, an uploaded picture or video, scaled to the frame size), and writes:

- ``progress.json`` — ``{"frames_done", "frames_total", "fps", "eta"}`` (frames,
  frames per second, seconds left), replaced atomically at most ten times a second;
- ``result.mp4`` / ``result.gif`` / ``result.zip`` (PNG frames) when it succeeds,
  each appearing whole (written under a temporary name, then renamed);
- ``error.json`` — ``{"error": "one line"}`` when it fails (exit status 1).
"""

from __future__ import annotations

import json
import os
import shutil
import time
import zipfile
from pathlib import Path

from kinegraph.errors import KinegraphError, RenderError
from kinegraph.studio.assets import AssetStore, kind_of
from kinegraph.studio.builder import Builder

RESULT_NAMES = {"mp4": "result.mp4", "gif": "result.gif", "png": "result.zip"}
PROGRESS_EVERY = 0.1   # seconds between progress files


def _write_json(path: Path, data: dict) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(json.dumps(data), encoding="utf-8")
    os.replace(temporary, path)


class _Progress:
    """Counts rendered frames and writes ``progress.json``."""

    def __init__(self, folder: Path, total: int):
        self.path = folder / "progress.json"
        self.total = total
        self.done = 0
        self.start = time.monotonic()
        self.written = 0.0
        self.write(force=True)

    def frame(self) -> None:
        self.done += 1
        self.write(force=self.done == self.total)

    def write(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self.written < PROGRESS_EVERY:
            return
        self.written = now
        elapsed = now - self.start
        rate = self.done / elapsed if self.done and elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else None
        _write_json(self.path, {"frames_done": self.done, "frames_total": self.total,
                                "fps": round(rate, 3), "eta": None if eta is None else round(eta, 2)})


def plan(animation, settings: dict) -> tuple[int, int, float]:
    """``(first, stop, fps)``: the half-open frame range a job renders and its rate.
    ``settings["frames"]`` is ``[first, last]`` (both included) or None (the film)."""
    from kinegraph.render.film import film_frame_count  # the worker's own: server start-up speed

    fps = settings["fps"] if settings.get("fps") is not None else float(animation.fps)
    count = film_frame_count(animation, fps)
    frames = settings.get("frames")
    if frames is None:
        return 0, count, fps
    first, last = frames
    if last >= count:
        raise RenderError(f"frames [{first}, {last}]: the film has frames 0–{count - 1} at "
                          f"{fps:g} fps; give a last frame ≤ {count - 1}")
    return first, last + 1, fps


def render_job(folder, assets_folder=None, scheduler: str | None = None) -> None:
    """Render the job in ``folder`` (see the module's docstring), on the Dask cluster
    at ``scheduler`` when one is given (``kinegraph studio --scheduler``). Never
    raises: a failure is written to ``error.json`` and the process exits with status 1."""
    folder = Path(folder)
    try:
        _render(folder, assets_folder, scheduler)
    except BaseException as exc:  # noqa: BLE001 - everything is reported, then exit 1
        message = exc.one_line() if isinstance(exc, KinegraphError) else \
            " ".join(f"{type(exc).__name__}: {exc}".split())
        _write_json(folder / "error.json", {"error": message[:1000]})
        os._exit(1)


def _render(folder: Path, assets_folder, scheduler: str | None) -> None:
    from kinegraph.render.film import render_film  # worker only: server start-up speed

    settings = json.loads((folder / "job.json").read_text(encoding="utf-8"))["settings"]
    doc = json.loads((folder / "document.json").read_text(encoding="utf-8"))
    result = Builder(assets=assets_folder).build(doc)
    animation = result.animation
    first, stop, fps = plan(animation, settings)
    size = tuple(settings["size"]) if settings.get("size") else result.size
    progress = _Progress(folder, stop - first)
    fmt = settings["format"]
    target = folder / RESULT_NAMES[fmt]
    film = folder / ("frames" if fmt == "png" else f"film.{fmt}")
    look = dict(frames=(first, stop), fps=fps, size=size, shading=settings.get("shading") or "phong",
                aa=settings.get("aa") or 1, fade_in=settings.get("fade_in") or 0,
                fade_out=settings.get("fade_out") or 0, progress=False, on_frame=progress.frame,
                matte=_matte(folder, assets_folder, settings.get("matte"), size, stop - first))
    if scheduler is None:
        render_film(animation, film, **look)
    else:
        from kinegraph.farm.cluster import open_client  # a farm only when asked: start-up speed

        with open_client(scheduler=scheduler) as client:
            render_film(animation, film, client=client, **look)
    shutil.rmtree(folder / "matte", ignore_errors=True)
    if fmt == "png":
        staged = folder / ".result.zip.tmp"
        with zipfile.ZipFile(staged, "w", zipfile.ZIP_STORED) as archive:  # PNGs are compressed
            for png in sorted(film.glob("*.png")):
                archive.write(png, png.name)
        shutil.rmtree(film)
        os.replace(staged, target)
    else:
        os.replace(film, target)


def _matte(folder: Path, assets_folder, asset, size, count: int):
    """The matte file ``render_film`` composites the frames over: the uploaded picture
    or video ``asset`` as it is when it has the frame size, else scaled to it (cover:
    the picture fills the frame, cropped to keep its proportions) into the job folder,
    a PNG for a picture, a PNG sequence of the first ``count`` frames for a video
    (a shorter one loops). None without a matte."""
    if asset is None:
        return None
    store = AssetStore(assets_folder) if assets_folder is not None else None
    info = store.info(asset) if store is not None else None
    path = store.file(asset) if store is not None else None
    if info is None or path is None:
        raise RenderError(f"matte {asset!r}: no such picture or video in the studio's assets; "
                          "upload it again")
    width, height = size
    if (info.get("width"), info.get("height")) == (width, height):
        return path
    from PIL import Image, ImageOps  # the worker's own: server start-up speed

    out = folder / "matte"
    out.mkdir(exist_ok=True)
    if kind_of(info) == "image":
        with Image.open(path) as picture:
            ImageOps.fit(picture.convert("RGB"), (width, height)).save(out / "matte.png")
        return out / "matte.png"
    import av  # PyAV, the worker's own: server start-up speed

    with av.open(str(path)) as container:
        for n, frame in enumerate(container.decode(video=0)):
            if n >= count:
                break
            ImageOps.fit(frame.to_image().convert("RGB"), (width, height)).save(out / f"{n:06d}.png")
    return out
