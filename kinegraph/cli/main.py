"""The ``kinegraph`` command: one sub-command per module, imported only when used.

Each sub-command lives in ``kinegraph/cli/<name>.py`` and provides
``add_arguments(parser)`` and ``run(args) -> int``. Nothing heavy (numba, sympy, av)
is imported before a sub-command runs, so ``kinegraph --help`` answers at once.

Errors: a :class:`kinegraph.errors.KinegraphError` (bad input) is printed as one line
``kinegraph: error: ...`` and the exit code is 2, as argparse does for bad options.
"""

from __future__ import annotations

import argparse
import importlib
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
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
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

    module = importlib.import_module(COMMANDS[args.command][0])
    try:
        return int(module.run(args) or 0)
    except KinegraphError as exc:
        print(f"kinegraph: error: {exc.one_line()}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("kinegraph: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # python -m kinegraph.cli.main
    sys.exit(main())
