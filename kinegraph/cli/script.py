"""Loading user scripts: a Python file that defines ``animation`` (or several).

Every command that takes a SCRIPT uses :func:`load_animation`, so a mistake in a
script is reported the same way everywhere: the script's file and line and what went
wrong, as a :class:`~kinegraph.errors.ScriptError` (one line, exit code 2).
"""

from __future__ import annotations

import runpy
import sys
import traceback
import types
from pathlib import Path

from kinegraph.errors import KinegraphError, ScriptError


def run_script(path) -> dict:
    """Execute a script and return its global names.

    A syntax error, or an exception raised while it runs, becomes a ScriptError
    naming the script's file and line (the deepest frame inside the script).
    """
    path = Path(path)
    if not path.is_file():
        raise ScriptError(f"script {str(path)!r} not found; expected a Python file that "
                          "defines `animation`")
    # Scripts import their neighbours (examples share helpers), as `python script.py` would.
    folder = str(path.resolve().parent)
    added = folder not in sys.path
    if added:
        sys.path.insert(0, folder)
    try:
        return runpy.run_path(str(path), run_name="__kinegraph_script__")
    except SyntaxError as exc:
        raise ScriptError(f"{path}:{exc.lineno}: syntax error: {exc.msg}") from None
    # the script's own exception stays the cause: `kinegraph --debug` shows its traceback
    except KinegraphError as exc:
        raise ScriptError(f"{path}:{_script_line(exc, path)}: {exc.one_line()}") from exc
    except SystemExit as exc:
        raise ScriptError(f"{path}: the script called exit({exc.code})") from None
    except Exception as exc:
        raise ScriptError(f"{path}:{_script_line(exc, path)}: {type(exc).__name__}: "
                          f"{' '.join(str(exc).split())}") from exc
    finally:
        if added and folder in sys.path:
            sys.path.remove(folder)


def _script_line(exc: BaseException, path: Path) -> int | str:
    target = str(path.resolve())
    line: int | str = "?"
    for frame in traceback.extract_tb(exc.__traceback__):
        if str(Path(frame.filename).resolve()) == target:
            line = frame.lineno
    return line


def animations_in(namespace: dict) -> dict:
    """The Animation objects a script defines, by variable name."""
    from kinegraph.animation import Animation

    return {k: v for k, v in namespace.items() if isinstance(v, Animation) and not k.startswith("_")}


def load_animation(path, name: str | None = None):
    """The Animation called ``name`` (default ``animation``) defined by a script."""
    return load_namespace_and_animation(path, name)[1]


def load_namespace_and_animation(path, name: str | None = None):
    """The script's global names and the chosen Animation (scripts may define
    extras that commands use, such as ``keyframes``)."""
    namespace = run_script(path)
    found = animations_in(namespace)
    wanted = name or "animation"
    if wanted in found:
        return namespace, found[wanted]
    if name is None and len(found) == 1:
        return namespace, next(iter(found.values()))
    if found:
        raise ScriptError(f"{path}: no Animation named {wanted!r}; it defines the Animations "
                          f"{', '.join(sorted(found))} (choose one with --name)")
    # what the script itself defines (not the modules it imports)
    defined = sorted(k for k, v in namespace.items()
                     if not k.startswith("_") and not isinstance(v, types.ModuleType))
    raise ScriptError(f"{path}: defines no Animation named {wanted!r} (names it defines: "
                      f"{', '.join(defined[:15]) or 'none'}); assign one, e.g. "
                      "`animation = kg.Animation(scene)`")
