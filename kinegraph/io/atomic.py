"""Writing files so that an existing file is never destroyed by a failed write.

Every kinegraph writer puts its output under a temporary name in the target's own
folder and renames it over the target only once it is complete (flushed and fsynced
first, so the rename never exposes a file whose bytes are still in flight). An
exception, Ctrl-C or SIGTERM on the way removes the temporary and leaves the old
file exactly as it was; so does SIGKILL or a power cut, since the rename never
happened.

Three shapes of output:

* :class:`AtomicFile` — one file (MP4, GIF, PNG, GLB, STL, …). The temporary keeps
  the target's extension, so writers that pick a format by extension still work.
* :class:`AtomicFiles` — a file with files beside it (``.gltf`` + ``.bin``, ``.obj``
  + ``.mtl``, ``.wrl`` + ``.motion``): the writer writes the target's own name in a
  staging folder, so sidecar names and the references between the files are the
  final ones; on commit each file is moved beside the target, the target last.
* a PNG sequence — :class:`AtomicFiles` with ``folder=True``: frames go to a staging
  folder that becomes the target folder (renamed into place when there is none yet,
  its frames moved in one by one when there is).

Temporaries are hidden names ``.kinegraph-<host>-<pid>-<random>.ext`` (folders without
the extension): never the target's name, so a leftover can't be taken for the film.
A write into a folder first removes leftovers there whose process has died on this
host (what a SIGKILLed run leaves behind).

Usage::

    with atomic_path("out/film.mp4") as tmp:   # tmp: out/.kinegraph-…-….mp4
        write_everything_to(tmp)
    # here out/film.mp4 is the new file; on an exception the old one is untouched

A failed write adds what it left alone to the exception (:func:`unchanged_note`),
which the command line appends to its message: "nothing written; film.mp4 unchanged".
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import tempfile
import threading
import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from kinegraph.errors import FormatError

PREFIX = ".kinegraph-"


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:24] or "host"


def _prefix() -> str:
    return f"{PREFIX}{_host()}-{os.getpid()}-"


_LEFTOVER = re.compile(re.escape(PREFIX) + r"([A-Za-z0-9]*)-(\d+)-")


# ------------------------------------------------------------------- folders
def ensure_folder(folder, for_path=None) -> Path | None:
    """Create ``folder`` (and its parents) when missing; return the outermost folder
    created, or None when it existed. A FormatError names the obstacle — a file where a
    folder should be, or a folder that cannot be made — and ``for_path``, the file
    that was to go there."""
    folder = Path(folder) if str(folder) else Path(".")
    if folder.is_dir():
        return None
    what = f"cannot write {str(for_path)!r}" if for_path is not None else "cannot create folder"
    blocker = next((f for f in (folder, *folder.parents) if f.exists() and not f.is_dir()), None)
    if blocker is not None:
        raise FormatError(f"{what}: {str(blocker)!r} is a file, not a folder")
    missing = folder
    while not missing.parent.is_dir() and missing.parent != missing:
        missing = missing.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FormatError(f"{what}: its folder {str(folder)!r} cannot be created "
                          f"({exc.strerror or exc})") from None
    return missing


def remove_leftovers(folder) -> list[Path]:
    """Remove the temporaries in ``folder`` left by kinegraph processes on this host
    that no longer run (killed before they could clean up); return what was removed.
    Temporaries of live processes, and of other hosts sharing the folder, are kept."""
    removed = []
    host = _host()
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return removed
    for entry in entries:
        m = _LEFTOVER.match(entry.name)
        if not m or m.group(1) != host or _alive(int(m.group(2))):
            continue
        try:
            shutil.rmtree(entry) if entry.is_dir() and not entry.is_symlink() else entry.unlink()
            removed.append(entry)
        except OSError:
            pass  # another run got there first, or no permission: harmless
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid() or os.name == "nt":  # Windows' os.kill(pid, 0) would stop it
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists but belongs to someone else
        return True
    return True


# ---------------------------------------------------------------- durability
def _fsync_path(path: Path) -> None:
    """fsync a file written by someone else (PyAV, Pillow, Graphviz): its bytes reach
    the disk before the rename makes them the target."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_folder(folder: Path) -> None:
    """fsync a folder so that a rename in it survives a crash (where supported)."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems do not sync folders; the rename is still atomic
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _set_mode(tmp: Path, target: Path) -> None:
    """The new file gets the old one's permissions, or the usual ones for a new file
    (temporaries are created private)."""
    try:
        if target.exists():
            mode = target.stat().st_mode & 0o7777
        else:
            mode = (0o777 if tmp.is_dir() else 0o666) & ~_umask()
        os.chmod(tmp, mode)
    except OSError:
        pass


@contextmanager
def _signals_held():
    """Ctrl-C and SIGTERM wait until the block is done: the renames of a commit are
    not cut in half (a .gltf never left old beside its new .bin). A signal that came
    meanwhile goes to the handler it was meant for at the end.

    Python runs signal handlers in the main thread only, so swapping the handlers
    there defers them reliably (masking the signal would not: another thread, numba's
    or PyAV's, would take it). Off the main thread a signal interrupts the main
    thread, not this block, and nothing needs doing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {}
    try:
        for number in (signal.SIGINT, getattr(signal, "SIGTERM", None)):
            if number is not None:
                previous[number] = signal.signal(number, lambda n, frame: caught.append(n))
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        for number in caught[:1]:  # one is enough: it stops the program
            handler = previous[number]
            if callable(handler):
                handler(number, None)
            elif handler != signal.SIG_IGN:
                signal.raise_signal(number)  # the default action, now that it is back


# ----------------------------------------------------------------- the notes
def unchanged_note(exc: BaseException) -> str | None:
    """What a failed write left alone, for the one-line message: "nothing written;
    film.mp4 unchanged", "nothing written" (there was no old file), or None when the
    exception did not stop a write."""
    notes = getattr(exc, "_kinegraph_unchanged", None)
    if not notes:
        cause = exc.__cause__ or exc.__context__
        return unchanged_note(cause) if cause is not None and cause is not exc else None
    kept = [target.name for target, existed in notes if existed]
    return "nothing written" + (f"; {', '.join(kept)} unchanged" if kept else "")


def _note(exc: BaseException | None, target: Path, existed: bool) -> None:
    if exc is None:
        return
    try:
        notes = exc.__dict__.setdefault("_kinegraph_unchanged", [])
        if (target, existed) not in notes:
            notes.append((target, existed))
    except (AttributeError, TypeError):  # an exception without a __dict__: no note
        pass


def _folder(folder: Path, target: Path, make: bool) -> None:
    if make:
        ensure_folder(folder, target)
    elif not folder.is_dir():
        raise FormatError(f"cannot write {str(target)!r}: folder {str(folder)!r} does not exist")


def _check_target(target: Path, folder_ok: bool) -> None:
    if target.is_dir() and not folder_ok:
        raise FormatError(f"cannot write {str(target)!r}: it is a folder; give a file name "
                          f"such as {str(target / ('out' + (target.suffix or '.dat')))!r}")
    if target.exists() and not target.is_dir() and not os.access(target, os.W_OK):
        raise FormatError(f"cannot write {str(target)!r}: the file is read-only")


# ------------------------------------------------------------ what both share
class _Staged:
    """What :class:`AtomicFile` and :class:`AtomicFiles` share: :meth:`discard`, and
    use as a context manager (commit on success, discard on any exception, Ctrl-C
    included). Subclasses set ``path``, ``target``, ``existed`` and ``done`` and give
    ``commit`` and ``_cleanup``."""

    committed = False   # True once the target was replaced (a later error changes nothing)

    def discard(self, exc: BaseException | None = None) -> None:
        """Remove what was staged; the target stays as it was. ``exc``, the exception
        that stopped the write, gets a note of that — unless the target was already
        replaced (a Ctrl-C held back during the rename arrives just after it)."""
        if self.committed:
            return
        if not self.done:
            self.done = True
            self._cleanup()
        _note(exc, self.target, self.existed)

    def __enter__(self) -> Path:
        return self.path

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard(exc)


# ---------------------------------------------------------------- one file
class AtomicFile(_Staged):
    """A temporary file beside ``target`` that becomes ``target`` on :meth:`commit`.

    ``path`` is the temporary (``.kinegraph-…`` + the target's extension), created
    empty at once — so an unwritable folder fails here, before any work. The folder
    is created when missing (``make_folder=False``: a FormatError instead).
    :meth:`discard` (or garbage collection of an uncommitted AtomicFile) removes the
    temporary. As a context manager: commit on success, discard on any exception,
    Ctrl-C included. A target that is a symbolic link stays one: the file it points
    to is replaced.
    """

    def __init__(self, target, make_folder: bool = True):
        self.target = Path(target)
        _check_target(self.target, folder_ok=False)
        # the file itself, through symbolic links: renaming over a link would replace
        # the link, not the file the user keeps elsewhere
        self._dest = Path(os.path.realpath(self.target)) if self.target.is_symlink() else self.target
        self.folder = self._dest.parent if str(self._dest.parent) else Path(".")
        _folder(self.folder, self.target, make_folder)
        remove_leftovers(self.folder)
        self.existed = self.target.exists()
        try:
            fd, name = tempfile.mkstemp(prefix=_prefix(), suffix=self._dest.suffix,
                                        dir=self.folder)
        except OSError as exc:
            raise FormatError(f"cannot write {str(self.target)!r}: {exc.strerror or exc} "
                              f"(the folder {str(self.folder)!r} does not take new files)") from None
        os.close(fd)
        self.path = Path(name)
        self.done = False
        self._cleanup = weakref.finalize(self, _remove, self.path)

    def __repr__(self) -> str:
        return f"AtomicFile({str(self.target)!r} via {self.path.name!r})"

    def commit(self) -> Path:
        """Make the temporary the target (fsync, then rename); return the target."""
        if self.done:
            return self.target
        try:
            _fsync_path(self.path)
            _set_mode(self.path, self._dest)
            with _signals_held():
                os.replace(self.path, self._dest)
                self.done = self.committed = True
        except OSError as exc:
            error = FormatError(f"cannot write {str(self.target)!r}: {exc.strerror or exc}")
            self.discard(error)
            raise error from None
        except BaseException as exc:  # Ctrl-C during the fsync: the old file stays
            self.discard(exc)
            raise
        self._cleanup.detach()
        _fsync_folder(self.folder)
        return self.target



# ------------------------------------------------------ a file and its sidecars
class AtomicFiles(_Staged):
    """A staging folder beside ``target`` whose files are moved beside it on commit.

    ``path`` is ``<staging folder>/<target's name>``: write the target and its
    sidecars there under their final names. On :meth:`commit` every file written is
    moved into the target's folder (``os.replace`` each), the target's own file last,
    so a reader never sees the new target with old sidecars missing.

    ``folder=True``: ``target`` is a folder of files (a PNG sequence). Then ``path``
    is the staging folder itself; on commit it is renamed to ``target`` when there is
    none yet, else its files replace the same names in ``target`` (other files there
    stay); the staging folder is made inside an existing ``target``, else beside it.
    """

    def __init__(self, target, folder: bool = False, make_folder: bool = True):
        self.target = Path(target)
        self.is_folder = folder
        _check_target(self.target, folder_ok=folder)
        if folder and self.target.exists() and not self.target.is_dir():
            raise FormatError(f"cannot write {str(self.target)!r}: it is a file, and a PNG "
                              "sequence goes into a folder")
        self.folder = self.target.parent if str(self.target.parent) else Path(".")
        _folder(self.folder, self.target, make_folder)
        self.existed = self.target.exists()
        # an existing sequence folder holds its own staging folder: same file system
        # even when the folder is a mount point
        where = self.target if folder and self.existed else self.folder
        remove_leftovers(where)
        try:
            self.stage = Path(tempfile.mkdtemp(prefix=_prefix(), dir=where))
        except OSError as exc:
            raise FormatError(f"cannot write {str(self.target)!r}: {exc.strerror or exc} "
                              f"(the folder {str(self.folder)!r} does not take new files)") from None
        self.path = self.stage if folder else self.stage / self.target.name
        self.done = False
        self._cleanup = weakref.finalize(self, _remove, self.stage)

    def __repr__(self) -> str:
        return f"AtomicFiles({str(self.target)!r} via {self.stage.name!r})"

    def commit(self) -> Path:
        """Move what was written into place; return the target."""
        if self.done:
            return self.target
        moved: list[str] = []
        try:
            files = sorted(p for p in self.stage.iterdir() if p.is_file())
            for f in files:
                _fsync_path(f)
            with _signals_held():
                if self.is_folder and not self.target.exists():
                    _set_mode(self.stage, self.target)
                    os.replace(self.stage, self.target)
                else:
                    into = self.target if self.is_folder else self.folder
                    main = self.stage / self.target.name
                    for f in sorted(files, key=lambda p: p == main):  # the target's file last
                        _set_mode(f, into / f.name)
                        os.replace(f, into / f.name)
                        moved.append(f.name)
                    _fsync_folder(into)
                self.done = self.committed = True
        except OSError as exc:
            error = FormatError(f"cannot write {str(self.target)!r}: {exc.strerror or exc}"
                                + (f"; already replaced: {', '.join(moved)}" if moved else ""))
            if moved:   # not "unchanged": some files are new; say which, and stop
                self.committed = True
                self._cleanup()
            self.discard(error)
            raise error from None
        except BaseException as exc:  # Ctrl-C during the fsyncs: nothing moved yet
            self.discard(exc)
            raise
        self._cleanup()   # the emptied staging folder (gone already when renamed)
        _fsync_folder(self.folder)
        return self.target



def _remove(path: Path) -> None:
    try:
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    except OSError:
        pass


@contextmanager
def atomic_path(target, sidecars: bool = False, make_folder: bool = True) -> Iterator[Path]:
    """Context manager yielding the path to write instead of ``target``: a temporary
    file (``sidecars=False``) or the target's name in a staging folder (``sidecars``:
    the writer also writes files beside it). See :class:`AtomicFile` and
    :class:`AtomicFiles`."""
    output = (AtomicFiles(target, make_folder=make_folder) if sidecars
              else AtomicFile(target, make_folder=make_folder))
    with output as path:
        yield path
