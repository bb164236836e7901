"""Parametric models for PLaSM++: the paper's ``DEF Arm (a1, a2, a3::IsReal) = …``.

:func:`DEF` turns a Python generating function of named degrees of freedom into a
:class:`PlasmModel` — a kinegraph :class:`~kinegraph.scene.Model`, so the renderer,
the exporters and ``Animation`` treat it like any other parametric model. Called
with one configuration list, as PLaSM does (``arm([a1, a2, a3])``), it builds the
structure for that configuration.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

import numpy as np

from kinegraph.errors import KinegraphError, PlasmError
from kinegraph.plasm.structure import leaf_node
from kinegraph.scene.model import DOF, Model
from kinegraph.scene.node import Node


class PlasmModel(Model):
    """A Model whose generating function may return any PLaSM value (a STRUCT Node,
    a complex, a mesh) and which can be called PLaSM-style with one configuration
    list: ``arm([10, 20, 30])`` (or ``arm(10, 20, 30)``, ``arm(a1=10, …)``)."""

    def __init__(self, name: str, build: Callable, dofs=None):
        self.function = build

        def generate(**config):
            value = build(**config)
            return leaf_node(value, 0, f"model {name!r}") if not _is_node(value) else value

        generate.__signature__ = inspect.signature(build)
        super().__init__(name, generate, dofs)

    def build(self, *args, **values):
        if len(args) == 1 and not values and isinstance(args[0], (list, tuple, np.ndarray)):
            args = tuple(np.asarray(args[0], dtype=np.float64).reshape(-1))
        try:
            return super().build(*args, **values)
        except PlasmError:
            raise
        except KinegraphError as exc:  # a configuration out of range, a wrong count
            raise PlasmError(str(exc)) from None

    __call__ = build


def _is_node(value) -> bool:
    return isinstance(value, Node)


def DEF(function=None, *, name: str | None = None, units: str = "", **ranges):
    """Make a :class:`PlasmModel` of a generating function of named DOFs.

    ``@DEF(a1=(-180, 180), a2=(-180, 180))`` over ``def arm(a1, a2): …`` gives each
    DOF a range (low, high) or ``(low, high, default)``; DOFs without a range are
    unbounded with the function's default (or 0). ``units`` labels all DOFs
    (e.g. ``"deg"``). Bare ``@DEF`` works too.
    """
    def make(fn):
        params = list(inspect.signature(fn).parameters.values())
        unknown = set(ranges) - {p.name for p in params}
        if unknown:
            raise PlasmError(f"DEF {fn.__name__}: ranges given for {sorted(unknown)}, which are not "
                             f"parameters of the function ({', '.join(p.name for p in params)})")
        dofs = []
        for p in params:
            default = 0.0 if p.default is inspect.Parameter.empty else float(p.default)
            spec = ranges.get(p.name)
            if spec is None:
                dofs.append(DOF(p.name, default=default, unit=units))
                continue
            if not isinstance(spec, (list, tuple)) or len(spec) not in (2, 3):
                raise PlasmError(f"DEF {fn.__name__}: the range of {p.name!r} is {spec!r}; give "
                                 "(low, high) or (low, high, default)")
            lo, hi = float(spec[0]), float(spec[1])
            d = float(spec[2]) if len(spec) == 3 else (default if lo <= default <= hi else
                                                        min(max(0.0, lo), hi))
            try:
                dofs.append(DOF(p.name, (lo, hi), d, units))
            except KinegraphError as exc:
                raise PlasmError(f"DEF {fn.__name__}: {exc}") from None
        return PlasmModel(name or fn.__name__, fn, dofs)

    if function is not None:
        return make(function)
    return make
