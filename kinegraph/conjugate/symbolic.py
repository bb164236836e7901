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
also derived and compiled for pointwise use, by
:mod:`kinegraph.conjugate.derivation`; this module holds the inputs: the parsed
expressions, the cutter :class:`Surface` and the two frames' :class:`Motion`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from kinegraph.errors import ConjugateError
from kinegraph.expressions import parse_expression as read_expression

# The only free symbols an expression may use. Real, so that SymPy simplifies
# conjugates and absolute values away.
u, v, t = sp.symbols("u v t", real=True)
SYMBOLS = {"u": u, "v": v, "t": t}

MOTION_PARAMETERS = ("a", "b", "c", "theta", "phi", "psi")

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
