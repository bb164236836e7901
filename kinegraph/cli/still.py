"""``kinegraph still SCRIPT --time T -o frame.png``: one frame as a picture; with
``--superimpose``, every key-frame of the script drawn in one picture; with
``--times T1,T2,…``, a batch of pictures (``-o folder/`` or ``-o still_%03d.png``),
which ``--workers`` / ``--scheduler`` render on a Dask cluster."""

from __future__ import annotations

from pathlib import Path

from kinegraph.cli import common
from kinegraph.errors import AnimationError, FormatError


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("--time", type=float, default=None, help="time in seconds (default 0)")
    parser.add_argument("--times", default=None, metavar="T1,T2,…",
                        help="a batch of stills at these times (s), written as -o folder/ or "
                             "-o still_%%03d.png, numbered in the order given")
    parser.add_argument("-o", "--output", default=None,
                        help="frame.png (default out/SCRIPT.png; with --times out/SCRIPT_%%03d.png)")
    parser.add_argument("--superimpose", action="store_true",
                        help="draw all key-frames at once (the script's `keyframes`, else its "
                             "segment boundaries or keys), older ones fading")
    common.add_look(parser, aa="4")
    parser.add_argument("--matte", default=None, metavar="PICTURE|VIDEO",
                        help="composite the still over this picture (or a video's first frame) "
                             "(default: the script's, else none)")
    common.add_show_paths(parser)
    common.add_budget(parser, "pixels")
    common.add_farm(parser)


def run(args) -> int:
    with common.budget_limits(args, "pixels"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_namespace_and_animation

    given = common.given_look(args, aa=4)  # checked before the script loads
    given["matte"] = args.matte
    farm = common.farm_options(args)
    if args.times is not None:
        return _batch(args, given, farm)
    if farm is not None:
        raise AnimationError("--workers / --scheduler render batches of stills: give --times "
                             "T1,T2,… (one still renders here)")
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
                            shading=shading, aa=aa, backend=backend, show_paths=args.show_paths,
                            edges=look["edges"], line_color=look["line_color"], cull=look["cull"],
                            shadows=look["shadows"], matte=look["matte"])
    else:
        time = 0.0 if args.time is None else args.time
        if not 0 <= time <= animation.duration:
            raise AnimationError(f"--time {time:g}: the animation runs from 0 to "
                                 f"{animation.duration:g} s")
        from kinegraph.render.film import render_still

        image = render_still(animation, time, size=size, shading=shading, aa=aa,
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


def parse_times(text: str) -> list[float]:
    """``--times``: comma-separated seconds, at least one, each a finite number."""
    times = []
    for part in text.split(","):
        try:
            value = float(part)
        except ValueError:
            value = float("nan")
        if not part.strip() or value != value or abs(value) == float("inf"):
            raise AnimationError(f"--times {text!r}: {part.strip()!r} is not a time in seconds; "
                                 "give numbers separated by commas, e.g. 0,0.5,1")
        times.append(value)
    if len(times) > 100_000:
        raise AnimationError(f"--times: {len(times)} stills; at most 100000 in one batch")
    return times


def batch_paths(output: str | None, script: str, count: int) -> list[Path]:
    """The file of each still of a batch: ``output`` a folder (an existing one, or a
    name ending in /) holds SCRIPT_000.png …; a name with a printf field (%03d) is
    filled with the still's number; default out/SCRIPT_%03d.png."""
    stem = Path(script).stem
    if output is None:
        pattern = str(Path("out") / f"{stem}_%03d.png")
    elif output.endswith(("/", "\\")) or Path(output).is_dir():
        pattern = str(Path(output) / f"{stem}_%03d.png")
    else:
        pattern = output
    try:
        paths = [Path(pattern % k) for k in range(count)]
    except (TypeError, ValueError):
        paths = []
    if count > 1 and len(set(paths)) != count:
        raise FormatError(f"still --times -o {output!r}: give a folder (ending in /) or a file name "
                          f"with a number field, such as {stem}_%03d.png")
    for path in paths[:1]:
        _check_picture_path(str(path), path, stem)
    return paths


def _batch(args, given: dict, farm) -> int:
    from kinegraph.cli.script import load_animation

    if args.superimpose or args.time is not None:
        raise AnimationError("--times draws a batch of stills: leave out --time and --superimpose")
    times = parse_times(args.times)
    paths = batch_paths(args.output, args.script, len(times))
    animation = load_animation(args.script, args.name)
    look = common.look(animation, given, {"aa": 4})
    for t in times:
        if not 0 <= t <= animation.duration:
            raise AnimationError(f"--times: {t:g} s is outside the animation, which runs from 0 to "
                                 f"{animation.duration:g} s")
    from kinegraph.io.video import write_image
    from kinegraph.render.film import render_stills

    for path in paths:
        common.prepare_output(path)
    with common.farm_client(farm) as client:
        images = render_stills(animation, times, size=look["size"], shading=look["shading"],
                               aa=look["aa"], backend=look["backend"], edges=look["edges"],
                               line_color=look["line_color"], matte=look["matte"], cull=look["cull"],
                               client=client, chunk=None if farm is None else farm["chunk"],
                               show_paths=args.show_paths, shadows=look.get("shadows"))
        for path, image in zip(paths, images):
            write_image(path, image)
            print(path)
    return 0
