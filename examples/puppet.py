"""Puppet Theater's puppet: atoms grouped into comps that move together and apart.

Every limb is an atom; the upper and lower arm (and leg) form a comp that swings from
the shoulder (hip), the lower part bending again at the elbow (knee) inside it; the
head nods on its own; the whole puppet is a comp that walks forward. Each motion is
a sequence of per-frame increments, so the parts move separately and, through the
comps, together.

    kinegraph render examples/puppet.py -o out/puppet.mp4
"""

import numpy as np

import kinegraph as kg
from kinegraph.motion import Increments

CLOTH = kg.Material(color=(0.2, 0.45, 0.7), specular=0.2, name="cloth")
SKIN = kg.Material(color=(0.93, 0.76, 0.62), specular=0.15, name="skin")
WOOD = kg.Material(color=(0.55, 0.38, 0.22), specular=0.1, name="wood")


def limb(name: str, length: float, radius: float, material) -> kg.Node:
    """An atom hanging down from its joint (the node's origin), ``length`` long."""
    return kg.Node(name, mesh=kg.cylinder(radius, length, segments=16).translated((0, 0, -length)),
                   material=material)


def jointed(name: str, at, upper: float, lower: float, material) -> tuple:
    """A comp of two atoms: the upper swings at ``at``; the lower, at its end, bends."""
    bend = kg.Node(f"{name}_lower", translation=(0, 0, -upper),
                   children=[limb(f"{name}_shin", lower, 0.13, material)])
    swing = kg.Node(name, translation=at, children=[limb(f"{name}_upper", upper, 0.16, material), bend])
    return swing, bend


head = kg.Node("head", translation=(0, 0, 3.35), children=[
    kg.Node("face", mesh=kg.sphere(0.42, segments=24, rings=12), translation=(0, 0, 0.4), material=SKIN)])
torso = kg.Node("torso", mesh=kg.cuboid((0.8, 0.5, 1.5), center=True), translation=(0, 0, 2.55),
                material=CLOTH)
arms = [jointed(f"{side}_arm", (0, y, 3.2), 0.8, 0.75, SKIN) for side, y in (("left", 0.55), ("right", -0.55))]
legs = [jointed(f"{side}_leg", (0, y, 1.8), 0.9, 0.85, WOOD) for side, y in (("left", 0.22), ("right", -0.22))]
puppet = kg.Node("puppet", children=[torso, head, *(a for a, _ in arms), *(g for g, _ in legs)])
stage = kg.Node("stage", children=[puppet, kg.Node("floor", mesh=kg.grid(14.0, 6.0, 7, 3),
                material=kg.Material(color=(0.8, 0.78, 0.72), specular=0.05, name="boards"))])

STEP = 12        # frames per half stride
SWING = np.radians(2.5)


def swinging(sign: float, strides: int = 4, bend: bool = False) -> Increments:
    """Per-frame rotation about y: forward for STEP frames, back for STEP (a lower limb
    only bends one way: it bends and straightens, ``bend``)."""
    a = sign * SWING
    first = (0.0, abs(a) if bend else a, 0.0)
    second = (0.0, -abs(a) if bend else -a, 0.0)
    seq = Increments(rotation=(0.0, a / 2, 0.0), frames=STEP // 2)   # from rest to the front
    for _ in range(strides):
        seq = seq.then(frames=STEP, rotation=tuple(-x for x in first)).then(
            frames=STEP, rotation=tuple(-x for x in second))
    return seq


animation = kg.Animation(stage, duration=(4 * 2 * STEP + STEP // 2) / 24, fps=24, view=(0.9, -1.0, 0.35),
                         background=((0.75, 0.8, 0.9), (0.98, 0.97, 0.95)))
for (arm, elbow), sign in zip(arms, (+1.0, -1.0)):     # arms swing against the legs
    animation.bind(arm, "increments", swinging(sign))
    animation.bind(elbow, "increments", swinging(sign, bend=True))
for (leg, knee), sign in zip(legs, (-1.0, +1.0)):
    animation.bind(leg, "increments", swinging(sign))
    animation.bind(knee, "increments", swinging(sign, bend=True))
animation.bind(head, "increments", Increments(rotation=(0.0, 0.0, np.radians(1.5)), frames=24).then(
    frames=48, rotation=(0.0, 0.0, -np.radians(1.5))).then(frames=30, rotation=(0.0, 0.0, np.radians(1.2))))
# the whole comp walks forward: a translation increment per frame
animation.bind(puppet, "increments", Increments(translation=(0.05, 0.0, 0.0), frames=4 * 2 * STEP + STEP // 2))
