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
    parser.add_argument("--fade-in", type=int, default=None,
                        help="frames of fade-in from black (default: the script's, else 0)")
    parser.add_argument("--fade-out", type=int, default=None,
                        help="frames of fade-out to black (default: the script's, else 0)")
    parser.add_argument("--fade-color", default=None,
                        help="colour of the fades, R,G,B in 0–1 or a name (default: the "
                             "script's, else black)")
    parser.add_argument("--matte", default=None, metavar="PICTURE|VIDEO",
                        help="composite the film over this picture or video (default: the "
                             "script's, else none)")
    common.add_show_paths(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    common.add_budget(parser, "pixels")
    common.add_budget(parser, "frames")
    common.add_farm(parser)


def run(args) -> int:
    with common.budget_limits(args, "pixels", "frames"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_animation

    given = common.given_look(args)  # checked before the script loads
    given.update(fade_in=args.fade_in, fade_out=args.fade_out, matte=args.matte,
                 fade_color=common.parse_color(args.fade_color, "--fade-color"))
    fps = common.parse_fps(args.fps)
    farm = common.farm_options(args)
    animation = load_animation(args.script, args.name)
    look = common.look(animation, given)  # the command line, else the script's settings
    from kinegraph.render.film import film_frame_count, render_film

    count = film_frame_count(animation, fps, args.include_end)  # --fps resamples: frames at that rate
    frames = common.parse_frames(args.frames, count)
    common.check_film(frames, look["fade_in"], look["fade_out"])  # before any folder is made
    # the path as given (a trailing slash asks for a PNG sequence folder)
    output = args.output or str(Path("out") / (Path(args.script).stem + ".mp4"))
    from kinegraph.io.video import output_kind

    output_kind(output)  # a bad extension is an error before any folder is made
    common.prepare_output(output)

    with common.farm_client(farm) as client:
        path = render_film(animation, output, frames=frames, fps=fps, progress=not args.quiet,
                           include_end=args.include_end, show_paths=args.show_paths, client=client,
                           chunk=None if farm is None else farm["chunk"], **look)
    print(path)
    return 0
