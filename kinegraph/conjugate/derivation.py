"""Deriving a conjugate-surface problem: the simplified symbolic results, compiled.

From a cutter :class:`~kinegraph.conjugate.symbolic.Surface` and the two frames'
:class:`~kinegraph.conjugate.symbolic.Motion`, :func:`derive` derives M21, the
relative velocity, the blank-frame normal and the condition of contact, split into a
time part W(t) = R21ᵀ · Ṁ21 and a surface part n1 ⊗ r1 so that the solver evaluates
con on a whole (u, v, t) grid as one matrix product.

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
from collections.abc import Callable
from pathlib import Path

import numpy as np
import sympy as sp

from kinegraph.conjugate.symbolic import SYMBOLS, Motion, Surface, t, u, v
from kinegraph.errors import ConjugateError, FormatError
from kinegraph.io.atomic import atomic_path
from kinegraph.srepr import read_srepr

_CACHE_VERSION = "kinegraph-conjugate-3"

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
