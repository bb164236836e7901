"""Scanning: the roots of con along the solved parameter on the whole grid.

con is sampled on a (g, s, t) lattice as one matrix product (surface part ⊗
twist, see :mod:`kinegraph.conjugate.symbolic`), in chunks of t to bound memory;
sign changes along s are brackets, refined all at once by
:func:`kinegraph.conjugate.roots.regula_falsi`. A parallel circle whose |con|
stays below ``slide_tol`` · |n1||v2| for every s is in sliding contact. Roots are
labelled by the slope of con (rising "+k", falling "-k") and their rank k among
the roots of the same (g, t), which keeps sheets continuous.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.derivation import Derivation
from kinegraph.conjugate.envelope.contact import con_at, layout
from kinegraph.conjugate.envelope.patch import PatchSolution
from kinegraph.conjugate.roots import regula_falsi
from kinegraph.conjugate.symbolic import Surface

SCAN_CHUNK = 3_000_000      # lattice points per scan chunk (about 24 MB per array)


def scan_patch(d: Derivation, surface: Surface, solve: str, grid: np.ndarray,
               times: np.ndarray, scan: int, slide_tol: float) -> PatchSolution:
    """Roots of con on ``surface`` at every (grid value, time sample): ``scan``
    samples of the solved parameter, brackets refined to 1e-13 of its range."""
    s0, s1 = surface.v_range if solve == "v" else surface.u_range
    periodic = solve == "v" and surface.periodic_v
    ss = s0 + (s1 - s0) * np.arange(scan) / scan if periodic else np.linspace(s0, s1, scan + 1)
    ns, ng, nt = len(ss), len(grid), len(times)
    G, S = np.meshgrid(grid, ss, indexing="ij")
    uu, vv = (G, S) if solve == "v" else (S, G)
    sf = d.surface(uu, vv, ("r1", "n1"))
    r1h = np.concatenate([sf["r1"], np.ones((1, ng, ns))])
    n1 = sf["n1"]
    # con = Σ n1_i W_ij r1h_j: a (g·s, 12) × (12, t) product; |v2|² likewise with WᵀW.
    k_con = np.einsum("igs,jgs->gsij", n1, r1h).reshape(ng * ns, 12)
    k_vel = np.einsum("igs,jgs->gsij", r1h, r1h).reshape(ng * ns, 16)
    n_len2 = np.einsum("igs,igs->gs", n1, n1)                   # |n1|², (g, s)
    tw = d.twist(times)                                         # (t, 3, 4)
    wtw = np.einsum("tki,tkj->tij", tw, tw).reshape(nt, 16)
    w12 = tw.reshape(nt, 12)

    sliding = np.zeros((ng, nt), bool)
    count = np.zeros((ng, nt), np.int64)
    br = {k: [] for k in ("g", "t", "k", "rise", "fa", "fb")}
    chunk = max(1, SCAN_CHUNK // max(ng * ns, 1))
    for c0 in range(0, nt, chunk):
        c1 = min(nt, c0 + chunk)
        con = (k_con @ w12[c0:c1].T).reshape(ng, ns, c1 - c0).transpose(0, 2, 1)
        vel2 = (k_vel @ wtw[c0:c1].T).reshape(ng, ns, c1 - c0)
        scale = np.sqrt(np.maximum((n_len2[:, :, None] * vel2).max(axis=1), 0.0))  # (g, tc)
        slide = np.abs(con).max(axis=2) <= slide_tol * scale
        slide |= scale <= 0.0                                   # no relative motion at all
        sliding[:, c0:c1] = slide
        pos = con >= 0.0
        if periodic:
            # the pair (last sample, first sample) closes the circle
            change = np.concatenate([pos[..., :-1] != pos[..., 1:],
                                     pos[..., -1:] != pos[..., :1]], axis=2)
        else:
            change = pos[..., :-1] != pos[..., 1:]
        change &= ~slide[:, :, None]
        gi, ti, ki = np.nonzero(change)
        count[:, c0:c1] = change.sum(axis=2)
        br["g"].append(gi)
        br["t"].append(ti + c0)
        br["k"].append(ki)
        br["rise"].append(~pos[gi, ti, ki])
        br["fa"].append(con[gi, ti, ki])
        br["fb"].append(con[gi, ti, (ki + 1) % ns])
    gi, ti, ki, rise, fa, fb = (np.concatenate(br[k]) for k in ("g", "t", "k", "rise", "fa", "fb"))
    step = (s1 - s0) / scan
    a = s0 + ki * step
    b = a + step
    g_of, twt = grid[gi], layout(tw)
    roots_flat, iters = regula_falsi(lambda idx, x: con_at(d, solve, g_of[idx], x, twt, ti[idx]),
                                     a, b, fa, fb, xtol=1e-13 * max(1.0, abs(s1 - s0)))
    if periodic:
        roots_flat = s0 + np.mod(roots_flat - s0, s1 - s0)

    # rank of each root among the roots of the same (g, t) and slope sign
    sign = np.where(rise, 0, 1)
    order = np.lexsort((ki, sign, ti, gi))
    key = (gi[order] * nt + ti[order]) * 2 + sign[order]
    first = np.r_[0, np.flatnonzero(np.diff(key)) + 1]
    rank_sorted = np.arange(len(order)) - np.repeat(first, np.diff(np.r_[first, len(order)]))
    rank = np.empty_like(rank_sorted)
    rank[order] = rank_sorted
    kmax = int(rank.max()) + 1 if len(rank) else 1
    labels = [f"+{r}" for r in range(kmax)] + [f"-{r}" for r in range(kmax)]
    roots = np.full((ng, nt, 2 * kmax), np.nan)
    roots[gi, ti, sign * kmax + rank] = roots_flat
    return PatchSolution(surface, d, solve, grid, times, labels, roots, count, sliding,
                         iterations=iters)
