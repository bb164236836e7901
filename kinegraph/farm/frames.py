"""The frames of a film rendered on a Dask cluster, streamed back in frame order.

The animation travels to the workers once per task as cloudpickle bytes (a few
hundred kilobytes for the Luxo film; carrying it in every task, instead of scattering
it once, means a worker that replaces a lost one needs nothing from it). Functions of
the user's own modules (a script and the neighbours it imports, which the workers
cannot import) travel by value. Each worker unpickles an animation once and keeps
one renderer per look, so compiled kernels are reused from chunk to chunk.

The film is cut into chunks of consecutive frames, one task each; at most
``in_flight`` chunks are submitted or finished-but-unwritten at a time, so memory stays
flat however long the film is. Dask re-runs the chunks of a worker that dies; a chunk
that fails in the scene's own code stops the render with that error (its frame and
message), and the caller's writer leaves no partial film.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
import sysconfig
from collections import deque
from collections.abc import Iterator
from pathlib import Path

import kinegraph
from kinegraph.errors import FarmError, KinegraphError

# Largest chunk chosen automatically (frames): long enough that Dask's per-task cost
# (about a millisecond) is lost in the rendering, short enough that the last chunks
# do not leave workers idle and that a lost worker costs little work.
MAX_AUTO_CHUNK = 24


def chunk_size(frames: int, workers: int) -> int:
    """Frames per task when none is given: about four chunks per worker, at most
    :data:`MAX_AUTO_CHUNK` frames, at least one."""
    return max(1, min(MAX_AUTO_CHUNK, -(-frames // (4 * max(1, workers)))))


def ship(animation) -> bytes:
    """``animation`` as cloudpickle bytes a worker can load, the user's own modules
    (not kinegraph, the standard library or installed packages) by value."""
    import cloudpickle

    own = _user_modules()
    for module in own:
        cloudpickle.register_pickle_by_value(module)
    try:
        return cloudpickle.dumps(animation)
    finally:
        for module in own:
            cloudpickle.unregister_pickle_by_value(module)


def _user_modules() -> list:
    """Modules loaded from files outside kinegraph, the standard library and
    site-packages: the user's script folder, which the workers need by value."""
    skip = {str(Path(kinegraph.__file__).resolve().parent)}
    for key in ("stdlib", "platstdlib", "purelib", "platlib"):
        folder = sysconfig.get_paths().get(key)
        if folder:
            skip.add(str(Path(folder).resolve()))
    skip.add(str(Path(sys.prefix).resolve()))
    skip.add(str(Path(sys.base_prefix).resolve()))
    found = []
    for name, module in list(sys.modules.items()):
        file = getattr(module, "__file__", None)
        if not file or name == "__main__" or name.startswith("_"):
            continue
        resolved = str(Path(file).resolve())
        if not any(resolved.startswith(folder + os.sep) for folder in skip):
            found.append(module)
    return found


# --- on the worker ---------------------------------------------------------------

class FrameFailed(Exception):
    """A frame whose evaluation raised in the scene's own code on a worker: its
    ``index`` (None for a still), ``time`` (s) and the exception as text. (cloudpickle ships the user's functions
    without their file names, so the one-line error naming the file and line is
    made here, by evaluating that frame again: :func:`_frame_error`.)"""

    def __init__(self, index: int | None, time: float, text: str):
        super().__init__(index, time, text)
        self.index, self.time, self.text = index, time, text

_ANIMATIONS: dict = {}   # payload hash → animation (one per worker process)
_RENDERERS: dict = {}    # (payload hash, look) → Renderer


def render_chunk(key: str, payload: bytes, look: tuple, shots: list, overlays=None) -> list:
    """The pictures of ``shots`` — (frame index or None, time in seconds) pairs — of
    the animation in ``payload``, as H×W×3 (or ×4 with alpha) uint8 arrays: the ones
    one process makes for them (:func:`kinegraph.render.film.render_film`), with the
    motion-path ``overlays`` drawn over them when given."""
    import cloudpickle

    from kinegraph.render.api import Renderer
    from kinegraph.render.film import evaluate_at

    animation = _ANIMATIONS.get(key)
    if animation is None:
        _ANIMATIONS.clear()  # one film at a time per worker: drop the last one's
        _RENDERERS.clear()
        animation = _ANIMATIONS[key] = cloudpickle.loads(payload)
    renderer = _RENDERERS.get((key, look))
    if renderer is None:
        renderer = _RENDERERS[(key, look)] = Renderer(**dict(look))
    renderer.overlays = overlays
    images = []
    for index, time in shots:
        try:
            frame = evaluate_at(animation, time, index=index)
        except KinegraphError:
            raise
        except Exception as exc:
            raise FrameFailed(index, time, f"{type(exc).__name__}: {' '.join(str(exc).split())}") from None
        images.append(renderer.render(frame))
    return images


def _frame_error(animation, failed: FrameFailed) -> Exception:
    """The error to show for a frame that failed on a worker: the one evaluating it
    here gives (it names the user's file and line), else one from the worker's text."""
    from kinegraph.errors import ScriptError
    from kinegraph.render.film import evaluate_at

    try:
        evaluate_at(animation, failed.time, index=failed.index)
    except Exception as exc:  # the same failure, now with the file and line
        return exc
    frame = "" if failed.index is None else f" (frame {failed.index})"
    return ScriptError(f"t = {failed.time:.4g} s{frame}: {failed.text} (raised on a worker)")


# --- here ------------------------------------------------------------------------

def film_shots(first: int, stop: int, rate, duration: float) -> list:
    """(index, time) of frames ``first`` ≤ i < ``stop`` at ``rate`` frames/s: time
    i / rate, the closing frame of a film that includes its end capped at ``duration``
    (as :func:`kinegraph.render.film.render_film` draws them)."""
    return [(i, min(float(i / rate), duration)) for i in range(first, stop)]


def farm_pictures(client, animation, renderer_options: dict, shots: list,
                  chunk: int | None = None, in_flight: int | None = None) -> Iterator:
    """The rendered pictures of ``shots`` ((frame index or None, time in s) pairs,
    e.g. :func:`film_shots`), in order, from the workers of ``client``.

    renderer_options : the keyword arguments of :class:`~kinegraph.render.api.Renderer`.
    chunk : shots per task (default :func:`chunk_size`).
    in_flight : chunks submitted but not yet handed on, at most (default twice the
        workers, at least two).

    Closing the generator early (an error downstream, Ctrl-C) cancels what is left.
    """
    from kinegraph.farm.cluster import import_distributed

    distributed = import_distributed()
    workers = max(1, len(client.scheduler_info(n_workers=-1).get("workers", {})))
    size = chunk_size(len(shots), workers) if chunk is None else int(chunk)
    if size < 1:
        raise FarmError(f"--chunk {chunk!r}: give a whole number of frames per task, at least 1")
    limit = max(2, 2 * workers) if in_flight is None else max(1, int(in_flight))
    payload = ship(animation)
    key = hashlib.sha256(payload).hexdigest()[:16]
    options = dict(renderer_options)
    overlays = options.pop("overlays", None)  # arrays: not part of the renderer's cache key
    look = tuple(sorted(options.items()))
    starts = iter(range(0, len(shots), size))
    pending: deque = deque()

    def submit() -> bool:
        start = next(starts, None)
        if start is None:
            return False
        pending.append(client.submit(render_chunk, key, payload, look, shots[start:start + size],
                                     overlays, pure=False))
        return True

    try:
        while len(pending) < limit and submit():
            pass
        while pending:
            head = pending[0]
            while not head.done():
                # short waits: Ctrl-C is seen at once, not when the chunk is done
                with contextlib.suppress(TimeoutError):
                    distributed.wait([head], timeout=0.5)
            future = pending.popleft()
            try:
                images = future.result()   # re-raises the chunk's error (its frame and message)
            except FrameFailed as failed:
                raise _frame_error(animation, failed) from None
            future.release()
            submit()
            yield from images
    finally:
        if pending:
            client.cancel(list(pending))
