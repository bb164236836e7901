"""``kinegraph render SCRIPT``: the film, rendered frame by frame to MP4, GIF or PNGs."""

from __future__ import annotations

from pathlib import Path

from kinegraph.cli import common


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("-o", "--output", default=None,
                        help="out.mp4 | out.gif | frames/ or frame_%%04d.png (default out/SCRIPT.mp4)")
    parser.add_argument("--frames", default=None, help="frame range A:B (default: the whole film)")
    parser.add_argument("--fps", default=None, help="frames per second (default: the animation's)")
    parser.add_argument("--include-end", action="store_true",
                        help="add a closing frame at the very end (default: frames stop one short, for loops)")
    common.add_look(parser)
    parser.add_argument("--fade-in", type=int, default=0, help="frames of fade-in from black")
    parser.add_argument("--fade-out", type=int, default=0, help="frames of fade-out to black")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    common.add_budget(parser, "pixels")
    common.add_budget(parser, "frames")


def run(args) -> int:
    with common.budget_limits(args, "pixels", "frames"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_animation

    size = common.parse_size(args.size)
    shading = common.parse_shading(args.shading)
    aa = common.parse_aa(args.aa)
    common.check_pixels(size, aa)  # before the script loads
    backend = common.parse_backend(args.backend)
    fps = common.parse_fps(args.fps)
    animation = load_animation(args.script, args.name)
    from kinegraph.render.film import film_frame_count, render_film

    count = film_frame_count(animation, fps, args.include_end)  # --fps resamples: frames at that rate
    frames = common.parse_frames(args.frames, count)
    common.check_film(frames, args.fade_in, args.fade_out)  # before any folder is made
    # the path as given (a trailing slash asks for a PNG sequence folder)
    output = args.output or str(Path("out") / (Path(args.script).stem + ".mp4"))
    from kinegraph.io.video import output_kind

    output_kind(output)  # a bad extension is an error before any folder is made
    common.prepare_output(output)

    path = render_film(animation, output, frames=frames, fps=fps, size=size, shading=shading,
                       aa=aa, backend=backend, fade_in=args.fade_in, fade_out=args.fade_out,
                       progress=not args.quiet, include_end=args.include_end)
    print(path)
    return 0
