"""The studio's render jobs and exports, end to end: a real `kinegraph studio` process
on loopback, real HTTP, the films opened with PyAV."""

import contextlib
import io
import json
import threading
import time
import zipfile
from pathlib import Path

import av
import httpx
import pytest
from test_studio_server import glb_json, new_project, studio

SMALL = {"size": [64, 48], "frames": [0, 5]}
FINAL = ("done", "failed", "cancelled")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with studio(tmp_path_factory.mktemp("studio-jobs")) as s:
        yield s


def wait_for(http, job, condition, timeout=120.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        status = http.get(f"/api/renders/{job}").json()
        if condition(status):
            return status
        time.sleep(0.1)
    raise AssertionError(f"render job {job}: condition not met in time: {status}")


def render_children(server) -> list[int]:
    """The server's render worker processes (spawned children, not the resource
    tracker), read from /proc."""
    pid = server.proc.pid
    try:
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except OSError:
        return []
    out = []
    for child in children:
        try:
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in cmdline and not _build_worker(child):
            out.append(int(child))
    return out


def _build_worker(pid) -> bool:
    """Whether a child is the server's scene build worker (it names itself)."""
    from kinegraph.studio.build_pool import PROCESS_NAME

    try:
        return Path(f"/proc/{pid}/comm").read_text().strip() == PROCESS_NAME
    except OSError:
        return False


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


FORMATS = {"glb": "model/gltf-binary", "gltf": "model/gltf+json", "wrl": "model/vrml",
           "iv": "application/x-inventor", "obj": "model/obj", "stl": "model/stl",
           "ply": "application/x-ply", "kgproj": "application/json"}


def test_every_export_format_downloads_the_current_document(server):
    pid = new_project(server, "vase", "vase")
    with server.http() as http:
        got = {}
        for fmt, media in FORMATS.items():
            r = http.get(f"/api/projects/{pid}/export.{fmt}")
            assert r.status_code == 200, (fmt, r.text)
            assert r.headers["content-type"].startswith(media)
            assert r.headers["content-disposition"] == f'attachment; filename="vase.{fmt}"'
            got[fmt] = r.content
        bad = http.get(f"/api/projects/{pid}/export.dwg")
        missing = http.get("/api/projects/nothere/export.glb")
    assert got["glb"][:4] == b"glTF" and "vase" in [n.get("name") for n in glb_json(got["glb"])["nodes"]]
    gltf = json.loads(got["gltf"])   # one file: the buffer is embedded
    assert gltf["buffers"][0]["uri"].startswith("data:application/octet-stream;base64,")
    assert gltf["animations"]
    assert got["wrl"].startswith(b"#VRML V2.0") and got["iv"].startswith(b"#Inventor V2.1")
    assert b"\nv " in got["obj"] and got["ply"].startswith(b"ply")
    assert set(json.loads(got["kgproj"])["nodes"]) >= {"vase", "ground", "camera"}
    assert bad.status_code == 400 and "glb" in bad.json()["error"]
    assert missing.status_code == 404


def test_films_render_to_mp4_gif_and_png_zip_with_progress(server):
    pid = new_project(server, "films", "vase")
    with server.http() as http:
        jobs = {}
        for fmt in ("mp4", "gif", "png"):
            r = http.post(f"/api/projects/{pid}/renders", json={**SMALL, "format": fmt})
            assert r.status_code == 201, r.text
            jobs[fmt] = r.json()["job"]
        # the progress events of one job, until it is final
        events = []
        with http.stream("GET", f"/api/renders/{jobs['mp4']}/events") as stream:
            assert stream.headers["content-type"].startswith("text/event-stream")
            for line in stream.iter_lines():
                if line.startswith("data: "):
                    events.append(json.loads(line[6:]))
                    if events[-1]["state"] in FINAL:
                        break
        assert events[-1]["state"] == "done", events[-1]
        assert len(events) >= 2 and events[0]["state"] in ("queued", "running")
        statuses = {fmt: wait_for(http, job, lambda s: s["state"] in FINAL)
                    for fmt, job in jobs.items()}
        for status in statuses.values():
            assert status["state"] == "done", status
            assert status["frames_done"] == status["frames_total"] == 6
            assert status["settings"]["size"] == [64, 48] and status["project"] == pid
        listed = http.get(f"/api/projects/{pid}/renders").json()
        results = {fmt: http.get(f"/api/renders/{job}/result") for fmt, job in jobs.items()}
    assert {j["job"] for j in listed} == set(jobs.values())
    assert results["mp4"].headers["content-type"] == "video/mp4"
    assert results["gif"].headers["content-type"] == "image/gif"
    assert results["png"].headers["content-type"] == "application/zip"
    with av.open(io.BytesIO(results["mp4"].content)) as film:
        frames = list(film.decode(video=0))
    assert len(frames) == 6 and (frames[0].width, frames[0].height) == (64, 48)
    assert results["gif"].content[:6] == b"GIF89a"
    with zipfile.ZipFile(io.BytesIO(results["png"].content)) as archive:
        names = archive.namelist()
        assert len(names) == 6 and all(n.endswith(".png") for n in names)
        assert archive.read(names[0])[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("body, field", [
    ({"size": [64, 48]}, "format"),
    ({"format": "avi"}, "format"),
    ({"format": "mp4", "size": [1, 48]}, "size[0]"),
    ({"format": "mp4", "size": "big"}, "size"),
    ({"format": "mp4", "fps": 0}, "fps"),
    ({"format": "mp4", "shading": "toon"}, "shading"),
    ({"format": "mp4", "aa": 3}, "aa"),
    ({"format": "mp4", "frames": [5, 2]}, "frames[1]"),
    ({"format": "mp4", "fade_in": -1}, "fade_in"),
    ({"format": "mp4", "colour": "red"}, "colour"),
    ({"format": "mp4", "size": [8192, 8192], "aa": 16}, "size"),   # the pixels budget
])
def test_bad_render_settings_are_400_naming_the_field(server, body, field):
    pid = new_project(server, "bad")
    with server.http() as http:
        r = http.post(f"/api/projects/{pid}/renders", json=body)
        assert r.status_code == 400
        assert r.json()["error"].startswith(field)
        assert http.get(f"/api/projects/{pid}/renders").json() == []


def test_unknown_jobs_are_404(server):
    with server.http() as http:
        for url in ("/api/renders/0123456789abcdef", "/api/renders/../etc/result",
                    "/api/renders/0123456789abcdef/result"):
            assert http.get(url).status_code in (400, 404)
        assert http.post("/api/renders/0123456789abcdef/cancel").status_code == 404


def test_a_frame_range_beyond_the_film_fails_the_job(server):
    pid = new_project(server, "short", "vase")   # 48 frames at 24 fps
    with server.http() as http:
        job = http.post(f"/api/projects/{pid}/renders",
                        json={"format": "gif", "size": [64, 48], "frames": [40, 60]}).json()["job"]
        status = wait_for(http, job, lambda s: s["state"] in FINAL)
        assert status["state"] == "failed" and "last frame" in status["error"]
        assert http.get(f"/api/renders/{job}/result").status_code == 400


def test_cancel_stops_the_process_and_a_restart_fails_unfinished_jobs(tmp_path):
    long_job = {"format": "mp4", "size": [1280, 720], "aa": 16}   # minutes of rendering
    with studio(tmp_path) as s:
        pid = new_project(s, "long", "vase")
        with s.http() as http:
            job = http.post(f"/api/projects/{pid}/renders", json=long_job).json()["job"]
            wait_for(http, job, lambda st: st["frames_done"] >= 1)
            assert render_children(s)
            r = http.post(f"/api/renders/{job}/cancel")
            assert r.status_code == 200 and r.json()["state"] == "cancelled"
            assert http.get(f"/api/renders/{job}").json()["state"] == "cancelled"
            assert http.get(f"/api/renders/{job}/result").status_code == 400
            assert render_children(s) == []
            # nothing partial is left: only the job's status file
            assert [p.name for p in (tmp_path / "renders" / job).iterdir()] == ["job.json"]
            # a job running when the server stops, its progress stream open
            other = http.post(f"/api/projects/{pid}/renders", json=long_job).json()["job"]
            wait_for(http, other, lambda st: st["state"] == "running")
            seen = []

            def follow():
                with contextlib.suppress(httpx.HTTPError), s.http() as h, \
                        h.stream("GET", f"/api/renders/{other}/events") as stream:
                    seen.extend(line for line in stream.iter_lines() if line.startswith("data: "))
            reader = threading.Thread(target=follow, daemon=True)
            reader.start()
            wait_for(http, other, lambda st: seen)
            workers = render_children(s)
            assert len(workers) == 1
        # the open stream does not hold the server up: it stops (exit 0), not killed
        assert s.stop() == 0
        reader.join(20)
        assert not reader.is_alive() and json.loads(seen[0][6:])["state"] == "running"
        assert not alive(workers[0])   # the server's shutdown ended its worker
    with studio(tmp_path) as s, s.http() as http:
        status = http.get(f"/api/renders/{other}").json()
        assert status["state"] == "failed" and "interrupted" in status["error"]
        assert http.get(f"/api/renders/{job}").json()["state"] == "cancelled"
        assert {j["job"] for j in http.get(f"/api/projects/{pid}/renders").json()} == {job, other}


def test_delete_removes_a_final_job_and_refuses_a_running_one(server):
    pid = new_project(server, "deleted jobs", "vase")
    renders = Path(server.proc.args[4]) / "renders"
    with server.http() as http:
        small = http.post(f"/api/projects/{pid}/renders", json={**SMALL, "format": "gif"}).json()["job"]
        assert wait_for(http, small, lambda s: s["state"] in FINAL)["state"] == "done"
        long_job = http.post(f"/api/projects/{pid}/renders",
                             json={"format": "mp4", "size": [1280, 720], "aa": 16}).json()["job"]
        r = http.delete(f"/api/renders/{long_job}")
        assert r.status_code == 409
        state = http.get(f"/api/renders/{long_job}").json()["state"]
        assert state in ("queued", "running") and state in r.json()["error"]
        assert http.post(f"/api/renders/{long_job}/cancel").json()["state"] == "cancelled"
        for job in (small, long_job):
            r = http.delete(f"/api/renders/{job}")
            assert r.status_code == 200 and r.json() == {"deleted": job}
            assert not (renders / job).exists()
            assert http.get(f"/api/renders/{job}").status_code == 404
            assert http.delete(f"/api/renders/{job}").status_code == 404
        assert http.get(f"/api/projects/{pid}/renders").json() == []
