"""Comparing images: mean absolute difference and SSIM (structural similarity).

SSIM follows Wang et al. (2004): luminance of each image (Rec. 709 weights),
Gaussian window σ = 1.5, constants K1 = 0.01, K2 = 0.03 for a range of 255; the
mean of the SSIM map over the whole image. Used to check that the CPU and GL
backends draw the same picture.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter

from kinegraph.errors import RenderError


def _pair(a, b):
    a = np.asarray(a)
    b = np.asarray(b)
    if a.shape != b.shape:
        raise RenderError(f"images of shapes {a.shape} and {b.shape} cannot be compared; "
                          "they must have the same size and channels")
    return a.astype(np.float64), b.astype(np.float64)


def mean_difference(a, b) -> float:
    """Mean absolute per-channel difference, in 0–255 levels."""
    a, b = _pair(a, b)
    return float(np.abs(a - b).mean())


def luminance(image: np.ndarray) -> np.ndarray:
    """H×W×3 (or ×4, alpha ignored) 0–255 → H×W luminance."""
    image = np.asarray(image, dtype=np.float64)
    if image.ndim == 2:
        return image
    return 0.2126 * image[..., 0] + 0.7152 * image[..., 1] + 0.0722 * image[..., 2]


def ssim(a, b, sigma: float = 1.5) -> float:
    """Mean SSIM of the luminance of two 8-bit images (1 = identical)."""
    a, b = _pair(a, b)
    x, y = luminance(a), luminance(b)
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2

    def blur(v):
        return gaussian_filter(v, sigma, mode="reflect", truncate=3.5)

    mx, my = blur(x), blur(y)
    sxx = blur(x * x) - mx * mx
    syy = blur(y * y) - my * my
    sxy = blur(x * y) - mx * my
    num = (2 * mx * my + c1) * (2 * sxy + c2)
    den = (mx * mx + my * my + c1) * (sxx + syy + c2)
    return float((num / den).mean())
