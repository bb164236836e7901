"""Parametric surfaces: PLaSM's MAP of a function over a grid domain.

``f(u, v)`` is evaluated once on whole arrays (the grid of every (u, v) pair), never
point by point. Closed directions and poles are found from the points themselves,
so a sphere or a torus written the obvious way comes out watertight.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.revolve import check_flag
from kinegraph.geometry.surface_grid import check_triangles, collapse_tolerance, grid_mesh, rows_coincide
from kinegraph.geometry.uv_grid import parameter_fractions, uv_grid_mesh


def _domain(values, what: str) -> np.ndarray:
    """A 1D parameter array from an array or a (start, stop, count) tuple."""
    if isinstance(values, tuple) and len(values) == 3:
        start, stop, count = values
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 2:
            raise GeometryError(f"parametric_surface: {what}={values!r}: count {count!r} "
                                "must be an integer ≥ 2")
        # one direction alone makes 2 (count − 1) triangles: checked before linspace
        check_triangles(2 * (int(count) - 1), f"parametric_surface: {what} count {int(count)}")
        arr = np.linspace(float(start), float(stop), int(count))
    else:
        try:
            arr = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise GeometryError(f"parametric_surface: {what}={values!r} is not a list of "
                                "numbers; give an array or a (start, stop, count) tuple") from None
        if arr.ndim != 1:
            raise GeometryError(f"parametric_surface: {what} has shape {arr.shape}; give a "
                                "1D array of parameter values or (start, stop, count)")
    if len(arr) < 2:
        raise GeometryError(f"parametric_surface: the {what} domain has {len(arr)} value(s); "
                            "it needs at least 2 (an empty domain has no surface)")
    if not np.all(np.isfinite(arr)):
        raise GeometryError(f"parametric_surface: the {what} domain holds non-finite values; "
                            "parameter values must be real numbers")
    return arr


def _evaluate(f, uu: np.ndarray, vv: np.ndarray) -> np.ndarray:
    shape = uu.shape
    try:
        out = f(uu, vv)
    except GeometryError:
        raise
    except Exception as exc:  # the user's function failed; report it at the boundary
        raise GeometryError(f"parametric_surface: f(u, v) failed on the {shape[0]}×{shape[1]} "
                            f"parameter grid: {type(exc).__name__}: {exc}") from None
    if isinstance(out, (tuple, list)):
        if len(out) != 3:
            raise GeometryError(f"parametric_surface: f(u, v) returned {len(out)} arrays; it "
                                "must return x, y, z (3 arrays) or one (..., 3) array")
        try:
            parts = [np.broadcast_to(np.asarray(c, dtype=np.float64), shape) for c in out]
        except ValueError:
            got = [np.shape(c) for c in out]
            raise GeometryError(f"parametric_surface: f(u, v) returned arrays of shapes {got}; "
                                f"each must have the parameter grid's shape {shape} (or be a "
                                "number)") from None
        points = np.stack(parts, axis=-1)
    else:
        arr = np.asarray(out, dtype=np.float64)
        if arr.shape == shape + (3,):
            points = arr
        elif arr.shape == (3,) + shape:
            points = np.moveaxis(arr, 0, -1)
        else:
            raise GeometryError(f"parametric_surface: f(u, v) returned shape {arr.shape}; "
                                f"expected x, y, z arrays of shape {shape} or one array of "
                                f"shape {shape + (3,)}")
    bad = ~np.isfinite(points).all(axis=-1)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise GeometryError(f"parametric_surface: f(u={uu[i, j]:g}, v={vv[i, j]:g}) gives "
                            f"{points[i, j].tolist()}; every point must be finite (no NaN "
                            "or infinity)")
    return np.ascontiguousarray(points)


def parametric_surface(f, u, v, name: str = "surface", uvs: bool = False) -> Mesh:
    """The surface ``f(u, v)`` sampled over the grid ``u`` × ``v``.

    Parameters
    ----------
    f:
        ``f(U, V)`` with U, V arrays of the same (nu, nv) shape, returning x, y, z
        arrays of that shape (numbers broadcast) or one (nu, nv, 3) array.
    u, v:
        1D arrays of parameter values, or ``(start, stop, count)`` tuples.

    A direction whose first and last grid lines coincide is closed (the seam shares
    vertices); a grid line collapsed to one point (a pole) becomes one vertex, its
    degenerate triangles dropped. Triangles wind as ∂f/∂u × ∂f/∂v, except that a
    closed surface is turned to face outward (positive volume).

    With ``uvs`` the mesh carries texture coordinates: the parameters mapped onto
    [0, 1] (u from the first to the last u value, v likewise). A closed direction
    then keeps both seam rows, at 0 and at 1 (not watertight by vertex indices; the
    same surface).
    """
    us, vs = _domain(u, "u"), _domain(v, "v")
    check_triangles(2 * (len(us) - 1) * (len(vs) - 1),
                    f"parametric_surface: {len(us)} × {len(vs)} parameter values")
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    points = full = _evaluate(f, uu, vv)
    tol = collapse_tolerance(points)
    closed_u = len(us) > 2 and rows_coincide(points[0], points[-1], tol)
    if closed_u:
        points = points[:-1]
    closed_v = len(vs) > 2 and rows_coincide(points[:, 0], points[:, -1], tol)
    if closed_v:
        points = points[:, :-1]
    mesh = grid_mesh(points, closed_u=closed_u, closed_v=closed_v, name=name, tol=tol)
    if len(mesh.triangles) == 0:
        raise GeometryError("parametric_surface: every grid cell collapsed to a point or a "
                            "line; f(u, v) must vary with both u and v")
    inward = mesh.is_watertight and mesh.volume < 0
    if check_flag(uvs, "uvs", "parametric_surface"):
        # the full grid, seam rows included: the same triangles, cut open at the seams
        return uv_grid_mesh(full, parameter_fractions(us), parameter_fractions(vs),
                            name=name, tol=tol, flip=inward)
    if inward:
        mesh = mesh.flipped()
    return mesh
