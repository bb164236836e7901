"""Storyboards as TOML files.

The file::

    name = "luxo"               # optional
    mode = "average"            # earliest | latest | fluid | average (default average)

    [[segment]]
    from = 0                    # event ids: integers or strings
    to = 1
    duration = 3.0              # seconds; 0 for a dummy
    name = "jump"               # optional
    actor = "luxo"              # optional
    subtiming = [0.0, 0.1, 0.6, 1.0]   # optional Bézier time map control values
    timing = "earliest"         # optional: this segment's own mode (default: the file's)
    payload = { pose = "crouch" }      # optional free-form table, kept as a dict

A segment may hold a nested storyboard, inline (``[segment.storyboard]`` with its own
``mode`` and ``[[segment.storyboard.segment]]`` entries) or as a file path relative to
the including file (``storyboard = "jump.toml"``); its duration then defaults to the
nested storyboard's total. Unknown keys are errors, so a misspelt key does not go
unnoticed. Reading uses :mod:`tomllib`; writing is done here (a small TOML subset).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError, StoryboardError
from kinegraph.storyboard.cpm import MODES

TOP_KEYS = ("name", "mode", "segment")
SEGMENT_KEYS = ("from", "to", "duration", "name", "actor", "subtiming", "timing", "storyboard",
                "payload")


def read_toml(path_or_text, board_type):
    """A storyboard of class ``board_type`` (:class:`~kinegraph.storyboard.Storyboard`,
    which passes itself: this module builds boards but does not import their module)
    from a TOML file (``Path`` or path string) or TOML text.

    A string holding a newline, or an ``=`` while naming no existing file, is read
    as TOML text, any other string as a path. Structural problems (missing
    ``from``/``to``, wrong types, unknown keys)
    raise :class:`FormatError`; durations and the graph are checked when the
    storyboard is validated or scheduled.
    """
    text, where, folder = _read(path_or_text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise FormatError(f"{where} is not valid TOML: {exc}") from None
    return _storyboard_from_table(data, where, folder, (), board_type)


def _read(path_or_text):
    if isinstance(path_or_text, str) and ("\n" in path_or_text or (
            "=" in path_or_text and not Path(path_or_text).is_file())):
        return path_or_text, "storyboard text", Path.cwd()
    if not isinstance(path_or_text, (str, Path)):
        raise FormatError(f"cannot read a storyboard from {type(path_or_text).__name__}; "
                          "give a file path or TOML text")
    path = Path(path_or_text)
    try:
        return path.read_text(encoding="utf-8"), str(path), path.parent
    except FileNotFoundError:
        raise FormatError(f"storyboard file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FormatError(f"cannot read storyboard file {str(path)!r}: {exc}") from None


def _storyboard_from_table(data: dict, where: str, folder: Path, seen: tuple, board_type):
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise FormatError(f"{where}: unknown key {unknown[0]!r}; valid top-level keys "
                          "are " + ", ".join(TOP_KEYS))
    mode = data.get("mode", "average")
    if mode not in MODES:
        raise FormatError(f"{where}: unknown mode = {mode!r}; valid modes are "
                          + ", ".join(f'"{m}"' for m in MODES))
    name = data.get("name")
    if name is not None and not isinstance(name, str):
        raise FormatError(f"{where}: name = {name!r} is not a string")
    segments = data.get("segment")
    if segments is None:
        raise FormatError(f"{where}: no [[segment]] tables; a storyboard needs at least "
                          "one segment with from, to and duration")
    if not isinstance(segments, list) or not all(isinstance(s, dict) for s in segments):
        raise FormatError(f"{where}: 'segment' must be an array of tables, written "
                          "[[segment]]")
    board = board_type(mode=mode, name=name)
    for k, table in enumerate(segments, 1):
        label = f"{where}: segment {k}"
        unknown = sorted(set(table) - set(SEGMENT_KEYS))
        if unknown:
            raise FormatError(f"{label}: unknown key {unknown[0]!r}; valid keys are "
                              + ", ".join(SEGMENT_KEYS))
        for key in ("from", "to"):
            if key not in table:
                raise FormatError(f"{label} has no {key!r} key; give the event id it "
                                  f"goes {key} (an integer or a string)")
        nested = table.get("storyboard")
        if nested is not None:
            nested = _nested(nested, label, folder, seen, board_type)
        subtiming = table.get("subtiming")
        if subtiming is not None and not isinstance(subtiming, list):
            raise FormatError(f"{label}: subtiming = {subtiming!r} is not a list such as "
                              "[0.0, 0.1, 0.6, 1.0]")
        timing = table.get("timing")
        if timing is not None and timing not in MODES:
            raise FormatError(f"{label}: unknown timing = {timing!r}; valid timings are "
                              + ", ".join(f'"{m}"' for m in MODES)
                              + " (or leave it out: the storyboard's mode)")
        payload = table.get("payload")
        if payload is not None and not isinstance(payload, dict):
            raise FormatError(f"{label}: payload must be a table, e.g. payload = "
                              "{ pose = \"crouch\" }")
        try:
            board.segment(table["from"], table["to"], table.get("duration"),
                          name=table.get("name"), actor=table.get("actor"),
                          subtiming=subtiming, storyboard=nested, payload=payload,
                          timing=timing)
        except StoryboardError as exc:
            raise FormatError(f"{label}: {exc.one_line()}") from None
    return board


def _nested(value, label: str, folder: Path, seen: tuple, board_type):
    if isinstance(value, dict):
        return _storyboard_from_table(value, f"{label}'s storyboard", folder, seen, board_type)
    if isinstance(value, str):
        path = (folder / value).resolve()
        if path in seen:
            raise FormatError(f"{label}: storyboard file {value!r} includes itself")
        text, where, sub_folder = _read(path)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise FormatError(f"{where} is not valid TOML: {exc}") from None
        return _storyboard_from_table(data, where, sub_folder, seen + (path,), board_type)
    raise FormatError(f"{label}: storyboard must be a table or a file name, got "
                      f"{value!r}")


# -- writing -----------------------------------------------------------------------
def dumps_toml(board) -> str:
    """TOML text for a storyboard (behaviours and models are not serializable)."""
    lines: list[str] = []
    _write_board(board, "", lines)
    return "\n".join(lines).rstrip() + "\n"


def save_toml(board, path) -> None:
    """Write :func:`dumps_toml` to ``path`` (UTF-8)."""
    try:
        Path(path).write_text(dumps_toml(board), encoding="utf-8")
    except OSError as exc:
        raise FormatError(f"cannot write storyboard file {str(path)!r}: {exc}") from None


def _write_board(board, prefix: str, lines: list[str]) -> None:
    if board.name is not None:
        lines.append(f"name = {_value(board.name)}")
    lines.append(f"mode = {_value(board.mode)}")
    for seg in board.segments:
        lines.append("")
        lines.append(f"[[{prefix}segment]]")
        lines.append(f"from = {_value(seg.source)}")
        lines.append(f"to = {_value(seg.target)}")
        if seg.duration is not None:
            lines.append(f"duration = {_value(seg.duration)}")
        if seg.named:
            lines.append(f"name = {_value(seg.name)}")
        if seg.actor is not None:
            lines.append(f"actor = {_value(seg.actor)}")
        if seg.subtiming is not None:
            lines.append(f"subtiming = {_value(list(seg.subtiming))}")
        if seg.timing is not None:
            lines.append(f"timing = {_value(seg.timing)}")
        if seg.payload is not None:
            lines.append(f"payload = {_value(seg.payload)}")
        if seg.storyboard is not None:
            lines.append("")
            lines.append(f"[{prefix}segment.storyboard]")
            _write_board(seg.storyboard, f"{prefix}segment.storyboard.", lines)


def _value(v) -> str:
    """One TOML value (strings, integers, finite floats, booleans, lists, tables)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise FormatError(f"cannot write the number {v!r} to TOML; only finite "
                              "numbers can be stored")
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, np.integer):
        return str(int(v))
    if isinstance(v, np.floating):
        return _value(float(v))
    raise FormatError(f"cannot write {v!r} ({type(v).__name__}) to TOML; only strings, "
                      "numbers, booleans, lists and tables can be stored")


def _key(k) -> str:
    if not isinstance(k, str):
        raise FormatError(f"cannot write the table key {k!r} to TOML; keys are strings")
    if k and all(c.isascii() and (c.isalnum() or c in "-_") for c in k):
        return k
    return _string(k)


def _string(s: str) -> str:
    escapes = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r",
               "\b": "\\b", "\f": "\\f"}
    out = []
    for c in s:
        if c in escapes:
            out.append(escapes[c])
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'
