"""``kinegraph export SCRIPT -o FILE``: write a script's animation to an exchange format.

The format comes from the extension: .glb/.gltf (glTF 2.0), .wrl (VRML97, with
``.motion`` files beside it), .iv (Open Inventor, with ``.motion`` files), .obj/.stl/.ply
(one frame as a mesh). ``--time T`` writes a still of the scene at T seconds (mesh
formats are always stills, at 0 s by default); ``--samples N`` sets how many samples
per second sampled motion gets (default: the animation's fps).

The writing is :func:`kinegraph.io.export` (the table of formats is
:data:`kinegraph.io.formats.FORMATS`): atomic, so a failed export leaves the old files.
"""

from __future__ import annotations

import os
from pathlib import Path

from kinegraph import validate
from kinegraph.cli import common
from kinegraph.errors import FormatError
from kinegraph.io.formats import FORMATS as _TABLE
from kinegraph.io.formats import export_format

#: extension → description (the library's table, kept here under its old name)
FORMATS = {ext: row.description for ext, row in _TABLE.items()}


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("-o", "--output", required=True, metavar="FILE",
                        help="output file: " + ", ".join(FORMATS))
    parser.add_argument("--time", default=None, metavar="T",
                        help="write a still of the scene at T seconds instead of the animation")
    parser.add_argument("--samples", default=None, metavar="N",
                        help="samples per second for sampled motion (default: the animation's fps)")
    parser.add_argument("--ascii", action="store_true", help="text STL/PLY instead of binary")
    common.add_budget(parser, "samples")


def _number(text, option: str, positive: bool) -> float | None:
    """An option's text as a finite number: > 0 when ``positive`` (--samples, per
    second), else a time in seconds ≥ 0 (--time); None when the option is absent."""
    if text is None:
        return None
    if positive:
        return validate.positive(text, option, FormatError, kind="number of samples per second")
    return validate.number(text, option, FormatError, low=0, kind="time in seconds")


def check_output(path: str) -> Path:
    """The output path, checked before any work: a known extension, and not a folder
    or a read-only file. (A missing folder is created when the export is written.)"""
    out = Path(path)
    try:
        export_format(out)
    except FormatError:
        ext = out.suffix.lower()
        raise FormatError(f"-o {path!r}: unknown format {ext or '(no extension)'!r}; valid "
                          f"extensions: {', '.join(FORMATS)}") from None
    if out.is_dir() or (out.exists() and not os.access(out, os.W_OK)):
        raise FormatError(f"-o {path!r}: cannot write there (no permission, or it is a folder)")
    return out


def export(animation, out: Path, time: float | None = None, samples: float | None = None,
           ascii: bool = False) -> Path:
    """Write ``animation`` to ``out`` in the format of its extension (the library's
    :func:`kinegraph.io.export`)."""
    from kinegraph.io.formats import export as export_file

    return export_file(animation, out, time=time, samples=samples, ascii=ascii)


def run(args) -> int:
    with common.budget_limits(args, "samples"):
        return _run(args)


def _run(args) -> int:
    from kinegraph.cli.script import load_animation

    out = check_output(args.output)
    time = _number(args.time, "--time", positive=False)
    samples = _number(args.samples, "--samples", positive=True)
    animation = load_animation(args.script, args.name)
    if time is not None and time > animation.duration:
        raise FormatError(f"--time {time:g}: the animation {animation.name!r} lasts "
                          f"{animation.duration:g} s; give a time in [0, {animation.duration:g}]")
    if time is None and _TABLE[out.suffix.lower()].animated:
        from kinegraph.io.sampling import sample_times

        sample_times(animation, samples)  # the samples budget, before any folder is made
    common.prepare_output(out)
    written = export(animation, out, time=time, samples=samples, ascii=args.ascii)
    ext = out.suffix.lower()
    if time is None and not _TABLE[ext].animated:
        time = 0.0  # mesh formats have no animation: the still at the start
    what = f"still at {time:g} s" if time is not None else f"{animation.duration:g} s animation"
    kind = FORMATS[ext] + ((" text" if args.ascii else " binary") if ext in (".stl", ".ply") else "")
    print(f"wrote {written} ({kind}, {what})")
    return 0
