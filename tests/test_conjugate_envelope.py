"""The envelope solver: closed forms, residuals, sliding contact, swept volume."""

import math

import numpy as np
import pytest

from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.conjugate.symbolic import Motion
from kinegraph.errors import ConjugateError

BULL = GenericCutter.bull_nose(10, 2, h=8, h1=2)
ALONG_X = Motion.of(cutter={"a": "20*t"})
ARC_PATH = Motion.of(cutter={"a": "12 + 3*t"}, blank={"psi": "0.8*t"})


def _profile_distance(cutter, rho, z):
    """Distance of (ρ, z) points from the cutter's profile (analytic segments)."""
    best = np.full(rho.shape, np.inf)
    for s in cutter.segments:
        if s.kind == "corner":
            d = np.abs(np.hypot(rho - cutter.e, z - cutter.f) - cutter.r)
            ang = np.arctan2(z - cutter.f, rho - cutter.e)
            a0 = math.atan2(s.start[1] - cutter.f, s.start[0] - cutter.e)
            a1 = math.atan2(s.end[1] - cutter.f, s.end[0] - cutter.e)
            d = np.where((ang >= a0 - 1e-9) & (ang <= a1 + 1e-9), d, np.inf)
        else:
            p0, p1 = np.array(s.start), np.array(s.end)
            w = p1 - p0
            q = np.stack([rho, z], -1) - p0
            lam = np.clip(q @ w / (w @ w), 0, 1)
            d = np.linalg.norm(q - lam[:, None] * w, axis=1)
        best = np.minimum(best, d)
    return best


def _check_points_on_cutter(result, cutter):
    for p in result.patches:
        m = np.isfinite(p.roots)
        gi, ti, li = np.nonzero(m)
        inv = np.linalg.inv(p.derivation.transform(p.times[ti]))
        pts = np.einsum("nij,nj->ni", inv[:, :3, :3], p.points[m]) + inv[:, :3, 3]
        dist = _profile_distance(cutter, np.hypot(pts[:, 0], pts[:, 1]), pts[:, 2])
        assert np.all(dist < 1e-9 * cutter.d), p.name
        real = m & ~p.extended
        assert np.all(p.residual[real] < 1e-9), p.name


def test_bull_nose_groove_is_the_extruded_profile():
    res = solve_envelope(BULL, ALONG_X, grid=(96, 24), trim=False)
    pts = res.contact_points()
    y, z = np.abs(pts[:, 1]), pts[:, 2]
    below = z < 2 - 1e-12
    expect = np.where(y <= 3, 0.0, 2 - np.sqrt(np.maximum(4 - (y - 3) ** 2, 0)))
    assert np.abs(z[below] - expect[below]).max() < 1e-6 * 10
    assert np.abs(y[(z > 2) & (z < 8)] - 5).max() < 1e-6 * 10      # the wall
    d = res.diagnostics()
    assert d["sliding_points"] > 0 and d["singular_points"] == 0    # the flat bottom slides
    _check_points_on_cutter(res, BULL)


def test_ball_groove():
    ball = GenericCutter.ball(10, 6)
    res = solve_envelope(ball, ALONG_X, grid=(64, 16), kinds=("corner",), trim=False)
    pts = res.contact_points()
    assert len(pts) > 500
    assert np.abs(pts[:, 2] - (5 - np.sqrt(25 - pts[:, 1] ** 2))).max() < 1e-6 * 10


def test_closed_cut_is_watertight_and_matches_the_swept_volume_exactly():
    res = solve_envelope(BULL, ALONG_X, grid=(200, 6), trim_samples=64)
    mesh = res.mesh
    assert mesh.is_watertight and mesh.volume > 0
    assert np.all(mesh.face_areas > 0)
    tool = BULL.to_mesh(segments=512, per_arc=128)
    # groove cross-section (twice the profile's area) times 20, plus the tool
    rho_z = BULL.profile(128)
    area = 2 * abs(np.sum(rho_z[:-1, 0] * rho_z[1:, 1] - rho_z[1:, 0] * rho_z[:-1, 1]) / 2)
    assert mesh.volume == pytest.approx(tool.volume + 20 * area, rel=2e-3)


def test_generated_points_lie_on_the_cutter_with_tiny_residual_under_rotation():
    motion = Motion.of(cutter={"a": "15*t", "b": "3*sin(2*t)", "phi": "0.3*t", "c": "2*t"},
                       blank={"psi": "0.4*t", "theta": "0.1*t"})
    cutter = GenericCutter.from_degrees(10, 1.5, alpha=5, beta=6, h=9, h1=1)
    res = solve_envelope(cutter, motion, grid=(64, 24), trim=False)
    assert res.diagnostics()["roots_found"] > 1000
    _check_points_on_cutter(res, cutter)
    assert np.isfinite(res.mesh.vertices).all() and np.all(res.mesh.face_areas > 0)


@pytest.mark.parametrize("cutter,motion,kind", [
    (GenericCutter.flat(10, 5), Motion.of(cutter={"a": "10*t", "b": "4*t"}), "bottom"),
    (GenericCutter.flat(10, 5), Motion.of(cutter={"c": "10*t"}), "side"),
    (GenericCutter.bull_nose(10, 2, 5), Motion.of(cutter={"psi": "3*t"}), None),
])
def test_degenerate_motions_are_sliding_not_failures(cutter, motion, kind):
    res = solve_envelope(cutter, motion, grid=(32, 8))
    for p in res.patches:
        seg = p.name.split(".")[-1]
        if kind is None or seg == kind:
            assert p.sliding.all(), p.name
    d = res.diagnostics()
    assert d["sliding_points"] > 0 and d["sliding_regions"]


def test_spin_about_own_axis_generates_nothing_but_reports_sliding():
    res = solve_envelope(GenericCutter.ball(8, 6), Motion.of(cutter={"psi": "t"}), grid=(16, 8))
    d = res.diagnostics()
    assert d["roots_found"] == 0
    assert d["sliding_points"] == sum(p.sliding.size for p in res.patches)
    assert res.mesh.triangle_count == 0


def test_singular_points_are_flagged_and_not_meshed_through():
    # A flat follower on a disc cam whose lift is too steep for its base radius:
    # p + p'' = 15 + 30 cos 2t < 0 near t = π/2: the profile has cusps (undercut).
    from kinegraph.conjugate.cams import LiftLaw, disc_cam

    res = disc_cam(LiftLaw.smooth("10*(1 - cos(2*t))"), base_radius=5, grid=(3, 181))
    d = res.diagnostics()
    assert d["singular_points"] > 0
    env = res.results[0]
    assert env.diagnostics()["singular_regions"]


def test_bad_grids_are_rejected():
    with pytest.raises(ConjugateError, match="empty or too small"):
        solve_envelope(BULL, ALONG_X, grid=(0, 10))
    with pytest.raises(ConjugateError, match="start < end"):
        solve_envelope(BULL, ALONG_X, grid=(8, 8), t_range=(1, 0))
    with pytest.raises(ConjugateError, match="solved for v"):
        solve_envelope(BULL, ALONG_X, grid=(8, 8), solve="u")


def test_partial_mesh_grows_with_time():
    res = solve_envelope(BULL, ALONG_X, grid=(48, 20))
    areas = [res.partial_mesh(f).area for f in (0.0, 0.25, 0.5, 1.0)]
    assert areas == sorted(areas) and areas[0] > 0
    assert res.partial_mesh(1.0).triangle_count == res.mesh.triangle_count
    assert res.partial_mesh(0.5).is_watertight


def _point_triangle_distance(points, tri_pts):
    """Exact distance from each point (K, 3) to the nearest of its candidate
    triangles (K, C, 3, 3): the plane when the projection falls inside, else the
    nearest edge."""
    p = points[:, None, :]
    a, b, c = tri_pts[..., 0, :], tri_pts[..., 1, :], tri_pts[..., 2, :]
    n = np.cross(b - a, c - a)
    nn = np.linalg.norm(n, axis=-1, keepdims=True)
    n = n / np.where(nn > 0, nn, 1)
    h = np.einsum("kci,kci->kc", p - a, n)
    q = p - h[..., None] * n
    inside = np.ones(h.shape, bool)
    for u, w in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("kci,kci->kc", np.cross(w - u, q - u), n) >= 0
    best = np.where(inside, np.abs(h), np.inf)
    for u, w in ((a, b), (b, c), (c, a)):
        e = w - u
        lam = np.clip(np.einsum("kci,kci->kc", p - u, e)
                      / np.maximum(np.einsum("kci,kci->kc", e, e), 1e-300), 0, 1)
        best = np.minimum(best, np.linalg.norm(p - (u + lam[..., None] * e), axis=-1))
    return best.min(axis=1)


def _surface_distance(points, mesh, chunk=10):
    """Distance of each point to the mesh surface, against every triangle (exact)."""
    tris = mesh.vertices[mesh.triangles]
    out = [_point_triangle_distance(points[i:i + chunk],
                                    np.broadcast_to(tris, (len(points[i:i + chunk]),) + tris.shape))
           for i in range(0, len(points), chunk)]
    return np.concatenate(out)


def test_hausdorff_against_brute_force_swept_volume():
    import manifold3d as mf

    from kinegraph.geometry.mesh import Mesh

    cutter = GenericCutter.bull_nose(10, 2, h=5, h1=0)
    res = solve_envelope(cutter, ARC_PATH, grid=(64, 48))
    assert res.mesh.is_watertight
    tool = cutter.to_mesh(segments=64, per_arc=8)
    d = res.patches[0].derivation
    parts = []
    for m in d.transform(np.linspace(0, 1, 200)):
        v = tool.vertices @ m[:3, :3].T + m[:3, 3]
        parts.append(mf.Manifold(mf.Mesh(vert_properties=v.astype(np.float32),
                                         tri_verts=tool.triangles.astype(np.uint32))))
    union = mf.Manifold.batch_boolean(parts, mf.OpType.Add).to_mesh()
    swept = Mesh(np.asarray(union.vert_properties)[:, :3], np.asarray(union.tri_verts))
    rng = np.random.default_rng(0)
    ours = res.mesh.vertices[rng.choice(res.mesh.vertex_count, 300, replace=False)]
    theirs = swept.vertices[rng.choice(swept.vertex_count, 300, replace=False)]
    h = max(_surface_distance(ours, swept).max(), _surface_distance(theirs, res.mesh).max())
    assert h < 0.01 * cutter.d
    assert res.mesh.volume == pytest.approx(swept.volume, rel=0.01)


def test_fold_curves_close_a_sphere_plunging_on_a_slant():
    # A sphere translating on a slant: the parallel circles near its poles face
    # wholly along or against the motion (no contact); the two contact sheets join
    # along fold curves and those circles go to the trims: a closed capsule.
    import sympy as sp

    from kinegraph.conjugate.symbolic import Surface, u, v

    radius = 3.0
    sphere = Surface(radius * sp.sin(u) * sp.cos(v), radius * sp.sin(u) * sp.sin(v),
                     -radius * sp.cos(u), (0, math.pi), (0, 2 * math.pi), periodic_v=True,
                     normal=(sp.sin(u) * sp.cos(v), sp.sin(u) * sp.sin(v), -sp.cos(u)),
                     name="sphere")
    motion = Motion.of(cutter={"a": "10*t", "c": "6*t", "theta": "0.5*t"})
    res = solve_envelope(sphere, motion, grid=(96, 48), trim_samples=32)
    assert res.patches[0].folds is not None and res.diagnostics()["no_contact_points"] > 0
    mesh = res.mesh
    assert mesh.is_watertight
    exact = 4 / 3 * math.pi * radius ** 3 + math.pi * radius ** 2 * math.hypot(10, 6)
    assert mesh.volume == pytest.approx(exact, rel=3e-3)
    _check_residuals(res)


def _check_residuals(res):
    for p in res.patches:
        real = np.isfinite(p.roots) & ~p.extended
        assert np.all(p.residual[real] < 1e-9)


def test_a_motion_with_infinite_velocity_at_a_sample_is_rejected_with_the_time():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning leaks out either
        with pytest.raises(ConjugateError, match=r"motion's velocity is not finite at t = 0 "
                                                 r".*'cutter.a': 'sqrt\(t\)'"):
            solve_envelope(GenericCutter.ball(10.0, 20.0), Motion.of({"a": "sqrt(t)"}),
                           grid=(8, 8))
    # off that instant the same motion is smooth and solves
    result = solve_envelope(GenericCutter.ball(10.0, 20.0), Motion.of({"a": "sqrt(t)"}),
                            grid=(8, 8), t_range=(0.5, 1.0))
    assert result.diagnostics()["roots_found"] > 0
