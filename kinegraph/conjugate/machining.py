"""Material removal: the blank with the cut in it.

The envelope solver's trimmed mesh is the boundary of the volume the tool sweeps
(the sheets plus the trimming surfaces at the start and end of the motion). When it
is a closed solid, :func:`cut` subtracts it from the blank with manifold3d's
Boolean difference, which is exact about topology. When it is not (an untrimmed
result, three or more contact roots, a fold), the swept volume is approximated by the
union of tool poses sampled along the motion (at most ``max_poses``; for a convex tool
the hulls of consecutive poses), and a warning says so. Blanks: :func:`cuboid_blank`,
:func:`cylinder_blank`, or any closed mesh.
Lengths in scene units, in the blank frame.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.meshing import box
from kinegraph.errors import ConjugateError, GeometryError
from kinegraph.geometry.booleans import difference
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.primitives import cylinder

BLANK_COLOR = (0.62, 0.72, 0.86)   # the part's outer faces
CUT_COLOR = (0.9, 0.55, 0.2)       # faces made by the tool (the generated surface's colour)


@dataclass(frozen=True)
class MachinedPart:
    """What :func:`machine` returns: the part, how the swept volume was made
    (``"envelope"`` or ``"poses"``), the number of tool poses (0 for the envelope)
    and the volume removed (cubic scene units)."""

    mesh: Mesh
    method: str
    poses: int
    removed_volume: float


def cuboid_blank(lo, hi, name: str = "blank") -> Mesh:
    """An axis-aligned box from corner ``lo`` to corner ``hi`` (x, y, z)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if lo.shape != (3,) or hi.shape != (3,) or not np.all(np.isfinite(lo + hi)) \
            or not np.all(hi > lo):
        raise ConjugateError(f"cuboid blank: min = {lo.tolist()}, max = {hi.tolist()}; valid: "
                             "three finite numbers each, with max > min on every axis")
    return box(hi - lo, (lo + hi) / 2, name=name).with_color(BLANK_COLOR)


def cylinder_blank(radius: float, height: float, base=(0.0, 0.0, 0.0), axis: str = "z",
                   segments: int = 128, name: str = "blank") -> Mesh:
    """A closed cylinder of ``radius`` and ``height`` along ``axis`` (x, y or z) from
    ``base``."""
    if axis not in ("x", "y", "z"):
        raise ConjugateError(f"cylinder blank: axis = {axis!r}; valid: 'x', 'y' or 'z'")
    try:
        mesh = cylinder(radius, height, segments=segments, name=name)
    except GeometryError as exc:
        raise ConjugateError(f"cylinder blank: {exc}") from None
    turn = {"z": np.eye(3), "x": np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float),
            "y": np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float)}[axis]
    m = np.eye(4)
    m[:3, :3] = turn
    m[:3, 3] = np.asarray(base, float)
    return mesh.transformed(m).with_color(BLANK_COLOR)


def tool_mesh(result, tool: Mesh | None = None) -> Mesh:
    """The closed tool solid in its own frame: ``tool``, or the result's generic
    cutter revolved."""
    if tool is not None:
        return tool
    cutter = getattr(result, "cutter", None)
    if isinstance(cutter, GenericCutter):
        return cutter.to_mesh(48, 8)
    raise ConjugateError("the swept volume is not closed and the cutter is a general "
                         "surface, so no tool solid is known for the fallback; pass "
                         "tool= a closed mesh of the cutter, or use a generic cutter")


def swept_by_poses(result, tool: Mesh, fraction: float = 1.0, poses: int = 120) -> Mesh:
    """The volume ``tool`` (closed, in its own frame) sweeps when placed by M21(t) at
    ``poses`` equal steps of the time range up to ``fraction`` of it: see
    :func:`swept_by_matrices`."""
    if isinstance(poses, bool) or int(poses) < 2:
        raise ConjugateError(f"poses = {poses}; valid: a whole number ≥ 2")
    t0, t1 = float(result.times[0]), float(result.times[-1])
    times = np.linspace(t0, t0 + (t1 - t0) * float(np.clip(fraction, 0.0, 1.0)), int(poses))
    return swept_by_matrices(tool, [result.transform(float(t)) for t in times])


def is_convex(mesh: Mesh, rel: float = 1e-6) -> bool:
    """Whether a closed mesh fills its convex hull (volumes equal within ``rel``)."""
    import manifold3d  # imported on first use: start-up speed

    hull = manifold3d.Manifold.hull_points(np.asarray(mesh.vertices, np.float64))
    return abs(hull.volume() - abs(mesh.volume)) <= rel * max(hull.volume(), 1e-300)


def swept_by_matrices(tool: Mesh, matrices) -> Mesh:
    """The union of the tool placed by each 4×4 matrix in turn. A convex tool (every
    generic cutter with r ≥ 0 and a convex profile, a roller) is swept by the convex
    hulls of consecutive poses, which leave no scallops between them, only the chord
    error of the path; any other tool by the poses themselves."""
    import manifold3d  # imported on first use: start-up speed

    mats = [np.asarray(m, float) for m in matrices]
    verts = np.asarray(tool.vertices, np.float64)
    placed = [verts @ m[:3, :3].T + m[:3, 3] for m in mats]
    if len(placed) > 1 and is_convex(tool):
        solids = [manifold3d.Manifold.hull_points(np.concatenate([a, b]))
                  for a, b in zip(placed, placed[1:])]
    else:
        tris = np.asarray(tool.triangles, np.uint64)
        flip = tool.volume < 0
        solids = [manifold3d.Manifold(manifold3d.Mesh64(
            vert_properties=np.ascontiguousarray(p),
            tri_verts=np.ascontiguousarray(tris[:, ::-1] if flip else tris))) for p in placed]
    out = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add).to_mesh64()
    mesh = Mesh(np.asarray(out.vert_properties, np.float64)[:, :3],
                np.asarray(out.tri_verts, np.int64).reshape(-1, 3), name="swept by poses")
    return mesh.with_color(CUT_COLOR)


def machine(blank: Mesh, result, fraction: float = 1.0, tool: Mesh | None = None,
            max_poses: int = 120, method: str = "auto") -> MachinedPart:
    """``blank`` minus the volume the tool swept up to ``fraction`` (0..1) of the
    motion. ``method``: ``"auto"`` (the envelope solid when it is closed, else the
    tool poses, with a warning), ``"envelope"`` or ``"poses"``."""
    if not isinstance(blank, Mesh) or not blank.is_watertight:
        raise ConjugateError("cut: the blank must be a closed (watertight) Mesh; make it with "
                             "cuboid_blank, cylinder_blank or a closed mesh file")
    if method not in ("auto", "envelope", "poses"):
        raise ConjugateError(f"cut: method = {method!r}; valid: 'auto', 'envelope', 'poses'")
    if isinstance(max_poses, bool) or not isinstance(max_poses, int) or max_poses < 2:
        raise ConjugateError(f"cut: max_poses = {max_poses!r}; valid: a whole number ≥ 2")
    fraction = float(np.clip(fraction, 0.0, 1.0))
    blank = blank if blank.face_colors is not None else blank.with_color(BLANK_COLOR)
    if method != "poses":
        solid = result.mesh if fraction >= 1.0 else result.partial_mesh(fraction)
        why = None
        if solid.triangle_count == 0:
            why = "the tool generated no surface"
        elif not solid.is_watertight:
            why = "the envelope mesh is open (untrimmed, or a fold or singular points split it)"
        else:
            try:
                part = difference(blank, solid.with_color(CUT_COLOR), name="machined part")
                return MachinedPart(part, "envelope", 0, blank.volume - part.volume)
            except GeometryError as exc:
                why = str(exc)
    # part of the motion, part of the poses: the steps stay as fine as for the whole
    poses = max(2, math.ceil(int(max_poses) * max(fraction, 1e-9)))
    if method != "poses":
        if method == "envelope":
            raise ConjugateError(f"cut: the envelope solid cannot be subtracted: {why}")
        msg = (f"cut: {why}; the swept volume is approximated by the union of "
               f"{poses} tool poses instead")
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    swept = swept_by_poses(result, tool_mesh(result, tool).with_color(CUT_COLOR), fraction,
                           poses)
    part = difference(blank, swept, name="machined part")
    return MachinedPart(part, "poses", poses, blank.volume - part.volume)


def cut(blank: Mesh, result, fraction: float = 1.0, tool: Mesh | None = None,
        max_poses: int = 120) -> Mesh:
    """The machined part: ``blank`` minus the volume swept by the tool of ``result``
    (an :class:`~kinegraph.conjugate.envelope.EnvelopeResult`), through manifold3d's
    Boolean difference against the closed envelope solid; where that solid is not
    closed, against the union of at most ``max_poses`` tool poses (with a warning)."""
    return machine(blank, result, fraction, tool, max_poses).mesh
