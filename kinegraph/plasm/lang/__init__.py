"""The PLaSM language: ``.psm`` programs parsed (lark) and evaluated in a sandbox.

    from kinegraph.plasm.lang import run
    run("DEF sq (x::IsReal) = x * x; AA:sq:<1, 2, 3>")          # [1, 4, 9]

* :func:`run` evaluates a program and returns the value of its last expression;
  :func:`session` keeps definitions between calls (the REPL);
* :func:`build_mesh` is the studio's entry point: a program's geometry as one Mesh,
  under a time budget;
* every error is a :class:`PlasmError` with the file, line and column, and a caret
  under the offending token; the sandbox limits are :class:`Limits`.

The standard library is :mod:`kinegraph.plasm` (see
:mod:`~kinegraph.plasm.lang.stdlib`); the paper's toolboxes are in ``lib/*.psm``
(:func:`library_source`).
"""

from __future__ import annotations

from pathlib import Path

from kinegraph.plasm.lang.errors import LimitError, PlasmError
from kinegraph.plasm.lang.evaluator import Interpreter
from kinegraph.plasm.lang.limits import Limits
from kinegraph.plasm.lang.parser import parse
from kinegraph.plasm.lang.scope import Closure
from kinegraph.plasm.lang.values import format_value
from kinegraph.plasm.values import world_mesh

LIB = Path(__file__).with_name("lib")

__all__ = ["PlasmError", "LimitError", "Limits", "Session", "Closure", "run", "session", "parse",
           "build_mesh", "format_value", "library_source", "LIB"]


def _limits(max_steps, timeout, max_items, max_depth, max_cells) -> Limits:
    defaults = Limits()
    return Limits(max_steps=defaults.max_steps if max_steps is None else int(max_steps),
                  timeout=timeout,
                  max_depth=defaults.max_depth if max_depth is None else int(max_depth),
                  max_items=defaults.max_items if max_items is None else int(max_items),
                  max_cells=defaults.max_cells if max_cells is None else int(max_cells))


class Session:
    """An interpreter that keeps its definitions from one program to the next."""

    def __init__(self, limits: Limits | None = None):
        self.interpreter = Interpreter(limits)

    def run(self, source: str, file: str = "<program>"):
        """Evaluate ``source``; the value of its last expression (None if it has none).
        Only PlasmErrors leave it (a fault of the interpreter itself becomes one too)."""
        try:
            return self.run_unguarded(source, file)
        except PlasmError:
            raise
        except Exception as exc:  # an interpreter bug: still one line, never a traceback
            raise PlasmError(f"internal error of the PLaSM interpreter ({type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:200]}); please report the program",
                             file=file) from exc

    def run_unguarded(self, source: str, file: str = "<program>"):
        """:meth:`run` without turning the interpreter's own faults into PlasmErrors
        (what the fuzzer calls, so that they show)."""
        program = parse(source, file, max_source=self.interpreter.limits.max_source)
        self.interpreter.budget.__init__(self.interpreter.limits)  # a fresh budget per run
        return self.interpreter.run(program)

    def value(self, name: str):
        """The value of a definition (names are case-insensitive)."""
        return self.interpreter.value_of(name.upper())

    def load(self, path) -> object:
        """Run a ``.psm`` file (its DEFs stay defined)."""
        path = Path(path)
        return self.run(_read(path), str(path))

    @property
    def last_definition(self):
        d = getattr(self.interpreter, "last_definition", None)
        return None if d is None else d.name.text


def session(*, max_steps=None, timeout=None, max_items=None, max_depth=None, max_cells=None,
            libraries=()) -> Session:
    """A :class:`Session` with the given limits, the named ``lib/`` toolboxes loaded
    (e.g. ``libraries=("geometry", "motion", "bezier")``)."""
    s = Session(_limits(max_steps, timeout, max_items, max_depth, max_cells))
    for name in libraries:
        s.run(library_source(name), f"lib/{name}.psm")
    return s


def run(source: str, *, file: str = "<program>", max_steps=None, timeout=None, max_items=None,
        max_depth=None, max_cells=None, libraries=()):
    """Evaluate a PLaSM program; the value of its last expression.

    ``max_steps`` (evaluation steps), ``timeout`` (wall seconds), ``max_items``
    (elements of a sequence, counts given to generators), ``max_depth`` (nested
    applications), ``max_cells`` (vertices of one complex): each limit passed is a
    :class:`LimitError` (a PlasmError) saying which."""
    s = session(max_steps=max_steps, timeout=timeout, max_items=max_items, max_depth=max_depth,
                max_cells=max_cells, libraries=libraries)
    return s.run(source, file)


def library_source(name: str) -> str:
    """The source of a toolbox in ``lib/`` (``geometry``, ``motion``, ``bezier``)."""
    path = LIB / f"{name}.psm"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in LIB.glob("*.psm")))
        raise PlasmError(f"unknown PLaSM library {name!r}; the libraries are {known}")
    return path.read_text(encoding="utf-8")


def _read(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PlasmError(f"program {str(path)!r} not found; expected a .psm file",
                         file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PlasmError(f"program {str(path)!r} cannot be read as UTF-8 text ({exc})",
                         file=str(path)) from None


def build_mesh(source: str, *, budget_s: float | None = None, file: str = "<program>", **limits):
    """The geometry of a PLaSM program as one kinegraph Mesh (world coordinates).

    The program's last expression (or, without one, its last definition) is the
    geometry: a complex, a STRUCT or a mesh. ``budget_s`` is the wall-time budget
    (seconds). Raises :class:`PlasmError` with the line and column."""
    s = session(timeout=budget_s, **limits)
    value = s.run(source, file)
    if value is None and s.last_definition is not None:
        value = s.value(s.last_definition)
    if value is None:
        raise PlasmError("the program has no expression to build; end it with the geometry, "
                         "e.g. `CUBOID:<1, 1, 1>`", file=file)
    try:
        return world_mesh(value, "build_mesh", "program's value")
    except PlasmError as exc:
        if isinstance(exc, PlasmError.__mro__[0]):
            raise
        raise PlasmError(exc.one_line(), file=file) from None
