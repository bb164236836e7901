"""The PLaSM++ paper's planar arm (docs/algorithms.md#behaviours), with kinegraph's Python API.

Four rods — red, green, blue, white — joined by three rotational degrees of freedom
a1, a2, a3 (degrees, as in the paper). The arm is a parametric Model: a function from
a configuration to a Node tree. Its behaviour is a cubic Bézier curve in configuration
space [−180, 180]³, followed over three seconds.

    kinegraph render examples/arm.py -o out/arm.mp4
"""

import numpy as np

import kinegraph as kg
from kinegraph.motion import Bezier, quat_from_axis_angle
from kinegraph.scene import COLORS, DOF

ROD = kg.cuboid((2.0, 20.0, 2.0), center=True).translated((0.0, 10.0, 0.0))  # 20 long, along +y
JOINT_OFFSET = 18.0  # each joint sits 18 units up the previous rod (the paper's T:2:18)


def arm(a1=0.0, a2=0.0, a3=0.0):
    """The arm at one configuration (angles in degrees), rods in the x–y plane.

    As in the paper's STRUCT, each joint transform applies to everything after it:
    rod1 holds joint1, which holds rod2 and joint2, and so on to the white rod4.
    """
    colours = ("red", "green", "blue", "white")
    rods = [kg.Node(f"rod{k + 1}", mesh=ROD, material=kg.Material(color=COLORS[c], name=c))
            for k, c in enumerate(colours)]
    for k, angle in enumerate((a1, a2, a3)):
        joint = kg.Node(f"joint{k + 1}", translation=(0.0, JOINT_OFFSET, 0.0),
                        rotation=quat_from_axis_angle((0.0, 0.0, 1.0), np.radians(angle)),
                        children=[rods[k + 1]])
        rods[k].add(joint)
    return kg.Node("arm", children=[rods[0]])


model = kg.Model("arm", arm, dofs=[DOF(name, (-180.0, 180.0), 0.0, "deg")
                                    for name in ("a1", "a2", "a3")])

# The behaviour: a cubic Bézier in configuration space (degrees).
path_in_cs = Bezier([[0.0, 0.0, 0.0], [90.0, -60.0, 30.0], [-45.0, 120.0, -90.0],
                     [60.0, 45.0, 150.0]])

# A table under the arm and a hub at its shoulder give the motion a place to happen.
table = kg.Node("table", mesh=kg.disc(80.0, 96).translated((0.0, 0.0, -1.05)),
                material=kg.Material(color=(0.86, 0.84, 0.80), specular=0.05, name="table"))
hub = kg.Node("hub", mesh=kg.cylinder(2.5, 2.2, 32).translated((0.0, 0.0, -1.05)),
              material=kg.Material(color=(0.3, 0.3, 0.32), name="hub"))
scene = kg.Node("world", children=[table, hub, model])
camera = kg.PerspectiveCamera(fov=np.radians(42), position=(-10.0, -62.0, 88.0),
                              target=(-18.0, 32.0, 0.0))
animation = kg.Animation(scene, duration=3.0, fps=24, camera=camera,
                         background=((0.93, 0.95, 1.0), (0.72, 0.76, 0.86)))
animation.bind(model, ("a1", "a2", "a3"), path_in_cs, start=0.0, end=3.0)
