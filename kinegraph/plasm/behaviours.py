"""Behaviours: sampled curves in the state space [0, 1] × CS (docs/algorithms.md#behaviours).

A :class:`Behaviour` holds rows ``[t, q1, …, qd]`` whose time ``t`` strictly
increases (anything else is rejected, naming the sample). ``Sampling(n)`` is
``[0, 1/n, …, 1]`` (n + 1 values, as the paper's ``(AA:LIST ~ AA:/ ~ DISTR):<0..n, n>``,
but plain numbers instead of one-element lists — BEZIER and the tools here take
either). :func:`behaviour` is the paper's ``behaviour:Constraints:CSpath:nSamples``.
Times are seconds, or fractions of a segment when a storyboard places them.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.curves import BEZIER


def Sampling(n: int) -> list[float]:
    """``[0, 1/n, 2/n, …, 1]``: n + 1 equally spaced parameters in [0, 1]."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise PlasmError(f"Sampling: {n!r} is not a whole number ≥ 1 of intervals")
    return [k / int(n) for k in range(int(n) + 1)]


class Behaviour:
    """A sampled behaviour: rows ``[t, q1, …, qd]`` with strictly increasing t.

    ``times`` (n,) and ``configurations`` (n, d) are read-only arrays; ``parameters``
    (n,) are the times rescaled to [0, 1] (what a storyboard segment stretches).
    """

    def __init__(self, samples, name: str = "behaviour"):
        self.name = name
        if callable(samples):
            raise PlasmError(f"Behaviour {name!r}: got a function; sample it first, e.g. "
                             "Behaviour.from_curve(curve, Sampling(18))")
        try:
            a = np.asarray([np.asarray(s, dtype=np.float64).reshape(-1) for s in samples])
        except (TypeError, ValueError):
            raise PlasmError(f"Behaviour {name!r}: the samples must be points [t, q1, …, qd] of "
                             "equal length") from None
        if a.ndim != 2 or a.shape[0] < 2 or a.shape[1] < 2:
            raise PlasmError(f"Behaviour {name!r}: got samples of shape {a.shape}; expected at "
                             "least 2 samples [t, q1, …] with a time and one DOF value")
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        if bad.size:
            raise PlasmError(f"Behaviour {name!r}: sample {int(bad[0])} {a[bad[0]].tolist()} has a "
                             "non-finite value")
        steps = np.diff(a[:, 0])
        wrong = np.flatnonzero(steps <= 0)
        if wrong.size:
            k = int(wrong[0]) + 1
            raise PlasmError(f"Behaviour {name!r}: the time of sample {k} ({a[k, 0]:g}) is not "
                             f"after the time of sample {k - 1} ({a[k - 1, 0]:g}); the time "
                             "component of a behaviour must strictly increase")
        a.setflags(write=False)
        self.samples = a

    @classmethod
    def from_curve(cls, curve, samples, name: str = "behaviour") -> Behaviour:
        """Sample a curve ``u ↦ [t, q1, …, qd]`` (e.g. a BEZIER over XCS points) at the
        parameters ``samples`` (a list such as ``Sampling(18)``, or a count n for
        ``Sampling(n)``)."""
        if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
            samples = Sampling(int(samples))
        return cls([_point(curve, u) for u in samples], name)

    def __repr__(self) -> str:
        return f"Behaviour({self.name!r}, {len(self)} samples, {self.dim} DOFs)"

    def __len__(self) -> int:
        return self.samples.shape[0]

    @property
    def times(self) -> np.ndarray:
        return self.samples[:, 0]

    @property
    def configurations(self) -> np.ndarray:
        return self.samples[:, 1:]

    @property
    def dim(self) -> int:
        """Number of DOFs d (the configuration space's dimension)."""
        return self.samples.shape[1] - 1

    @property
    def parameters(self) -> np.ndarray:
        t = self.times
        return (t - t[0]) / (t[-1] - t[0])


def _point(curve, u) -> np.ndarray:
    value = curve([u])
    try:
        return np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise PlasmError(f"the behaviour curve gave {value!r:.60} at u = {u}; it must return a "
                         "point [t, q1, …]") from None


def behaviour(constraints, cspath, samples) -> Behaviour:
    """The paper's ``behaviour:Constraints:CSpath:nSamples``: times from a real Bézier
    map of the ``constraints`` (two values for linear timing, more for sub-timing),
    configurations from ``cspath``, both at ``Sampling(n)`` (or the given parameters)."""
    try:
        values = [[float(c)] for c in constraints]
    except (TypeError, ValueError):
        raise PlasmError(f"behaviour: the time constraints {constraints!r:.60} must be numbers "
                         "(seconds)") from None
    if len(values) < 2:
        raise PlasmError("behaviour: give at least two time constraints (start and end, seconds)")
    time = BEZIER(values)
    if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
        samples = Sampling(int(samples))
    rows = [np.concatenate([np.asarray(time([u]), dtype=np.float64).reshape(-1)[:1],
                            _point(cspath, u)]) for u in samples]
    return Behaviour(rows)
