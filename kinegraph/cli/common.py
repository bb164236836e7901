"""Options shared by the commands that take a SCRIPT, and their checks.

Values are checked here rather than with argparse ``choices`` so that every mistake
reads the same: one line naming the bad value and listing the valid ones.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from kinegraph import validate
from kinegraph.errors import KinegraphError, RenderError
from kinegraph.render import BACKENDS
from kinegraph.render import SHADING_MODES as SHADINGS

AA_LEVELS = (1, 4, 16)


def add_script(parser):
    parser.add_argument("script", metavar="SCRIPT",
                        help="a Python file that defines `animation` (a kinegraph Animation)")
    parser.add_argument("--name", default=None,
                        help="which Animation to use when the script defines several")


def add_look(parser, shading="phong", size="640x480", aa="1"):
    parser.add_argument("--size", default=size, help=f"image size WxH in pixels (default {size})")
    parser.add_argument("--shading", default=shading, help=f"{'|'.join(SHADINGS)} (default {shading})")
    parser.add_argument("--aa", default=aa, help="supersampling anti-aliasing 1|4|16 (default %(default)s)")
    parser.add_argument("--backend", default="auto", help="renderer auto|cpu|gl (default auto)")


def parse_size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(-?\d+)\s*[xX×]\s*(-?\d+)\s*", str(text))
    if not m:
        raise RenderError(f"--size {text!r}: expected WIDTHxHEIGHT in pixels, e.g. 640x480")
    return validate.size((int(m.group(1)), int(m.group(2))), f"--size {text!r}", RenderError)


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
    if not m:
        raise KinegraphError(f"--frames {text!r}: expected A:B (first frame, one past the last), "
                             f"e.g. 0:{frame_count}")
    start, stop, _ = slice(int(m.group(1)) if m.group(1) else None,
                           int(m.group(2)) if m.group(2) else None).indices(frame_count)
    if stop <= start:
        raise KinegraphError(f"--frames {text!r} selects no frames; the animation has frames "
                             f"0:{frame_count}")
    return start, stop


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
