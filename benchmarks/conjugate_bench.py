"""Envelope solver benchmark.

A bull-nose cutter (d = 10, r = 2) on a motion with rotation and translation:
kinegraph's whole-grid solver (scan + vectorized Illinois + meshing) against the
point-by-point approach, scipy's brentq called per (u, t) point and per bracket on
the same compiled contact function. The per-point baseline is timed on a random
subset of the grid and scaled to the full grid (it would take minutes otherwise).

    .venv/bin/python benchmarks/conjugate_bench.py [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.optimize import brentq

from kinegraph import budgets
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.derivation import derive
from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.conjugate.symbolic import Motion

CUTTER = GenericCutter.bull_nose(10, 2, h=12, h1=3)
MOTION = Motion.of(cutter={"a": "20*t", "b": "4*sin(t)"}, blank={"psi": "0.6*t"})


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def brentq_per_point(con, sample, scan=32, seed=0):
    """Seconds per (u, t) point for the point-by-point approach: scan v at ``scan``
    angles with a scalar function, then brentq on each bracket."""
    corner = [s for s in CUTTER.segments if s.kind == "corner"][0]
    rng = np.random.default_rng(seed)
    us = rng.uniform(corner.u0, corner.u1, sample)
    ts = rng.uniform(0, 1, sample)
    vs = np.linspace(0, 2 * np.pi, scan + 1)
    start = time.perf_counter()
    roots = 0
    for u, t in zip(us, ts):
        f = [con(u, v, t) for v in vs]
        for k in range(scan):
            if (f[k] < 0) != (f[k + 1] < 0):
                brentq(lambda v: con(u, v, t), vs[k], vs[k + 1], xtol=1e-14)
                roots += 1
    return (time.perf_counter() - start) / sample, roots / sample


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="skip the 1024² grid")
    args = ap.parse_args()

    start = time.perf_counter()
    solve_envelope(CUTTER, MOTION, grid=(16, 16), use_disk_cache=False)   # derive + compile
    print(f"one-time symbolic derivation + compilation: {time.perf_counter() - start:.2f} s "
          "(then cached in memory and on disk)")

    sizes = [64, 256] + ([] if args.quick else [1024])
    rows = []
    for n in sizes:
        # 1024² is past the default grid budget (1,000,000 points): raised, as a user would
        with budgets.raised(grid=n * n):
            secs, res = best_of(lambda: solve_envelope(CUTTER, MOTION, grid=(n, n)), 7 if n < 1024 else 2)
        tm = res.timings
        rows.append((n, secs, tm["solve"], tm["mesh"], res.diagnostics()["roots_found"],
                     res.mesh.triangle_count, res.mesh.is_watertight))
        print(f"kinegraph {n:5d}²: {secs * 1e3:8.1f} ms (solve {tm['solve'] * 1e3:.1f} ms, "
              f"mesh {tm['mesh'] * 1e3:.1f} ms), {rows[-1][4]} roots, {rows[-1][5]} triangles, "
              f"watertight={rows[-1][6]}")
    corner = [s for s in CUTTER.segments if s.kind == "corner"][0]
    d = derive(corner.surface(CUTTER.name), MOTION)
    ours_256 = [r for r in rows if r[0] == 256][0][1]
    points = 256 * 256
    # (a) the same compiled (numpy) function the solver uses, called per point;
    # (b) a scalar (math-module) compilation of con: the strongest per-point baseline.
    baselines = (("brentq on the solver's numpy function", lambda u, v, t: float(d.con(u, v, t)),
                  60), ("brentq on a scalar math-module con", d.scalar_con(), 400))
    for label, fn, sample in baselines:
        per_point, roots_pp = brentq_per_point(fn, sample)
        total = per_point * points
        print(f"{label}: {per_point * 1e6:.0f} µs/point ({roots_pp:.2f} roots/point), "
              f"256² ≈ {total:.1f} s (solve only, no mesh); kinegraph solve+mesh is "
              f"{total / ours_256:.0f}× faster")
    base = rows[0]
    for r in rows:
        print(f"scaling: {r[0]}² / 64² points ×{(r[0] / 64) ** 2:.0f}, time ×{r[1] / base[1]:.1f}")
    cut_cost()


def cut_cost():
    """The machined part: the blank minus the closed envelope solid (manifold3d), and
    the fallback, the hulls of consecutive tool poses, for the same motion."""
    from kinegraph.conjugate.machining import cuboid_blank, machine

    blank = cuboid_blank((-10, -12, -4), (32, 16, 3))
    for n in (64, 256):
        res = solve_envelope(CUTTER, MOTION, grid=(n, n))
        secs, part = best_of(lambda: machine(blank, res), 3)
        print(f"cut {n:4d}²: {secs * 1e3:8.1f} ms ({part.method}, envelope "
              f"{res.mesh.triangle_count} triangles → part {part.mesh.triangle_count}, "
              f"removed {part.removed_volume:.2f})")
    res = solve_envelope(CUTTER, MOTION, grid=(64, 64))
    for poses in (60, 240):
        secs, part = best_of(lambda: machine(blank, res, method="poses", max_poses=poses), 1)
        print(f"cut by {poses} tool-pose hulls: {secs * 1e3:8.1f} ms, removed "
              f"{part.removed_volume:.2f}")


if __name__ == "__main__":
    main()
