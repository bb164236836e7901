"""``kinegraph still SCRIPT --time T -o frame.png``: one frame as a picture; with
``--superimpose``, every key-frame of the script drawn in one picture."""

from __future__ import annotations

from pathlib import Path

from kinegraph.cli import common
from kinegraph.errors import AnimationError


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("--time", type=float, default=0.0, help="time in seconds (default 0)")
    parser.add_argument("-o", "--output", default=None, help="frame.png (default out/SCRIPT.png)")
    parser.add_argument("--superimpose", action="store_true",
                        help="draw all key-frames at once (the script's `keyframes`, else its "
                             "segment boundaries or keys), older ones fading")
    common.add_look(parser, aa="4")
    common.add_budget(parser, "pixels")


def run(args) -> int:
    with common.budget_limits(args, "pixels"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_namespace_and_animation

    size = common.parse_size(args.size)
    shading = common.parse_shading(args.shading)
    aa = common.parse_aa(args.aa)
    common.check_pixels(size, aa)  # before the script loads
    backend = common.parse_backend(args.backend)
    namespace, animation = load_namespace_and_animation(args.script, args.name)
    output = Path(args.output or Path("out") / (Path(args.script).stem + ".png"))
    from kinegraph.io.video import write_image

    if args.superimpose:
        from kinegraph.render.onion import superimpose

        # the script's own `keyframes` list, else the animation's key times
        image = superimpose(animation, namespace.get("keyframes"), size=size,
                            shading=shading, aa=aa, backend=backend)
    else:
        if not 0 <= args.time <= animation.duration:
            raise AnimationError(f"--time {args.time:g}: the animation runs from 0 to "
                                 f"{animation.duration:g} s")
        from kinegraph.render import render
        from kinegraph.render.film import evaluate_at

        image = render(evaluate_at(animation, args.time), size=size, shading=shading, aa=aa,
                       backend=backend)
    common.prepare_output(output)
    write_image(output, image)
    print(output)
    return 0
