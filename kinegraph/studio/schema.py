"""The studio document's schema: version, limits and the field readers the builder uses.

A studio document is plain JSON (the Yjs document's ``to_py()``): every reader here
takes an untrusted value and either returns it checked and converted, or raises
:class:`DocumentError` whose message names the field and says what would be valid.
The builder turns those errors into per-item entries of ``status.errors``; nothing
here ever sees a Python object other than dict, list, str, number, bool and None.

Units: lengths in scene units, times in seconds (or frames where ``meta.timing`` is
``"frames"``), angles in degrees (rotations are unit quaternions w, x, y, z), colours
RGB in [0, 1].
"""

from __future__ import annotations

import math
import re

from kinegraph.errors import KinegraphError

SCHEMA_VERSION = 1
TOP_LEVEL = ("meta", "nodes", "tracks", "paths", "increments", "storyboard", "status")
NODE_KINDS = ("group", "mesh", "instance", "camera", "light")
INTERPOLATIONS = ("step", "linear", "bezier", "tcb")
TIMING = ("seconds", "frames")
STORYBOARD_MODES = ("earliest", "latest", "fluid", "average")
LIGHT_TYPES = ("ambient", "directional", "point", "spot")
MATERIAL_NUMBERS = {"ambient": (0.0, 10.0), "diffuse": (0.0, 10.0), "specular": (0.0, 10.0),
                    "shininess": (0.001, 10000.0), "opacity": (0.0, 1.0)}
MATERIAL_COLOURS = ("color", "emissive")
# a material's optional ``texture`` (see kinegraph.studio.textures)
TEXTURE_WRAPS = ("repeat", "clamp")
TEXTURE_FILTERS = ("mipmap", "linear", "nearest")
MAX_TEXTURE_SCALE = 1000.0  # repeats of the image across a mesh's natural coordinates

# Bounds that keep one hostile or mistaken document from exhausting the server.
MAX_SEGMENTS = 512          # around an axis (revolve, cylinder, sphere, …)
MAX_GRID = 512              # grid cells along one side
MAX_PROFILE_POINTS = 4096   # revolve profile, extrude outline, path control points
MAX_VERTICES = 100_000      # polyhedron
MAX_KEYS = 100_000          # per track
MAX_FRAMES = 1_000_000      # per increment sequence
MAX_DURATION = 3600.0       # seconds
MAX_COORD = 1e6             # any length or coordinate
MAX_TRIANGLES = 4_000_000  # all distinct meshes of one document together
MAX_ITEMS = 20_000          # nodes, tracks, paths, increments, segments (each)
ID_PATTERN = re.compile(r"^[A-Za-z0-9_.-]{1,64}$")


class DocumentError(KinegraphError):
    """A studio document field that cannot be used: names the field and what is valid."""


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_id(value, what: str = "id") -> str:
    """An item id: 1–64 letters, digits, '_', '-' or '.' (also safe as a file name)."""
    if not isinstance(value, str) or not ID_PATTERN.match(value) or value in (".", ".."):
        raise DocumentError(f"{what} {_show(value)}: expected 1–64 characters from "
                            "A–Z a–z 0–9 _ - .")
    return value


def mapping(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise DocumentError(f"{where} = {_show(value)}: expected an object")
    return value


def number(value, where: str, lo: float = -MAX_COORD, hi: float = MAX_COORD) -> float:
    """A finite real number in [lo, hi] (bools are not numbers)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DocumentError(f"{where} = {_show(value)}: expected a number in [{lo:g}, {hi:g}]")
    x = float(value)
    if not math.isfinite(x) or not lo <= x <= hi:
        raise DocumentError(f"{where} = {_show(value)}: expected a number in [{lo:g}, {hi:g}]")
    return x


def integer(value, where: str, lo: int, hi: int) -> int:
    """An integer in [lo, hi]; integral floats (Yjs numbers are doubles) are accepted."""
    x = number(value, where, lo, hi) if not isinstance(value, bool) else None
    if x is None or x != int(x):
        raise DocumentError(f"{where} = {_show(value)}: expected a whole number in [{lo}, {hi}]")
    return int(x)


def boolean(value, where: str) -> bool:
    if not isinstance(value, bool):
        raise DocumentError(f"{where} = {_show(value)}: expected true or false")
    return value


def text(value, where: str, max_length: int = 200) -> str:
    if not isinstance(value, str) or len(value) > max_length:
        raise DocumentError(f"{where} = {_show(value)}: expected a string of at most "
                            f"{max_length} characters")
    return value


def choice(value, options, where: str) -> str:
    if value not in options or not isinstance(value, str):
        raise DocumentError(f"{where} = {_show(value)}: expected one of "
                            + ", ".join(repr(o) for o in options))
    return value


def vector(value, size: int, where: str, lo: float = -MAX_COORD,
           hi: float = MAX_COORD) -> tuple:
    """A list of exactly ``size`` numbers in [lo, hi]."""
    if not isinstance(value, list) or len(value) != size:
        raise DocumentError(f"{where} = {_show(value)}: expected a list of {size} numbers")
    return tuple(number(v, f"{where}[{i}]", lo, hi) for i, v in enumerate(value))


def points(value, dim: int, where: str, minimum: int, maximum: int = MAX_PROFILE_POINTS) -> list:
    """A list of ``minimum``–``maximum`` points of ``dim`` coordinates."""
    if not isinstance(value, list) or not minimum <= len(value) <= maximum:
        raise DocumentError(f"{where}: expected a list of {minimum}–{maximum} points of "
                            f"{dim} numbers")
    return [vector(p, dim, f"{where}[{i}]") for i, p in enumerate(value)]


def colour(value, where: str) -> tuple:
    return vector(value, 3, where, 0.0, 1.0)


def quaternion(value, where: str) -> tuple:
    q = vector(value, 4, where, -1e6, 1e6)
    if math.fsum(c * c for c in q) < 1e-24:
        raise DocumentError(f"{where} = {_show(value)}: a rotation quaternion (w, x, y, z) "
                            "must not be zero; the identity is [1, 0, 0, 0]")
    return q


def get(item: dict, key: str, default):
    """``item[key]``, or ``default`` when the key is missing or null."""
    value = item.get(key)
    return default if value is None else value
