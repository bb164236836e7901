"""The PLaSM++ paper's planar arm, written with kinegraph's PLaSM vocabulary.

Three rotational degrees of freedom a1, a2, a3 (degrees, in [−180, 180]) join four
rods; the arm moves along a cubic Bézier curve in its state space [0, 20 s] × CS,
sampled 18 times (19 samples), and the animation engine interpolates linearly
between samples.

    kinegraph render examples/arm_plasm.py      # the MOVE, as a film
    kinegraph still examples/arm_plasm.py       # a frame

``superimposition`` is the movement as one static object:
``(STRUCT ~ AA:arm ~ AA:CSpath):(Sampling:18)``.
"""

from kinegraph.plasm import (
    AA,
    ANIMATION,
    BEZIER,
    COLOR,
    CUBOID,
    DEF,
    MOVE,
    PI,
    STRUCT,
    XSTRUCT,
    Behaviour,
    R,
    Sampling,
    T,
)
from kinegraph.scene import PerspectiveCamera

# DEF red = Color:<1,0,0>; … (the paper's four colours)
red, green, blue, white = (COLOR(c) for c in ("red", "green", "blue", "white"))

# DEF rod = T:<1,2>:<-1,-18>:(CUBOID:<2,18,1>) — a 2 × 18 × 1 bar hanging down −y
rod = T([1, 2])([-1, -18])(CUBOID([2, 18, 1]))


def DOF(alpha):
    """DEF DOF (alpha::IsReal) = T:2:-18 ~ R:<1,2>:(PI/180 * alpha): go to the end of
    the rod, then turn by alpha degrees about z."""
    return T(2)(-18) @ R([1, 2])(PI / 180 * alpha)


@DEF(a1=(-180, 180), a2=(-180, 180), a3=(-180, 180), units="deg")
def arm(a1, a2, a3):
    """DEF arm (a1,a2,a3::IsReal) = STRUCT:< rod, DOF:a1, rod, DOF:a2, rod, DOF:a3, rod >"""
    return STRUCT([rod, DOF(a1), rod, DOF(a2), rod, DOF(a3), rod])


@DEF(a1=(-180, 180), a2=(-180, 180), a3=(-180, 180), units="deg")
def Arm(a1, a2, a3):
    """The coloured arm: XSTRUCT:< red,Rod, DOF:a1, green,Rod, DOF:a2, blue,Rod,
    DOF:a3, white,Rod >"""
    return XSTRUCT([red, rod, DOF(a1), green, rod, DOF(a2), blue, rod, DOF(a3), white, rod])


# The movement in configuration space [−180, 180]³.
CSpath = BEZIER([[0, 0, 0], [150, -120, 90], [-90, 160, -150], [60, 45, 135]])

# Superimposition: every sampled configuration of the arm at once.
superimposition = STRUCT(AA(arm)(AA(CSpath)(Sampling(18))))

# The behaviour is a cubic Bézier in [0, t] × CS — the time component is the
# first coordinate; DEF t1 = 10; DEF t2 = t1 + 5; the motion ends at 20 s.
t1 = 10
t2 = t1 + 5
Motion = BEZIER([[0, 0, 0, 0], [t1, 150, -120, 90], [t2, -90, 160, -150], [20, 60, 45, 135]])
behaviour = Behaviour.from_curve(Motion, Sampling(18), name="arm motion")

# DEF Animation = MOVE:Arm:Behaviour — seen from above, like the paper's figures
camera = PerspectiveCamera(fov=0.7, position=(19.0, -75.0, 120.0), target=(19.0, -36.0, 0.0))
move = MOVE(Arm, behaviour, name="arm motion")
animation = ANIMATION([move], camera=camera, name="arm")
# `kinegraph still --superimpose` draws every sample at once, in colour
keyframes = list(move.times)
