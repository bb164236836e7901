"""The standard library of PLaSM programs.

Three layers, looked up in this order (names are case-insensitive):

* the *core* of the language, which the vocabulary cannot replace: the type
  predicates used in typed formals (``IsReal``, ``IsSeqOf:IsInt`` …, with PLaSM's
  meaning: an integer is a real), ``#`` and ``##``, and the PLaSM++ adapters that
  let MOVE, ANIMATION and ``behaviour`` take functions defined in PLaSM, with the
  storyboard functions STORYBOARD, CAMERA, STATIC and BACKGROUND;
* every upper-case public name of :mod:`kinegraph.plasm` (and its lower-case
  PLaSM++ names such as ``behaviour``), read when a program starts, so names added
  to the vocabulary appear without a change here; names that reach files
  (TEXTURE, saving, loading) are left out — a program computes, it does not read
  or write;
* *fallbacks* for names the vocabulary may lack (comparisons GT, LT …, NOT, AND,
  OR): used only when :mod:`kinegraph.plasm` has no such name.
"""

from __future__ import annotations

import numbers
import operator as op
from functools import reduce

import numpy as np

import kinegraph.plasm as vocabulary
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm.fl import Fun
from kinegraph.scene import PerspectiveCamera
from kinegraph.scene.node import Node
from kinegraph.storyboard import Storyboard

# names that would reach the file system or the screen: not part of a sandboxed program
_DENIED = frozenset({"TEXTURE", "VIEW", "PLOT", "SHOW", "PRINT", "EVAL", "EXEC"})
_DENIED_PREFIXES = ("SAVE", "EXPORT", "IMPORT", "LOAD", "OPEN", "READ", "WRITE", "PRINT")
_DENIED_SUFFIXES = ("FILE", "_PATH", "URL")


def is_number(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def is_int(x) -> bool:
    if isinstance(x, bool):
        return False
    if isinstance(x, numbers.Integral):
        return True
    return isinstance(x, float) and x.is_integer()


def is_seq(x) -> bool:
    return isinstance(x, (list, tuple)) or (isinstance(x, np.ndarray) and x.ndim > 0)


def is_fun(x) -> bool:
    return callable(x) and not isinstance(x, type)


def _pred(fn, name):
    return Fun(lambda x: bool(fn(x)), name)


def _seq_of(pred):
    if not is_fun(pred):
        raise TypeError("IsSeqOf: the argument must be a predicate, e.g. IsSeqOf:IsReal")
    return Fun(lambda x: is_seq(x) and all(bool(pred(e)) for e in x), "IsSeqOf")


def _is_pol(x) -> bool:
    return isinstance(x, (vocabulary.Hpc, Mesh, Node))


def _comparison(name, relation):
    # pyplasm's convention: GT:a:b is b > a (``GT:0`` is the predicate "positive")
    return Fun(lambda a: Fun(lambda b: bool(relation(b, a)), f"{name}:{a!r}"), name)


def _logical(name, fold):
    return Fun(lambda seq: fold(bool(x) for x in seq), name)


class Static:
    """Background geometry of an ANIMATION (``STATIC:<COLOR:…, floor>``)."""

    def __init__(self, items):
        self.items = list(items) if is_seq(items) else [items]

    def __repr__(self):
        return f"STATIC ({len(self.items)} items)"


class Background:
    def __init__(self, colors):
        self.colors = colors

    def __repr__(self):
        return "BACKGROUND"


def _camera(spec):
    if not is_seq(spec) or len(spec) not in (2, 3):
        raise TypeError("CAMERA: give <position, target> or <position, target, fov> "
                        "(points <x, y, z>, fov in radians)")
    position, target = (tuple(float(c) for c in p) for p in spec[:2])
    if len(spec) == 3:
        return PerspectiveCamera(fov=float(spec[2]), position=position, target=target)
    return PerspectiveCamera(position=position, target=target)


def _storyboard(spec):
    """``STORYBOARD:<mode, <segment, …>>`` with segments ``<from, to, duration, 'name',
    'actor', <sub-timing values>>`` (name, actor and sub-timing optional; a sequence
    after the duration is the sub-timing)."""
    if not is_seq(spec) or len(spec) != 2 or not isinstance(spec[0], str) or not is_seq(spec[1]):
        raise TypeError("STORYBOARD: give <mode, <segments>>, e.g. STORYBOARD:<'average', "
                        "<<0, 1, 3, 'jump'>, …>>")
    board = Storyboard(spec[0])
    for k, seg in enumerate(spec[1], 1):
        if not is_seq(seg) or len(seg) < 3:
            raise TypeError(f"STORYBOARD: segment {k} is not <from, to, duration, …>")
        texts = [x for x in seg[3:] if isinstance(x, str)]
        seqs = [x for x in seg[3:] if is_seq(x)]
        board.segment(_event(seg[0]), _event(seg[1]), seg[2],
                      name=texts[0] if texts else None, actor=texts[1] if len(texts) > 1 else None,
                      subtiming=[float(v) for v in seqs[0]] if seqs else None)
    board.validate()
    return board


def _event(x):
    return int(x) if is_int(x) else x


def core(adapters) -> dict:
    """The core names; ``adapters`` are the evaluator's MOVE, ANIMATION, BEHAVIOUR."""
    names = {
        "ISREAL": _pred(is_number, "IsReal"),
        "ISNUM": _pred(is_number, "IsNum"),
        "ISINT": _pred(is_int, "IsInt"),
        "ISINTPOS": _pred(lambda x: is_int(x) and x > 0, "IsIntPos"),
        "ISNAT": _pred(lambda x: is_int(x) and x >= 0, "IsNat"),
        "ISSEQ": _pred(is_seq, "IsSeq"),
        "ISSEQOF": Fun(_seq_of, "IsSeqOf"),
        "ISFUN": _pred(is_fun, "IsFun"),
        "ISSTRING": _pred(lambda x: isinstance(x, str), "IsString"),
        "ISBOOL": _pred(lambda x: isinstance(x, (bool, np.bool_)), "IsBool"),
        "ISPOL": _pred(_is_pol, "IsPol"),
        "ISNULL": _pred(lambda x: is_seq(x) and len(x) == 0, "IsNull"),
        "TRUE": True,
        "FALSE": False,
        "STORYBOARD": Fun(_storyboard, "STORYBOARD"),
        "CAMERA": Fun(_camera, "CAMERA"),
        "STATIC": Fun(Static, "STATIC"),
        "BACKGROUND": Fun(Background, "BACKGROUND"),
    }
    names.update(adapters)
    return names


def fallbacks() -> dict:
    return {
        "GT": _comparison("GT", op.gt), "LT": _comparison("LT", op.lt),
        "GE": _comparison("GE", op.ge), "LE": _comparison("LE", op.le),
        "EQ": Fun(lambda seq: all(_equal(seq[0], x) for x in seq[1:]), "EQ"),
        "NOT": Fun(lambda x: not bool(x), "NOT"),
        "AND": _logical("AND", all), "OR": _logical("OR", any),
        "C": Fun(lambda f: Fun(lambda a: Fun(lambda b: f([a, b]), "C"), "C"), "C"),
        "SUM": Fun(lambda seq: reduce(lambda a, b: a + b, seq), "SUM"),
    }


class _Budget:
    """Comparisons left to one ``==`` (shared sequences can be huge to walk)."""

    def __init__(self, n: int):
        self.n = n


def _equal(a, b, budget: _Budget | None = None) -> bool:
    """Structural equality of PLaSM values; a TypeError past 10⁶ element comparisons."""
    budget = budget or _Budget(1_000_000)
    budget.n -= 1
    if budget.n < 0:
        raise TypeError("the values are too large to compare (more than 1,000,000 elements)")
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        try:
            return bool(np.array_equal(np.asarray(a), np.asarray(b)))
        except (TypeError, ValueError):
            return False
    if is_seq(a) and is_seq(b):
        return len(a) == len(b) and all(_equal(x, y, budget) for x, y in zip(a, b))
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def denied(name: str) -> bool:
    """True for a name that reads or writes files or shows windows."""
    return (name in _DENIED or name.startswith(_DENIED_PREFIXES)
            or name.endswith(_DENIED_SUFFIXES))


def vocabulary_names() -> dict:
    """kinegraph.plasm's PLaSM names, upper-cased, read now (so additions show up)."""
    out = {}
    for attr in dir(vocabulary):
        if attr.startswith("_"):
            continue
        value = getattr(vocabulary, attr)
        if isinstance(value, type) or type(value).__name__ == "module":
            continue
        if not (attr.isupper() or attr in ("behaviour", "keyframe_times")):
            continue
        key = attr.upper()
        if denied(key) or key == "DEF":
            continue
        out[key] = value
    return out


def standard_library(adapters) -> dict:
    names = fallbacks()
    names.update(vocabulary_names())
    names.update(core(adapters))
    return names
