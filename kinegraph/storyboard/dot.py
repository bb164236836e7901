"""Graphviz DOT text of a scheduled storyboard.

Events are circles labelled with their id and (t, T); segments are arcs labelled with
name and duration. The critical path is drawn bold (every critical segment and
critical event: thick and bold; with several critical paths all of them); dummy
segments are dashed (the PLaSM++ paper draws them hatched). Render with
``dot -Tsvg storyboard.dot -o storyboard.svg``, or let :func:`save_picture` write the
text or the drawing.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from kinegraph.errors import FormatError
from kinegraph.io.atomic import AtomicFile
from kinegraph.storyboard.timeline import Timeline


def _quote(text) -> str:
    """A DOT double-quoted string."""
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _number(x: float) -> str:
    return f"{x:.6g}"


def timeline_to_dot(timeline: Timeline, name: str = "storyboard") -> str:
    """DOT text for ``timeline`` with its critical path(s) drawn bold."""
    title = f"{name}: total {_number(timeline.total)} s, {timeline.mode} timing"
    lines = [f"digraph {_quote(name)} {{",
             "  rankdir=LR;",
             f"  label={_quote(title)};",
             '  node [shape=circle, fontname="Helvetica"];',
             '  edge [fontname="Helvetica"];']
    for event, times in timeline.events.items():
        label = f"{event}\nt={_number(times.t)} T={_number(times.T)}"
        style = ", style=bold, penwidth=3" if times.t == times.T else ""
        lines.append(f"  {_quote(event)} [label={_quote(label)}{style}];")
    for seg in timeline.segments:
        label = f"{seg.name}\n{_number(seg.duration)} s"
        if seg.slack > 0:
            label += f" (slack {_number(seg.slack)})"
        styles = []
        if seg.is_dummy:
            styles.append("dashed")
        attributes = [f"label={_quote(label)}"]
        if seg.critical:
            styles.append("bold")
            attributes.append("penwidth=3")
        if styles:
            attributes.append(f"style={_quote(','.join(styles))}")
        lines.append(f"  {_quote(seg.source)} -> {_quote(seg.target)} "
                     f"[{', '.join(attributes)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


PICTURE_FORMATS = (".svg", ".png", ".pdf")   # drawn by Graphviz's `dot`
TEXT_FORMATS = (".dot", ".gv")               # the DOT text itself


def save_picture(dot_text: str, path) -> Path:
    """DOT text to ``path``: as text for ``.dot``/``.gv``, drawn by Graphviz for
    ``.svg``/``.png``/``.pdf``. Written atomically (an existing file is replaced only
    by a complete one; see :mod:`kinegraph.io.atomic`); the folder is created when
    missing. Returns the path."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in TEXT_FORMATS + PICTURE_FORMATS:
        raise FormatError(f"--dot {str(path)!r}: unknown picture format {suffix or '(none)'!r}; "
                          f"valid: {', '.join(TEXT_FORMATS + PICTURE_FORMATS)}")
    dot = None
    if suffix in PICTURE_FORMATS:
        dot = shutil.which("dot")
        if dot is None:
            raise FormatError(f"--dot {str(path)!r}: drawing {suffix} needs Graphviz's `dot` "
                              "program (Debian package graphviz); or write the .dot text instead")
    try:
        output = AtomicFile(path)
    except FormatError as exc:
        reason = exc.one_line().split(": ", 1)[-1]  # without its own "cannot write PATH"
        raise FormatError(f"cannot write DOT file {str(path)!r}: {reason}") from None
    with output as staged:
        if dot is None:
            try:
                staged.write_text(dot_text, encoding="utf-8")
            except OSError as exc:
                raise FormatError(f"cannot write DOT file {str(path)!r}: {exc.strerror}") from None
        else:
            result = subprocess.run([dot, f"-T{suffix[1:]}", "-o", str(staged)], input=dot_text,
                                    capture_output=True, text=True, check=False)
            if result.returncode:
                message = (result.stderr.strip().splitlines() or ["no message"])[-1]
                raise FormatError(f"--dot {str(path)!r}: Graphviz failed: {message}")
    return path
