"""Parametric models: a scene that is a function of named degrees of freedom.

This is PLaSM's ``DEF Arm (a1, a2, a3::IsReal) = …``: a generating function takes a
configuration (one value per DOF) and builds a Node tree. The model records which node
transforms and which node meshes change with which DOF (by building it at perturbed
configurations and comparing), so exporters can animate those transforms directly and
know which DOFs change geometry.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from kinegraph import validate
from kinegraph.errors import SceneError
from kinegraph.scene import revision
from kinegraph.scene.node import Node, Parametric, flatten


@dataclass(frozen=True)
class DOF:
    """One degree of freedom: its name, admissible range, default value and unit.

    The unit is a label for people and files ("rad", "m", "deg", "" for a pure
    number); kinegraph does not convert it.
    """

    name: str
    range: tuple = (-np.inf, np.inf)
    default: float = 0.0
    unit: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not isinstance(self.unit, str):
            bad = "name" if not isinstance(self.name, str) else "unit"
            raise SceneError(f"DOF {bad} {getattr(self, bad)!r} is not text; give a name such "
                             "as \"angle\" and a unit such as \"deg\" (or \"\")")
        try:
            if isinstance(self.range, (str, bytes)) or any(
                    isinstance(x, (bool, np.bool_)) for x in self.range):
                raise TypeError
            lo, hi = (float(x) for x in self.range)
        except (TypeError, ValueError, OverflowError):
            lo = hi = math.nan  # refused just below, with the rule
        if not lo <= hi:  # (nan is never ≤)
            raise SceneError(f"DOF {self.name!r} range {self.range!r}: expected (low, high), "
                             "two numbers with low ≤ high (-inf or inf: no bound)")
        object.__setattr__(self, "range", (lo, hi))
        d = validate.number(self.default, f"DOF {self.name!r} default", SceneError)
        if not lo <= d <= hi:
            raise SceneError(f"DOF {self.name!r} default {d} lies outside its range [{lo}, {hi}]")
        object.__setattr__(self, "default", d)

    def check(self, value, model: str) -> float:
        """``value`` as a float within this DOF's range (in its unit)."""
        lo, hi = self.range
        kind = f"value in {self.unit}" if self.unit else "value"
        return validate.number(value, f"model {model!r} DOF {self.name!r}", SceneError,
                               low=lo if np.isfinite(lo) else None,
                               high=hi if np.isfinite(hi) else None, kind=kind)


class Model(Parametric):
    """A parametric model: named DOFs plus a function that builds a Node tree.

    Parameters
    ----------
    name : label of the model (used to bind its DOFs by name; the Node tree it
        builds keeps the names the generating function gives).
    dofs : DOF objects, or names (unbounded, default 0); when omitted they are read
        from the generating function's parameters and their defaults.
    build : function taking one keyword argument per DOF and returning a Node.

    ``name`` and ``dofs`` can be set later; each change bumps the scene revision.
    """

    def __init__(self, name: str, build: Callable, dofs=None):
        self._name = name
        self._build = build
        if dofs is None:
            dofs = []
            for p in inspect.signature(build).parameters.values():
                default = 0.0 if p.default is inspect.Parameter.empty else p.default
                dofs.append(DOF(p.name, default=default))
        self._set_dofs(dofs)

    def __repr__(self) -> str:
        return f"Model({self.name!r}, dofs={[d.name for d in self.dofs]})"

    def _set_dofs(self, dofs):
        if isinstance(dofs, (str, bytes, DOF)) or not hasattr(dofs, "__iter__"):
            raise SceneError(f"model {self._name!r}: dofs = {dofs!r} is not a list; give a "
                             "list of DOFs or DOF names, e.g. [DOF('a', (0, 1)), 'b']")
        for d in dofs:
            if not isinstance(d, (DOF, str)):
                raise SceneError(f"model {self._name!r}: DOF {d!r} is neither a DOF nor a "
                                 "name; give DOF('a', (0, 1)) or 'a'")
        dofs = tuple(d if isinstance(d, DOF) else DOF(d) for d in dofs)
        by_name = {d.name: d for d in dofs}
        if len(by_name) != len(dofs):
            raise SceneError(f"model {self._name!r}: DOF names repeat: {[d.name for d in dofs]}")
        self._dofs, self._by_name = dofs, by_name
        self._dependencies = None

    # Like a Node's, every setter bumps the scene revision (kinegraph.scene.revision).
    @property
    def name(self) -> str:
        return self._name

    @name.setter
    def name(self, value: str):
        self._name = value
        revision.bump()

    @property
    def dofs(self) -> tuple:
        """The DOF objects, in order (assign a new sequence to change them)."""
        return self._dofs

    @dofs.setter
    def dofs(self, value):
        self._set_dofs(value)
        revision.bump()

    @property
    def dof_names(self) -> tuple[str, ...]:
        return tuple(d.name for d in self.dofs)

    def dof(self, name: str) -> DOF:
        try:
            return self._by_name[name]
        except KeyError:
            raise SceneError(f"model {self.name!r} has no DOF {name!r}; "
                             f"its DOFs are {', '.join(self.dof_names) or 'none'}") from None

    def configuration(self, *args, **values) -> dict[str, float]:
        """A full, checked configuration: positional values in DOF order, keywords by
        name, defaults for the rest."""
        if len(args) > len(self.dofs):
            raise SceneError(f"model {self.name!r} takes {len(self.dofs)} DOF values, got {len(args)}")
        config = {d.name: d.default for d in self.dofs}
        for d, v in zip(self.dofs, args):
            config[d.name] = v
        for key, v in values.items():
            self.dof(key)
            config[key] = v
        return {k: self._by_name[k].check(v, self.name) for k, v in config.items()}

    def build(self, *args, **values):
        """The Node tree for a configuration."""
        config = self.configuration(*args, **values)
        with revision.quiet():   # the nodes it builds are new: editing them changes no scene
            node = self._build(**config)
        if not isinstance(node, Node):
            raise SceneError(f"model {self.name!r}: its generating function returned a "
                             f"{type(node).__name__}; it must return a Node")
        return node

    __call__ = build

    def dependencies(self) -> dict[str, dict[str, list[str]]]:
        """For each DOF, the node paths whose local transform and whose mesh change
        with it: ``{dof: {"transform": [...], "geometry": [...]}}``."""
        if self._dependencies is None:
            base_config = self.configuration()
            base = flatten(self.build(**base_config))
            base_locals = base.local_matrices()
            deps = {}
            for d in self.dofs:
                lo, hi = d.range
                # an irrational fraction of the range, so that a periodic DOF (an angle
                # whose range spans whole turns) is never probed by a whole turn
                step = 0.25 if not np.isfinite(hi - lo) else (hi - lo) * 0.0618034
                probe = d.default + step if d.default + step <= hi else d.default - step
                other = flatten(self.build(**{**base_config, d.name: probe}))
                changed = {"transform": [], "geometry": []}
                if other.paths != base.paths:
                    changed["geometry"] = sorted(set(base.paths) ^ set(other.paths)) or list(base.paths)
                else:
                    locals_ = other.local_matrices()
                    for i, path in enumerate(base.paths):
                        if not np.allclose(locals_[i], base_locals[i]):
                            changed["transform"].append(path)
                        m0, m1 = base.nodes[i].mesh, other.nodes[i].mesh
                        if m0 is not m1 and not _same_mesh(m0, m1):
                            changed["geometry"].append(path)
                deps[d.name] = changed
            self._dependencies = deps
        return self._dependencies


def _same_mesh(a, b) -> bool:
    if a is None or b is None:
        return a is b
    return (a.vertices.shape == b.vertices.shape and a.triangles.shape == b.triangles.shape
            and np.array_equal(a.triangles, b.triangles) and np.allclose(a.vertices, b.vertices))
