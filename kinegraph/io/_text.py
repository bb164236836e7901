"""Number and list formatting shared by the text exporters (VRML97, Open Inventor)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError


def num(x) -> str:
    """A number as VRML text: short, and never in an exponent form some readers
    reject."""
    x = float(x)
    if abs(x) < 1e-12:
        return "0"
    return f"{x:.7f}".rstrip("0").rstrip(".")


def vec(v) -> str:
    return " ".join(num(x) for x in np.asarray(v).reshape(-1))


def rows(a, per_line: int = 4) -> str:
    a = np.asarray(a, dtype=np.float64)
    items = [vec(r) for r in a.reshape(len(a), -1)]
    lines = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return ",\n".join(lines)


def axis_angle(q) -> np.ndarray:
    """(K, 4) quaternions w x y z → (K, 4) VRML rotations (axis x y z, angle rad)."""
    q = np.asarray(q, dtype=np.float64).reshape(-1, 4)
    q = q * np.where(q[:, :1] < 0, -1.0, 1.0)
    angle = 2.0 * np.arccos(np.clip(q[:, 0], -1.0, 1.0))
    s = np.sqrt(np.maximum(1.0 - q[:, 0] ** 2, 0.0))
    axis = np.where(s[:, None] > 1e-9, q[:, 1:] / np.where(s > 1e-9, s, 1.0)[:, None], [0.0, 0.0, 1.0])
    return np.column_stack([axis, np.where(s > 1e-9, angle, 0.0)])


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
