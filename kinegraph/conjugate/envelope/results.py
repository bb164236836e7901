"""What the envelope solver returns: the mesh in the blank frame, the patch
solutions, their sheets, diagnostics and partial meshes for films.

Lengths in scene units, angles in radians, time in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinegraph.conjugate import meshing
from kinegraph.conjugate.envelope.assemble import assemble
from kinegraph.conjugate.envelope.patch import PatchSolution
from kinegraph.geometry.mesh import Mesh, merge


@dataclass
class Sheet:
    """One sheet of the generated surface: points (g, t, 3) on the blank frame
    (NaN where there is no contact), from patch ``patch`` with root ``label``."""

    patch: str
    label: str
    grid: np.ndarray
    times: np.ndarray
    roots: np.ndarray
    points: np.ndarray
    residual: np.ndarray
    sliding: np.ndarray
    singular: np.ndarray


@dataclass
class EnvelopeResult:
    """What :func:`solve_envelope` returns: the mesh in the blank frame, the patch
    solutions, timings (seconds) and the options used."""

    mesh: Mesh
    patches: list[PatchSolution]
    times: np.ndarray
    trim: bool
    connected: bool
    timings: dict = field(default_factory=dict)
    trim_samples: int = 16
    trim_ends: tuple = (True, True)
    cutter: object = None   # the cutter solved for (a tool solid for the cut's fallback)

    @property
    def sheets(self) -> list[Sheet]:
        out = []
        for p in self.patches:
            for k, lab in enumerate(p.labels):
                out.append(Sheet(p.name, lab, p.grid, p.times, p.roots[:, :, k],
                                 p.points[:, :, k], p.residual[:, :, k], p.sliding,
                                 p.singular[:, :, k]))
        return out

    @property
    def roots(self) -> dict[str, np.ndarray]:
        """Roots per (g, t) and label, by patch name."""
        return {p.name: p.roots for p in self.patches}

    @property
    def residuals(self) -> dict[str, np.ndarray]:
        return {p.name: p.residual for p in self.patches}

    @property
    def flags(self) -> dict[str, dict[str, np.ndarray]]:
        """Sliding (g, t) and singular (g, t, label) masks by patch name."""
        return {p.name: {"sliding": p.sliding, "singular": p.singular} for p in self.patches}

    def contact_points(self, include_extended: bool = False) -> np.ndarray:
        """(K, 3) every generated point (roots of con) in the blank frame."""
        pts = []
        for p in self.patches:
            m = np.isfinite(p.roots)
            if not include_extended:
                m &= ~p.extended
            pts.append(p.points[m])
        return np.concatenate(pts) if pts else np.zeros((0, 3))

    def partial_mesh(self, fraction: float) -> Mesh:
        """The surface generated from the start up to ``fraction`` (0..1) of the
        time range, with the trimming surfaces at the start and at that instant."""
        f = float(np.clip(fraction, 0.0, 1.0))
        last = int(round(f * (len(self.times) - 1)))
        return assemble(self.patches, last, self.trim, self.connected, self.trim_samples,
                        (self.trim_ends[0], True))

    def transform(self, time: float) -> np.ndarray:
        """M21 at ``time`` (seconds): the cutter's placement in the blank frame, 4×4."""
        return self.patches[0].derivation.transform(float(time))

    def diagnostics(self) -> dict:
        """Roots found, sliding and singular regions, residuals, mesh facts."""
        roots = sliding = singular = extended = no_contact = multiple = 0
        max_res = 0.0
        slide_regions, sing_regions = [], []
        for p in self.patches:
            m = np.isfinite(p.roots)
            roots += int((m & ~p.extended).sum())
            extended += int(p.extended.sum())
            sliding += int(p.sliding.sum())
            singular += int(p.singular.sum())
            no_contact += int(((p.count == 0) & ~p.sliding).sum())
            multiple += int((p.count > (2 if p.periodic else 1)).sum())
            if (m & ~p.extended).any():
                max_res = max(max_res, float(np.nanmax(p.residual[m & ~p.extended])))
            slide_regions += _regions(p, p.sliding)
            sing_regions += _regions(p, p.singular.any(axis=2))
        mesh = self.mesh
        edges = mesh.edges_unique_counts[1] if mesh.triangle_count else np.zeros(0)
        return {
            "patches": len(self.patches),
            "grid": [int(sum(len(p.grid) for p in self.patches)), int(len(self.times))],
            "roots_found": roots,
            "sliding_points": sliding,
            "sliding_filled": extended,
            "sliding_regions": slide_regions[:20],
            "singular_points": singular,
            "singular_regions": sing_regions[:20],
            "no_contact_points": no_contact,
            "fold_points": int(sum(0 if p.folds is None else len(p.folds["row"])
                                   for p in self.patches)),
            "multiple_root_points": multiple,
            "max_residual": max_res,
            "vertices": mesh.vertex_count,
            "triangles": mesh.triangle_count,
            "watertight": bool(mesh.is_watertight),
            # edges used by one triangle: the open rim of an untrimmed or partial cut,
            # holes at singular points, and fold curves where two roots merge
            "boundary_edges": int(np.sum(edges == 1)),
            "trimmed": self.trim,
            "timings": {k: round(v, 6) for k, v in self.timings.items()},
        }


def _regions(p: PatchSolution, mask: np.ndarray) -> list[dict]:
    if not mask.any():
        return []
    from scipy import ndimage  # scipy on first use: start-up speed

    lab, n = ndimage.label(mask)
    out = []
    for k, sl in enumerate(ndimage.find_objects(lab)[:20]):
        gs, ts = sl
        out.append({"patch": p.name, "u" if p.solve == "v" else "v":
                    [float(p.grid[gs.start]), float(p.grid[gs.stop - 1])],
                    "t": [float(p.times[ts.start]), float(p.times[ts.stop - 1])],
                    "points": int((lab[sl] == k + 1).sum())})
    return out


class CompositeEnvelopeResult(EnvelopeResult):
    """The solution of a piecewise motion: one :class:`EnvelopeResult` per smooth
    piece (``parts``), their meshes joined along the shared instants."""

    parts: list

    @classmethod
    def join(cls, parts: list[EnvelopeResult]) -> CompositeEnvelopeResult:
        mesh = _join_meshes([p.mesh for p in parts])
        timings = {}
        for p in parts:
            for k, v in p.timings.items():
                timings[k] = timings.get(k, 0.0) + v
        times = np.concatenate([parts[0].times] + [p.times[1:] for p in parts[1:]])
        out = cls(mesh, [pt for p in parts for pt in p.patches], times, parts[0].trim,
                  parts[0].connected, timings, parts[0].trim_samples, (True, True))
        out.parts = parts
        return out

    def partial_mesh(self, fraction: float) -> Mesh:
        t = self.times[0] + float(np.clip(fraction, 0.0, 1.0)) * (self.times[-1] - self.times[0])
        meshes = []
        for k, part in enumerate(self.parts):
            a, b = float(part.times[0]), float(part.times[-1])
            if t >= b and k < len(self.parts) - 1:
                meshes.append(part.mesh)
                continue
            meshes.append(part.partial_mesh((t - a) / (b - a)))
            break
        return _join_meshes(meshes)

    def transform(self, time: float) -> np.ndarray:
        for part in self.parts:
            if time <= part.times[-1]:
                return part.transform(time)
        return self.parts[-1].transform(time)


def _join_meshes(meshes: list[Mesh]) -> Mesh:
    """Meshes that meet along open rims, merged and welded there."""
    meshes = [m for m in meshes if m.triangle_count]
    if not meshes:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.int64), name="generated surface")
    if len(meshes) == 1:
        return meshes[0]
    joined = merge(meshes, name="generated surface")
    edges, counts = joined.edges_unique_counts
    rim = np.unique(edges[counts == 1])
    size = float(np.linalg.norm(joined.extents)) or 1.0
    mapping = meshing.weld_subset(np.asarray(joined.vertices), rim, 1e-8 * size)
    (pts, tris), keep = meshing.compact(np.asarray(joined.vertices), mapping[joined.triangles])
    colors = None if joined.face_colors is None else np.asarray(joined.face_colors)[keep]
    return Mesh(pts, tris, face_colors=colors, name="generated surface")

