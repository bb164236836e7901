"""The PLaSM++ paper's Figure 5a: the arm's behaviour as a curve in its configuration
space, beside the arm.

The arm (examples/arm.py) has three rotational degrees of freedom a1, a2, a3, each in
[−180°, 180°]: its configuration space is a cube. Its behaviour is a curve in that
cube — a cubic Bézier here — and playing the animation moves a point along the curve
while the arm takes each configuration the point passes. This scene draws both: the
arm, and on its right the cube with the curve as a tube and a ball at the current
configuration.

    kinegraph render examples/arm_cs.py -o out/arm_cs.mp4
"""

import numpy as np
from arm import hub, model, path_in_cs, table

import kinegraph as kg

SIDE = 120.0                        # the cube's edge in scene units, for 360°
CENTRE = np.array([150.0, 40.0, 60.0])  # beside the arm
EDGE = kg.Material(color=(0.35, 0.35, 0.4), specular=0.1, name="edge")
CURVE = kg.Material(color=(0.85, 0.3, 0.15), specular=0.4, name="curve")
POINT = kg.Material(color=(0.15, 0.35, 0.85), specular=0.6, name="point")


def to_cube(config) -> np.ndarray:
    """Scene coordinates of configurations (…, 3) in degrees."""
    return CENTRE + np.asarray(config, dtype=float) / 360.0 * SIDE


def cube_edges() -> list[kg.Node]:
    """The twelve edges of [−180, 180]³ as thin bars."""
    bars = []
    h = SIDE / 2
    for axis in range(3):
        for a in (-h, h):
            for b in (-h, h):
                size = [0.8, 0.8, 0.8]
                size[axis] = SIDE + 0.8
                where = [a, b]
                where.insert(axis, 0.0)
                bars.append(kg.Node(f"edge{len(bars)}", mesh=kg.cuboid(tuple(size), center=True),
                                    translation=tuple(CENTRE + where), material=EDGE))
    return bars


u = np.linspace(0.0, 1.0, 200)
curve = kg.Node("behaviour", mesh=kg.sweep([(np.cos(a) * 1.6, np.sin(a) * 1.6)
                                            for a in np.linspace(0, 2 * np.pi, 12, endpoint=False)],
                                           to_cube(path_in_cs(u)), samples=200), material=CURVE)
point = kg.Node("configuration", mesh=kg.sphere(3.5, segments=24, rings=12), material=POINT)
space = kg.Node("configuration_space", children=[*cube_edges(), curve, point])
scene = kg.Node("world", children=[table, hub, model, space])

animation = kg.Animation(scene, duration=3.0, fps=24, view=(0.2, -1.0, 0.9),
                         background=((0.93, 0.95, 1.0), (0.72, 0.76, 0.86)))
animation.bind(model, ("a1", "a2", "a3"), path_in_cs, start=0.0, end=3.0)
animation.bind(point, "translation", lambda t: tuple(to_cube(path_in_cs(np.array([t / 3.0]))[0])),
               start=0.0, end=3.0)
