"""glTF textures: kinegraph's :class:`~kinegraph.scene.texture.Texture` as glTF's
``images`` / ``samplers`` / ``textures`` and back.

* The image is PNG (a JPEG source stays JPEG, see :mod:`kinegraph.io.texture_files`):
  in a .glb a buffer view of the binary chunk, in a .gltf a file beside it (as the
  buffer's .bin is); a file read may also give it as a ``data:`` URI.
* The sampler: wrap ``repeat`` → REPEAT (10497), ``clamp`` → CLAMP_TO_EDGE (33071),
  on both axes; filter ``mipmap`` → minFilter LINEAR_MIPMAP_LINEAR (9987),
  ``linear`` → LINEAR (9729), ``nearest`` → NEAREST (9728), magFilter NEAREST for
  ``nearest``, else LINEAR. Reading maps every mipmapped minFilter to ``mipmap``,
  MIRRORED_REPEAT to ``repeat``, and a missing sampler to the defaults.
* Texture coordinates: kinegraph's v points up (v = 0 is the image's bottom row),
  glTF's ``TEXCOORD_0`` down, so the file holds (u, 1 − v).
"""

from __future__ import annotations

import base64
import binascii
import io
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from kinegraph.errors import FormatError, KinegraphError

REPEAT, CLAMP, MIRRORED = 10497, 33071, 33648
NEAREST, LINEAR = 9728, 9729
_MIN = {"mipmap": 9987, "linear": LINEAR, "nearest": NEAREST}
_MIPMAPPED = (9984, 9985, 9986, 9987)


def flip_v(uvs) -> np.ndarray:
    """(u, v) rows with v turned over: kinegraph's v-up ↔ glTF's v-down."""
    uv = np.array(uvs, dtype=np.float64).reshape(-1, 2)
    uv[:, 1] = 1.0 - uv[:, 1]
    return uv


def sampler_entry(texture) -> dict:
    """The glTF sampler of a texture's wrap and filter."""
    wrap = REPEAT if texture.wrap == "repeat" else CLAMP
    return {"magFilter": NEAREST if texture.filter == "nearest" else LINEAR,
            "minFilter": _MIN[texture.filter], "wrapS": wrap, "wrapT": wrap}


def sampler_settings(sampler: dict) -> tuple[str, str]:
    """(wrap, filter) of kinegraph for a glTF sampler (its S wrap decides)."""
    wrap = "clamp" if sampler.get("wrapS", REPEAT) == CLAMP else "repeat"
    min_filter = sampler.get("minFilter")
    mag_filter = sampler.get("magFilter")
    if min_filter == NEAREST or (min_filter is None and mag_filter == NEAREST):
        return wrap, "nearest"
    if min_filter == LINEAR:
        return wrap, "linear"
    return wrap, "mipmap"      # the mipmapped filters, or none given (the viewer's choice)


def decode_image(data: bytes, what: str) -> np.ndarray:
    """PNG/JPEG bytes as an (H, W, 4) uint8 RGBA array, top row first."""
    from PIL import Image, UnidentifiedImageError  # Pillow on first use: start-up speed

    try:
        with Image.open(io.BytesIO(data)) as image:
            return np.asarray(image.convert("RGBA"), dtype=np.uint8).copy()
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise FormatError(f"{what} is not a readable PNG or JPEG image ({exc})") from None


def image_data(d, index: int, folder: Path) -> bytes:
    """The bytes of glTF image ``index``: a buffer view, a data URI or a file beside
    the document (``folder``)."""
    index, entry = d.ref("images", index, "texture", "source")
    owner = f"image {index}"
    if "bufferView" in entry:
        v_index, view = d.ref("bufferViews", entry["bufferView"], owner, "bufferView")
        mv = f"buffer view {v_index}"
        b_index, _ = d.ref("buffers", d.field(view, "buffer", mv, int), mv, "buffer")
        blob = d.blobs[b_index]
        start = d.field(view, "byteOffset", mv, int, 0)
        length = d.field(view, "byteLength", mv, int)
        if start < 0 or length < 0 or start + length > len(blob):
            raise d.error(f"{mv}: bytes {start}..{start + length} lie outside buffer {b_index} "
                          f"({len(blob)} bytes)")
        return bytes(blob[start:start + length])
    uri = d.field(entry, "uri", owner, str)
    if uri.startswith("data:"):
        try:
            return base64.b64decode(uri.partition(",")[2], validate=True)
        except binascii.Error as exc:
            raise d.error(f"{owner}: its data URI is not base64 ({exc})") from None
    try:
        return (folder / unquote(uri)).read_bytes()
    except OSError as exc:
        raise d.error(f"{owner}: image file {uri!r} cannot be read ({exc.strerror or exc}); "
                      "a PNG or JPEG file beside the glTF file is expected") from None


def read_texture(d, info: dict, owner: str, folder: Path, cache: dict):
    """The :class:`~kinegraph.scene.texture.Texture` a ``baseColorTexture`` info
    object names (``cache``: texture index → Texture, shared across materials)."""
    from kinegraph.scene.texture import Texture  # Pillow behind it, on first use: start-up speed

    t_index, entry = d.ref("textures", d.field(info, "index", owner, int), owner, "index")
    if t_index in cache:
        return cache[t_index]
    me = f"texture {t_index}"
    if d.field(info, "texCoord", owner, int, 0) != 0:
        raise d.error(f"{owner}: texCoord {info['texCoord']}; only TEXCOORD_0 is read")
    if "source" not in entry:
        raise d.error(f"{me} has no source image (an extension's image format is not read)")
    data = image_data(d, entry["source"], folder)
    pixels = decode_image(data, f"{d.where}: image {entry['source']}")
    sampler = {}
    if "sampler" in entry:
        sampler = d.ref("samplers", entry["sampler"], me, "sampler")[1]
    wrap, filter_ = sampler_settings(sampler)
    name = str(entry.get("name") or d.items("images")[entry["source"]].get("name") or f"texture{t_index}")
    try:
        texture = Texture(pixels, wrap=wrap, filter=filter_, name=name)
    except KinegraphError as exc:
        raise d.error(f"{me}: {exc.one_line()}") from None
    cache[t_index] = texture
    return texture
