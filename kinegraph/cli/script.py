"""Loading user scripts: a Python file that defines ``animation`` (or several).

Every command that takes a SCRIPT uses :func:`load_animation`, so a mistake in a
script is reported the same way everywhere: the script's file and line and what went
wrong, as a :class:`~kinegraph.errors.ScriptError` (one line, exit code 2).
"""

from __future__ import annotations

import io
import runpy
import sys
import tokenize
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
    if path.suffix.lower() == ".kgproj":
        return _project(path)
    if path.suffix.lower() == ".psm":
        return _plasm_program(path)
    _check_script_file(path)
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


def _check_script_file(path: Path) -> None:
    """A ScriptError unless ``path`` is a readable text file (Python would report a
    folder, or binary data, in words that do not say what is wrong)."""
    expected = "expected a Python (.py) file that defines `animation`"
    if path.is_dir():
        raise ScriptError(f"script {str(path)!r} is a folder; {expected}")
    if not path.exists():
        raise ScriptError(f"script {str(path)!r} not found; {expected}")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ScriptError(f"script {str(path)!r} cannot be read ({exc.strerror or exc}); "
                          f"{expected}") from None
    if b"\0" in data:
        raise ScriptError(f"script {str(path)!r} is not a text Python file (it holds binary "
                          f"data); {expected}")
    try:
        encoding, _ = tokenize.detect_encoding(io.BytesIO(data).readline)
        data.decode(encoding)
    except (SyntaxError, LookupError, UnicodeDecodeError) as exc:
        where = f" at byte {exc.start}" if isinstance(exc, UnicodeDecodeError) else ""
        raise ScriptError(f"script {str(path)!r} is not a text Python file (not valid "
                          f"UTF-8{where}); {expected}") from None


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


def _project(path: Path) -> dict:
    """A studio project saved as JSON, as a script's names would be: ``animation``,
    ``errors`` and ``document``. Items the builder left out are named on stderr, one
    line each, and the rest renders."""
    from kinegraph.studio.document import project_namespace  # the studio's modules: start-up speed

    names = project_namespace(path)
    for item, message in names["errors"].items():
        print(f"kinegraph: warning: {path}: {item}: {message}", file=sys.stderr)
    return names


def _plasm_program(path: Path) -> dict:
    """A PLaSM program's names as a script's would be: ``animation`` is the value of its
    last expression (or last definition) when that is an ANIMATION, else a still
    animation of that geometry; ``keyframes`` the key-frame times of MOVE segments."""
    from kinegraph.animation import Animation
    from kinegraph.plasm.lang import PlasmError, session
    from kinegraph.plasm.structure import STRUCT

    if path.is_dir() or not path.exists():
        raise ScriptError(f"program {str(path)!r} not found; expected a PLaSM (.psm) file")
    s = session()
    try:
        value = s.load(path)
        if value is None and s.last_definition is not None:
            value = s.value(s.last_definition)
        if value is None:
            raise ScriptError(f"{path}: the program has no expression; end it with the scene, "
                              "e.g. its ANIMATION or a STRUCT")
        if isinstance(value, Animation):
            return {"animation": value, "keyframes": value.key_times()}
        return {"animation": Animation(STRUCT([value], name=path.stem), name=path.stem)}
    except PlasmError as exc:
        raise ScriptError(exc.one_line()) from exc
    except KinegraphError as exc:  # the value is not a scene (a number, a function)
        raise ScriptError(f"{path}: the program's value cannot be shown: {exc.one_line()}") from exc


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
    if wanted in namespace:
        value = namespace[wanted]
        raise ScriptError(f"{path}: `{wanted}` is {_describe(value)}, not an Animation; "
                          f"assign one, e.g. `{wanted} = kg.Animation(scene)`")
    if found:
        raise ScriptError(f"{path}: no Animation named {wanted!r}; it defines the Animations "
                          f"{', '.join(sorted(found))} (choose one with --name)")
    # what the script itself defines (not the modules it imports)
    defined = sorted(k for k, v in namespace.items()
                     if not k.startswith("_") and not isinstance(v, types.ModuleType))
    raise ScriptError(f"{path}: defines no Animation named {wanted!r} (names it defines: "
                      f"{', '.join(defined[:15]) or 'none'}); assign one, e.g. "
                      "`animation = kg.Animation(scene)`")


def _describe(value) -> str:
    """What a value is, in a few words: "an int (42)", "a Node", "None"."""
    if value is None:
        return "None"
    kind = type(value).__name__
    article = "an" if kind[:1].lower() in "aeiou" else "a"
    text = repr(value) if isinstance(value, (int, float, complex, str, bytes, bool)) else ""
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{article} {kind}" + (f" ({text})" if text else "")
