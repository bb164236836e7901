"""Interrupted and failing renders never lose work: `kinegraph render` run as a child
process over an existing film, stopped by SIGINT, SIGTERM, SIGKILL or an exception in
the user's script after a few frames. The old film must be byte-identical afterwards
and no temporary may remain (SIGKILL: a hidden leftover, swept by the next run)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

OLD = b"the old film: not a video, but it must survive byte for byte"

# Frame 5 (t = 5/24 s) writes a marker, so the test knows frames were rendered; after
# it each frame takes a while, so the child is still rendering when the signal comes.
# Frame 37 raises when STOP_AT is set. (The animation also samples the function at
# quarter seconds when it starts: neither time is one of those.)
SCRIPT = """\
import os, time
import kinegraph as kg

MARKER = {marker!r}
box = kg.Node("box", mesh=kg.cuboid(1.0))
animation = kg.Animation(box, duration=10.0, fps=24)


def lift(t):
    if abs(t - 5 / 24) < 1e-9:
        open(MARKER, "w").close()
    if os.environ.get("STOP_AT") and abs(t - 37 / 24) < 1e-9:
        return [0, 0, 1 / 0]   # the user's bug
    if t > 5 / 24:
        time.sleep(0.05)
    return [0.0, 0.0, t]


animation.bind(box, "translation", lift)
"""


def start(script, out, **env):
    return subprocess.Popen(
        [sys.executable, "-m", "kinegraph", "render", str(script), "-o", str(out),
         "--size", "32x24", "--backend", "cpu", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, **env})


def wait_for(marker, proc, limit=300.0) -> None:
    """Until the child has rendered a few frames (bounded: a stuck child fails)."""
    end = time.monotonic() + limit
    while not marker.exists():
        if proc.poll() is not None:
            pytest.fail(f"the render ended before frame 5: {proc.communicate()[1]}")
        if time.monotonic() > end:
            pytest.fail("no frame 5 after 300 s")
        time.sleep(0.05)


@pytest.fixture
def setup(tmp_path):
    films, work = tmp_path / "films", tmp_path / "work"
    films.mkdir()
    work.mkdir()
    marker = work / "frame5"
    script = work / "slow.py"
    script.write_text(SCRIPT.format(marker=str(marker)))
    target = films / "film.mp4"
    target.write_bytes(OLD)
    return script, target, marker


def run_and_stop(script, target, marker, sig=None, **env):
    proc = start(script, target, **env)
    try:
        if sig is not None:
            wait_for(marker, proc)
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=300)
        return proc.returncode, err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_mid_render_leaves_the_old_film(setup, sig, code):
    script, target, marker = setup
    returncode, err = run_and_stop(script, target, marker, sig)
    assert returncode == code, err
    assert err.strip() == "kinegraph: interrupted; nothing written; film.mp4 unchanged"
    assert target.read_bytes() == OLD
    assert [p.name for p in target.parent.iterdir()] == ["film.mp4"]  # no temporary


def test_an_exception_in_the_script_mid_render_leaves_the_old_film(setup):
    script, target, marker = setup
    returncode, err = run_and_stop(script, target, marker, STOP_AT="1")
    assert returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    bug = next(n for n, line in enumerate(SCRIPT.splitlines(), 1) if "1 / 0" in line)
    assert lines[0].startswith("kinegraph: error: ") and f"slow.py:{bug}:" in lines[0]
    assert "t = 1.542 s (frame 37)" in lines[0] and "ZeroDivisionError" in lines[0]
    assert lines[0].endswith("nothing written; film.mp4 unchanged")
    assert target.read_bytes() == OLD
    assert [p.name for p in target.parent.iterdir()] == ["film.mp4"]


def test_debug_shows_the_traceback_of_the_users_code(setup):
    script, target, _ = setup
    proc = subprocess.run(
        [sys.executable, "-m", "kinegraph", "--debug", "render", str(script), "-o", str(target),
         "--size", "32x24", "--backend", "cpu", "--quiet", "--frames", "30:40"],
        capture_output=True, text=True, timeout=300, env={**os.environ, "STOP_AT": "1"},
        check=False)
    assert proc.returncode == 2
    assert "Traceback" in proc.stderr and "ZeroDivisionError: division by zero" in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("kinegraph: error: ")
    assert target.read_bytes() == OLD


def test_sigkill_leaves_the_old_film_and_the_next_run_sweeps_the_leftover(setup):
    """SIGKILL cannot be handled, but the rename never happened: the old film is
    intact. The temporary left behind is hidden and never named like the film; the
    next write into the folder removes it (its process is gone)."""
    script, target, marker = setup
    returncode, _ = run_and_stop(script, target, marker, signal.SIGKILL)
    assert returncode == -signal.SIGKILL
    assert target.read_bytes() == OLD
    leftovers = [p for p in target.parent.iterdir() if p != target]
    assert all(p.name.startswith(".kinegraph-") and p.suffix == ".mp4" for p in leftovers)
    proc = subprocess.run(
        [sys.executable, "-m", "kinegraph", "render", str(script), "-o", str(target),
         "--size", "32x24", "--backend", "cpu", "--quiet", "--frames", "0:3"],
        capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert [p.name for p in target.parent.iterdir()] == ["film.mp4"]
    assert target.read_bytes() != OLD and target.read_bytes()[4:8] == b"ftyp"
