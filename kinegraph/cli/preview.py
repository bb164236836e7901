"""``kinegraph preview SCRIPT``: Puppet Theater's cyclic preview — a small, fast,
looping GIF of 24 frames in wireframe or flat shading."""

from __future__ import annotations

from pathlib import Path

from kinegraph.cli import common
from kinegraph.errors import KinegraphError, RenderError

PREVIEW_FRAMES = 24  # frames in a preview: a small GIF that loops
PREVIEW_SIZE = (320, 240)  # the box a preview fits in, in pixels
PREVIEW_SHADINGS = ("wireframe", "flat")


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("-o", "--output", default=None, help="out.gif (default out/SCRIPT-preview.gif)")
    parser.add_argument("--frames", default=None, help="frame range A:B (default the first 24 frames)")
    parser.add_argument("--span", default="start", choices=("start", "all"),
                        help="start: the first 24 frames (default); all: 24 frames sampled "
                             "evenly across the whole film, played over its duration")
    parser.add_argument("--fps", default=None, help="playback rate (default: the animation's)")
    parser.add_argument("--include-end", action="store_true",
                        help="add a closing frame at the very end (default: frames stop one short, for loops)")
    parser.add_argument("--size", default=None,
                        help="image size WxH (default 320x240, or the script's size scaled "
                             "down to fit it)")
    parser.add_argument("--shading", default=None,
                        help="wireframe|flat (default: the script's when it is one of them, "
                             "else wireframe)")
    parser.add_argument("--backend", default=None, help="renderer auto|cpu|gl")
    common.add_lines(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    common.add_budget(parser, "pixels")
    common.add_budget(parser, "frames")


def run(args) -> int:
    with common.budget_limits(args, "pixels", "frames"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_animation

    if args.shading is not None and args.shading not in PREVIEW_SHADINGS:
        raise RenderError(f"--shading {args.shading!r}: a preview is drawn in wireframe or flat")
    given = common.given_look(args)  # checked before the script loads
    fps = common.parse_fps(args.fps)
    if args.span == "all":
        for option, value in (("--frames", args.frames), ("--fps", args.fps)):
            if value is not None:
                raise KinegraphError(f"{option} {value}: --span all picks its own frames "
                                     f"({PREVIEW_FRAMES} across the whole film); give one "
                                     "or the other")
    animation = load_animation(args.script, args.name)
    look = _preview_look(animation, given)
    from kinegraph.render.film import film_frame_count, render_film

    count = film_frame_count(animation, fps, args.include_end)  # --fps resamples: frames at that rate
    if args.span == "all" and count > PREVIEW_FRAMES:
        # resampling at this rate gives frames at i × duration / 24 s, and plays them
        # over the film's own duration
        fps = PREVIEW_FRAMES / float(animation.duration)
        count = film_frame_count(animation, fps, args.include_end)
    shown = count if args.span == "all" else min(PREVIEW_FRAMES, count)   # all: with the end frame
    frames = common.parse_frames(args.frames or f"0:{shown}", count)
    # the path as given (a trailing slash asks for a PNG sequence folder)
    output = args.output or str(Path("out") / (Path(args.script).stem + "-preview.gif"))
    from kinegraph.io.video import output_kind

    output_kind(output)  # a bad extension is an error before any folder is made
    common.prepare_output(output)

    path = render_film(animation, output, frames=frames, fps=fps, progress=not args.quiet,
                       include_end=args.include_end, **look)
    print(path)
    return 0


def _preview_look(animation, given: dict) -> dict:
    """The render settings of a preview: the options given, else the script's render
    settings where a quick draft takes them — its size scaled down to fit
    :data:`PREVIEW_SIZE` (same shape), its shading when wireframe or flat, its edges,
    line colour and backend — else 320×240 wireframe. Always aa 1, no fades, no matte:
    a preview is a fast loop."""
    declared = common.settings_of(animation).given()
    defaults = {"size": PREVIEW_SIZE, "shading": "wireframe"}
    if "size" in declared:
        w, h = declared["size"]
        scale = min(1.0, PREVIEW_SIZE[0] / w, PREVIEW_SIZE[1] / h)
        defaults["size"] = (max(1, round(w * scale)), max(1, round(h * scale)))
    if declared.get("shading") in PREVIEW_SHADINGS:
        defaults["shading"] = declared["shading"]
    options = {k: given.get(k) for k in ("backend", "edges", "line_color", "cull", "shadows")}
    options.update(size=given.get("size") or defaults["size"],
                   shading=given.get("shading") or defaults["shading"],
                   aa=1, fade_in=0, fade_out=0)
    values = common.look(animation, options)
    values["matte"] = None  # not "not given": a preview never has one
    return values
