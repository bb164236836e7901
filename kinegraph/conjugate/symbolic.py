"""The symbolic model of a conjugate-surface problem.

A cutter surface r1(u, v) (in the cutter frame S1) moves relative to a blank (frame
S2). Each frame i has six motion parameters, SymPy expressions of the time t:
translations a, b, c (scene units) and rotations theta, phi, psi (radians) about
x, y, z, composed as

    M_i(t) = Trans(a, b, c) · Rz(psi) · Ry(phi) · Rx(theta)        (frame i → S0)

and M21 = M2⁻¹ · M1 maps cutter coordinates into the blank frame. With the relative
velocity v2 = Ṁ21 · r1 and the normal n2 = R21 · n1, the condition of contact is
con = n2 · v2 = 0.

Because R21 is a rotation, con = n1 · (R21ᵀ Ṁ21) r1: a *time part*
W(t) = R21ᵀ · Ṁ21 (3×4, the relative twist seen from the cutter) contracted with a
*surface part* n1 ⊗ r1. Both parts are derived and simplified here, separately,
which keeps the simplification cheap and lets the solver evaluate con on a whole
(u, v, t) grid as one matrix product. The full expressions (r2, v2, n2, con) are
also derived and compiled for pointwise use.

Derivations are cached in memory and on disk (``$KINEGRAPH_CACHE_DIR`` or
``~/.cache/kinegraph/conjugate``) as ``srepr`` text, keyed by the problem: lambdified
functions cannot be pickled, but re-lambdifying simplified expressions is fast. The
text is read back by :func:`kinegraph.srepr.read_srepr`, which builds it from a
whitelist of SymPy classes and never evaluates it: a damaged or hostile cache file is
ignored and derived again.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from kinegraph.errors import ConjugateError, FormatError
from kinegraph.expressions import parse_expression as read_expression
from kinegraph.io.atomic import atomic_path
from kinegraph.srepr import read_srepr

# The only free symbols an expression may use. Real, so that SymPy simplifies
# conjugates and absolute values away.
u, v, t = sp.symbols("u v t", real=True)
SYMBOLS = {"u": u, "v": v, "t": t}

MOTION_PARAMETERS = ("a", "b", "c", "theta", "phi", "psi")
_CACHE_VERSION = "kinegraph-conjugate-3"

# Functions whose derivative does not exist everywhere: a motion built from them
# has no velocity at its kinks, so the condition of contact is undefined there.
_NON_DIFFERENTIABLE = (sp.Abs, sp.sign, sp.Piecewise, sp.floor, sp.ceiling, sp.frac,
                       sp.Heaviside, sp.DiracDelta, sp.Max, sp.Min, sp.Mod)


def parse_expression(value, what: str, allowed: tuple[str, ...] = ("u", "v", "t")) -> sp.Expr:
    """``value`` (a number, a string such as ``"20*t"`` or a SymPy expression) as a
    SymPy expression of the symbols ``allowed``. Strings are read by the restricted
    grammar of :mod:`kinegraph.expressions` (numbers, the allowed symbols, + - * / ^,
    sin, cos, sqrt, ... and pi, e), which never runs any of their text.

    Raises ConjugateError naming ``what`` and the unknown symbols when the
    expression uses any other name.
    """
    if isinstance(value, sp.Basic):
        expr = value
        # Foreign symbols that merely share a name (u, v, t without real=True) are
        # mapped onto ours so that the user may build expressions with sp.Symbol.
        expr = expr.subs({s: SYMBOLS[s.name] for s in expr.free_symbols
                          if s.name in SYMBOLS and s != SYMBOLS[s.name]})
    elif isinstance(value, bool):
        raise ConjugateError(f"{what}: {value!r} is not a number or an expression")
    elif isinstance(value, (int, float)):
        if not np.isfinite(value):
            raise ConjugateError(f"{what}: {value!r} is not a finite number")
        expr = sp.nsimplify(value) if float(value).is_integer() else sp.Float(value)
    elif isinstance(value, str):
        # The restricted grammar: a file's text is never evaluated.
        expr = read_expression(value, {n: SYMBOLS[n] for n in allowed if n in SYMBOLS},
                               what, ConjugateError)
    else:
        raise ConjugateError(f"{what}: {value!r} is a {type(value).__name__}; expected a "
                             "number, a string expression or a SymPy expression")
    if not isinstance(expr, sp.Expr):
        raise ConjugateError(f"{what}: {value!r} is not a scalar expression")
    unknown = sorted(s.name for s in expr.free_symbols if s.name not in allowed
                     or s != SYMBOLS.get(s.name))
    if unknown:
        raise ConjugateError(f"{what}: unknown symbol(s) {', '.join(unknown)} in {value!r}; "
                             f"the allowed symbols are {', '.join(allowed)}")
    undefined = sorted({type(f).__name__ for f in expr.atoms(sp.Function)
                        if isinstance(f, sp.core.function.AppliedUndef)})
    if undefined:
        raise ConjugateError(f"{what}: unknown function(s) {', '.join(undefined)} in "
                             f"{value!r}; use SymPy's functions (sin, cos, exp, sqrt, ...)")
    return expr


def check_differentiable(expr: sp.Expr, what: str) -> None:
    """Raise ConjugateError when ``expr`` uses a function with kinks in t."""
    bad = sorted({type(a).__name__ for a in expr.atoms(*_NON_DIFFERENTIABLE)
                  if t in a.free_symbols})
    if bad:
        raise ConjugateError(
            f"{what} = {expr} is not differentiable in t (it uses {', '.join(bad)}); the "
            "condition of contact needs the velocity at every instant: use a smooth "
            "expression, or split the time range at the kink and solve each piece")


# --------------------------------------------------------------------- surface
@dataclass(frozen=True)
class Surface:
    """A parametric cutter surface r1(u, v) = (x, y, z) in the cutter frame.

    ``u_range``, ``v_range`` bound the parameters; ``periodic_v`` says that v wraps
    around (a surface of revolution, v ∈ [0, 2π)). ``normal``, when given, is the
    outward normal as three expressions (for a revolved profile, the unit profile
    normal, which unlike ∂r/∂u × ∂r/∂v does not vanish on the axis); otherwise the
    normal is ∂r/∂u × ∂r/∂v, reversed when ``flip_normal``. Lengths in scene units.
    """

    x: sp.Expr
    y: sp.Expr
    z: sp.Expr
    u_range: tuple[float, float] = (0.0, 1.0)
    v_range: tuple[float, float] = (0.0, 1.0)
    periodic_v: bool = False
    normal: tuple[sp.Expr, sp.Expr, sp.Expr] | None = None
    flip_normal: bool = False
    name: str = "surface"

    @classmethod
    def from_expressions(cls, x, y, z, u_range=(0.0, 1.0), v_range=(0.0, 1.0),
                         periodic_v: bool = False, flip_normal: bool = False,
                         name: str = "surface") -> Surface:
        """A surface from three expressions of u and v (strings, numbers or SymPy),
        checked: only u and v may appear, and the surface must depend on both."""
        exprs = [parse_expression(e, f"surface {name!r} {axis}", ("u", "v"))
                 for e, axis in zip((x, y, z), "xyz")]
        surface = cls(*exprs, u_range=_range(u_range, "u", name),
                      v_range=_range(v_range, "v", name), periodic_v=periodic_v,
                      flip_normal=flip_normal, name=name)
        surface.validate()
        return surface

    @property
    def position(self) -> sp.Matrix:
        return sp.Matrix([self.x, self.y, self.z])

    def normal_vector(self) -> sp.Matrix:
        """The outward normal n1(u, v) (not necessarily of unit length)."""
        if self.normal is not None:
            return sp.Matrix(self.normal)
        r = self.position
        n = r.diff(u).cross(r.diff(v))
        return -n if self.flip_normal else n

    def validate(self) -> None:
        """Raise ConjugateError when the surface does not depend on both u and v
        (then it is a curve or a point, and has no normal)."""
        used = set().union(*(e.free_symbols for e in (self.x, self.y, self.z)))
        missing = [s.name for s in (u, v) if s not in used]
        if missing:
            raise ConjugateError(
                f"surface {self.name!r} ({self.x}, {self.y}, {self.z}) does not depend on "
                f"{' or '.join(missing)}; a surface needs both parameters u and v")
        n = self.normal_vector()
        if all(sp.simplify(c) == 0 for c in n):
            raise ConjugateError(
                f"surface {self.name!r} ({self.x}, {self.y}, {self.z}) has ∂r/∂u × ∂r/∂v ≡ 0: "
                "it is a curve, not a surface; make x, y, z depend independently on u and v")


def _range(value, name: str, surface: str) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in value)
    except (TypeError, ValueError):
        raise ConjugateError(f"surface {surface!r}: the {name} range {value!r} must be two "
                             "numbers [low, high]") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        raise ConjugateError(f"surface {surface!r}: the {name} range [{lo}, {hi}] must be "
                             "finite with low < high")
    return lo, hi


# ---------------------------------------------------------------------- motion
def rotation_x(angle):
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rotation_y(angle):
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotation_z(angle):
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@dataclass(frozen=True)
class FrameMotion:
    """Six parameters of one moving frame as SymPy expressions of t."""

    a: sp.Expr = sp.Integer(0)
    b: sp.Expr = sp.Integer(0)
    c: sp.Expr = sp.Integer(0)
    theta: sp.Expr = sp.Integer(0)
    phi: sp.Expr = sp.Integer(0)
    psi: sp.Expr = sp.Integer(0)

    @classmethod
    def from_mapping(cls, values: Mapping | None, frame: str) -> FrameMotion:
        values = dict(values or {})
        unknown = sorted(set(values) - set(MOTION_PARAMETERS))
        if unknown:
            raise ConjugateError(f"motion of the {frame}: unknown parameter(s) "
                                 f"{', '.join(map(str, unknown))}; valid: "
                                 f"{', '.join(MOTION_PARAMETERS)}")
        exprs = {}
        for name in MOTION_PARAMETERS:
            what = f"motion.{frame}.{name}"
            e = parse_expression(values.get(name, 0), what, ("t",))
            check_differentiable(e, what)
            exprs[name] = e
        return cls(**exprs)

    def values(self) -> tuple[sp.Expr, ...]:
        return tuple(getattr(self, n) for n in MOTION_PARAMETERS)

    def rotation(self) -> sp.Matrix:
        return rotation_z(self.psi) * rotation_y(self.phi) * rotation_x(self.theta)

    def translation(self) -> sp.Matrix:
        return sp.Matrix([self.a, self.b, self.c])


@dataclass(frozen=True)
class Motion:
    """The relative motion: the twelve parameters of the cutter and blank frames.

    Build it with ``Motion.of(cutter={"a": "20*t"}, blank={"psi": "t"})`` (any
    parameter left out is 0) or ``Motion.linear(...)`` from 24 start/end values.
    """

    cutter: FrameMotion = field(default_factory=FrameMotion)
    blank: FrameMotion = field(default_factory=FrameMotion)

    @classmethod
    def of(cls, cutter: Mapping | None = None, blank: Mapping | None = None) -> Motion:
        return cls(FrameMotion.from_mapping(cutter, "cutter"),
                   FrameMotion.from_mapping(blank, "blank"))

    @classmethod
    def linear(cls, cutter_start: Mapping | None = None, cutter_end: Mapping | None = None,
               blank_start: Mapping | None = None, blank_end: Mapping | None = None,
               start: float = 0.0, end: float = 1.0) -> Motion:
        """Linear in-betweening (docs/algorithms.md#motion-parameters): each of the twelve parameters goes
        linearly from its start value (at t = start) to its end value (at t = end).
        Values are numbers (lengths, radians); a missing one is 0."""
        if not end > start:
            raise ConjugateError(f"linear motion: end time {end} must be after start {start}")
        frames = {}
        for frame, s, e in (("cutter", cutter_start, cutter_end), ("blank", blank_start, blank_end)):
            s, e = dict(s or {}), dict(e or {})
            for key in set(s) | set(e):
                if key not in MOTION_PARAMETERS:
                    raise ConjugateError(f"motion.{frame}: unknown parameter {key!r}; valid: "
                                         f"{', '.join(MOTION_PARAMETERS)}")
            exprs = {}
            for name in MOTION_PARAMETERS:
                p0 = _number(s.get(name, 0.0), f"motion.{frame}.start.{name}")
                p1 = _number(e.get(name, 0.0), f"motion.{frame}.end.{name}")
                exprs[name] = (sp.Float(p0) + (sp.Float(p1) - sp.Float(p0))
                               * (t - sp.Float(start)) / sp.Float(end - start))
            frames[frame] = exprs
        return cls.of(frames["cutter"], frames["blank"])

    def matrices(self) -> tuple[sp.Matrix, sp.Matrix]:
        """(R21, d21): M21 = M2⁻¹ · M1 as rotation and translation."""
        r1, r2 = self.cutter.rotation(), self.blank.rotation()
        d1, d2 = self.cutter.translation(), self.blank.translation()
        r2t = r2.T
        return r2t * r1, r2t * (d1 - d2)

    def describe(self) -> dict[str, dict[str, str]]:
        return {f: {n: str(getattr(getattr(self, f), n)) for n in MOTION_PARAMETERS}
                for f in ("cutter", "blank")}


def _number(value, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConjugateError(f"{what}: {value!r} is not a number") from None
    if not np.isfinite(x):
        raise ConjugateError(f"{what}: {value!r} is not a finite number")
    return x


# ------------------------------------------------------------------ derivation
def _simplify(expr: sp.Expr) -> sp.Expr:
    """Simplify, but never spend long on a large expression: small entries get the
    full simplify, medium ones trigsimp (what rotation products need), and large
    ones (many moving parameters at once) are left to lambdify's common
    subexpression elimination, which costs nothing at derivation time."""
    expr = sp.sympify(expr)
    if expr.is_number:
        return expr
    ops = sp.count_ops(expr)
    if ops <= 30:
        return sp.simplify(expr)
    if ops <= 120:
        return sp.trigsimp(expr)
    return expr


def _matrix_exprs(m: sp.Matrix) -> list[sp.Expr]:
    return [m[i, j] for i in range(m.rows) for j in range(m.cols)]


class _Compiled:
    """A list of expressions compiled to one numpy function whose outputs are
    broadcast to the common shape of the inputs (constants become arrays)."""

    def __init__(self, exprs: list[sp.Expr], args: tuple):
        self.exprs = exprs
        self._fn = sp.lambdify(args, exprs, modules="numpy", cse=True)

    def __call__(self, *values) -> np.ndarray:
        arrays = [np.asarray(x, dtype=np.float64) for x in values]
        shape = np.broadcast_shapes(*(a.shape for a in arrays)) if arrays else ()
        out = self._fn(*arrays)
        return np.stack([np.broadcast_to(np.asarray(o, dtype=np.float64), shape) for o in out])


class Derivation:
    """The simplified symbolic results of one problem, compiled to numpy.

    Expressions (SymPy, in ``self.exprs``): ``R21``/``d21`` (rotation, translation of
    M21), ``W``/``Wdot`` (R21ᵀ·Ṁ21 and its time derivative, 3×4 row-major), surface
    parts ``r1``, ``n1``, ``r1_u``, ``r1_v``, ``n1_u``, ``n1_v``, and the full ``r2``,
    ``v2``, ``n2``, ``con``.

    Numeric functions (numpy arrays, broadcast over their arguments):
    ``con(u, v, t)``, ``r2(u, v, t)`` (3, ...), ``v2``, ``n2``; time parts
    ``transform(t)`` (..., 4, 4) M21, ``twist(t)`` (..., 3, 4) W, ``twist_rate(t)``;
    surface parts ``surface(u, v)`` → dict of (3, ...) arrays.
    """

    TIME_KEYS = ("R21", "d21", "W", "Wdot")
    SURFACE_KEYS = ("r1", "n1", "r1_u", "r1_v", "n1_u", "n1_v")
    FULL_KEYS = ("r2", "v2", "n2", "con")

    def __init__(self, exprs: dict[str, list[sp.Expr]], key: str, seconds: float = 0.0,
                 from_cache: str = "no"):
        self.exprs = exprs
        self.key = key
        self.seconds = seconds          # time spent deriving (0 when cached)
        self.from_cache = from_cache    # "no", "memory" or "disk"
        self._fns: dict[str, _Compiled] = {}

    def _fn(self, name: str) -> _Compiled:
        fn = self._fns.get(name)
        if fn is None:
            args = (t,) if name in self.TIME_KEYS else (u, v) if name in self.SURFACE_KEYS \
                else (u, v, t)
            fn = self._fns[name] = _Compiled(self.exprs[name], args)
        return fn

    # full expressions, pointwise or on arrays
    def con(self, uu, vv, tt) -> np.ndarray:
        """Condition of contact n2·v2 (units: length² / time for a unit-free normal)."""
        return self._fn("con")(uu, vv, tt)[0]

    def r2(self, uu, vv, tt) -> np.ndarray:
        """Cutter point in the blank frame, shape (3, ...)."""
        return self._fn("r2")(uu, vv, tt)

    def v2(self, uu, vv, tt) -> np.ndarray:
        """Relative velocity of the cutter point in the blank frame, (3, ...)."""
        return self._fn("v2")(uu, vv, tt)

    def n2(self, uu, vv, tt) -> np.ndarray:
        """Cutter normal in the blank frame, (3, ...)."""
        return self._fn("n2")(uu, vv, tt)

    def scalar_con(self) -> Callable[[float, float, float], float]:
        """con as a plain Python function of three floats (for scalar root finders)."""
        return sp.lambdify((u, v, t), self.exprs["con"][0], modules="math", cse=True)

    # factored parts
    def transform(self, tt) -> np.ndarray:
        """M21(t), shape (..., 4, 4)."""
        tt = np.asarray(tt, dtype=np.float64)
        rot = self._fn("R21")(tt)        # (9, ...)
        d = self._fn("d21")(tt)          # (3, ...)
        m = np.zeros(tt.shape + (4, 4))
        m[..., :3, :3] = np.moveaxis(rot, 0, -1).reshape(tt.shape + (3, 3))
        m[..., :3, 3] = np.moveaxis(d, 0, -1)
        m[..., 3, 3] = 1.0
        return m

    def twist(self, tt) -> np.ndarray:
        """W(t) = R21ᵀ·Ṁ21, shape (..., 3, 4): v2 expressed in the cutter frame is
        W · (x, y, z, 1)."""
        tt = np.asarray(tt, dtype=np.float64)
        return np.moveaxis(self._fn("W")(tt), 0, -1).reshape(tt.shape + (3, 4))

    def twist_rate(self, tt) -> np.ndarray:
        """dW/dt, shape (..., 3, 4)."""
        tt = np.asarray(tt, dtype=np.float64)
        return np.moveaxis(self._fn("Wdot")(tt), 0, -1).reshape(tt.shape + (3, 4))

    def surface(self, uu, vv, parts=SURFACE_KEYS) -> dict[str, np.ndarray]:
        """Surface parts at (u, v): each a (3, ...) array."""
        return {name: self._fn(name)(uu, vv) for name in parts}

    def to_json(self) -> dict:
        return {"version": _CACHE_VERSION, "key": self.key,
                "exprs": {k: [sp.srepr(e) for e in vals] for k, vals in self.exprs.items()}}

    @classmethod
    def from_json(cls, data, from_cache: str) -> Derivation:
        """The derivation stored by :meth:`to_json`. Raises ConjugateError when the
        data is not one: each expression is read back by :func:`read_srepr`, which
        builds it from a whitelist of SymPy classes and never evaluates the text."""
        keys = (*cls.TIME_KEYS, *cls.SURFACE_KEYS, *cls.FULL_KEYS)
        if not (isinstance(data, dict) and data.get("version") == _CACHE_VERSION
                and isinstance(data.get("key"), str) and isinstance(data.get("exprs"), dict)
                and set(data["exprs"]) == set(keys)
                and all(isinstance(v, list) for v in data["exprs"].values())):
            raise ConjugateError("cached derivation: not a derivation of this version")
        # srepr keeps the assumptions, so u, v, t come back as our real symbols.
        exprs = {k: [read_srepr(s, SYMBOLS, f"cached derivation {k}", ConjugateError)
                     for s in vals] for k, vals in data["exprs"].items()}
        return cls(exprs, data["key"], 0.0, from_cache)


_MEMORY: dict[str, Derivation] = {}
MEMORY_LIMIT = 64   # derivations kept in memory: a long-running server meets many problems


def _remember(cache: dict, key, value):
    """``cache[key] = value``, forgetting the oldest entry past MEMORY_LIMIT."""
    cache[key] = value
    while len(cache) > MEMORY_LIMIT:
        cache.pop(next(iter(cache)))
    return value
_MAX_CACHE_BYTES = 64 * 2**20   # a larger file is not ours


def cache_dir() -> Path:
    """Where derivations are stored on disk."""
    root = os.environ.get("KINEGRAPH_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "kinegraph"
    return base / "conjugate"


def problem_key(surface: Surface, motion: Motion) -> str:
    """A hash of the problem's srepr: equal problems share one derivation."""
    parts = [_CACHE_VERSION, sp.srepr(surface.position), sp.srepr(surface.normal_vector()),
             *(sp.srepr(e) for e in motion.cutter.values()),
             *(sp.srepr(e) for e in motion.blank.values())]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:32]


def derive(surface: Surface, motion: Motion, use_disk: bool = True) -> Derivation:
    """Derive (or fetch from the cache) the contact problem of a surface and a motion."""
    key = problem_key(surface, motion)
    hit = _MEMORY.get(key)
    if hit is not None:
        return hit
    path = cache_dir() / f"{key}.json"
    if use_disk and path.is_file():
        try:
            if path.stat().st_size <= _MAX_CACHE_BYTES:
                d = Derivation.from_json(json.loads(path.read_text(encoding="utf-8")), "disk")
                if d.key == key:
                    _remember(_MEMORY, key, d)
                    return d
        # A damaged, foreign or hostile cache file (bad bytes, bad JSON, a name outside
        # the whitelist): derive again, and overwrite it below.
        except (OSError, ValueError, ConjugateError):
            pass
    start = time.perf_counter()
    exprs = _derive_exprs(surface, motion)
    d = Derivation(exprs, key, time.perf_counter() - start, "no")
    _remember(_MEMORY, key, d)
    if use_disk:
        try:
            # atomic, with a temporary of its own: concurrent runs and threads never
            # read half a file
            with atomic_path(path) as tmp:
                tmp.write_text(json.dumps(d.to_json()))
        except (OSError, FormatError):
            pass  # a read-only home directory only costs the next run a derivation
    return d


_TIME_PARTS: dict[str, tuple] = {}


def _time_parts(motion: Motion):
    """R21, d21, W, Ẇ of a motion, simplified; shared by every patch of a cutter."""
    key = "\n".join(sp.srepr(e) for e in (*motion.cutter.values(), *motion.blank.values()))
    hit = _TIME_PARTS.get(key)
    if hit is not None:
        return hit
    rot, d = motion.matrices()
    rot = rot.applyfunc(_simplify)
    d = d.applyfunc(_simplify)
    # W = R21ᵀ·Ṁ21 = [R21ᵀ Ṙ21 | R21ᵀ ḋ21]: angular velocity (skew) and linear
    # velocity of the cutter relative to the blank, both seen from the cutter.
    rot_t = rot.T
    w_rot = (rot_t * rot.diff(t)).applyfunc(_simplify)
    w_lin = (rot_t * d.diff(t)).applyfunc(_simplify)
    w = w_rot.row_join(w_lin)
    wdot = w.diff(t).applyfunc(_simplify)
    _remember(_TIME_PARTS, key, (rot, d, w, wdot))
    return rot, d, w, wdot


def _derive_exprs(surface: Surface, motion: Motion) -> dict[str, list[sp.Expr]]:
    rot, d, w, wdot = _time_parts(motion)
    r1 = surface.position
    n1 = surface.normal_vector().applyfunc(_simplify)
    r1h = r1.col_join(sp.Matrix([1]))
    r2 = rot * r1 + d
    v2 = rot.diff(t) * r1 + d.diff(t)
    n2 = rot * n1
    con = (n1.T * (w * r1h))[0, 0]
    return {
        "R21": _matrix_exprs(rot), "d21": list(d), "W": _matrix_exprs(w),
        "Wdot": _matrix_exprs(wdot),
        "r1": list(r1), "n1": list(n1),
        "r1_u": list(r1.diff(u)), "r1_v": list(r1.diff(v)),
        "n1_u": list(n1.diff(u)), "n1_v": list(n1.diff(v)),
        "r2": list(r2), "v2": list(v2), "n2": list(n2), "con": [con],
    }
