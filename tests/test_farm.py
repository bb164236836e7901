"""Rendering on a Dask cluster (kinegraph.farm): the same film as a serial render,
a worker killed mid-render, a failing frame, Ctrl-C, version checks — with a real
local cluster of worker processes."""

from __future__ import annotations

import filecmp
import io
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import av
import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from kinegraph.cli.main import main  # noqa: E402
from kinegraph.cli.script import load_animation  # noqa: E402
from kinegraph.errors import FarmError, ScriptError  # noqa: E402
from kinegraph.farm.cluster import check_versions, open_client  # noqa: E402
from kinegraph.render.film import render_film  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
LOOK = dict(size=(96, 64), backend="cpu", shading="phong", progress=False)

SCRIPT = """
import time
import kinegraph as kg

box = kg.Node("box", mesh=kg.cuboid((1, 1, 1), center=True),
              material=kg.Material(color=(0.8, 0.3, 0.2)))
ball = kg.Node("ball", mesh=kg.sphere(0.5, segments=16, rings=8), translation=(0, 2, 0))
animation = kg.Animation(kg.Node("stage", children=[box, ball]), duration=2.0, fps=24,
                         view=(1.0, -1.4, 0.9))

FAIL_AT = {fail_at!r}

def slide(t):
    time.sleep({delay})
    if FAIL_AT is not None and abs(t - FAIL_AT) < 1e-9:  # one frame's time only
        raise ValueError("the box fell off the table")
    return (2.0 * t - 2.0, 0.0, 0.0)

animation.bind(box, "translation", slide)
"""


def script(tmp_path, delay=0.0, fail_at=None, name="scene.py") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(SCRIPT.format(delay=delay, fail_at=fail_at)))
    return path


@pytest.fixture(scope="module")
def client():
    with open_client(workers=2) as c:
        yield c


def test_png_sequence_is_byte_identical_to_a_serial_render(client, tmp_path):
    animation = load_animation(ROOT / "examples" / "luxo.py")
    serial = render_film(animation, tmp_path / "serial/", frames=(0, 20), **LOOK)
    farmed = render_film(animation, tmp_path / "farm/", frames=(0, 20), client=client, chunk=3, **LOOK)
    names = sorted(p.name for p in serial.iterdir())
    assert names == sorted(p.name for p in farmed.iterdir()) and len(names) == 20
    assert all(filecmp.cmp(serial / n, farmed / n, shallow=False) for n in names)


def decoded(path) -> list:
    with av.open(str(path)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


def test_mp4_decodes_to_the_same_frames_as_a_serial_render(client, tmp_path):
    animation = load_animation(script(tmp_path))
    serial = decoded(render_film(animation, tmp_path / "serial.mp4", **LOOK))
    farmed = decoded(render_film(animation, tmp_path / "farm.mp4", client=client, **LOOK))
    assert len(serial) == len(farmed) == 48
    assert all(np.array_equal(a, b) for a, b in zip(serial, farmed))
    assert not np.array_equal(farmed[0], farmed[-1])  # the box moved: a real film


def test_a_worker_killed_mid_render_has_its_chunks_rerun(tmp_path):
    animation = load_animation(script(tmp_path, delay=0.04))
    serial = render_film(animation, tmp_path / "serial/", **LOOK)
    with open_client(workers=2) as c:
        pids = c.run(os.getpid)
        killed = []

        def kill_one():
            time.sleep(1.0)   # chunks of 2 frames take 0.1 s: the render is under way
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

        killer = threading.Thread(target=kill_one)
        killer.start()
        try:
            farmed = render_film(animation, tmp_path / "farm/", client=c, chunk=2, **LOOK)
        finally:
            killer.join()
        assert killed
        alive = set(c.run(os.getpid).values())
        assert killed[0] not in alive  # the nanny started a new worker process
    names = sorted(p.name for p in serial.iterdir())
    assert len(names) == 48 and names == sorted(p.name for p in farmed.iterdir())
    assert all(filecmp.cmp(serial / n, farmed / n, shallow=False) for n in names)


def test_a_failing_frame_stops_the_render_and_leaves_no_film(client, tmp_path):
    animation = load_animation(script(tmp_path, fail_at=29 / 24))
    out = tmp_path / "film.mp4"
    with pytest.raises(ScriptError) as caught:
        render_film(animation, out, client=client, chunk=4, **LOOK)
    message = caught.value.one_line()
    assert "frame 29" in message and "the box fell off the table" in message
    assert "scene.py" in message  # the user's file and line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.py"]  # no film, no temporary


def test_cli_farm_film_matches_the_serial_one(tmp_path):
    path = script(tmp_path)
    assert main(["render", str(path), "-o", str(tmp_path) + "/serial/", "--size", "96x64",
                 "--backend", "cpu", "--quiet"]) == 0
    assert main(["render", str(path), "-o", str(tmp_path / "farm/"), "--size", "96x64",
                 "--backend", "cpu", "--quiet", "--workers", "2", "--chunk", "5"]) == 0
    names = sorted(p.name for p in (tmp_path / "serial").iterdir())
    assert len(names) == 48
    assert all(filecmp.cmp(tmp_path / "serial" / n, tmp_path / "farm" / n, shallow=False) for n in names)


@pytest.mark.parametrize("options, expected", [
    (["--chunk", "4"], "--chunk needs --workers N"),
    (["--workers", "0"], "--workers '0': expected a whole number ≥ 1"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "--workers and --scheduler: give one"),
    (["--scheduler", "localhost"], "--scheduler 'localhost': give a Dask scheduler address"),
    (["--scheduler", "tcp://127.0.0.1:9", "--threads-per-worker", "2"], "--threads-per-worker is for a local"),
])
def test_bad_farm_options_are_one_line_errors(tmp_path, capsys, options, expected):
    assert main(["render", str(script(tmp_path)), "-o", str(tmp_path / "f.mp4"), *options]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and expected in err
    assert not (tmp_path / "f.mp4").exists()


def installed_probe(folder: Path, version: str) -> str:
    """A folder holding an installed distribution ``kgfarmprobe`` of ``version``
    (what importlib.metadata, and so Dask's version check, reads)."""
    info = folder / f"kgfarmprobe-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: kgfarmprobe\nVersion: {version}\n")
    return str(folder)


def test_a_worker_with_another_package_version_is_refused(tmp_path, monkeypatch):
    import kinegraph.farm.cluster as cluster

    monkeypatch.setattr(cluster, "CHECKED_PACKAGES", cluster.CHECKED_PACKAGES + ("kgfarmprobe",))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0") as lc, \
            distributed.Client(lc) as c:
        # (every farm render's check passes where the versions agree; Dask caches a
        # package's version once read, so the probe is first read after its install)
        monkeypatch.syspath_prepend(installed_probe(tmp_path / "here", "1.2.3"))  # after the spawn
        there = installed_probe(tmp_path / "worker", "9.9")
        c.run(lambda: sys.path.insert(0, there))
        with pytest.raises(FarmError, match=r"runs kgfarmprobe 9\.9, this machine 1\.2\.3: install "
                                             r"the same kgfarmprobe version on every worker"):
            check_versions(c)


def test_no_farm_option_means_dask_is_never_imported(tmp_path):
    path = script(tmp_path)
    code = textwrap.dedent(f"""
        import sys
        from kinegraph.cli.main import main
        assert main(["render", {str(path)!r}, "-o", {str(tmp_path / 'f.gif')!r}, "--size", "32x24",
                     "--frames", "0:2", "--quiet"]) == 0
        loaded = sorted(m for m in sys.modules if m.split(".")[0] in ("dask", "distributed"))
        assert not loaded, loaded
        """)
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, timeout=120)


def test_ctrl_c_cancels_and_leaves_no_worker_behind(tmp_path):
    psutil = pytest.importorskip("psutil")
    path = script(tmp_path, delay=0.2)  # 48 frames × 0.2 s: still rendering when interrupted
    out = tmp_path / "film.mp4"
    process = subprocess.Popen([sys.executable, "-m", "kinegraph", "render", str(path), "-o", str(out),
                                "--size", "32x24", "--workers", "2", "--chunk", "2", "--quiet"],
                               cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    try:
        parent = psutil.Process(process.pid)
        deadline = time.monotonic() + 60
        children = []
        while time.monotonic() < deadline and len(children) < 2:  # two nannies started
            time.sleep(0.2)
            children = [c for c in parent.children(recursive=True) if c.is_running()]
        time.sleep(2.0)  # the workers are rendering
        assert process.poll() is None, process.stderr.read()
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, err
    assert "interrupted" in err
    gone, alive = psutil.wait_procs(children, timeout=20)
    assert not alive, [p.pid for p in alive]
    assert not out.exists()


def test_a_batch_of_stills_on_the_farm_matches_render_still(client, tmp_path):
    from kinegraph.render.film import render_still, render_stills

    animation = load_animation(ROOT / "examples" / "luxo.py")
    look = dict(size=(96, 64), backend="cpu", aa=4)
    times = [0.0, 1.5, 7.25, 20.0]
    farmed = list(render_stills(animation, times, client=client, chunk=1, **look))
    assert len(farmed) == 4
    for t, image in zip(times, farmed):
        assert np.array_equal(image, render_still(animation, t, **look))
    assert not np.array_equal(farmed[0], farmed[2])


def test_cli_still_batch_with_workers(tmp_path, capsys):
    path = script(tmp_path)
    assert main(["still", str(path), "--times", "0,0.5,1.75", "-o", str(tmp_path / "s_%02d.png"),
                 "--size", "64x48", "--backend", "cpu", "--workers", "1"]) == 0
    written = capsys.readouterr().out.split()
    assert written == [str(tmp_path / f"s_{k:02d}.png") for k in range(3)]
    assert main(["still", str(path), "--times", "0,0.5,1.75", "-o", str(tmp_path) + "/serial/",
                 "--size", "64x48", "--backend", "cpu"]) == 0
    for k in range(3):
        assert filecmp.cmp(tmp_path / f"s_{k:02d}.png", tmp_path / "serial" / f"scene_{k:03d}.png",
                           shallow=False)
    assert main(["still", str(path), "--times", "0,3", "-o", str(tmp_path) + "/x/"]) == 2
    assert "3 s is outside the animation" in capsys.readouterr().err
    assert main(["still", str(path), "--workers", "2"]) == 2
    assert "give --times" in capsys.readouterr().err


def test_studio_render_jobs_use_the_cluster_given_to_the_server(tmp_path):
    import zipfile

    from studio_proc import new_project, studio
    from test_studio_jobs import wait_for

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0") as lc, \
            distributed.Client(lc) as client:
        with studio(tmp_path / "projects", "--scheduler", lc.scheduler_address) as server:
            pid = new_project(server, "vase", "vase")
            with server.http() as http:
                job = http.post(f"/api/projects/{pid}/renders",
                                json={"size": [64, 48], "frames": [0, 3], "format": "png"}).json()["job"]
                status = wait_for(http, job, lambda s: s["state"] in ("done", "failed"))
                assert status["state"] == "done", status
                assert status["frames_done"] == 4
                result = http.get(f"/api/renders/{job}/result")
        with zipfile.ZipFile(io.BytesIO(result.content)) as archive:
            assert len(archive.namelist()) == 4
        # the frames were rendered by the cluster's worker: it ran render_chunk tasks
        done = client.run_on_scheduler(lambda dask_scheduler: [
            str(k) for k in dask_scheduler.task_prefixes])
        assert any("render_chunk" in name for name in done)
    assert main(["studio", str(tmp_path / "x"), "--scheduler", "nowhere"]) == 2


def test_a_conjugate_generation_film_on_the_farm_is_the_serial_one(tmp_path):
    problem = str(ROOT / "examples" / "conjugate" / "disc_cam.toml")
    common = ["conjugate", problem, "--grid", "2", "31", "--size", "96x72", "--duration", "1"]
    assert main([*common, "--video", str(tmp_path / "serial.mp4")]) == 0
    assert main([*common, "--video", str(tmp_path / "farm.mp4"), "--workers", "1"]) == 0
    serial, farmed = decoded(tmp_path / "serial.mp4"), decoded(tmp_path / "farm.mp4")
    assert len(serial) == len(farmed) == 24
    assert all(np.array_equal(a, b) for a, b in zip(serial, farmed))
    assert main(["conjugate", problem, "--workers", "2"]) == 2   # a farm is for --video
