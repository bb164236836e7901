"""Texture images as exporters write them: the file bytes of each image and one file
name per distinct texture beside the exported file.

Every exporter that writes textures (glTF, OBJ + MTL, VRML97, Open Inventor) goes
through here, so that they agree: a texture whose source is a JPEG file is written as
that JPEG, unchanged (re-encoding would lose quality); any other texture (a PNG file,
a numpy image, a procedural one) as PNG — or, for Open Inventor, as an SGI ``.rgb``
image, the lossless format SGI's Inventor reads (it reads no PNG; Coin3D reads both). Textures are told apart by
:attr:`~kinegraph.scene.texture.Texture.key` (their pixels, wrap and filter), so the
same image used by several materials is written once.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

from kinegraph.errors import FormatError

_JPEG = (".jpg", ".jpeg")


def image_bytes(texture, lossless: str = "png") -> tuple[bytes, str]:
    """(file bytes, MIME type) of a texture's image: its own JPEG file when it came
    from one, else PNG (``lossless="png"``) or SGI RGB (``"rgb"``)."""
    source = texture.source_path
    if source is not None and Path(source).suffix.lower() in _JPEG:
        try:
            return Path(source).read_bytes(), "image/jpeg"
        except OSError as exc:
            raise FormatError(f"texture {texture.name!r}: cannot read its image {str(source)!r} "
                              f"({exc.strerror or exc}); a PNG or JPEG file is expected") from None
    if lossless == "rgb":
        from PIL import Image  # Pillow on first use: start-up speed

        pixels = texture.pixels if not (texture.pixels[..., 3] == 255).all() else texture.pixels[..., :3]
        out = io.BytesIO()
        Image.fromarray(pixels).save(out, format="SGI")
        return out.getvalue(), "image/sgi"
    return texture.png_bytes(), "image/png"


class TextureFiles:
    """The image files written beside one exported file: ``<stem>_<texture name>.png``
    (``.rgb`` with ``lossless="rgb"``; ``.jpg`` for a JPEG source), one per distinct
    texture, unique within the export.

    Call :meth:`name` for each textured material while writing the text, then
    :meth:`write` into the folder the main file is written to.
    """

    def __init__(self, stem: str, lossless: str = "png"):
        self.lossless = lossless      # "png", or "rgb" (SGI) for Open Inventor
        self.stem = re.sub(r"[^A-Za-z0-9_.-]", "_", stem) or "texture"
        self.files: dict[str, tuple[str, bytes]] = {}   # texture key → (file name, bytes)
        self.used: set[str] = set()

    def name(self, texture) -> str:
        """The file name (no folder) of ``texture``'s image."""
        key = texture.key
        if key not in self.files:
            data, mime = image_bytes(texture, self.lossless)
            ext = {"image/jpeg": ".jpg", "image/sgi": ".rgb"}.get(mime, ".png")
            base = f"{self.stem}_{re.sub(r'[^A-Za-z0-9_.-]', '_', texture.name) or 'texture'}"
            name, k = base + ext, 2
            while name.lower() in self.used:
                name, k = f"{base}_{k}{ext}", k + 1
            self.used.add(name.lower())
            self.files[key] = (name, data)
        return self.files[key][0]

    def write(self, folder) -> list[Path]:
        """Write every named image into ``folder``; returns their paths."""
        out = []
        for name, data in self.files.values():
            target = Path(folder) / name
            target.write_bytes(data)
            out.append(target)
        return out
