"""Image textures: the picture a material paints on a mesh through its (u, v) coordinates.

A :class:`Texture` is an immutable record like :class:`~kinegraph.scene.Material`: the
image (a PNG or JPEG file, or an RGB/RGBA uint8 array, top row first), how
coordinates outside [0, 1] wrap and how the image is filtered. Its pixels are read
once (through Pillow) when the texture is made, so a missing file is reported where
the texture is written, and a texture can be pickled to render workers that do not
have the file.
"""

from __future__ import annotations

import hashlib
import io
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from kinegraph import validate
from kinegraph.errors import SceneError

#: How (u, v) outside [0, 1] is read: "repeat" tiles the image, "clamp" extends its
#: border texels.
WRAPS = ("repeat", "clamp")
#: "mipmap": trilinear (bilinear within the two nearest levels of a box-filtered mip
#: chain, blended by the level of detail); "linear": bilinear on the full image;
#: "nearest": the nearest texel.
FILTERS = ("mipmap", "linear", "nearest")

#: The largest image side accepted, in pixels (the limit of common GPUs' textures).
MAX_SIDE = 16384


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


def _rgba(array: np.ndarray, what: str) -> np.ndarray:
    """(H, W, 3|4) uint8 (or (H, W) grey) as (H, W, 4) uint8 RGBA."""
    a = np.asarray(array)
    if a.ndim == 2:
        a = np.repeat(a[:, :, None], 3, axis=2)
    if a.ndim != 3 or a.shape[2] not in (3, 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise SceneError(f"{what}: image array has shape {a.shape}; expected (H, W, 3) RGB "
                         "or (H, W, 4) RGBA, top row first")
    if a.dtype != np.uint8:
        raise SceneError(f"{what}: image array has dtype {a.dtype}; expected uint8 (0–255)")
    if max(a.shape[:2]) > MAX_SIDE:
        raise SceneError(f"{what}: image is {a.shape[1]}×{a.shape[0]} pixels; the largest "
                         f"side accepted is {MAX_SIDE}")
    if a.shape[2] == 3:
        a = np.concatenate([a, np.full(a.shape[:2] + (1,), 255, np.uint8)], axis=2)
    return _frozen(a)


def _load(path: Path, what: str) -> np.ndarray:
    try:
        with Image.open(path) as image:
            if image.format not in ("PNG", "JPEG"):
                raise SceneError(f"{what}: {str(path)!r} is a {image.format} image; "
                                 "expected a PNG or JPEG file")
            rgba = np.asarray(image.convert("RGBA"), dtype=np.uint8)
    except FileNotFoundError:
        raise SceneError(f"{what}: image file {str(path)!r} does not exist; expected a "
                         "PNG or JPEG file") from None
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise SceneError(f"{what}: cannot read image file {str(path)!r} ({exc}); expected "
                         "a PNG or JPEG file") from None
    return _rgba(rgba, what)


class Texture:
    """An image mapped onto surfaces by their texture coordinates.

    Parameters
    ----------
    image : a path (str or Path) to a PNG or JPEG file, or a uint8 array (H, W, 3)
        RGB or (H, W, 4) RGBA, top row first.
    wrap : "repeat" (tile) or "clamp" (extend the border) outside [0, 1].
    filter : "mipmap" (trilinear, the default), "linear" (bilinear) or "nearest".
    name : label for messages and exported files (default: the file's stem).

    The colours are sRGB-encoded 8-bit values, used as the renderer uses a
    material's ``color``: the base colour is texture × ``Material.color``.
    """

    __slots__ = ("_pixels", "wrap", "filter", "name", "source_path", "_key")

    def __init__(self, image, wrap: str = "repeat", filter: str = "mipmap",
                 name: str | None = None):
        if isinstance(image, (str, Path)):
            path = Path(image)
            label = name if name is not None else path.stem
            pixels = _load(path, f"texture {label!r}")
        elif isinstance(image, np.ndarray):
            path, label = None, name if name is not None else "texture"
            pixels = _rgba(image, f"texture {label!r}")
        else:
            label = name if name is not None else "texture"
            raise SceneError(f"texture {label!r}: image = {type(image).__name__}; expected a "
                             "path to a PNG or JPEG file or a uint8 (H, W, 3|4) array")
        self._init(pixels, wrap, filter, str(label), path)

    def _init(self, pixels, wrap, filter, name, path) -> None:
        what = f"texture {name!r}"
        if wrap not in WRAPS:
            raise SceneError(f"{what}: wrap = {wrap!r}; expected one of {', '.join(WRAPS)}")
        if filter not in FILTERS:
            raise SceneError(f"{what}: filter = {filter!r}; expected one of {', '.join(FILTERS)}")
        for key, value in (("_pixels", pixels), ("wrap", wrap), ("filter", filter),
                           ("name", name), ("source_path", path), ("_key", None)):
            object.__setattr__(self, key, value)

    @classmethod
    def _from_pixels(cls, pixels, wrap, filter, name, path):
        texture = cls.__new__(cls)
        texture._init(_rgba(pixels, f"texture {name!r}"), wrap, filter, name,
                      None if path is None else Path(path))
        return texture

    def __setattr__(self, key, value):
        raise SceneError(f"texture {self.name!r} is immutable: cannot set {key!r}; use "
                         f"texture.with_({key}=...) for a changed copy")

    def __reduce__(self):
        return (Texture._from_pixels, (self._pixels, self.wrap, self.filter, self.name,
                                       None if self.source_path is None else str(self.source_path)))

    def with_(self, **changes) -> Texture:
        """A copy with ``wrap``, ``filter`` or ``name`` changed (same pixels)."""
        known = ("wrap", "filter", "name")
        for key in changes:
            if key not in known:
                raise SceneError(f"Texture {self.name!r} has no property {key!r} to change; "
                                 f"valid: {', '.join(known)}")
        fields = dict(wrap=self.wrap, filter=self.filter, name=self.name)
        fields.update(changes)
        return Texture._from_pixels(self._pixels, fields["wrap"], fields["filter"],
                                    str(fields["name"]), self.source_path)

    # ------------------------------------------------------------------ data
    @property
    def pixels(self) -> np.ndarray:
        """(H, W, 4) uint8 RGBA, read-only, top row first."""
        return self._pixels

    @property
    def width(self) -> int:
        return int(self._pixels.shape[1])

    @property
    def height(self) -> int:
        return int(self._pixels.shape[0])

    @property
    def key(self) -> str:
        """SHA-256 hex digest of the pixels, their size, ``wrap`` and ``filter``: equal
        keys mean the renderers and exporters may share one copy."""
        if self._key is None:
            h = hashlib.sha256()
            h.update(f"{self.height}x{self.width}:{self.wrap}:{self.filter}:".encode())
            h.update(self._pixels.tobytes())
            object.__setattr__(self, "_key", h.hexdigest())
        return self._key

    def png_bytes(self) -> bytes:
        """The pixels as the bytes of a PNG file (RGBA; RGB when fully opaque)."""
        pixels = self._pixels
        if np.all(pixels[..., 3] == 255):
            pixels = pixels[..., :3]
        buffer = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="PNG")
        return buffer.getvalue()

    def __eq__(self, other) -> bool:
        if not isinstance(other, Texture):
            return NotImplemented
        return self.key == other.key and self.name == other.name

    def __hash__(self) -> int:
        return hash((self.key, self.name))

    def __repr__(self) -> str:
        return (f"Texture({self.name!r}, {self.width}×{self.height}, wrap={self.wrap!r}, "
                f"filter={self.filter!r}, key={self.key[:12]})")

    # ----------------------------------------------------------- procedural
    @classmethod
    def checkerboard(cls, squares: int = 8, size: int = 256, colors=("white", "black"),
                     wrap: str = "repeat", filter: str = "mipmap",
                     name: str = "checkerboard") -> Texture:
        """A ``size`` × ``size`` image of ``squares`` × ``squares`` squares alternating
        between two colours (names or RGB in [0, 1]); the bottom-left square (u, v
        near 0) has the first colour. ``size`` must be a multiple of ``squares``."""
        n = validate.count(squares, f"texture {name!r}: squares", SceneError, low=1)
        side = validate.count(size, f"texture {name!r}: size", SceneError, low=1)
        if side % n or side > MAX_SIDE:
            raise SceneError(f"texture {name!r}: size = {side} must be a multiple of "
                             f"squares = {n} and at most {MAX_SIDE} pixels")
        if isinstance(colors, str) or len(colors) != 2:
            raise SceneError(f"texture {name!r}: colors = {colors!r}; expected two colours, "
                             "e.g. ('white', 'black')")
        rgb = [np.round(np.asarray(validate.color(c, f"texture {name!r} color {k}", SceneError))
                        * 255).astype(np.uint8) for k, c in enumerate(colors)]
        cell = side // n
        i = np.arange(side) // cell
        # rows run top to bottom: the bottom row (v = 0) is row side − 1, square row 0
        rows = (n - 1 - i)[:, None]
        odd = (rows + i[None, :]) % 2 == 1
        image = np.where(odd[..., None], rgb[1], rgb[0]).astype(np.uint8)
        return cls._from_pixels(image, wrap, filter, name, None)


__all__ = ["FILTERS", "Texture", "WRAPS"]
