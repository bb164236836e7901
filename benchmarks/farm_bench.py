"""Rendering on a Dask cluster against rendering in one process, side by side.

    .venv/bin/python benchmarks/farm_bench.py [--frames 96] [--size 960x540] [--aa 4]
                                              [--workers 1,2]

The Luxo film (examples/luxo.py) on the CPU backend: first serially in this process,
with one render thread (and, for reference, with all of numba's threads), then on a
local Dask cluster of each given number of worker processes (one render thread each),
every film to MP4 through the one encoder here. Each run renders the same frame range
after a warm-up chunk (numba's kernels are compiled in every new process), so the
ratios compare rendering, not start-up. Printed per run: frames/s,
speed-up against serial, and for one worker the farm's overhead per frame.

Then the numbers that decide how far a farm scales (docs/farm.md): the bytes a frame
takes on the wire (raw, and PNG-compressed) and the encoder's frames/s at this size —
one encoder keeps up with encode_rate / render_rate_per_worker workers.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def parse_size(text: str) -> tuple[int, int]:
    w, h = text.lower().split("x")
    return int(w), int(h)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=96, help="frames per run (default 96)")
    parser.add_argument("--size", default="960x540")
    parser.add_argument("--aa", type=int, default=4)
    parser.add_argument("--workers", default="1,2", help="cluster sizes to run, e.g. 1,2,4")
    args = parser.parse_args()
    size = parse_size(args.size)

    import numpy as np

    from kinegraph.cli.script import load_animation
    from kinegraph.farm.cluster import open_client
    from kinegraph.render.film import render_film

    animation = load_animation(ROOT / "examples" / "luxo.py")
    look = dict(size=size, aa=args.aa, backend="cpu", shading="phong", progress=False)
    first = 24  # frames 0–23: the warm-up range of every run
    frames = (first, first + args.frames)
    print(f"Luxo film, {args.frames} frames at {size[0]}×{size[1]}, aa={args.aa}, CPU backend, "
          f"{os.cpu_count()} cores")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        import numba

        render_film(animation, Path(tmp) / "warm.mp4", frames=(0, 4), **look)
        cores = numba.get_num_threads()
        for threads in (cores, 1) if cores > 1 else (1,):
            # the reference is one render thread, as each worker has: the farm's gain
            # is then the workers', not numba's threads against processes
            numba.set_num_threads(threads)
            t0 = time.perf_counter()
            render_film(animation, Path(tmp) / "serial.mp4", frames=frames, **look)
            results["serial"] = seconds = time.perf_counter() - t0
            print(f"  serial, {threads} thread{'s' if threads > 1 else ' '}    "
                  f"{args.frames / seconds:7.2f} frames/s")
        numba.set_num_threads(cores)
        for n in (int(w) for w in args.workers.split(",")):
            with open_client(workers=n) as client:
                render_film(animation, Path(tmp) / "warm.mp4", frames=(0, 4 * n), client=client,
                            chunk=4, **look)   # every worker compiles its kernels
                t0 = time.perf_counter()
                render_film(animation, Path(tmp) / f"farm{n}.mp4", frames=frames, client=client, **look)
                seconds = time.perf_counter() - t0
            results[n] = seconds
            speedup = results["serial"] / seconds
            line = f"  Dask, {n} worker{'s' if n > 1 else ' '}     {args.frames / seconds:7.2f} frames/s   " \
                   f"×{speedup:.2f} serial"
            if n == 1:
                line += f"   overhead {100 * (seconds / results['serial'] - 1):+.1f} % per frame"
            print(line)

        # what a frame costs on the wire, and how fast the one encoder takes frames
        from PIL import Image

        from kinegraph.io.video import VideoWriter
        from kinegraph.render.api import Renderer

        renderer = Renderer(size=size, aa=args.aa, backend="cpu")
        image = renderer.render(animation.evaluate(2.0))
        renderer.close()
        png = io.BytesIO()
        Image.fromarray(image).save(png, format="PNG", compress_level=3)
        encode_frames = [np.roll(image, 4 * i, axis=1) for i in range(48)]
        t0 = time.perf_counter()
        with VideoWriter(Path(tmp) / "encode.mp4", fps=24) as writer:
            for picture in encode_frames:
                writer.write(picture)
        encode_rate = len(encode_frames) / (time.perf_counter() - t0)
    per_worker = args.frames / results[1] if 1 in results else args.frames / results["serial"]
    print(f"  a frame on the wire: {image.nbytes / 1e6:.2f} MB raw, {png.tell() / 1e6:.2f} MB as PNG")
    print(f"  encoder: {encode_rate:.1f} frames/s at this size; one worker renders "
          f"{per_worker:.2f} frames/s, so one encoder keeps up with about "
          f"{encode_rate / per_worker:.0f} workers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
