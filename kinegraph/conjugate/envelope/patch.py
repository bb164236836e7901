"""The solution of the condition of contact on one cutter patch.

Lengths in scene units, angles in radians, time in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph.conjugate.derivation import Derivation
from kinegraph.conjugate.symbolic import Surface


@dataclass
class PatchSolution:
    """The solution on one cutter patch.

    Arrays are indexed (g, t, label): ``roots`` the solved parameter (NaN where
    no root), ``points`` (…, 3) in the blank frame, ``normals`` unit outward cutter
    normals there, ``residual`` |n2·v2| / (|n2||v2|); ``sliding`` (g, t) is true on
    parallel circles in sliding contact; ``extended`` marks roots filled in there;
    ``singular`` marks singular points; ``count`` (g, t) the roots found by the scan.
    """

    surface: Surface
    derivation: Derivation
    solve: str
    grid: np.ndarray
    times: np.ndarray
    labels: list[str]
    roots: np.ndarray
    count: np.ndarray
    sliding: np.ndarray
    extended: np.ndarray = None
    points: np.ndarray = None
    normals: np.ndarray = None
    residual: np.ndarray = None
    singular: np.ndarray = None
    iterations: int = 0
    folds: dict | None = None

    @property
    def name(self) -> str:
        return self.surface.name

    @property
    def periodic(self) -> bool:
        return self.solve == "v" and self.surface.periodic_v

    def label_index(self, label: str) -> int | None:
        return self.labels.index(label) if label in self.labels else None

    def uv(self, g, s):
        """(u, v) arrays from grid values and solved values."""
        return (g, s) if self.solve == "v" else (s, g)
