"""Options shared by the commands that take a SCRIPT, and their checks.

Values are checked here rather than with argparse ``choices`` so that every mistake
reads the same: one line naming the bad value and listing the valid ones. Every
``parse_*`` function takes any text and returns a valid value or raises a
KinegraphError, never another exception.

The ``--max-…`` options set the budgets of :mod:`kinegraph.budgets` for one command
(:func:`add_budget`, :func:`budget_limits`).
"""

from __future__ import annotations

import contextlib
import re
import sys
from pathlib import Path

from kinegraph import budgets, validate
from kinegraph.errors import KinegraphError, RenderError
from kinegraph.render import BACKENDS, EDGE_MODES, api
from kinegraph.render import SHADING_MODES as SHADINGS
from kinegraph.render.settings import settings_of

AA_LEVELS = (1, 4, 16)


def add_script(parser):
    parser.add_argument("script", metavar="SCRIPT",
                        help="a Python file that defines `animation` (a kinegraph Animation)")
    parser.add_argument("--name", default=None,
                        help="which Animation to use when the script defines several")


def add_look(parser, shading="phong", size="640x480", aa="1"):
    """``--size``, ``--shading``, ``--aa``, ``--backend``, ``--edges`` and
    ``--line-color``. Each is None when not given, so that the script's render
    settings apply (:func:`look`); the defaults named here are the last resort."""
    parser.add_argument("--size", default=None,
                        help=f"image size WxH in pixels (default: the script's, else {size})")
    parser.add_argument("--shading", default=None,
                        help=f"{'|'.join(SHADINGS)} (default: the script's, else {shading})")
    parser.add_argument("--aa", default=None,
                        help=f"supersampling anti-aliasing 1|4|16 (default: the script's, else {aa})")
    parser.add_argument("--backend", default=None,
                        help="renderer auto|cpu|gl (default: the script's, else auto)")
    add_lines(parser)


def add_show_paths(parser) -> None:
    """``--show-paths``: draw the motion paths, their control points and a tick per
    frame over the pictures."""
    parser.add_argument("--show-paths", action="store_true",
                        help="draw every motion path over the picture: the curve, its control "
                             "points and polygon, and a tick where the node is at each frame")


def add_lines(parser):
    """``--edges`` and ``--line-color``, for the wireframe and hidden-line modes."""
    parser.add_argument("--edges", default=None,
                        help="edges of wireframe and hidden-line drawings: feature (polygon "
                             "edges, not those between coplanar triangles) or all (every "
                             "triangle edge) (default: the script's, else feature)")
    parser.add_argument("--cull", default=None, choices=("none", "back"),
                        help="back: skip triangles whose back faces the camera, for models "
                             "that give both windings (default: the script's, else none)")
    parser.add_argument("--shadows", action="store_true", default=None,
                        help="every directional and spot light casts shadows (default: the "
                             "script's, else only lights with cast_shadows)")
    parser.add_argument("--line-color", default=None,
                        help="colour of the lines: R,G,B in 0–1 or a name such as black "
                             "(default: the script's, else black or white against the background)")


def parse_color(text, option: str) -> tuple[float, float, float] | None:
    """``R,G,B`` (0–1) or a colour name as an RGB tuple; None when not given."""
    if text is None:
        return None
    parts = str(text).split(",")
    value = str(text) if len(parts) == 1 else parts
    if len(parts) == 3:
        with contextlib.suppress(ValueError):  # not numbers: the check below says so
            value = [float(p) for p in parts]
    return validate.color(value, option, RenderError)


def parse_edges(text) -> str | None:
    if text is None:
        return None
    if text not in EDGE_MODES:
        raise RenderError(f"--edges {text!r}: valid: {', '.join(EDGE_MODES)}")
    return text


def given_look(args, aa: int = 1) -> dict:
    """The look options of ``args`` that were given, checked (None for the others):
    size, shading, aa, backend, edges, line_color — before the script loads (a given
    size is checked with ``aa``, the command's default, when --aa is not given)."""
    given = {
        "size": None if getattr(args, "size", None) is None else parse_size(args.size),
        "shading": None if getattr(args, "shading", None) is None else parse_shading(args.shading),
        "aa": None if getattr(args, "aa", None) is None else parse_aa(args.aa),
        "backend": None if getattr(args, "backend", None) is None else parse_backend(args.backend),
        "edges": parse_edges(getattr(args, "edges", None)),
        "line_color": parse_color(getattr(args, "line_color", None), "--line-color"),
        "cull": None if getattr(args, "cull", None) is None else args.cull == "back",
        "shadows": True if getattr(args, "shadows", None) else None,
    }
    if given["size"] is not None:
        check_pixels(given["size"], given["aa"] or aa)  # before the script loads
    return given


def look(animation, given: dict, defaults: dict | None = None) -> dict:
    """Every render setting for ``animation``: the option given on the command line,
    else the script's ``render_settings``, else ``defaults`` (the command's own), else
    the built-in default (see :mod:`kinegraph.render.settings`). The size is checked
    against the pixels budget."""
    values = settings_of(animation).resolved(defaults, **given)
    api.check_pixels(values["size"], values["aa"], "--size" if given.get("size") else "the image size")
    return values


def parse_size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(-?\d+)\s*[xX×]\s*(-?\d+)\s*", str(text))
    try:
        w, h = int(m.group(1)), int(m.group(2))
    except (AttributeError, ValueError):  # no match, or digits past int's 4300
        raise RenderError(f"--size {text!r}: expected WIDTHxHEIGHT in pixels, e.g. 640x480") from None
    return validate.size((w, h), f"--size {text!r}", RenderError)


def check_pixels(size: tuple[int, int], aa: int = 1) -> tuple[int, int]:
    """``--size`` × ``--aa`` within the pixels budget, checked before the script loads."""
    from kinegraph.render.api import check_pixels as check

    return check(size, aa, "--size")


def add_budget(parser, name: str) -> None:
    """The ``--max-…`` option of budget ``name`` (see :mod:`kinegraph.budgets`)."""
    b = budgets.BUDGETS[name]
    parser.add_argument(b.option, default=None, metavar="N",
                        help=f"the {b.name} budget, in {b.unit} (default {b.limit:,}): "
                             "raise it for bigger work")


def parse_count(text, option: str) -> int | None:
    """A whole number ≥ 1 (``1000000``, ``1_000_000`` or ``1e6``); None when not given."""
    if text is None:
        return None
    try:
        value = int(str(text).strip())
    except ValueError:
        try:
            number = float(str(text))
        except (ValueError, OverflowError):
            number = float("nan")
        value = int(number) if number == number and abs(number) != float("inf") \
            and number == int(number) else None
    if value is None or value < 1:
        raise KinegraphError(f"{option} {text!r}: expected a whole number ≥ 1, e.g. 1000000")
    return value


def budget_limits(args, *names: str):
    """A context manager setting the budgets ``names`` from their ``--max-…`` options in
    ``args`` (those not given keep their defaults)."""
    limits = {}
    for name in names:
        option = budgets.BUDGETS[name].option
        limits[name] = parse_count(getattr(args, option.lstrip("-").replace("-", "_"), None), option)
    return budgets.raised(**limits) if limits else contextlib.nullcontext()


def parse_shading(text: str) -> str:
    if text not in SHADINGS:
        raise RenderError(f"--shading {text!r} is not a shading mode; valid: {', '.join(SHADINGS)}")
    return text


def parse_backend(text: str) -> str:
    if text not in BACKENDS:
        raise RenderError(f"--backend {text!r} is not a renderer; valid: {', '.join(BACKENDS)}")
    return text


def parse_aa(text) -> int:
    try:
        value = int(text)
    except (TypeError, ValueError):
        value = None
    if value not in AA_LEVELS:
        raise RenderError(f"--aa {text!r}: valid anti-aliasing levels are 1, 4 and 16")
    return value


def parse_frames(text: str | None, frame_count: int) -> tuple[int, int]:
    """``A:B`` → frames A ≤ i < B (either side may be omitted; negative counts from
    the end, as in Python slices). An empty range is an error."""
    if text is None:
        return 0, frame_count
    m = re.fullmatch(r"\s*(-?\d*)\s*:\s*(-?\d*)\s*", str(text))
    try:
        ends = [int(g) if g else None for g in m.groups()]
    except (AttributeError, ValueError):  # no match, or digits past int's 4300
        raise KinegraphError(f"--frames {text!r}: expected A:B (first frame, one past the last), "
                             f"e.g. 0:{frame_count}") from None
    start, stop, _ = slice(*ends).indices(frame_count)
    if stop <= start:
        raise KinegraphError(f"--frames {text!r} selects no frames; the animation has frames "
                             f"0:{frame_count}")
    return start, stop


def check_film(frames: tuple[int, int], fade_in: int = 0, fade_out: int = 0) -> None:
    """The frames ``frames`` (a, b) within the frames budget, and the fades no longer
    than them: the checks :func:`~kinegraph.render.film.render_film` makes, made
    before the command creates folders."""
    from kinegraph.render.effects import check_fades

    budgets.check(budgets.FRAMES, frames[1] - frames[0], f"film frames {frames[0]}:{frames[1]}",
                  RenderError)
    check_fades(fade_in, fade_out, frames[1] - frames[0])


def parse_fps(value) -> float | None:
    """``--fps`` as frames per second (None when not given)."""
    if value is None:
        return None
    return validate.fps(value, "--fps", KinegraphError)


def prepare_output(path) -> Path:
    """The one rule for output folders, in every command: the folder ``path`` goes
    into is created when missing, and one line on stderr says so ("kinegraph: created
    folder out/"). For a PNG sequence folder that is the folder's parent (the sequence
    folder itself appears when the film is complete). A file in the way is a
    FormatError naming it."""
    from kinegraph.io.atomic import ensure_folder

    path = Path(path)
    created = ensure_folder(path.parent, path)
    if created is not None:
        print(f"kinegraph: created folder {created}/", file=sys.stderr)
    return path


def json_text(value, what: str, *, null_for_nonfinite: bool = False,
              indent: int | None = None) -> str:
    """``value`` as strict JSON text for a command's ``--json`` output: never
    ``NaN`` or ``Infinity``, which JSON does not have and strict parsers refuse.

    numpy scalars and arrays become numbers and lists, tuples lists, dictionary keys
    text, anything else its ``str``. A float that is not finite raises a
    :class:`KinegraphError` naming ``what`` and where in it the number lies
    (``storyboard timeline: events.2.t = inf``), unless ``null_for_nonfinite``: then
    it is written as ``null``, and the command's help says what ``null`` means.
    """
    import json
    import math

    import numpy as np

    def plain(v, where):
        if isinstance(v, dict):
            return {str(k): plain(x, f"{where}.{k}") for k, x in v.items()}
        if isinstance(v, (list, tuple, np.ndarray)):
            items = v.tolist() if isinstance(v, np.ndarray) else v
            return [plain(x, f"{where}[{k}]") for k, x in enumerate(items)]
        if isinstance(v, (bool, np.bool_)):
            return bool(v)
        if isinstance(v, (int, np.integer)):
            return int(v)
        if isinstance(v, (float, np.floating)):
            x = float(v)
            if math.isfinite(x):
                return x
            if null_for_nonfinite:
                return None
            raise KinegraphError(f"{what}: {where.lstrip('.') or 'value'} = {x!r} is not a finite "
                                 "number, which JSON cannot hold; nothing printed")
        if v is None or isinstance(v, str):
            return v
        if hasattr(v, "tolist"):
            return plain(v.tolist(), where)
        return str(v)

    return json.dumps(plain(value, ""), indent=indent, allow_nan=False)


def add_farm(parser) -> None:
    """``--workers``, ``--threads-per-worker``, ``--scheduler``, ``--chunk`` and
    ``--dashboard``: render on a Dask cluster (see :mod:`kinegraph.farm`)."""
    group = parser.add_argument_group("render farm (Dask)")
    group.add_argument("--workers", default=None, metavar="N",
                       help="render on a local Dask cluster of N worker processes")
    group.add_argument("--threads-per-worker", default=None, metavar="T",
                       help="render threads of each local worker (default 1)")
    group.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="render on a running Dask cluster (started with `dask scheduler` "
                            "and `dask worker`)")
    group.add_argument("--chunk", default=None, metavar="FRAMES",
                       help="consecutive frames per task (default: about four tasks per worker, "
                            "at most 24 frames)")
    group.add_argument("--dashboard", action="store_true", help="print the Dask dashboard's link")


def farm_options(args) -> dict | None:
    """The farm options of ``args``, checked, or None when no farm was asked for
    (then Dask is never imported)."""
    given = [name for name in ("workers", "threads_per_worker", "scheduler", "chunk")
             if getattr(args, name, None) is not None] + (["dashboard"] if args.dashboard else [])
    if not given:
        return None
    if args.workers is None and args.scheduler is None:
        option = "--" + given[0].replace("_", "-")
        raise RenderError(f"{option} needs --workers N (a local cluster) or --scheduler "
                          "tcp://HOST:PORT (a running one)")
    if args.workers is not None and args.scheduler is not None:
        raise RenderError("--workers and --scheduler: give one (a new local cluster, or a "
                          "running one)")
    if args.scheduler is not None and args.threads_per_worker is not None:
        raise RenderError("--threads-per-worker is for a local cluster (--workers); a running "
                          "cluster's workers were started with their own --nthreads")
    workers = None if args.workers is None else parse_count(args.workers, "--workers")
    threads = 1 if args.threads_per_worker is None else parse_count(args.threads_per_worker,
                                                                   "--threads-per-worker")
    chunk = None if args.chunk is None else parse_count(args.chunk, "--chunk")
    for option, value, top in (("--workers", workers, 256), ("--threads-per-worker", threads, 256),
                               ("--chunk", chunk, 25600)):
        if value is not None and value > top:
            raise RenderError(f"{option} {value}: give a whole number from 1 to {top}")
    scheduler = args.scheduler
    if scheduler is not None and not re.fullmatch(r"(tcp|tls|ws|wss|inproc)://[^\s/]+(:\d+)?/?", scheduler):
        raise RenderError(f"--scheduler {scheduler!r}: give a Dask scheduler address such as "
                          "tcp://10.0.0.5:8786")
    return {"workers": workers, "threads": threads, "scheduler": scheduler, "chunk": chunk,
            "dashboard": bool(args.dashboard)}


@contextlib.contextmanager
def farm_client(options: dict | None):
    """A Dask client for ``options`` (from :func:`farm_options`) while the block runs,
    or None without a farm."""
    if options is None:
        yield None
        return
    from kinegraph.farm.cluster import open_client

    with open_client(workers=options["workers"], scheduler=options["scheduler"],
                     threads=options["threads"], dashboard=options["dashboard"]) as client:
        yield client
