"""``kinegraph plasm``: the PLaSM language on the command line.

    kinegraph plasm                     # the REPL (line editing and history)
    kinegraph plasm program.psm         # run it, print the last value, exit
    kinegraph plasm -i program.psm      # … then stay in the REPL
    kinegraph plasm -c '<1, 2> ** 2'    # one expression

Values print as PLaSM writes them (``<0, 3, 13>``; a complex as a summary). An error
prints its place and a caret line under the token (exit 2).
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

HISTORY = Path.home() / ".kinegraph_plasm_history"


def add_arguments(parser):
    parser.add_argument("program", nargs="?", help="a PLaSM program (.psm) to run")
    parser.add_argument("-c", dest="expression", metavar="EXPR", help="evaluate one expression")
    parser.add_argument("-i", dest="interactive", action="store_true",
                        help="stay in the REPL after the program (or -c) has run")
    parser.add_argument("--lib", action="append", default=[], metavar="NAME",
                        help="load a toolbox of the paper first: geometry, bezier, motion "
                             "(repeatable)")
    parser.add_argument("--timeout", type=float, default=None, metavar="S",
                        help="wall-time budget of each evaluation (seconds)")
    parser.add_argument("--max-steps", type=int, default=None, metavar="N",
                        help="evaluation-step budget of each evaluation")


def run(args) -> int:
    from kinegraph.plasm.lang import PlasmError, session

    s = session(timeout=args.timeout, max_steps=args.max_steps, libraries=tuple(args.lib))
    status = 0
    try:
        if args.program:
            _show(s.load(args.program))
        if args.expression is not None:
            _show(s.run(args.expression, "<-c>"))
    except PlasmError as exc:
        print(str(exc), file=sys.stderr)
        status = 2
        if not args.interactive:
            return status
    if args.interactive or (args.program is None and args.expression is None):
        repl(s)
    return status


def _show(value) -> None:
    from kinegraph.plasm.lang import format_value
    if value is not None:
        print(format_value(value))


def repl(s, stdin=None) -> None:
    """Read, evaluate, print: definitions stay; an error is shown and the loop goes on.
    A line whose brackets are not closed continues on the next."""
    from kinegraph.plasm.lang import PlasmError

    interactive = stdin is None and sys.stdin.isatty()
    if interactive:
        _readline()
        print("PLaSM (kinegraph). End a definition with `;`; Ctrl-D leaves.")
    if stdin is None and not interactive:
        stdin = sys.stdin  # piped input: no prompts
    lines = iter(stdin) if stdin is not None else None
    buffer = ""
    while True:
        try:
            if lines is not None:
                line = next(lines).rstrip("\n")
            else:
                line = input("... " if buffer else "plasm> ")
        except (EOFError, StopIteration):
            if interactive:
                print()
            break
        except KeyboardInterrupt:
            print()
            buffer = ""
            continue
        forced = buffer and not line.strip()  # an empty line ends an open input
        buffer = f"{buffer}\n{line}" if buffer else line
        if not buffer.strip() or (_open(buffer) and not forced):
            continue
        try:
            _show(s.run(buffer, "<repl>"))
        except PlasmError as exc:
            print(str(exc), file=sys.stderr if interactive else sys.stdout)
        buffer = ""
    if interactive:
        _save_history()


def _open(text: str) -> bool:
    """True while a bracket (``(``, ``[``, ``<``) or a comment is still open: the
    input goes on (an empty line ends it anyway)."""
    depth, k = 0, 0
    while k < len(text):
        c = text[k]
        if c in "%'\"":
            end = text.find(c, k + 1)
            if end < 0:
                return c == "%"
            k = end
        elif c in "([" or (c == "<" and text[k + 1:k + 2] != "="):
            depth += 1
        elif c in ")]" or (c == ">" and text[k + 1:k + 2] != "="):
            depth -= 1
        k += 1
    return depth > 0


def _readline() -> None:
    try:
        import readline
    except ImportError:  # no readline (Windows): plain input()
        return
    with contextlib.suppress(OSError):
        readline.read_history_file(HISTORY)
    readline.set_history_length(1000)


def _save_history() -> None:
    try:
        import readline
        readline.write_history_file(HISTORY)
    except (ImportError, OSError):
        pass
