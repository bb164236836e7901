"""Number and list formatting shared by the text exporters (VRML97, Open Inventor),
and the output-path check every exporter makes before it writes."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.motion.quaternion import quat_to_axis_angle
from kinegraph.vectors import unit_rows


def num(x) -> str:
    """A number as VRML text: short, and never in an exponent form some readers
    reject."""
    x = float(x)
    if abs(x) < 1e-12:
        return "0"
    return f"{x:.7f}".rstrip("0").rstrip(".")


def quoted(text) -> str:
    """A string field (VRML SFString, Inventor SbString): in double quotes, with
    quotes and backslashes escaped — a name like ``my "arm"`` would end it early."""
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


class Names:
    """Unique DEF names: the characters VRML and Inventor allow (letters, digits, _;
    not a digit first), ``_2``, ``_3`` … on repeats, never one of ``reserved`` (the
    names the writer DEFs itself, the format's keywords)."""

    def __init__(self, reserved=()):
        self.used: set = set(reserved)

    def __call__(self, name: str) -> str:
        base = re.sub(r"[^A-Za-z0-9_]", "_", name) or "node"
        if base[0].isdigit():
            base = "_" + base
        out, k = base, 2
        while out in self.used:
            out, k = f"{base}_{k}", k + 1
        self.used.add(out)
        return out


def unit_normals(mesh) -> np.ndarray:
    """A mesh's vertex normals as unit rows (+Z where a normal is zero)."""
    return unit_rows(mesh.vertex_normals, fallback=(0.0, 0.0, 1.0))


def vec(v) -> str:
    return " ".join(num(x) for x in np.asarray(v).reshape(-1))


def rows(a, per_line: int = 4) -> str:
    a = np.asarray(a, dtype=np.float64)
    items = [vec(r) for r in a.reshape(len(a), -1)]
    lines = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return ",\n".join(lines)


def axis_angle(q) -> np.ndarray:
    """(K, 4) quaternions w x y z → (K, 4) VRML/Inventor rotations (axis x y z, angle
    in radians); the identity is "0 0 1 0" (see :func:`quat_to_axis_angle`)."""
    axis, angle = quat_to_axis_angle(np.asarray(q, dtype=np.float64).reshape(-1, 4))
    return np.column_stack([axis, angle])


def continuous_axis_angle(q) -> np.ndarray:
    """Axis-angle rows that do not flip axis between neighbours (an angle near 0 with
    an arbitrary axis would make an interpolator spin)."""
    r = axis_angle(q)
    for i in range(1, len(r)):
        if np.dot(r[i, :3], r[i - 1, :3]) < 0:
            r[i, :3], r[i, 3] = -r[i, :3], -r[i, 3]
    return r


def write_text(path: Path, text: str):
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise FormatError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None


def output_path(path, suffixes, what: str) -> Path:
    """``path`` as a Path, checked before any work: it ends in one of ``suffixes``
    (``what`` names the kind of file, e.g. "a glTF file") and its folder exists."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise FormatError(f"{str(path)!r}: {what} must end in {' or '.join(suffixes)}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FormatError(f"cannot write {str(path)!r}: folder {str(folder)!r} does not exist")
    return path
