"""Video output: kinegraph's writers side by side with the plain way of doing the same.

    .venv/bin/python benchmarks/video_bench.py [--frames 96] [--size 1280x720]

Contenders, each run in its own process so that its peak memory is its own:

* MP4  — ``kinegraph.io.video.VideoWriter`` against a bare PyAV loop with the same
  encoder settings (libx264, CRF 18, preset medium, yuv420p): the cost of kinegraph's
  checks and conversions.
* GIF  — kinegraph (FFmpeg's GIF encoder through PyAV, one octree palette per frame,
  streamed) against Pillow's ``save(save_all=True, append_images=...)``, the usual
  one-liner, which keeps every frame until the end.
* PNG  — kinegraph's PNG sequence (compression level 3) against Pillow's default save.

Frames are synthetic but film-like: a smooth shaded backdrop and a flat-coloured box
moving across it. Printed: frames/s, ratio to the peer, file size, peak memory.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np


def frames(n: int, w: int, h: int):
    y, x = np.mgrid[0:h, 0:w]
    backdrop = np.stack([90 + 60 * x / w, 110 + 50 * y / h, 160 - 40 * x / w], axis=2).astype(np.uint8)
    for i in range(n):
        img = backdrop.copy()
        x0 = int((w - h // 3) * i / max(n - 1, 1))
        img[h // 3:2 * h // 3, x0:x0 + h // 3] = (200, 40, 30)
        img[2 * h // 3:2 * h // 3 + 8, x0:x0 + h // 3] = (60, 20, 15)  # a shadow line
        yield img


def run_kinegraph(kind: str, out: Path, n: int, w: int, h: int):
    from kinegraph.io.video import VideoWriter

    target = {"mp4": out / "k.mp4", "gif": out / "k.gif", "png": out / "k" / "f_%04d.png"}[kind]
    with VideoWriter(target, fps=24) as writer:
        for img in frames(n, w, h):
            writer.write(img)
    return target


def run_peer(kind: str, out: Path, n: int, w: int, h: int):
    from PIL import Image

    if kind == "mp4":
        import av
        from av.video.frame import VideoFrame

        target = out / "p.mp4"
        with av.open(str(target), "w") as c:
            s = c.add_stream("libx264", rate=Fraction(24), options={"crf": "18", "preset": "medium"})
            s.width, s.height, s.pix_fmt = w, h, "yuv420p"
            for img in frames(n, w, h):
                for p in s.encode(VideoFrame.from_ndarray(img, format="rgb24")):
                    c.mux(p)
            for p in s.encode(None):
                c.mux(p)
        return target
    if kind == "gif":
        target = out / "p.gif"
        images = [Image.fromarray(img) for img in frames(n, w, h)]
        images[0].save(target, save_all=True, append_images=images[1:], duration=1000 / 24, loop=0)
        return target
    folder = out / "p"
    folder.mkdir()
    for i, img in enumerate(frames(n, w, h)):
        Image.fromarray(img).save(folder / f"f_{i:04d}.png")
    return folder


def one(kind: str, who: str, n: int, w: int, h: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        t0 = time.perf_counter()
        target = (run_kinegraph if who == "kinegraph" else run_peer)(kind, out, n, w, h)
        dt = time.perf_counter() - t0
        folder = target if target.is_dir() else target.parent
        size = sum(p.stat().st_size for p in folder.iterdir()) if kind == "png" else target.stat().st_size
    return {"seconds": dt, "bytes": size, "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=96)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--one", nargs=2, metavar=("KIND", "WHO"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.lower().split("x"))
    if args.one:
        print(json.dumps(one(*args.one, args.frames, w, h)))
        return 0
    peers = {"mp4": "bare PyAV loop", "gif": "Pillow save_all", "png": "Pillow default"}
    print(f"{args.frames} frames at {w}×{h}, 24 fps")
    print(f"{'format':6} {'contender':18} {'frames/s':>9} {'ratio':>7} {'MiB':>8} {'peak MiB':>9}")
    for kind in ("mp4", "gif", "png"):
        results = {}
        for who in ("kinegraph", "peer"):
            cmd = [sys.executable, __file__, "--frames", str(args.frames), "--size", args.size,
                   "--one", kind, who]
            results[who] = json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                                     text=True).stdout)
        for who in ("kinegraph", "peer"):
            r = results[who]
            fps = args.frames / r["seconds"]
            ratio = r["seconds"] / results["peer"]["seconds"]
            name = "kinegraph" if who == "kinegraph" else peers[kind]
            print(f"{kind:6} {name:18} {fps:9.1f} {ratio:7.2f} {r['bytes'] / 2**20:8.2f} {r['peak_mib']:9.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
