"""Graphviz DOT text of a scheduled storyboard.

Events are circles labelled with their id and (t, T); segments are arcs labelled with
name and duration. The critical path is drawn bold (every critical segment and
critical event: thick and bold; with several critical paths all of them); dummy
segments are dashed, as the hatched arcs of the paper's Figure 8. Render with
``dot -Tsvg storyboard.dot -o storyboard.svg``.
"""

from __future__ import annotations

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
