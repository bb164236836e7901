"""``kinegraph storyboard FILE``: time a storyboard by the critical path method.

Prints a table of events (t, T, tm) and segments (duration, slack, critical, chosen
interval); ``--json`` prints the timeline as one JSON object instead; ``--dot`` writes a
Graphviz picture with the critical path in bold (DOT text, or SVG/PNG/PDF drawn by
Graphviz). The JSON is strict (no ``NaN`` or ``Infinity``): every time in it is a
finite number of seconds, as a storyboard whose durations overflow is an error.

FILE may also be a script (``.py``) whose animation plays a storyboard: its
``timeline`` (or its ``storyboard``, scheduled) is the one reported, and
``--plot-cs DOF_X DOF_Y`` draws it in the plane of two DOFs of the configuration
space (events as numbered points, segments as arcs of the behaviour curve,
key-frames marked; see :mod:`kinegraph.animation.cs_plot`) into ``-o`` (PNG, SVG
or PDF; default ``out/SCRIPT_cs.png``).
"""

from __future__ import annotations

import argparse

from kinegraph.storyboard.cpm import MODES  # numpy only: numba loads when scheduling
from kinegraph.storyboard.dot import PICTURE_FORMATS

CS_FORMATS = (".png", ".svg", ".pdf")  # what matplotlib draws for --plot-cs


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE",
                        help="storyboard TOML file, or a script (.py) whose animation plays a "
                             "storyboard (its `timeline`, else its `storyboard`)")
    parser.add_argument("--json", action="store_true",
                        help="print the timeline as one JSON object")
    parser.add_argument("--dot", metavar="OUT",
                        help="write the storyboard as a Graphviz picture, critical path bold: "
                             "OUT.dot (DOT text), or OUT.svg / OUT.png / OUT.pdf (drawn by "
                             "Graphviz's `dot`)")
    parser.add_argument("--mode", choices=MODES,
                        help="timing mode (default: the file's mode)")
    parser.add_argument("--plot-cs", nargs=2, metavar=("DOF_X", "DOF_Y"), default=None,
                        help="with a script: draw the storyboard in the plane of these two DOFs "
                             "of the configuration space (`model.dof`, or `dof` for each "
                             "actor's own), events as points, segments as arcs (needs matplotlib)")
    parser.add_argument("-o", "--output", default=None, metavar="PICTURE",
                        help="the --plot-cs picture: .png, .svg or .pdf (default out/SCRIPT_cs.png)")
    parser.add_argument("--name", default=None,
                        help="with a script: which Animation, when it defines several")


def run(args: argparse.Namespace) -> int:
    from kinegraph.cli.common import json_text
    from kinegraph.errors import StoryboardError
    from kinegraph.storyboard import Storyboard, timeline_to_dot

    if args.output is not None and args.plot_cs is None:
        raise StoryboardError(f"-o {args.output}: it names the --plot-cs picture; give "
                              "--plot-cs DOF_X DOF_Y too (--dot takes its own file name)")
    picture = _picture_path(args) if args.plot_cs is not None else None
    if str(args.file).lower().endswith(".py"):
        animation, timeline, name = _from_script(args)
    else:
        if args.plot_cs is not None:
            raise StoryboardError(f"{args.file}: --plot-cs needs a script whose animation plays "
                                  "the storyboard (such as examples/luxo_cs.py); a storyboard "
                                  "file alone has no degrees of freedom")
        animation = None
        board = Storyboard.from_toml(_as_path(args.file))
        name = board.name
        try:
            timeline = board.schedule(args.mode)
        except StoryboardError as exc:  # name the file: the board may have no name
            raise StoryboardError(f"{args.file}: {exc.one_line()}") from None
    if picture is not None:  # before the reports: a bad DOF prints nothing else
        plot_cs(animation, timeline, args.plot_cs, picture, name)
    if args.dot:
        write_picture(timeline_to_dot(timeline, name=name or "storyboard"), args.dot)
    if args.json:
        print(json_text(timeline.to_dict(), f"{args.file}: timeline", indent=2))
    else:
        print(format_table(timeline, name))
        if picture is not None:
            print(picture)
    return 0


def _picture_path(args) -> str:
    """The --plot-cs picture's path, its format checked before anything loads."""
    from pathlib import Path

    from kinegraph.errors import StoryboardError

    path = args.output or str(Path("out") / f"{Path(args.file).stem}_cs.png")
    if Path(path).suffix.lower() not in CS_FORMATS:
        raise StoryboardError(f"-o {path}: the --plot-cs picture is drawn as "
                              f"{', '.join(CS_FORMATS)}; give a name ending in one of them")
    return path


def _from_script(args):
    """(animation, timeline, name) of a script: its ``timeline``, else its one
    Timeline, else its ``storyboard`` (or its one Storyboard) scheduled."""
    from kinegraph.cli.script import load_namespace_and_animation
    from kinegraph.errors import StoryboardError
    from kinegraph.storyboard import Storyboard, Timeline

    namespace, animation = load_namespace_and_animation(args.file, args.name)
    boards = [v for v in namespace.values() if isinstance(v, Storyboard)]
    board = namespace.get("storyboard") if isinstance(namespace.get("storyboard"), Storyboard) \
        else (boards[0] if len(boards) == 1 else None)
    timelines = [v for v in namespace.values() if isinstance(v, Timeline)]
    timeline = namespace.get("timeline") if isinstance(namespace.get("timeline"), Timeline) \
        else (timelines[0] if len(timelines) == 1 else None)
    name = board.name if board is not None and board.name else animation.name
    if timeline is not None:
        if args.mode is not None and args.mode != timeline.mode:
            raise StoryboardError(f"{args.file}: --mode {args.mode}: the script's animation plays "
                                  f"its timeline in {timeline.mode} timing; leave out --mode")
        return animation, timeline, name
    if board is None:
        raise StoryboardError(f"{args.file}: the script defines no `timeline` (a scheduled "
                              "Storyboard) and no `storyboard`; assign one, e.g. "
                              "`timeline = Storyboard.from_toml(path).schedule()`")
    try:
        return animation, board.schedule(args.mode), name
    except StoryboardError as exc:
        raise StoryboardError(f"{args.file}: {exc.one_line()}") from None


def plot_cs(animation, timeline, axes, path: str, name: str | None = None) -> str:
    """Draw ``timeline`` as ``animation`` plays it in the plane of the DOFs ``axes``
    (see :mod:`kinegraph.animation.cs_plot`) into ``path``; its folder is made."""
    from kinegraph.animation.cs_plot import plot_projection, project_storyboard
    from kinegraph.cli.common import prepare_output

    title = (f"storyboard {name!r} in the ({axes[0]}, {axes[1]}) plane of the configuration "
             "space" if name else None)
    projection = project_storyboard(animation, timeline, axes[0], axes[1], title=title)
    prepare_output(path)
    return plot_projection(projection, path)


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
