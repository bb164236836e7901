"""Textures as the renderers read them: mip chains built once per image, packed.

Both backends sample the same texels. Each level is stored bottom row first (row 0
is v = 0, as OpenGL's first row of texture data) in 8 bits per channel, exactly as
the GL backend uploads it; level k + 1 is the 2 × 2 box filter of level k (of its
even part: an odd last row or column is dropped), rounded half up, down to 1 × 1.
The GL backend uploads these levels instead of letting the driver make its own,
so the two backends filter the same numbers.

The chains are kept by ``Texture.key`` (least recently used first out, up to
:data:`CACHE_BYTES`), so a film re-uses them on every frame.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

#: Filters and wraps as the kernels and shaders number them.
FILTER_CODES = {"mipmap": 0, "linear": 1, "nearest": 2}
WRAP_CODES = {"repeat": 0, "clamp": 1}
#: Mip chains kept across frames, in bytes of texels (uint8).
CACHE_BYTES = 256 * 2 ** 20

_chains: OrderedDict[str, tuple] = OrderedDict()
_chain_bytes = 0


def _halve(level: np.ndarray) -> np.ndarray:
    """The next mip level: 2 × 2 box filter of the even part (1 × 2 or 2 × 1 once a
    side is 1 texel), rounded half up."""
    a = level.astype(np.float64)
    h, w = a.shape[:2]
    if w > 1:
        a = a[:, 0:2 * (w // 2):2] + a[:, 1:2 * (w // 2):2]
    else:
        a = 2.0 * a
    if h > 1:
        a = a[0:2 * (h // 2):2] + a[1:2 * (h // 2):2]
    else:
        a = 2.0 * a
    return np.floor(a / 4.0 + 0.5).astype(np.uint8)


def mip_chain(texture) -> tuple[np.ndarray, ...]:
    """The texture's levels, (H_k, W_k, 4) uint8 each, bottom row first; one level
    unless its filter is "mipmap". Kept by ``texture.key``."""
    global _chain_bytes
    key = texture.key
    chain = _chains.get(key)
    if chain is not None:
        _chains.move_to_end(key)
        return chain
    level = np.ascontiguousarray(texture.pixels[::-1])
    levels = [level]
    if texture.filter == "mipmap":
        while level.shape[0] > 1 or level.shape[1] > 1:
            level = _halve(level)
            levels.append(level)
    for lv in levels:
        lv.setflags(write=False)
    chain = tuple(levels)
    _chains[key] = chain
    _chain_bytes += sum(lv.nbytes for lv in chain)
    while len(_chains) > 1 and _chain_bytes > CACHE_BYTES:
        _, old = _chains.popitem(last=False)
        _chain_bytes -= sum(lv.nbytes for lv in old)
    return chain


_words: OrderedDict[str, np.ndarray] = OrderedDict()


def packed_texels(texture) -> np.ndarray:
    """The texture's whole mip chain as (S,) uint32 words, level after level, one
    RGBA texel each (red in the low byte). Kept by ``texture.key`` with the chain."""
    key = texture.key
    words = _words.get(key)
    chain = mip_chain(texture)
    if words is None:
        rgba = np.concatenate([lv.reshape(-1, 4) for lv in chain]).astype(np.uint32)
        words = np.ascontiguousarray(rgba[:, 0] | (rgba[:, 1] << 8) | (rgba[:, 2] << 16)
                                     | (rgba[:, 3] << 24))
        words.setflags(write=False)
        _words[key] = words
    _words.move_to_end(key)
    for old in [k for k in _words if k not in _chains]:     # evicted with the chains
        del _words[old]
    return words


class TexturePack:
    """Several textures' mip chains in flat arrays for the numba kernels.

    texels : (S,) uint32, every level of every texture, one RGBA texel a word (8 bits
        a channel as GL stores them, read with one load; red in the low byte).
    levels : (L, 3) int64 — first texel, width, height of each level.
    info : (T, 4) int64 — first level, number of levels, wrap code, filter code.
    """

    def __init__(self, textures):
        texels, levels, info = [], [], []
        offset = 0
        for texture in textures:
            chain = mip_chain(texture)
            info.append((len(levels), len(chain), WRAP_CODES[texture.wrap],
                         FILTER_CODES[texture.filter]))
            for lv in chain:
                levels.append((offset, lv.shape[1], lv.shape[0]))
                offset += lv.shape[0] * lv.shape[1]
            texels.append(packed_texels(texture))
        if len(texels) == 1:        # the common case: the cached words, not a copy
            self.texels = texels[0]
        elif texels:
            self.texels = np.concatenate(texels)
        else:
            self.texels = np.zeros(1, np.uint32)
        self.levels = np.array(levels, dtype=np.int64).reshape(-1, 3) if levels else \
            np.zeros((1, 3), np.int64)
        self.info = np.array(info, dtype=np.int64).reshape(-1, 4) if info else \
            np.zeros((1, 4), np.int64)
