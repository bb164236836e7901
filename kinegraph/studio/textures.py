"""Image textures of studio nodes: a node's ``material.texture`` read and loaded.

A node's material may carry ``texture``: ``{"asset": HASH, "wrap", "filter",
"scale"}`` — the SHA-256 of an uploaded picture (PNG or JPEG, see
:mod:`kinegraph.studio.assets`), ``wrap`` ``"repeat"`` | ``"clamp"`` (default
repeat), ``filter`` ``"mipmap"`` | ``"linear"`` | ``"nearest"`` (default mipmap) and
``scale`` ``[su, sv]`` (default ``[1, 1]``: how many times the image fits across the
mesh's natural texture coordinates; the coordinates are multiplied by it).

:func:`texture_spec` checks the field (a :class:`TextureSpec` or DocumentError naming
the node and the field), :func:`node_texture` a node's; :class:`TextureCache` reads a
picture asset into a :class:`kinegraph.Texture` once per (hash, wrap, filter);
:func:`textured_material` is a node's material with it; :func:`scaled_uvs` gives a
mesh its scaled coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import kinegraph as kg
from kinegraph.errors import KinegraphError
from kinegraph.studio import schema as S
from kinegraph.studio.assets import AssetStore, check_hash, kind_of
from kinegraph.studio.recipes import UV_RECIPES
from kinegraph.studio.schema import TEXTURE_FILTERS, TEXTURE_WRAPS

MAX_CACHED = 64         # textures kept in memory by one cache


@dataclass(frozen=True)
class TextureSpec:
    """A checked ``material.texture``: the asset hash, wrap, filter and uv scale."""

    asset: str
    wrap: str = "repeat"
    filter: str = "mipmap"
    scale: tuple = (1.0, 1.0)


def texture_spec(value, where: str) -> TextureSpec:
    """The checked texture of a material (``where``: e.g. ``node 'vase' material.texture``)."""
    value = S.mapping(value, where)
    asset = value.get("asset")
    try:
        check_hash(asset, f"{where}.asset")
    except KinegraphError as exc:
        raise S.DocumentError(exc.one_line()) from None
    return TextureSpec(
        asset=asset,
        wrap=S.choice(S.get(value, "wrap", "repeat"), TEXTURE_WRAPS, f"{where}.wrap"),
        filter=S.choice(S.get(value, "filter", "mipmap"), TEXTURE_FILTERS, f"{where}.filter"),
        scale=S.vector(S.get(value, "scale", [1.0, 1.0]), 2, f"{where}.scale",
                       -S.MAX_TEXTURE_SCALE, S.MAX_TEXTURE_SCALE))


def node_texture(nid: str, item: dict, kind: str) -> TextureSpec | None:
    """The checked ``material.texture`` of node ``nid`` (its document ``item``, of
    ``kind``), or None without one; DocumentError for a bad one or a non-mesh node."""
    material = item.get("material")
    if not isinstance(material, dict) or material.get("texture") is None:
        return None
    where = f"node {nid!r} material.texture"
    if kind != "mesh":
        raise S.DocumentError(f"{where}: {kind} nodes have no surface of their own; texture a "
                              "mesh node")
    return texture_spec(material["texture"], where)


def textured_material(nid: str, recipe, mesh, material, spec: TextureSpec, cache, assets):
    """``material`` (a kinegraph Material or None) with the texture of ``spec`` on node
    ``nid``'s ``mesh``; DocumentError when the mesh has no texture coordinates or the
    picture fails (read through ``cache``, a :class:`TextureCache`, from ``assets``)."""
    where = f"node {nid!r} material.texture"
    if mesh is None:
        return material
    if mesh.uvs is None:
        kind = recipe.get("type") if isinstance(recipe, dict) else None
        raise S.DocumentError(f"{where}: the {kind!r} recipe makes no texture coordinates; "
                              "textures go on " + ", ".join(UV_RECIPES)
                              + " recipes or on uploaded meshes with texture coordinates")
    texture = cache.texture(spec, assets, where)
    return (material or kg.Material()).with_(texture=texture)


class TextureCache:
    """Textures read from a studio's picture assets, kept by (hash, wrap, filter)."""

    def __init__(self):
        self._textures: dict = {}

    def texture(self, spec: TextureSpec, assets, where: str):
        """The :class:`kinegraph.Texture` of ``spec``'s picture; DocumentError naming
        ``where`` when the asset is missing, is not a picture, or does not read."""
        key = (spec.asset, spec.wrap, spec.filter)
        if key in self._textures:
            return self._textures[key]
        if assets is None:
            raise S.DocumentError(f"{where}.asset {spec.asset!r}: pictures are only found by "
                                  "the studio server (no asset folder here)")
        if not isinstance(assets, AssetStore):
            assets = AssetStore(assets)
        info, path = assets.info(spec.asset), assets.file(spec.asset)
        if info is None or path is None:
            raise S.DocumentError(f"{where}.asset {spec.asset!r}: no such asset in this studio; "
                                  "upload a PNG or JPEG picture first and give its hash")
        if kind_of(info) != "image":
            raise S.DocumentError(f"{where}.asset {spec.asset!r}: {info.get('name', '?')[:60]!r} "
                                  f"is a {kind_of(info)}, not a picture; a texture is a PNG or "
                                  "JPEG picture asset")
        try:
            # Texture reads the picture at once, so a broken file is this node's error
            texture = kg.Texture(path, wrap=spec.wrap, filter=spec.filter,
                                 name=_stem(info.get("name")))
        except KinegraphError as exc:
            raise S.DocumentError(f"{where}.asset {spec.asset!r}: {exc.one_line()}") from None
        if len(self._textures) >= MAX_CACHED:
            self._textures.pop(next(iter(self._textures)))
        self._textures[key] = texture
        return texture


def _stem(name) -> str:
    """A texture's name from its upload's file name (letters, digits, - and _)."""
    stem = str(name or "texture").rsplit(".", 1)[0]
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in stem)[:60] or "texture"


def scaled_uvs(mesh, scale: tuple):
    """``mesh`` with its texture coordinates multiplied by ``scale`` (su, sv)."""
    if tuple(scale) == (1.0, 1.0):
        return mesh
    return mesh.replace(uvs=mesh.uvs * [scale[0], scale[1]])


__all__ = ["TextureCache", "TextureSpec", "node_texture", "scaled_uvs", "texture_spec",
           "textured_material"]
