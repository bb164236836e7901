"""A Luxo-style lamp and its friend, the PLaSM++ paper's closing example, in kinegraph's
PLaSM vocabulary.

The lamp (base, two jointed rods with hinges, a head of truncated cones) and a ball
are parametric models (DEF). Their segments are timed by the
Luxo storyboard (``luxo_storyboard.toml`` here; docs/algorithms.md#luxo-storyboard):
average timing, 10 behaviour samples per segment (Sampling(10): 11 key samples),
and a non-linear Bézier sub-timing on segment 7→8 (slow start, fast finish).

    kinegraph render examples/luxo.py
    kinegraph still --superimpose examples/luxo.py    # all segment key-frames at once

``animation`` is the film; ``keyframes`` the segment key-frame times (seconds).
Lengths are in decimetres of a desk lamp; angles in degrees.
"""

from pathlib import Path

import numpy as np

from kinegraph.animation import Framed
from kinegraph.plasm import (
    ANIMATION,
    BEZIER,
    COLOR,
    CONS,
    COS,
    CUBOID,
    CYLINDER,
    DEF,
    EMBED,
    JOIN,
    MAP,
    MKPOL,
    MOVE,
    PI,
    REPEAT,
    S1,
    SIN,
    SIZE,
    SPHERE,
    STRUCT,
    TOP,
    TORUS,
    TRUNCONE,
    UKPOL,
    XSTRUCT,
    Q,
    R,
    S,
    T,
    behaviour,
    keyframe_times,
)
from kinegraph.scene import AmbientLight, DirectionalLight, PerspectiveCamera, SpotLight
from kinegraph.storyboard import Storyboard

DEG = PI / 180


# --------------------------------------------------------- the geometry toolbox
def circle(a):
    """PLaSM's DEF circle (a)(r)(n) =
    (S:<1,2>:<r,r> ~ JOIN):(MAP:([cos,sin]~s1):((Q~#:n):(a/n)))
    — the convex n-gon of radius r (a 2D cell)."""
    return lambda r: lambda n: (S([1, 2])([r, r]) @ JOIN)(MAP(CONS([COS, SIN]) @ S1)((Q @ REPEAT(n))(a / n)))


# hinge plate: a disc round the pin joined to a tab, 0.5 thick, turned upright so the
# pin runs along y; (MKPOL ~ UKPOL) rebuilds it from its cells, as in the paper
hinge2D = JOIN([circle(2 * PI)(1.2)(20), T(1)(-1.2)(CUBOID([2.4, 2.5]))])
hinge = T(2)(0.25)(R([2, 3])(PI / 2)((MKPOL @ UKPOL)(hinge2D * Q(0.5))))
pin = T(2)(0.8)(R([2, 3])(PI / 2)(CYLINDER([0.35, 1.6])(12)))
maleJoint = STRUCT([hinge], name="male_joint")                  # pin at the origin, tab up
femaleJoint = STRUCT([R([3, 1])(PI), T(2)(-0.55), hinge, T(2)(1.1), hinge, T(2)(-0.55), pin],
                     name="female_joint")                      # two plates, tab down

rodLength = 7.0
rod = T([1, 2])([-0.3, -0.3])(CUBOID([0.6, 0.6, rodLength]))
# DEF JointedRod = maleJoint TOP rod TOP femaleJoint: pin to pin is rodLength + 2·2.5
JointedRod = TOP([maleJoint, rod, femaleJoint])
jointOffset = 2.5
pinToPin = rodLength + 2 * jointOffset

basisRadius, basisHeight = 3.5, 0.8
basis = TOP([circle(2 * PI)(basisRadius)(32) * Q(basisHeight), femaleJoint])
basisPin = SIZE(3)(circle(2 * PI)(basisRadius)(8) * Q(basisHeight)) + jointOffset

# DEF head = STRUCT~[K:maleJoint, K:(T:3:5), embed:1~circle:(2*PI):4, TrunCone:<…>,
#                    K:(T:3:8), TrunCone:<…>] — a neck and a shade of truncated cones
head = STRUCT([maleJoint, T(3)(jointOffset), EMBED(1)(circle(2 * PI)(1.0)(24)),
               TRUNCONE([1.0, 1.2, 1.5])(24), T(3)(1.5), TRUNCONE([1.2, 3.4, 3.0])(32),
               T(3)(0.9), SPHERE(0.9)([8, 16])], name="head")

grey, orange, cream = COLOR([0.35, 0.35, 0.4]), COLOR([0.95, 0.55, 0.15]), COLOR([0.97, 0.95, 0.85])


@DEF(x=(-30, 30), y=(-30, 30), z=(0, 20), heading=(-360, 360),
     a1=(-180, 180, -25), a2=(-180, 180, 80), a3=(-180, 180, 80))
def luxo(x, y, z, heading, a1, a2, a3):
    """The lamp at (x, y, z) turned by ``heading`` about z; a1, a2, a3 are the base,
    elbow and head hinges (degrees, 0 = straight up; positive leans forward, +x)."""
    return XSTRUCT([T([1, 2, 3])([x, y, z]), R([1, 2])(heading * DEG),
                    grey, basis,
                    T(3)(basisPin), R([3, 1])(a1 * DEG), orange, JointedRod,
                    T(3)(pinToPin), R([3, 1])(a2 * DEG), JointedRod,
                    T(3)(pinToPin), R([3, 1])(a3 * DEG), cream, head], name="luxo")


ballRadius = 1.5
ball = STRUCT([SPHERE(ballRadius)([12, 24])], name="ball")
stripe = R([1, 3])(PI / 2)(TORUS([ballRadius - 0.12, ballRadius + 0.18])([6, 32]))


@DEF(x=(-30, 30), y=(-30, 30), z=(0, 20), spin=(-2500, 2500))
def friend(x, y, z, spin):
    """A striped ball resting on the floor at (x, y) lifted by z, rolled by ``spin``
    degrees about the y axis."""
    return XSTRUCT([T([1, 2, 3])([x, y, z + ballRadius]), R([3, 1])(spin * DEG),
                    COLOR("blue"), ball, COLOR("red"), stripe], name="friend")


floor = T([1, 2, 3])([-20, -13, -0.2])(CUBOID([40, 26, 0.2]))


# --------------------------------------------------------- behaviours (CS paths)
def path(*points):
    """A Bézier CS curve through the given configurations (the paper's
    ``(Bezier ~ AA:XCAT):<…>``): degree = number of points − 1."""
    return BEZIER([list(p) for p in points])


def roll(x0, x1):
    """Degrees a ball of radius ballRadius turns rolling from x0 to x1."""
    return (x1 - x0) / ballRadius / DEG


# luxo: x, y, z, heading, a1, a2, a3
CSpath_0_1 = path([-14, 0, 0, 0, -25, 80, 80], [-11, 0, 9, 0, -5, 40, 60],
                  [-7, 0, 9, 0, -5, 40, 60], [-4, 0, 0, 0, -25, 80, 80])
CSpath_1_2 = path([-4, 0, 0, 0, -25, 80, 80], [-4, 0, 0, 70, -35, 95, 40],
                  [-4, 0, 0, -70, -15, 60, 110], [-4, 0, 0, 0, -25, 80, 80])
CSpath_2_3 = path([-4, 0, 0, 0, -25, 80, 80], [-4, 0, 0, -30, -30, 90, 70],
                  [-4, 0, 0, -50, -25, 80, 80])
CSpath_3_4 = path([-4, 0, 0, -50, -25, 80, 80], [-3, -1, 7, -50, -5, 40, 60],
                  [-2, -3, 7, -50, -5, 40, 60], [-1, -4, 0, -50, -25, 80, 100])
# friend: x, y, z, spin
CSpath_5_6 = path([16, 5, 0, 0], [8, 5, 0, roll(16, 8)], [3, 5, 0, roll(16, 3)])
CSpath_6_7 = path([3, 5, 0, roll(16, 3)], [-2, 11, 0, roll(16, -5)],
                  [-14, 4, 0, roll(16, -16)], [-10, -5, 0, roll(16, -24)])
CSpath_7_8 = path([-10, -5, 0, roll(16, -24)], [-6, -7, 6, roll(16, -28)],
                  [-1, -8, 6, roll(16, -32)], [2, -9, 0, roll(16, -36)])

# --------------------------------------------------------- storyboard and film
storyboard = Storyboard.from_toml(Path(__file__).with_name("luxo_storyboard.toml"))
timeline = storyboard.schedule("average")

# DEF SceneAnimation = ANIMATION:< MOVE:mobileLuxo:(behaviour:<…>:CSpath_0_1:10), … >
# Each behaviour spans [0, 1] in time; the timeline stretches it over its segment and
# applies the segment's sub-timing (7→8: Bézier [0, 0.1, 0.6, 1]).
samples = 10
moves = [
    MOVE(luxo, behaviour([0, 1], CSpath_0_1, samples), name="luxo jumps in"),
    MOVE(luxo, behaviour([0, 1], CSpath_1_2, samples), name="luxo looks around"),
    MOVE(luxo, behaviour([0, 1], CSpath_2_3, samples), name="luxo turns to the friend"),
    MOVE(luxo, behaviour([0, 1], CSpath_3_4, samples), name="luxo hops after the friend"),
    MOVE(friend, behaviour([0, 1], CSpath_5_6, samples), name="friend rolls in"),
    MOVE(friend, behaviour([0, 1], CSpath_6_7, samples), name="friend circles luxo"),
    MOVE(friend, behaviour([0, 1], CSpath_7_8, samples), name="friend bounces away"),
]
# The camera keeps the lamp and the ball in the picture at every frame, jumps included:
# the union of their bounds over the whole film, seen from in front and a little above.
camera = Framed(["luxo/luxo", "luxo/friend"], samples=97, view=(0.14, -1.0, 0.32), margin=1.0)
animation = ANIMATION(moves, timeline, static=[COLOR([0.8, 0.78, 0.72]), floor], camera=camera,
                      name="luxo")
animation.background = ((0.75, 0.85, 0.95), (1.0, 1.0, 1.0))

# The lamp's own light: a spot in the head's shade, in front of the bulb, placed and
# aimed by the head's pose at every time — read from the same motion evaluated
# without lights (light bindings are evaluated before the poses they would follow)
# — casting the lamp's and the ball's shadows on the table; a key light from above
# and in front casts too, and a fill and some ambient light keep the shadows readable.
pose = ANIMATION(moves, timeline, static=[floor], camera=PerspectiveCamera(), name="luxo pose")
bulb = np.array([0.0, 0.0, 5.9, 1.0])   # in the head's frame, whose +z the shade faces
_heads = {}


def head_matrix(t):
    """The world matrix of the lamp's head at ``t`` seconds (the last few kept)."""
    t = min(max(float(t), 0.0), float(pose.duration))
    if t not in _heads:
        frame = pose.evaluate(t)
        row = next(i for i, p in enumerate(frame.instance_paths) if p.endswith("/head"))
        if len(_heads) > 8:
            _heads.clear()
        _heads[t] = np.asarray(frame.world_matrices[row], dtype=np.float64)
    return _heads[t]


def spot_position(t):
    return tuple((head_matrix(t) @ bulb)[:3])


def spot_direction(t):
    axis = head_matrix(t)[:3, 2]
    return tuple(axis / np.linalg.norm(axis))


spot = SpotLight(position=spot_position(0.0), direction=spot_direction(0.0),
                 angle=np.radians(42), blend=0.35, color=(1.0, 0.93, 0.8), intensity=1.1,
                 attenuation=(1.0, 0.0, 0.004), name="luxo bulb", cast_shadows=True)
animation.lights = (AmbientLight(intensity=0.35),
                    DirectionalLight(direction=(0.35, 0.45, -1.0), intensity=0.65, name="key",
                                     cast_shadows=True),
                    DirectionalLight(direction=(0.7, -0.4, -0.3), intensity=0.2, name="fill"),
                    spot)
animation.bind(spot, "position", spot_position)
animation.bind(spot, "direction", spot_direction)

# the segment key-frames (start and end of every segment), for superimposition
keyframes = keyframe_times(animation)
