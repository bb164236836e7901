"""A streaming animated-GIF writer: one frame in, one frame written, memory of one frame.

GIF is simple enough to lay out by hand (GIF89a: a screen descriptor, a colour table,
the NETSCAPE2.0 extension that makes it loop, then per frame a graphic control
extension — delay, disposal, transparent index — an image descriptor and the
LZW-compressed colour indices). Only the LZW coding is delegated: Pillow compresses
each frame (it is fast C code), and its output is taken apart to keep the compressed
block alone.

What keeps the file small:

* colours — a frame is quantized by Pillow's fast octree to at most 255 colours;
  when the previous palette renders the pixels that changed about as well, that
  palette is kept, so unchanged pixels keep their indices;
* dithering — a smooth gradient (a sky) would fall into bands of one palette colour
  each, so every pixel is drawn with one of two palette colours: its nearest, c1, and
  the next one in the direction of its colour, c2, chosen where an 8×8 ordered (Bayer)
  threshold is below the pixel's fraction of the way from c1 to c2. The choice depends
  only on the colour, the palette and the pixel's position, so an unchanged pixel keeps
  its index (the differences below still work), and a colour that is in the palette —
  flat shading — stays exactly that colour;
* differences — with a kept palette, only the rectangle around the pixels that
  changed is stored, and inside it the unchanged pixels are index 255, transparent,
  so that the previous frame shows through ("do not dispose"): long runs of one index
  compress to almost nothing;
* the first palette is the global colour table; a frame with another palette carries
  it as a local table.

Delays are whole centiseconds; they are rounded cumulatively (24 fps gives 4, 4, 5, 4,
…), so the film keeps its duration. Browsers slow down delays under 2 cs, so rates
above 50 fps play slower than asked.
"""

from __future__ import annotations

import io
import struct

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.io import _dither_kernels

TRANSPARENT = 255  # the colour index reserved for "unchanged since the previous frame"


def _bayer(n: int) -> np.ndarray:
    """The n×n ordered-dither threshold map (n a power of two), thresholds in (0, 1)."""
    m = np.zeros((1, 1), dtype=np.int64)
    while m.shape[0] < n:
        m = np.block([[4 * m, 4 * m + 2], [4 * m + 3, 4 * m + 1]])
    return (m + 0.5) / m.size


BAYER = _bayer(8)
# the dither draws no pixel further than this from its colour (levels 0–255, any
# channel): where the palette is sparser, the nearest colour alone is used
DITHER_REACH = 12.0


class GifStream:
    """Write an animated GIF to the binary file ``file`` frame by frame.

    ``size`` is (width, height) in pixels (each at most 65535), ``fps`` frames per
    second, ``loop`` the number of repeats (0 = for ever, None = play once).
    """

    def __init__(self, file, size, fps: float, loop: int | None = 0):
        self.file = file
        self.width, self.height = (int(v) for v in size)
        if not (0 < self.width < 65536 and 0 < self.height < 65536):
            raise FormatError(f"GIF size {self.width}×{self.height}: width and height must be 1–65535")
        self.fps = float(fps)
        self.loop = loop
        self.frames = 0
        self.colors = None      # (n, 3) colours of the palette in use
        self.palette = None     # the same as a Pillow image, for mapping new frames to it
        self.global_colors = None
        self.previous = None    # colour indices on screen after the last frame
        self.previous_rgb = None  # the last frame itself (the one frame of memory)
        self._header_written = False

    # ------------------------------------------------------------ public
    def write(self, rgb: np.ndarray) -> None:
        """Add one H×W×3 uint8 frame."""
        if rgb.shape != (self.height, self.width, 3):
            raise FormatError(f"GIF frame is {rgb.shape[1]}×{rgb.shape[0]}; expected "
                              f"{self.width}×{self.height}")
        indices, colors, kept = self._quantize(rgb)
        if not self._header_written:
            self._write_header(colors)
        if kept:
            changed = indices != self.previous
            self.previous = indices
            rows, cols = np.nonzero(changed.any(axis=1))[0], np.nonzero(changed.any(axis=0))[0]
            if len(rows) == 0:  # nothing moved: one transparent pixel carries the delay
                x, y, block, transparent = 0, 0, np.full((1, 1), TRANSPARENT, np.uint8), True
            else:
                y, x = int(rows[0]), int(cols[0])
                window = (slice(y, int(rows[-1]) + 1), slice(x, int(cols[-1]) + 1))
                block = np.where(changed[window], indices[window], np.uint8(TRANSPARENT))
                transparent = bool(np.any(~changed[window]))
        else:
            self.previous = indices
            x, y, block, transparent = 0, 0, indices, False
        local = None if np.array_equal(colors, self.global_colors) else colors
        self._write_frame(block, x, y, local, transparent)
        self.frames += 1

    def close(self) -> None:
        """Write the trailer (the file itself is the caller's to close)."""
        if self._header_written:
            self.file.write(b"\x3b")
            self._header_written = False

    # ---------------------------------------------------------- colours
    def _quantize(self, rgb: np.ndarray):
        """(indices, colours, whether the previous palette was kept).

        Only the pixels whose colour changed since the previous frame are looked at: the
        others map to the same index as before (Pillow's mapping to a fixed palette is
        a function of the colour), so keeping the palette costs work in proportion to
        what moved.
        """
        from PIL import Image  # Pillow on first use: start-up speed

        if self.palette is not None:
            moved = np.any(rgb != self.previous_rgb, axis=2)
            rows, cols = np.nonzero(moved.any(axis=1))[0], np.nonzero(moved.any(axis=0))[0]
            if len(rows) == 0:
                return self.previous, self.colors, True
            window = (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))
            crop = np.ascontiguousarray(rgb[window])
            mapped = np.asarray(Image.fromarray(crop).quantize(palette=self.palette, dither=Image.Dither.NONE),
                                dtype=np.uint8)
            sel = moved[window]
            err_kept = np.abs(self.colors[mapped[sel]].astype(np.int16) - crop[sel])
            good = err_kept.mean() <= 1.0 and err_kept.max() <= 16
            if not good:
                own, own_colors, own_indices = self._octree(rgb)
                err_own = np.abs(own_colors[own_indices[window][sel]].astype(np.int16) - crop[sel])
                # "about as well": a little worse on average, and no colour badly missed
                good = (err_kept.mean() <= 1.25 * err_own.mean() + 0.5
                        and err_kept.max() <= err_own.max() + 8)
            if good:
                indices = self.previous.copy()
                indices[window] = _dither(crop, mapped, self.colors, self.palette,
                                          int(rows[0]), int(cols[0]))
                self.previous_rgb = rgb.copy()
                return indices, self.colors, True
        else:
            own, own_colors, own_indices = self._octree(rgb)
        self.palette, self.colors, self.previous_rgb = own, own_colors, rgb.copy()
        # the octree's own leaves are not always the nearest colour: remap the inexact
        return _dither(rgb, own_indices, own_colors, own, 0, 0, remap=True), own_colors, False

    @staticmethod
    def _octree(rgb: np.ndarray):
        from PIL import Image  # Pillow on first use: start-up speed

        own = Image.fromarray(rgb).quantize(TRANSPARENT, method=Image.Quantize.FASTOCTREE,
                                            dither=Image.Dither.NONE)
        colors = np.asarray(own.getpalette()[:3 * TRANSPARENT], dtype=np.uint8).reshape(-1, 3)
        return own, colors, np.asarray(own, dtype=np.uint8)

    # ------------------------------------------------------------ bytes
    @staticmethod
    def _table(colors: np.ndarray) -> bytes:
        table = np.zeros((256, 3), dtype=np.uint8)
        table[:len(colors)] = colors[:256]
        return table.tobytes()

    def _write_header(self, colors: np.ndarray) -> None:
        self.global_colors = colors
        # screen descriptor: global table present (0x80), 8 bits of colour resolution
        # (0x70), a table of 2^(7+1) = 256 entries (0x07)
        self.file.write(b"GIF89a" + struct.pack("<HHBBB", self.width, self.height, 0xF7, 0, 0))
        self.file.write(self._table(colors))
        if self.loop is not None:
            self.file.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01" + struct.pack("<H", int(self.loop)) + b"\x00")
        self._header_written = True

    def _delay(self) -> int:
        """This frame's delay in centiseconds, rounded so that the sum stays exact."""
        k = self.frames
        return int(round((k + 1) * 100 / self.fps) - round(k * 100 / self.fps))

    def _write_frame(self, block: np.ndarray, x: int, y: int, local, transparent: bool) -> None:
        # graphic control: disposal 1 ("leave in place", so transparent pixels show the
        # previous frame) and the transparent-index flag
        packed = (1 << 2) | (1 if transparent else 0)
        self.file.write(b"\x21\xf9\x04" + struct.pack("<BHB", packed, self._delay(),
                                                      TRANSPARENT if transparent else 0) + b"\x00")
        h, w = block.shape
        self.file.write(b"\x2c" + struct.pack("<HHHHB", x, y, w, h, 0x87 if local is not None else 0))
        if local is not None:
            self.file.write(self._table(local))
        self.file.write(_lzw_block(block))


def _nearest(rgb: np.ndarray, palette) -> np.ndarray:
    """Indices of the palette colours nearest to the N×3 uint8 colours ``rgb`` (Pillow's
    mapping to a fixed palette)."""
    from PIL import Image  # Pillow on first use: start-up speed

    row = Image.fromarray(np.ascontiguousarray(rgb.reshape(1, -1, 3)))
    return np.asarray(row.quantize(palette=palette, dither=Image.Dither.NONE),
                      dtype=np.uint8).reshape(-1)


def _packed(rgb: np.ndarray) -> np.ndarray:
    """…×3 uint8 colours as one uint32 each (0xRRGGBB), for fast comparison."""
    rgb = rgb.astype(np.uint32)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]


def _dither(rgb: np.ndarray, indices: np.ndarray, colors: np.ndarray, palette,
            y0: int, x0: int, remap: bool = False) -> np.ndarray:
    """Ordered two-colour dithering of the H×W×3 block ``rgb`` (whose top-left pixel is
    (x0, y0) of the frame), given its undithered palette ``indices`` (the nearest
    colours; with ``remap``, a mapping that is exact where it can be, such as the
    octree's, whose other pixels are mapped to their nearest colour here): each pixel
    is c1 = its nearest colour or c2 = the nearest colour a step further along its
    error p − c1, c2 where the Bayer threshold at its position is below
    α = (p − c1)·(c2 − c1) / |c2 − c1|², the fraction of the way from c1 to c2 (so the
    mean over a patch is the patch's colour). Pixels shown exactly keep c1, and c2 is
    at most DITHER_REACH levels from the pixel's colour in each channel."""
    out = indices.copy()
    if len(colors) < 2:
        return out
    # only pixels not shown exactly have anything to mix (flat and wireframe pictures
    # are mostly exact): compare colours packed into one integer, then do the float
    # work on the others alone
    lut = np.zeros(256, dtype=np.uint32)
    lut[:len(colors)] = _packed(colors)
    todo = np.nonzero(_packed(rgb) != lut[indices])
    if len(todo[0]) == 0:
        return out
    nearest = _nearest(rgb[todo], palette) if remap else indices[todo]
    pixels = np.ascontiguousarray(rgb[todo])
    # probe a few distances past p along the error, all in one palette lookup; c2 is
    # the first colour found that is not c1 (further where the palette is sparse)
    reaches = np.array([2.0, 4.0, 8.0, DITHER_REACH])
    probes = _dither_kernels.probes(pixels, np.ascontiguousarray(colors[nearest]), reaches)
    found = _nearest(probes, palette).reshape(len(reaches), -1)
    ys, xs = todo
    out[todo] = _dither_kernels.choose(pixels, nearest, found, colors, ys, xs, y0, x0, BAYER,
                                       DITHER_REACH)
    return out


def _lzw_block(indices: np.ndarray) -> bytes:
    """The LZW code size and data sub-blocks of one frame of 8-bit colour indices,
    compressed by Pillow (taken out of the one-frame GIF it writes)."""
    from PIL import Image  # Pillow on first use: start-up speed

    image = Image.frombytes("P", (indices.shape[1], indices.shape[0]),
                            np.ascontiguousarray(indices).tobytes())
    image.putpalette(bytes(range(256)) * 3)  # a full 256-entry palette: 8-bit codes, no remapping
    buffer = io.BytesIO()
    image.save(buffer, format="GIF", optimize=False, interlace=False)
    data = buffer.getvalue()
    pos = 13
    flags = data[10]
    if flags & 0x80:
        pos += 3 * (2 << (flags & 7))
    while data[pos] == 0x21:  # skip extensions Pillow may add
        pos += 2
        while data[pos]:
            pos += data[pos] + 1
        pos += 1
    if data[pos] != 0x2C or data[-1] != 0x3B:
        raise FormatError("Pillow wrote a GIF frame in an unexpected layout; cannot stream this GIF")
    descriptor_flags = data[pos + 9]
    if descriptor_flags & 0x40:
        raise FormatError("Pillow wrote an interlaced GIF frame; cannot stream this GIF")
    pos += 10
    if descriptor_flags & 0x80:
        pos += 3 * (2 << (descriptor_flags & 7))
    return data[pos:-1]
