"""``kinegraph storyboard FILE``: time a storyboard by the critical path method.

Prints a table of events (t, T, tm) and segments (duration, slack, critical, chosen
interval); ``--json`` prints the timeline as one JSON object instead; ``--dot`` writes a
Graphviz picture with the critical path in bold (DOT text, or SVG/PNG/PDF drawn by
Graphviz). The JSON is strict (no ``NaN`` or ``Infinity``): every time in it is a
finite number of seconds, as a storyboard whose durations overflow is an error.
"""

from __future__ import annotations

import argparse

from kinegraph.storyboard.cpm import MODES  # numpy only: numba loads when scheduling
from kinegraph.storyboard.dot import PICTURE_FORMATS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="storyboard TOML file")
    parser.add_argument("--json", action="store_true",
                        help="print the timeline as one JSON object")
    parser.add_argument("--dot", metavar="OUT",
                        help="write the storyboard as a Graphviz picture, critical path bold: "
                             "OUT.dot (DOT text), or OUT.svg / OUT.png / OUT.pdf (drawn by "
                             "Graphviz's `dot`)")
    parser.add_argument("--mode", choices=MODES,
                        help="timing mode (default: the file's mode)")


def run(args: argparse.Namespace) -> int:
    from kinegraph.cli.common import json_text
    from kinegraph.errors import StoryboardError
    from kinegraph.storyboard import Storyboard, timeline_to_dot

    board = Storyboard.from_toml(_as_path(args.file))
    try:
        timeline = board.schedule(args.mode)
    except StoryboardError as exc:  # name the file: the board may have no name
        raise StoryboardError(f"{args.file}: {exc.one_line()}") from None
    if args.dot:
        write_picture(timeline_to_dot(timeline, name=board.name or "storyboard"), args.dot)
    if args.json:
        print(json_text(timeline.to_dict(), f"{args.file}: timeline", indent=2))
    else:
        print(format_table(timeline, board.name))
    return 0


def write_picture(dot_text: str, path: str) -> None:
    """DOT text to ``path`` (see :func:`kinegraph.storyboard.dot.save_picture`), its
    folder created when missing, as every command does."""
    from pathlib import Path

    from kinegraph.cli.common import prepare_output
    from kinegraph.storyboard.dot import TEXT_FORMATS, save_picture

    if Path(path).suffix.lower() in TEXT_FORMATS + PICTURE_FORMATS:
        prepare_output(path)  # (a bad extension is an error without a folder made)
    save_picture(dot_text, path)


def _as_path(name: str):
    from pathlib import Path

    return Path(name)  # a Path is always read as a file, never as TOML text


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _table(headers: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(headers)]
    line = "  ".join(h.ljust(w) for h, w in zip(headers, widths)).rstrip()
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    return out


def format_table(timeline, name: str | None = None) -> str:
    """The readable report: totals, critical path, events and segments (seconds)."""
    title = f"storyboard {name!r}" if name else "storyboard"
    lines = [f"{title}: total {_fmt(timeline.total)} s, {timeline.mode} timing",
             "critical path: " + " -> ".join(str(e) for e in timeline.critical_path), ""]
    lines += _table(["event", "t", "T", "tm"],
                    [[str(e), _fmt(v.t), _fmt(v.T), _fmt(v.tm)]
                     for e, v in timeline.events.items()])
    lines.append("")
    lines += _table(
        ["from", "to", "name", "actor", "duration", "slack", "critical", "start", "end"],
        [[str(s.source), str(s.target), s.name, s.actor or "", _fmt(s.duration),
          _fmt(s.slack), "yes" if s.critical else "no", _fmt(s.start), _fmt(s.end)]
         for s in timeline.segments])
    return "\n".join(lines)
