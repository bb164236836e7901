"""Puppet Theater's scissors: a comp of two blades that open and close by increments
while the pair walks across the table along a B-spline path.

Each blade is an atom — an extruded outline with a ring handle — pivoting about the
screw at the comp's origin. Per-frame increments of rotation about the screw open the
blades for 6 frames and close them for 6 (a cut every half second, in 24-frame
sequences of two cuts); the comp follows a B-spline across the table, turned along
its way, and hops a little at each cut.

    kinegraph render examples/scissors.py -o out/scissors.mp4
"""

import numpy as np

import kinegraph as kg
from kinegraph.motion import BSpline, FollowPath, Increments

STEEL = kg.Material(color=(0.72, 0.74, 0.78), specular=0.9, shininess=90.0, name="steel")
RED = kg.Material(color=(0.8, 0.12, 0.1), specular=0.3, name="handle")


def blade(side: float) -> kg.Node:
    """One blade along +x from the screw, its handle ring behind it along −x; ``side``
    (±1) mirrors it across the x axis and stacks it above or below the other."""
    outline = [(0.0, -0.12), (3.6, 0.0), (3.8, 0.05), (0.0, 0.3), (-1.4, 0.22), (-1.4, -0.1)]
    outline = [(x, side * y) for x, y in outline]
    if side < 0:
        outline = outline[::-1]  # keep the outline counter-clockwise
    steel = kg.Node("blade", mesh=kg.extrude(outline, height=0.08), material=STEEL,
                    translation=(0.0, 0.0, 0.08 if side > 0 else 0.0))
    ring = kg.Node("ring", mesh=kg.torus(0.45, 0.1, segments=24, tube_segments=8), material=RED,
                   translation=(-1.85, side * 0.35, 0.08))
    return kg.Node("upper" if side > 0 else "lower", children=[steel, ring])


upper, lower = blade(+1.0), blade(-1.0)
screw = kg.Node("screw", mesh=kg.cylinder(0.12, 0.3, segments=16), material=STEEL)
scissors = kg.Node("scissors", children=[upper, lower, screw], translation=(0.0, 0.0, 0.25))
table = kg.Node("table", mesh=kg.cuboid((16.0, 9.0, 0.2), center=True), translation=(0, 0, -0.1),
                material=kg.Material(color=(0.62, 0.48, 0.34), specular=0.1, name="wood"))
scene = kg.Node("stage", children=[table, scissors])

SNIP = np.radians(3.0)   # per frame: 6 frames open (18°), 6 frames shut
CUTS = 8


def cutting(sign: float) -> Increments:
    """The blade's increments: open by ``sign``·SNIP a frame, then shut, CUTS times."""
    seq = Increments(rotation=(0.0, 0.0, sign * SNIP), frames=6).then(
        frames=6, rotation=(0.0, 0.0, -sign * SNIP))
    for _ in range(CUTS - 1):
        seq = seq.then(frames=6, rotation=(0.0, 0.0, sign * SNIP)).then(
            frames=6, rotation=(0.0, 0.0, -sign * SNIP))
    return seq


animation = kg.Animation(scene, duration=CUTS * 12 / 24, fps=24, view=(0.25, -1.0, 0.8),
                         background=((0.88, 0.9, 0.93), (1.0, 1.0, 1.0)))
animation.bind(upper, "increments", cutting(+1.0))
animation.bind(lower, "increments", cutting(-1.0))
walk = BSpline([[-6.0, -2.5, 0.25], [-3.0, 1.5, 0.6], [0.0, -1.0, 0.25], [3.0, 2.0, 0.6],
                [6.0, -1.5, 0.25]])
animation.bind(scissors, "path", FollowPath(walk, orient=True))
