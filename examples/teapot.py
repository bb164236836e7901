"""The Utah teapot from its 32 bicubic Bézier patches, as parametric surfaces.

Martin Newell's teapot (1975) is the classic test of a surface modeller, and Puppet
Theater showed its teapots too. Each patch is a tensor-product Bézier surface
P(u, v) = Σᵢ Σⱼ Bᵢ(u) Bⱼ(v) Pᵢⱼ over 16 control points (examples/data/teapot.txt);
kinegraph samples each one as a parametric surface, welds the 32 sheets into one
mesh, and shows three teapots — glazed, brass and matte — turning on a table.

    kinegraph render examples/teapot.py -o out/teapot.mp4
    kinegraph still examples/teapot.py --time 1 -o out/teapot.png
"""

from pathlib import Path

import numpy as np

import kinegraph as kg
from kinegraph.geometry import merge
from kinegraph.motion import Increments

DATA = Path(__file__).with_name("data") / "teapot.txt"


def read_patches(path=DATA) -> tuple[list[str], np.ndarray]:
    """The part name and the 4×4×3 control points of each patch in ``path``."""
    names, indices, points = [], [], []
    for line in path.read_text().splitlines():
        fields = line.split()
        if not fields or fields[0].startswith("#"):
            continue
        if fields[0] == "patch":
            names.append(fields[1])
            indices.append([int(k) for k in fields[2:]])
        elif fields[0] == "point":
            points.append([float(x) for x in fields[1:]])
    points = np.array(points)
    return names, points[np.array(indices)].reshape(-1, 4, 4, 3)


def bernstein(t: np.ndarray) -> np.ndarray:
    """The four cubic Bernstein polynomials at ``t``: shape t.shape + (4,)."""
    s = 1.0 - t
    return np.stack([s ** 3, 3 * s * s * t, 3 * s * t * t, t ** 3], axis=-1)


def patch_surface(control: np.ndarray):
    """P(u, v) of one bicubic patch, for kg.parametric_surface."""
    def f(u, v):
        return np.einsum("...i,...j,ijk->...k", bernstein(u), bernstein(v), control)
    return f


def teapot_mesh(steps: int = 12) -> kg.Mesh:
    """The 32 patches sampled ``steps`` × ``steps`` each and welded into one mesh."""
    _, patches = read_patches()
    sheets = [kg.parametric_surface(patch_surface(c), (0.0, 1.0, steps + 1), (0.0, 1.0, steps + 1),
                                    name=f"patch{k}") for k, c in enumerate(patches)]
    return merge(sheets, name="teapot").welded(1e-6)


TEAPOT = teapot_mesh()
glaze = kg.Material(color=(0.2, 0.45, 0.8), specular=0.7, shininess=80.0, name="glaze")
brass = kg.Material(color=(0.78, 0.6, 0.25), specular=0.9, shininess=40.0, name="brass")
matte = kg.Material(color=(0.85, 0.3, 0.25), specular=0.05, name="matte")
pots = [kg.Node(name, mesh=TEAPOT, material=material, translation=(x, 0.0, 0.0), scale=(s, s, s))
        for name, material, x, s in (("glazed", glaze, -4.2, 0.8), ("brass", brass, 0.0, 1.0),
                                     ("matte", matte, 4.0, 0.7))]
table = kg.Node("table", mesh=kg.cuboid((14.0, 7.0, 0.2), center=True), translation=(0, 0, -0.1),
                material=kg.Material(color=(0.55, 0.42, 0.3), specular=0.1, name="wood"))
scene = kg.Node("stage", children=[table, *pots])

animation = kg.Animation(scene, duration=3.0, fps=24, view=(0.3, -1.0, 0.55),
                         background=((0.82, 0.86, 0.92), (0.98, 0.97, 0.95)))
for k, pot in enumerate(pots):  # each turns at its own pace, by per-frame increments
    turn = Increments(rotation=(0.0, 0.0, np.radians(2.5 * (k + 1))), frames=72)
    animation.bind(pot, "increments", turn)
