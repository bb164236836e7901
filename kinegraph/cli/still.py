"""``kinegraph still SCRIPT --time T -o frame.png``: one frame as a picture; with
``--superimpose``, every key-frame of the script drawn in one picture."""

from __future__ import annotations

from pathlib import Path

from kinegraph.cli import common
from kinegraph.errors import AnimationError, FormatError


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("--time", type=float, default=0.0, help="time in seconds (default 0)")
    parser.add_argument("-o", "--output", default=None, help="frame.png (default out/SCRIPT.png)")
    parser.add_argument("--superimpose", action="store_true",
                        help="draw all key-frames at once (the script's `keyframes`, else its "
                             "segment boundaries or keys), older ones fading")
    common.add_look(parser, aa="4")
    parser.add_argument("--matte", default=None, metavar="PICTURE|VIDEO",
                        help="composite the still over this picture (or a video's first frame) "
                             "(default: the script's, else none)")
    common.add_show_paths(parser)
    common.add_budget(parser, "pixels")


def run(args) -> int:
    with common.budget_limits(args, "pixels"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_namespace_and_animation

    given = common.given_look(args, aa=4)  # checked before the script loads
    given["matte"] = args.matte
    output = Path(args.output or Path("out") / (Path(args.script).stem + ".png"))
    _check_picture_path(args.output, output, Path(args.script).stem)
    namespace, animation = load_namespace_and_animation(args.script, args.name)
    look = common.look(animation, given, {"aa": 4})  # the command line, else the script's
    size, shading, aa, backend = look["size"], look["shading"], look["aa"], look["backend"]
    from kinegraph.io.video import write_image

    if args.superimpose:
        from kinegraph.render.onion import superimpose

        # the script's own `keyframes` list, else the animation's key times
        image = superimpose(animation, namespace.get("keyframes"), size=size,
                            shading=shading, aa=aa, backend=backend, show_paths=args.show_paths)
    else:
        if not 0 <= args.time <= animation.duration:
            raise AnimationError(f"--time {args.time:g}: the animation runs from 0 to "
                                 f"{animation.duration:g} s")
        from kinegraph.render.film import render_still

        image = render_still(animation, args.time, size=size, shading=shading, aa=aa,
                             backend=backend, edges=look["edges"], line_color=look["line_color"],
                             matte=look["matte"], cull=look["cull"], show_paths=args.show_paths,
                             shadows=look["shadows"])
    common.prepare_output(output)
    write_image(output, image)
    print(output)
    return 0


def _check_picture_path(given, output: Path, stem: str) -> None:
    """A FormatError, before the script runs, unless ``output`` names a picture file
    that Pillow can write (a still is one picture: a folder or a video name is a
    mistake, and the suggestion is a .png)."""
    if given is not None and (output.is_dir() or given.endswith(("/", "\\"))):
        raise FormatError(f"still -o {given!r}: it is a folder; give a picture file name "
                          f"such as {str(output / (stem + '.png'))!r}")
    from PIL import Image

    ext = output.suffix.lower()
    if ext not in Image.registered_extensions():
        Image.init()  # the full list of formats is loaded on demand
    if ext not in Image.registered_extensions():
        what = f"{ext} is not a picture format" if ext else "it has no extension"
        raise FormatError(f"still -o {str(output)!r}: {what}; give a .png (or .jpg, .tif, "
                          f".bmp) file such as {str(output.with_suffix('.png'))!r}")
