"""Mattes of studio renders, end to end (a real `kinegraph studio` process, real HTTP):
pictures and videos uploaded as assets (checked by opening them), render jobs with a
``matte`` (validated against the project's assets, the field named when refused), and
films whose background is the matte's pixels (decoded with PyAV)."""

from __future__ import annotations

import io
import time

import av
import numpy as np
import pytest
from PIL import Image
from studio_proc import new_project, studio

from kinegraph import cuboid
from kinegraph.geometry.meshio import save_mesh

W, H = 64, 48
FINAL = ("done", "failed", "cancelled")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with studio(tmp_path_factory.mktemp("studio-matte")) as s:
        yield s


def picture(width=W, height=H) -> np.ndarray:
    """Four flat quadrants (flat areas survive the codec's chroma subsampling)."""
    img = np.zeros((height, width, 3), np.uint8)
    img[: height // 2, : width // 2] = (200, 40, 40)
    img[: height // 2, width // 2:] = (40, 180, 60)
    img[height // 2:, : width // 2] = (30, 60, 200)
    img[height // 2:, width // 2:] = (230, 200, 40)
    return img


def png_bytes(img: np.ndarray, fmt="PNG") -> bytes:
    out = io.BytesIO()
    Image.fromarray(img).save(out, format=fmt)
    return out.getvalue()


def mp4_bytes(frames: list[np.ndarray], fps=24) -> bytes:
    out = io.BytesIO()
    with av.open(out, "w", format="mp4") as container:
        stream = container.add_stream("libx264", rate=fps)
        stream.width, stream.height, stream.pix_fmt = frames[0].shape[1], frames[0].shape[0], "yuv420p"
        stream.options = {"qp": "0"}   # lossless: the test compares pixels
        for f in frames:
            container.mux(stream.encode(av.VideoFrame.from_ndarray(f, format="rgb24")))
        container.mux(stream.encode())
    return out.getvalue()


def upload(http, pid, name, data):
    return http.post(f"/api/projects/{pid}/assets", params={"name": name}, content=data)


def render(http, pid, body, timeout=120.0) -> list[np.ndarray]:
    r = http.post(f"/api/projects/{pid}/renders", json=body)
    assert r.status_code == 201, r.text
    job = r.json()["job"]
    deadline = time.monotonic() + timeout
    while (status := http.get(f"/api/renders/{job}").json())["state"] not in FINAL:
        assert time.monotonic() < deadline, status
        time.sleep(0.1)
    assert status["state"] == "done", status
    assert status["settings"]["matte"] == body.get("matte")
    with av.open(io.BytesIO(http.get(f"/api/renders/{job}/result").content)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


def corners(img: np.ndarray) -> np.ndarray:
    """Blocks inside each quadrant's outer corner (8×8 at the top, 8×4 at the bottom):
    away from the vase and its floor, drawn between, and from the quadrant edges the
    codec blurs."""
    h, w = img.shape[:2]
    return np.concatenate([img[2:10, 2:10], img[2:10, w - 10:w - 2], img[h - 5:h - 1, 2:10],
                           img[h - 5:h - 1, w - 10:w - 2]]).astype(int)


def test_pictures_and_videos_are_assets_of_their_kind_and_bad_files_are_refused(server, tmp_path):
    pid = new_project(server, "assets")
    with server.http() as http:
        r = upload(http, pid, "bg.png", png_bytes(picture()))
        assert r.status_code == 201, r.text
        assert r.json()["kind"] == "image" and (r.json()["width"], r.json()["height"]) == (W, H)
        r = upload(http, pid, "bg.JPG", png_bytes(picture(), "JPEG"))
        assert r.status_code == 201 and r.json()["kind"] == "image", r.text
        r = upload(http, pid, "clip.mp4", mp4_bytes([picture()] * 3))
        assert r.status_code == 201, r.text
        assert r.json()["kind"] == "video" and r.json()["frames"] == 3 and r.json()["width"] == W
        mesh = save_mesh(cuboid([1, 1, 1]), tmp_path / "box.stl").read_bytes()
        assert upload(http, pid, "box.stl", mesh).json()["kind"] == "mesh"
        kinds = {a["name"]: a["kind"] for a in http.get(f"/api/projects/{pid}/assets").json()}
        assert kinds == {"bg.png": "image", "bg.JPG": "image", "clip.mp4": "video", "box.stl": "mesh"}
        for name, data, words in (("broken.png", b"\x89PNG not really", "not a readable picture"),
                                  ("broken.webm", b"\x1aE\xdf\xa3 nope", "not a readable video"),
                                  ("still.bmp", png_bytes(picture()), ".png, .jpg, .jpeg")):
            r = upload(http, pid, name, data)
            assert r.status_code == 400 and name in r.json()["error"] and words in r.json()["error"], r.text
        assert len(http.get(f"/api/projects/{pid}/assets").json()) == 4
        clip = upload(http, pid, "clip.mp4", mp4_bytes([picture()] * 3)).json()["asset"]   # stored once
        thumb = http.get(f"/api/projects/{pid}/assets/{clip}/thumbnail.png")
        assert thumb.status_code == 200 and thumb.headers["content-type"] == "image/png"
        assert Image.open(io.BytesIO(thumb.content)).size == (W, H)


def test_a_matte_must_be_a_picture_or_video_of_the_project(server, tmp_path):
    pid, other = new_project(server, "m1"), new_project(server, "m2")
    with server.http() as http:
        mesh = upload(http, pid, "box.stl", save_mesh(cuboid([1, 1, 1]), tmp_path / "b.stl").read_bytes()).json()
        foreign = upload(http, other, "bg.png", png_bytes(picture())).json()
        for matte, words in ((mesh["asset"], "is a mesh"), (foreign["asset"], "not an asset of this project"),
                             ("0" * 64, "not an asset of this project"), ("nope", "SHA-256")):
            r = http.post(f"/api/projects/{pid}/renders", json={"format": "mp4", "size": [W, H], "matte": matte})
            assert r.status_code == 400, r.text
            assert r.json()["error"].startswith("matte") and words in r.json()["error"], r.text
        assert http.get(f"/api/projects/{pid}/renders").json() == []


def test_frames_show_the_matte_where_nothing_is_drawn(server):
    pid = new_project(server, "vase", "vase")
    bg = picture()
    with server.http() as http:
        still = upload(http, pid, "bg.png", png_bytes(bg)).json()["asset"]
        # twice the frame size: scaled down to the frame (same proportions)
        big = upload(http, pid, "big.png", png_bytes(picture(2 * W, 2 * H))).json()["asset"]
        video_frames = [bg, 255 - bg]   # two different frames: the film follows the video
        clip = upload(http, pid, "clip.mp4", mp4_bytes(video_frames)).json()["asset"]
        plain = render(http, pid, {"format": "mp4", "size": [W, H], "frames": [0, 1]})
        for asset, expected in ((still, [bg, bg]), (big, [bg, bg]), (clip, video_frames)):
            frames = render(http, pid, {"format": "mp4", "size": [W, H], "frames": [0, 1], "matte": asset})
            assert len(frames) == 2
            for frame, want in zip(frames, expected):
                assert np.abs(corners(frame) - corners(want)).max() <= 12
            # the vase is still drawn over it: the middle differs from the matte
            assert np.abs(frames[0][H // 4: 3 * H // 4, W // 3: 2 * W // 3].astype(int)
                          - expected[0][H // 4: 3 * H // 4, W // 3: 2 * W // 3]).max() > 40
        # without a matte the corners are the document's background, not the picture
        assert np.abs(corners(plain[0]) - corners(bg)).max() > 40
