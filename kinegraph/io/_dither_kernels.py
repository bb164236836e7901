"""Compiled (numba) loops of the GIF writer's ordered dithering (see
:func:`kinegraph.io.gif._dither`), on the pixels that the palette does not show
exactly: N×3 uint8 colours, levels 0–255.

Imported only when a GIF frame has such pixels, so that ``kinegraph --help`` never
loads numba.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def probes(rgb, shown, reaches):
    """(R, N, 3) uint8 colours a distance ``reaches[r]`` (levels) past each pixel's
    colour p, along its error p − c1 (``shown`` holds c1)."""
    n_reach, n = len(reaches), rgb.shape[0]
    out = np.empty((n_reach, n, 3), dtype=np.uint8)
    for i in range(n):
        e0 = float(rgb[i, 0]) - float(shown[i, 0])
        e1 = float(rgb[i, 1]) - float(shown[i, 1])
        e2 = float(rgb[i, 2]) - float(shown[i, 2])
        length = max(np.sqrt(e0 * e0 + e1 * e1 + e2 * e2), 1e-6)
        for r in range(n_reach):
            k = reaches[r] / length
            for ch, e in ((0, e0), (1, e1), (2, e2)):
                v = np.rint(float(rgb[i, ch]) + e * k)
                out[r, i, ch] = min(max(v, 0.0), 255.0)
    return out


@njit(cache=True)
def choose(rgb, nearest, found, colors, ys, xs, y0, x0, bayer, reach):
    """Each pixel's index: c1 = ``nearest`` or c2 = the first of its ``found`` probes
    that differs from c1, c2 where the Bayer threshold at (x0 + xs, y0 + ys) is below
    α = (p − c1)·(c2 − c1) / |c2 − c1|²; c2 further than ``reach`` levels from p in any
    channel is not used."""
    n = rgb.shape[0]
    size = bayer.shape[0]
    out = nearest.copy()
    for i in range(n):
        c1 = nearest[i]
        c2 = c1
        for r in range(found.shape[0]):
            if found[r, i] != c1:
                c2 = found[r, i]
                break
        if c2 == c1:
            continue
        far = False
        dot = 0.0
        span = 0.0
        for ch in range(3):
            p = float(rgb[i, ch])
            a = float(colors[c1, ch])
            b = float(colors[c2, ch])
            if abs(b - p) > reach:
                far = True
            dot += (p - a) * (b - a)
            span += (b - a) * (b - a)
        if far or span == 0.0:
            continue
        if bayer[(ys[i] + y0) % size, (xs[i] + x0) % size] < dot / span:
            out[i] = c2
    return out
