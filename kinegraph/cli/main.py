"""The ``kinegraph`` command: one sub-command per module, imported only when used.

Each sub-command lives in ``kinegraph/cli/<name>.py`` and provides
``add_arguments(parser)`` and ``run(args) -> int``. Nothing heavy (numba, sympy, av)
is imported before a sub-command runs, so ``kinegraph --help`` answers at once.

Errors: a :class:`kinegraph.errors.KinegraphError` (bad input) is printed as one line
``kinegraph: error: ...`` and the exit code is 2, as argparse does for bad options. So
is an exception raised by the user's own code (a bound function, the script): the
user's file and line, the time and frame when it happened while rendering, the
exception. ``--debug`` prints the full traceback first. Only kinegraph's own bugs
show a traceback without it (exit 1).

Ctrl-C and SIGTERM stop a command the same way (exit 130 and 143): every writer is
atomic, so the message says what was left alone — "nothing written; film.mp4
unchanged".
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys

# name -> (module, one-line help). Order is the order shown in --help.
COMMANDS = {
    "render": ("kinegraph.cli.render", "render a script's animation to MP4, GIF or PNGs"),
    "preview": ("kinegraph.cli.preview", "a fast, small, looping GIF preview (24 frames)"),
    "still": ("kinegraph.cli.still", "render one frame of a script to PNG"),
    "info": ("kinegraph.cli.info", "nodes, DOFs, duration, frames and triangles of a script"),
    "export": ("kinegraph.cli.export", "export a script to glTF, VRML, Open Inventor, OBJ, STL, PLY"),
    "storyboard": ("kinegraph.cli.storyboard", "time a storyboard by the critical path method"),
    "conjugate": ("kinegraph.cli.conjugate", "solve a conjugate-surface (cutter envelope) problem"),
    "studio": ("kinegraph.cli.studio", "the collaborative studio server (browser, Yjs, glTF)"),
    # the PLaSM language (kinegraph.plasm.lang)
    "plasm": ("kinegraph.cli.plasm", "run a PLaSM program (.psm), an expression, or the PLaSM REPL"),
}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line on stderr (exit 2), like every
    other kinegraph error."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(load: str | None = None) -> argparse.ArgumentParser:
    """The argument parser; only the sub-command ``load`` has its module imported."""
    parser = _Parser(
        prog="kinegraph",
        description="kinegraph: programmable 3D animation — model, animate, render, export.")
    parser.add_argument("--version", action="version", version=_version())
    parser.add_argument("--debug", action="store_true",
                        help="on an error, print the full traceback too")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        # also after the command (`kinegraph render x.py --debug`); SUPPRESS keeps a
        # --debug given before it
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="on an error, print the full traceback too")
        if name == load:
            importlib.import_module(module).add_arguments(p)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return "kinegraph " + version("kinegraph")
    except PackageNotFoundError:  # running from a source tree
        return "kinegraph (source)"


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(command if command in COMMANDS else None)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from kinegraph.errors import KinegraphError
    from kinegraph.io.atomic import unchanged_note

    debug = bool(getattr(args, "debug", False))
    module = importlib.import_module(COMMANDS[args.command][0])
    previous = _stop_on_sigterm()
    try:
        return int(module.run(args) or 0)
    except KinegraphError as exc:
        _report(f"error: {exc.one_line()}", exc, unchanged_note(exc), debug)
        return 2
    except KeyboardInterrupt as exc:
        _report("interrupted", exc, unchanged_note(exc), debug)
        return 128 + getattr(exc, "signal", signal.SIGINT)
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        sys.stderr.close()
        return 0
    except Exception as exc:
        from kinegraph.render.film import user_code_error

        error = user_code_error(exc, "error in your code")
        if error is None:
            note = unchanged_note(exc)
            if note:
                print(f"kinegraph: {note}", file=sys.stderr)
            raise
        _report(f"error: {error.one_line()}", exc, unchanged_note(exc), debug)
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that the same clean-up runs (``signal``: the
    number, for the exit code 128 + 15)."""

    signal = signal.SIGTERM


def _on_sigterm(signum, frame):
    # a second SIGTERM must not cut the clean-up short (temporaries being removed)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise Terminated()


def _stop_on_sigterm():
    """Handle SIGTERM as Ctrl-C while a command runs; the previous handler (None off
    the main thread, where Python cannot install one)."""
    try:
        return signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread: leave signals alone
        return None


def _report(message: str, exc: BaseException, note: str | None, debug: bool) -> None:
    """One line on stderr (after the traceback with ``--debug``)."""
    if debug:
        import traceback

        traceback.print_exception(exc, file=sys.stderr)
    if note and note not in message:
        message += f"; {note}"
    print(f"kinegraph: {message}", file=sys.stderr)


if __name__ == "__main__":  # python -m kinegraph.cli.main
    sys.exit(main())
