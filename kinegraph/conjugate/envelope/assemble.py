"""Meshing the envelope: sheets, fold closures, trimming surfaces and seams.

Each sheet (one root label of one patch) is a grid of vertices in the blank frame
over (g, t), split at singular points; two-sheet patches are closed along their
fold curves; the trimming surfaces at the first and last instant are added
(:mod:`~kinegraph.conjugate.envelope.trim`), non-tangent profile corners are
bridged by seams (:mod:`~kinegraph.conjugate.envelope.seams`), boundary vertices
are welded and triangles face out of the cut.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate import meshing
from kinegraph.conjugate.envelope.builder import MeshBuilder, PatchGroup, grid_ids, half_steps
from kinegraph.conjugate.envelope.patch import PatchSolution
from kinegraph.conjugate.envelope.seams import add_seams
from kinegraph.conjugate.envelope.trim import add_trim
from kinegraph.conjugate.folds import zip_folds
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.surface_grid import grid_triangles

ENVELOPE_COLOR = (0.86, 0.56, 0.26)
TRIM_COLOR = (0.55, 0.68, 0.86)


def assemble(patches: list[PatchSolution], last: int, trim: bool, connected: bool,
             trim_samples: int = 16, trim_ends=(True, True)) -> Mesh:
    """The mesh of the surface generated over time samples 0..``last``: sheets
    (closed along fold curves), trimming surfaces at sample 0 and at ``last``, seams
    at sharp profile corners; boundary vertices welded; triangles facing out of
    the cut."""
    bld = MeshBuilder()
    sheet_ids = []
    for p in patches:
        ids_p = []
        for k in range(len(p.labels)):
            pts = p.points[:, : last + 1, k]
            valid = np.isfinite(pts).all(axis=2) & ~p.singular[:, : last + 1, k]
            ids = grid_ids(bld, pts, p.normals[:, : last + 1, k], valid)
            bld.candidates += [ids[0], ids[-1], ids[:, 0], ids[:, -1]]
            ids_p.append(ids)
        sheet_ids.append(ids_p)

    two_sheet = [p.periodic and p.labels == ["+0", "-0"] for p in patches]
    if connected and all(two_sheet):
        groups = [list(range(len(patches)))]
    else:
        groups = [[i] for i in range(len(patches))]
    for members in groups:
        group = PatchGroup([patches[i] for i in members], last)
        usable = all(two_sheet[i] for i in members)
        fold_ids = None
        if usable and group.folds is not None:
            fold_ids = bld.add_points(group.folds["point"], group.folds["normal"])
            bld.candidates.append(fold_ids)
        comb = None
        if usable:
            comb = [np.concatenate([sheet_ids[i][k] for i in members]) for k in range(2)]
        for i in members:
            for ids in sheet_ids[i]:
                if last >= 1:
                    bld.add_tris(grid_triangles(ids, paired=False), 0)
        if comb is not None and fold_ids is not None and last >= 1:
            # the two sheets end on the fold curve, where they meet each other
            for k in range(2):
                bld.add_tris(zip_folds(comb[k], group.folds, fold_ids, last,
                                       group.pole_low, group.pole_high), 0)
            caps = _fold_birth_caps(group, comb, fold_ids, last)
            if len(caps):
                bld.add_tris(caps, 0, loose=True)
        if trim and comb is not None:
            for col, at_end, wanted in ((0, False, trim_ends[0]), (last, True, trim_ends[1])):
                if wanted:
                    add_trim(bld, group, comb, col, at_end, trim_samples, fold_ids)
    if connected:
        for p, q, ip, iq in zip(patches[:-1], patches[1:], sheet_ids[:-1], sheet_ids[1:]):
            add_seams(bld, p, q, ip, iq, last, half_steps(trim_samples))

    if not bld.tris:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.int64), name="generated surface")
    pts = np.concatenate(bld.points)
    nrm = np.concatenate(bld.normals)
    # A block (one sheet, trim or seam grid) winds consistently; flip those whose
    # winding disagrees with the known outward normals (a vote, robust to slivers).
    tris = np.concatenate([meshing.orient_by_normals(pts, t, nrm) if loose else
                           meshing.orient_block(pts, t, nrm)
                           for t, loose in zip(bld.tris, bld.blocks)])
    kinds = np.concatenate(bld.kinds)
    size = float(np.linalg.norm(np.ptp(pts, axis=0))) or 1.0
    cand = np.concatenate([np.ravel(c) for c in bld.candidates])
    mapping = meshing.weld_subset(pts, cand[cand >= 0], 1e-8 * size)
    tris = mapping[tris]
    (pts, tris, nrm), keep = meshing.compact(pts, tris, nrm)
    kinds = kinds[keep]
    colors = np.where(kinds[:, None] == 1, TRIM_COLOR, ENVELOPE_COLOR)
    return Mesh(pts, tris, face_colors=colors, name="generated surface")


def _fold_birth_caps(group: PatchGroup, comb, fold_ids, last: int) -> np.ndarray:
    """A fold curve that emerges from a sharp corner of the profile starts on the
    corner circle: close the first cell with the triangle (A, B, fold point)."""
    f = group.folds
    first_rows = set(int(o) for o in group.offsets[1:-1])
    last_rows = set(int(o) - 1 for o in group.offsets[1:-1])
    have = {(int(c), bool(tp)) for c, tp in zip(f["col"], f["top"])}
    caps = []
    for k in range(len(f["col"])):
        j, top, row = int(f["col"][k]), bool(f["top"][k]), int(f["row"][k])
        edge_row = row if top else row + 1
        if edge_row not in (first_rows if top else last_rows):
            continue
        for nb in (j - 1, j + 1):
            if 0 <= nb <= last and (nb, top) not in have:
                a, b = comb[0][edge_row, j], comb[1][edge_row, j]
                if a >= 0 and b >= 0:
                    caps.append((a, b, int(fold_ids[k])))
                break
    return np.array(caps, np.int64).reshape(-1, 3)
