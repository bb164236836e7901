"""kinegraph.io.atomic: a temporary beside the target, renamed over it when complete."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest

from kinegraph.errors import FormatError
from kinegraph.io.atomic import (
    AtomicFile,
    AtomicFiles,
    atomic_path,
    ensure_folder,
    remove_leftovers,
    unchanged_note,
)


def names(folder):
    return sorted(p.name for p in folder.iterdir())


def test_the_target_appears_complete_with_its_extension_kept(tmp_path):
    target = tmp_path / "film.mp4"
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".mp4"
        assert tmp.name.startswith(".kinegraph-") and "film" not in tmp.name
        tmp.write_bytes(b"new")
        assert not target.exists()
    assert target.read_bytes() == b"new" and names(tmp_path) == ["film.mp4"]


def test_an_exception_keeps_the_old_file_and_notes_it(tmp_path):
    target = tmp_path / "film.mp4"
    target.write_bytes(b"old")
    with pytest.raises(ValueError) as info, atomic_path(target) as tmp:
        tmp.write_bytes(b"half")
        raise ValueError("boom")
    assert target.read_bytes() == b"old" and names(tmp_path) == ["film.mp4"]
    assert unchanged_note(info.value) == "nothing written; film.mp4 unchanged"
    with pytest.raises(KeyboardInterrupt) as info, atomic_path(tmp_path / "new.gif"):
        raise KeyboardInterrupt
    assert unchanged_note(info.value) == "nothing written" and names(tmp_path) == ["film.mp4"]
    assert unchanged_note(ValueError()) is None


def test_permissions_follow_the_old_file_or_the_umask(tmp_path):
    old = tmp_path / "old.png"
    old.write_bytes(b"x")
    old.chmod(0o640)
    with atomic_path(old) as tmp:
        tmp.write_bytes(b"y")
    assert stat.S_IMODE(old.stat().st_mode) == 0o640
    mask = os.umask(0o022)
    try:
        with atomic_path(tmp_path / "new.png") as tmp:
            tmp.write_bytes(b"z")
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "new.png").stat().st_mode) == 0o644  # not the private 0600


def test_sidecars_are_staged_under_their_final_names(tmp_path):
    target = tmp_path / "scene.gltf"
    for content in (b"first", b"second"):
        with AtomicFiles(target) as staged:
            assert staged.name == "scene.gltf" and staged.parent != tmp_path
            staged.with_suffix(".bin").write_bytes(content)
            staged.write_bytes(content)
    assert names(tmp_path) == ["scene.bin", "scene.gltf"]
    assert (tmp_path / "scene.bin").read_bytes() == b"second"
    with pytest.raises(OSError), AtomicFiles(target) as staged:
        staged.with_suffix(".bin").write_bytes(b"third")
        raise OSError("disk full")
    assert (tmp_path / "scene.bin").read_bytes() == b"second"
    assert names(tmp_path) == ["scene.bin", "scene.gltf"]


def test_a_folder_target_is_renamed_into_place_or_filled(tmp_path):
    frames = tmp_path / "frames"
    with AtomicFiles(frames, folder=True) as stage:
        (stage / "f0.png").write_bytes(b"0")
    assert names(frames) == ["f0.png"]
    (frames / "keep.txt").write_text("mine")
    with AtomicFiles(frames, folder=True) as stage:
        assert stage.parent == frames  # an existing folder holds its own stage
        (stage / "f0.png").write_bytes(b"new")
        (stage / "f1.png").write_bytes(b"1")
    assert names(frames) == ["f0.png", "f1.png", "keep.txt"]
    assert (frames / "f0.png").read_bytes() == b"new"


def test_bad_targets_fail_before_any_work(tmp_path):
    (tmp_path / "dir.mp4").mkdir()
    with pytest.raises(FormatError, match="it is a folder"):
        AtomicFile(tmp_path / "dir.mp4")
    blocker = tmp_path / "notes.txt"
    blocker.write_text("a file")
    with pytest.raises(FormatError, match="notes.txt' is a file, not a folder"):
        AtomicFile(blocker / "sub" / "film.mp4")
    with pytest.raises(FormatError, match="cannot write '/proc/x.mp4'"):
        AtomicFile("/proc/x.mp4")
    with pytest.raises(FormatError, match="does not exist"):
        AtomicFile(tmp_path / "missing" / "x.stl", make_folder=False)
    assert names(tmp_path) == ["dir.mp4", "notes.txt"]


def test_ensure_folder_reports_the_outermost_folder_made(tmp_path):
    assert ensure_folder(tmp_path / "a" / "b" / "c") == tmp_path / "a"
    assert (tmp_path / "a" / "b" / "c").is_dir()
    assert ensure_folder(tmp_path / "a" / "b") is None


def test_leftovers_of_dead_processes_are_swept_live_ones_kept(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    with atomic_path(tmp_path / "live.mp4") as live:
        host = live.name.split("-")[1]
        stale = tmp_path / f".kinegraph-{host}-{dead}-abcd1234.mp4"
        stale.write_bytes(b"left by a killed run")
        other_host = tmp_path / f".kinegraph-elsewhere-{dead}-abcd1234.mp4"
        other_host.write_bytes(b"maybe still being written on another machine")
        assert remove_leftovers(tmp_path) == [stale]
        assert live.exists() and other_host.exists()  # ours is alive; theirs unknown
        live.write_bytes(b"done")
    assert names(tmp_path) == [other_host.name, "live.mp4"]


def test_ctrl_c_during_the_renames_waits_until_they_are_done():
    import signal
    import threading

    from kinegraph.io.atomic import _signals_held

    done = []
    # another thread alive, as numba's and PyAV's are while rendering
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        with pytest.raises(KeyboardInterrupt), _signals_held():
            signal.raise_signal(signal.SIGINT)
            done.append("renames")  # not held, the interrupt would come before this line
    finally:
        stop.set()
        worker.join()
    assert done == ["renames"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_symbolic_link_stays_a_link_to_the_new_file(tmp_path):
    real = tmp_path / "store" / "film.gif"
    real.parent.mkdir()
    real.write_bytes(b"old")
    link = tmp_path / "film.gif"
    link.symlink_to(real)
    with atomic_path(link) as tmp:
        tmp.write_bytes(b"new")
    assert link.is_symlink() and real.read_bytes() == b"new"
    assert names(tmp_path) == ["film.gif", "store"] and names(real.parent) == ["film.gif"]


def test_a_signal_held_back_during_the_rename_does_not_claim_the_old_file_stayed(tmp_path, monkeypatch):
    """A Ctrl-C that arrived during the rename is delivered just after it: the file is
    new by then, and the message must not say "unchanged"."""
    import contextlib

    import kinegraph.io.atomic as atomic

    @contextlib.contextmanager
    def held_then_delivered():
        yield
        raise KeyboardInterrupt

    target = tmp_path / "f.txt"
    target.write_text("old")
    monkeypatch.setattr(atomic, "_signals_held", held_then_delivered)
    output = atomic.AtomicFile(target)
    output.path.write_text("new")
    with pytest.raises(KeyboardInterrupt) as caught:
        output.commit()
    assert target.read_text() == "new"
    assert atomic.unchanged_note(caught.value) is None
