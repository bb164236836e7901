"""Conjugate-surface problems read from TOML files.

A problem names a cutter (``[cutter]``: a generic cutter, one of its named
variants, or any parametric ``surface``), a motion (``[motion.cutter]`` and
``[motion.blank]`` with numbers or expressions of t — or 24 start and end values in
``[motion.cutter.start]``/``[motion.cutter.end]`` and the same for the blank, or
curve tables such as ``a = { bspline = [0.0, 8.0, 16.0], degree = 2 }``),
a time range (``[time]``), a grid (``[grid]``), solver options (``[solver]``) and,
optionally, the blank to cut (``[blank]``: ``type = "cuboid"`` with ``min`` and
``max`` corners, ``type = "cylinder"`` with ``radius``, ``height``, ``base`` and
``axis``, or ``type = "mesh"`` with a ``path`` relative to the problem file).
Angles in files are degrees for cutter parameters; motion rotations are radians
(they are expressions of t). Lengths in scene units.

Expressions are read by the restricted grammar of :mod:`kinegraph.expressions`
(numbers, the symbols allowed at that key, + - * / ^, sin, cos, sqrt, ..., pi, e):
a problem file never runs code.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from kinegraph import validate
from kinegraph.conjugate.curves import PiecewiseMotion
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import EnvelopeResult, solve_envelope
from kinegraph.conjugate.machining import BLANK_COLOR, cuboid_blank, cylinder_blank
from kinegraph.conjugate.symbolic import MOTION_PARAMETERS, Motion, Surface, check_differentiable, parse_expression
from kinegraph.errors import ConjugateError, KinegraphError, MotionError
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.meshio import load_mesh
from kinegraph.motion import Bezier, BSpline
from kinegraph.motion.curves import Curve

CUTTER_TYPES = ("generic", "flat", "ball", "bull-nose", "tapered", "drill", "surface")
# Keys each table may hold: anything else is a misspelling that would silently fall
# back to a default, so it is reported instead.
TOP_KEYS = ("name", "cutter", "motion", "time", "grid", "solver", "blank")
CUTTER_KEYS = ("type", "name", "d", "r", "e", "f", "alpha", "beta", "h", "h1", "fillet",
               "point_angle", "x", "y", "z", "u", "v", "solve", "periodic_v", "flip_normal")
TIME_KEYS = ("start", "end")
GRID_KEYS = ("u", "v", "t")
SOLVER_KEYS = ("scan", "trim")
BLANK_KEYS = {"cuboid": ("type", "min", "max"),
              "cylinder": ("type", "radius", "height", "base", "axis", "segments"),
              "mesh": ("type", "path")}


@dataclass
class Problem:
    """A complete conjugate-surface problem, ready to :meth:`solve`."""

    cutter: GenericCutter | Surface
    motion: Motion | PiecewiseMotion  # PiecewiseMotion when a parameter is a curve
    t_range: tuple[float, float]
    grid: tuple[int, int]
    solve_for: str = "v"
    scan: int = 32
    trim: bool = True
    name: str = "problem"
    blank: Mesh | None = None  # the closed blank of [blank], in the blank frame

    def solve(self, grid: tuple[int, int] | None = None, trim: bool | None = None,
              progress: Callable[[str], None] | None = None) -> EnvelopeResult:
        return solve_envelope(self.cutter, self.motion, grid=grid or self.grid,
                              t_range=self.t_range, solve=self.solve_for, scan=self.scan,
                              trim=self.trim if trim is None else trim, progress=progress)

    @classmethod
    def from_dict(cls, data: dict, source: str = "problem") -> Problem:
        """A problem from the parsed TOML tables; errors name the file and key."""
        if not isinstance(data, dict):
            raise ConjugateError(f"{source}: expected a table of [cutter], [motion], [time]")
        _known(data, TOP_KEYS, source, "top-level keys/tables")
        cutter_t = _table(data, "cutter", source)
        _known(cutter_t, CUTTER_KEYS, f"{source} [cutter]", "keys")
        cutter, solve_for = _cutter(cutter_t, source)
        time_t = _table(data, "time", source)
        _known(time_t, TIME_KEYS, f"{source} [time]", "keys")
        t0 = _num(_key(time_t, "start", f"{source} [time]"), f"{source} [time] start")
        t1 = _num(_key(time_t, "end", f"{source} [time]"), f"{source} [time] end")
        if not t1 > t0:
            raise ConjugateError(f"{source} [time]: end = {t1} must be after start = {t0}")
        motion = _motion(_table(data, "motion", source), source, (t0, t1))
        grid_t = _table(data, "grid", source, {})
        _known(grid_t, GRID_KEYS, f"{source} [grid]", "keys")
        g_key = "u" if "u" in grid_t or solve_for == "v" else "v"
        ng = _int(grid_t.get(g_key, 128), f"{source} [grid] {g_key}")
        nt = _int(grid_t.get("t", 128), f"{source} [grid] t")
        solver = _table(data, "solver", source, {})
        _known(solver, SOLVER_KEYS, f"{source} [solver]", "keys")
        scan = _int(solver.get("scan", 32), f"{source} [solver] scan")
        trim = _bool(solver.get("trim", True), f"{source} [solver] trim")
        blank = _blank(data["blank"], source) if "blank" in data else None
        return cls(cutter, motion, (t0, t1), (ng, nt), solve_for, scan, trim,
                   name=str(data.get("name", Path(source).stem)), blank=blank)


def load_problem(path) -> Problem:
    """Read a problem file (TOML)."""
    p = Path(path)
    if not p.is_file():
        raise ConjugateError(f"problem file {str(p)!r} does not exist")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConjugateError(f"problem file {str(p)!r} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ConjugateError(f"problem file {str(p)!r} is not UTF-8 text") from None
    return Problem.from_dict(data, str(p))


def _table(data: dict, key: str, source: str, default: dict | None = None) -> dict:
    """``data[key]``, which must be a table; ``default`` (if given) when it is absent."""
    if key not in data and default is not None:
        return default
    if key not in data:
        raise ConjugateError(f"{source}: the table [{key}] is missing; a problem needs "
                             "[cutter], [motion.cutter] and/or [motion.blank], and [time]")
    value = data[key]
    if not isinstance(value, dict):
        raise ConjugateError(f"{source}: [{key}] must be a table, not {type(value).__name__}")
    return value


def _known(table: dict, valid: tuple[str, ...], where: str, what: str) -> None:
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise ConjugateError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; valid "
                             f"{what} are {', '.join(valid)}")


def _bool(value, where: str) -> bool:
    if not isinstance(value, bool):
        raise ConjugateError(f"{where} = {value!r} must be true or false")
    return value


def _key(table: dict, key: str, where: str):
    if key not in table:
        raise ConjugateError(f"{where}: the key {key!r} is missing")
    return table[key]


def _num(value, where: str) -> float:
    """A number written as one in the file (TOML int or float; text is an expression
    elsewhere, not here), finite — a 400-digit integer included."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConjugateError(f"{where} = {value!r:.60} must be a number")
    return validate.number(value, where, ConjugateError)


def _int(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConjugateError(f"{where} = {value!r} must be a whole number")
    return int(value)


def _blank(t, source: str) -> Mesh:
    """The ``[blank]`` table as a closed mesh (colours of the machined part)."""
    where = f"{source} [blank]"
    if not isinstance(t, dict):
        raise ConjugateError(f"{where} must be a table, not {type(t).__name__}")
    kind = str(t.get("type", ""))
    if kind not in BLANK_KEYS:
        raise ConjugateError(f"{where}: type = {kind!r}; valid: {', '.join(BLANK_KEYS)}")
    _known(t, BLANK_KEYS[kind], where, "keys")

    def triple(key, default=None):
        value = t.get(key, default)
        if value is None:
            raise ConjugateError(f"{where}: the key {key!r} is missing")
        if not isinstance(value, list) or len(value) != 3:
            raise ConjugateError(f"{where} {key} = {value!r} must be three numbers [x, y, z]")
        return [_num(x, f"{where} {key}") for x in value]

    if kind == "cuboid":
        return cuboid_blank(triple("min"), triple("max"))
    if kind == "cylinder":
        return cylinder_blank(_num(_key(t, "radius", where), f"{where} radius"),
                              _num(_key(t, "height", where), f"{where} height"),
                              triple("base", [0.0, 0.0, 0.0]), str(t.get("axis", "z")),
                              _int(t.get("segments", 128), f"{where} segments"))
    path = Path(source).parent / str(_key(t, "path", where))
    if not path.is_file():
        raise ConjugateError(f"{where}: path = {str(path)!r} does not exist; give a .stl, "
                             ".obj or .ply file relative to the problem file")
    try:
        mesh = load_mesh(path)
    except KinegraphError as exc:
        raise ConjugateError(f"{where}: {exc}") from None
    if not mesh.is_watertight:
        mesh = mesh.welded()
    if not mesh.is_watertight:
        raise ConjugateError(f"{where}: the mesh {str(path)!r} is not closed (watertight); a "
                             "blank must be a solid")
    return mesh if mesh.face_colors is not None else mesh.with_color(BLANK_COLOR)


def _cutter(t: dict, source: str):
    kind = str(t.get("type", "generic")).lower().replace("_", "-")
    where = f"{source} [cutter]"
    if kind not in CUTTER_TYPES:
        raise ConjugateError(f"{where}: type = {kind!r} is unknown; valid: {', '.join(CUTTER_TYPES)}")
    if kind == "surface":
        for k in ("x", "y", "z", "u", "v"):
            _key(t, k, f"{where} (type = 'surface')")
        solve_for = str(t.get("solve", "v"))
        if solve_for not in ("u", "v"):
            raise ConjugateError(f"{where}: solve = {solve_for!r}; valid: 'u' or 'v'")
        # Parsed here, so that an error names the file and the key.
        xyz = [parse_expression(_expr(t[k], f"{where} {k}"), f"{where} {k}", ("u", "v"))
               for k in ("x", "y", "z")]
        surface = Surface.from_expressions(
            *xyz, t["u"], t["v"],
            periodic_v=_bool(t.get("periodic_v", False), f"{where} periodic_v"),
            flip_normal=_bool(t.get("flip_normal", False), f"{where} flip_normal"),
            name=str(t.get("name", "surface")))
        return surface, solve_for
    num = {k: _num(t[k], f"{where} {k}") for k in ("d", "r", "e", "f", "alpha", "beta", "h", "h1")
           if k in t}
    name = str(t.get("name", kind))
    need = {"generic": ("d", "r"), "flat": ("d", "h"), "ball": ("d", "h"),
            "bull-nose": ("d", "r", "h"), "tapered": ("d", "r", "beta", "h"),
            "drill": ("d", "h")}[kind]
    for k in need:
        _key(num, k, f"{where} (type = {kind!r})")
    h1 = num.get("h1", 0.0)
    if kind == "generic":
        return GenericCutter.from_degrees(num["d"], num["r"], num.get("e"), num.get("f"),
                                          num.get("alpha", 0.0), num.get("beta", 0.0),
                                          num.get("h"), h1,
                                          _bool(t.get("fillet", True), f"{where} fillet"),
                                          name), "v"
    if kind == "flat":
        return GenericCutter.flat(num["d"], num["h"], h1, name), "v"
    if kind == "ball":
        return GenericCutter.ball(num["d"], num["h"], h1, name), "v"
    if kind == "bull-nose":
        return GenericCutter.bull_nose(num["d"], num["r"], num["h"], h1, name), "v"
    if kind == "tapered":
        return GenericCutter.tapered(num["d"], num["r"], math.radians(num["beta"]), num["h"],
                                     h1, name), "v"
    point = math.radians(_num(t.get("point_angle", 118.0), f"{where} point_angle"))
    return GenericCutter.drill(num["d"], num["h"], h1, point, name), "v"


def _motion(t: dict, source: str, t_range: tuple[float, float]) -> Motion:
    unknown = sorted(set(t) - {"cutter", "blank"})
    if unknown:
        raise ConjugateError(f"{source} [motion]: unknown table(s) {', '.join(unknown)}; valid: "
                             "[motion.cutter], [motion.blank]")
    if not t:
        raise ConjugateError(f"{source} [motion]: give [motion.cutter] and/or [motion.blank]")
    for frame in t:
        _table(t, frame, f"{source} [motion]")
    linear = any(isinstance(t.get(f), dict) and ("start" in t[f] or "end" in t[f])
                 for f in ("cutter", "blank"))
    if not linear:
        cutter = {k: _value(v, f"{source} [motion.cutter] {k}")
                  for k, v in t.get("cutter", {}).items()}
        blank = {k: _value(v, f"{source} [motion.blank] {k}")
                 for k, v in t.get("blank", {}).items()}
        if any(_is_curve(v) for v in (*cutter.values(), *blank.values())):
            return PiecewiseMotion.from_sources(cutter, blank, t_range)
        return Motion.of(cutter, blank)
    parts = {}
    for frame in ("cutter", "blank"):
        table = t.get(frame, {})
        extra = sorted(set(table) - {"start", "end"})
        if extra:
            raise ConjugateError(f"{source} [motion.{frame}]: with start/end values, the other "
                                 f"keys ({', '.join(extra)}) are not allowed; put each of "
                                 f"{', '.join(MOTION_PARAMETERS)} in [motion.{frame}.start] "
                                 f"and [motion.{frame}.end]")
        parts[frame] = tuple(_table(table, end, f"{source} [motion.{frame}]", {})
                             for end in ("start", "end"))
    (cs, ce), (bs, be) = parts["cutter"], parts["blank"]
    return Motion.linear(cs, ce, bs, be, *t_range)


def _is_curve(value) -> bool:
    """True for a kinegraph motion curve, given where a number or expression could be."""
    return isinstance(value, Curve)


def _value(value, where: str):
    """A number, an expression string, or a curve table: ``{ bspline = [...],
    degree = 3 }`` or ``{ bezier = [...] }`` (values of the parameter, its curve's
    domain stretched over the time range)."""
    if not isinstance(value, dict):
        return _motion_value(value, where)
    kinds = [k for k in ("bspline", "bezier") if k in value]
    extra = sorted(set(value) - {"bspline", "bezier", "degree"})
    if len(kinds) != 1 or extra:
        raise ConjugateError(f"{where}: a curve is written {{ bspline = [v0, v1, ...], degree = 3 }} "
                             f"or {{ bezier = [v0, v1, ...] }}; got keys {sorted(value)}")
    points = value[kinds[0]]
    if not isinstance(points, list) or len(points) < 2 or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in points):
        raise ConjugateError(f"{where}: {kinds[0]} needs a list of at least 2 numbers")
    try:
        if kinds[0] == "bezier":
            return Bezier([[float(x)] for x in points])
        return BSpline([[float(x)] for x in points], degree=int(value.get("degree", 3)))
    except MotionError as exc:
        raise ConjugateError(f"{where}: {exc.one_line()}") from None


def _expr(value, where: str = "motion value"):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ConjugateError(f"{where} = {value!r} must be a number or an expression string")
    return value


def _motion_value(value, where: str):
    """A number or expression string of t, read by the restricted grammar (nothing
    in the file is evaluated), with errors naming the file and the key."""
    expr = parse_expression(_expr(value, where), where, ("t",))
    check_differentiable(expr, where)
    return expr
