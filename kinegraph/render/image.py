"""Image buffers: the background, supersampling's box filter, and the 8-bit result.

Colour buffers are float32 H×W×4 with premultiplied alpha. With ``alpha=False`` the
background is opaque colour; with ``alpha=True`` it is transparent (0, 0, 0, 0) and
the result is straight (not premultiplied) RGBA, as PNG files expect, so a matte
can composite it over other footage.
"""

from __future__ import annotations

import numpy as np

AA_FACTORS = {1: 1, 4: 2, 16: 4}   # samples per pixel → supersampling factor per axis


def background_rows(top: np.ndarray, bottom: np.ndarray, height: int) -> np.ndarray:
    """(height, 3) colour of each row: ``top`` at the top edge, ``bottom`` at the
    bottom, linear in between and sampled at pixel centres."""
    t = ((np.arange(height, dtype=np.float64) + 0.5) / height)[:, None]
    return (top[None] * (1.0 - t) + bottom[None] * t).astype(np.float32)


def box_filter(color: np.ndarray, factor: int) -> np.ndarray:
    """Average ``factor`` × ``factor`` blocks (float64 result)."""
    if factor == 1:
        return color.astype(np.float64)
    h, w, c = color.shape
    return color.reshape(h // factor, factor, w // factor, factor, c).astype(np.float64).mean(axis=(1, 3))


def to_uint8(color: np.ndarray, factor: int, alpha: bool) -> np.ndarray:
    """Premultiplied float RGBA at supersampled size → H×W×3 (or ×4) uint8."""
    img = box_filter(color, factor)
    if alpha:
        a = img[..., 3:4]
        rgb = np.where(a > 0, img[..., :3] / np.where(a > 0, a, 1.0), 0.0)
        img = np.concatenate([rgb, a], axis=-1)
    else:
        img = img[..., :3]
    return quantize(img)


def quantize(values: np.ndarray) -> np.ndarray:
    """[0, 1] floats → uint8 with round-half-up (what OpenGL does writing unorm8)."""
    return np.floor(np.clip(values, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
