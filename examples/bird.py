"""Puppet Theater's bird: typed polygons, wings flapping by increments, flight on a path.

The body and both wings are typed polygons (vertices and faces entered by hand, each
face with its colour), the way Puppet Theater's students built their models. The
wings are atoms of the bird comp; each flaps by per-frame increments of rotation about
the body's long axis, in 24-frame sequences (12 frames up, 12 down), while the whole
bird flies along a B-spline path, turned along its direction of travel.

    kinegraph render examples/bird.py -o out/bird.mp4
"""

import numpy as np

import kinegraph as kg
from kinegraph.motion import BSpline, FollowPath, Increments

FEATHER, BREAST, BEAK, WING = (0.32, 0.36, 0.5), (0.85, 0.55, 0.3), (0.95, 0.75, 0.15), (0.45, 0.5, 0.68)

# The body, +x forward: a diamond-section spindle from the tail (x = −1.6) to the
# beak (x = 1.7), its top in feathers, its belly in the breast colour.
body = kg.polyhedron(
    [(-1.6, 0.0, 0.1), (-0.6, 0.0, 0.45), (0.6, 0.0, 0.4), (1.1, 0.0, 0.2),   # 0–3 the ridge
     (-0.6, 0.42, 0.0), (0.6, 0.38, 0.0), (-0.6, -0.42, 0.0), (0.6, -0.38, 0.0),  # 4–7 the sides
     (-0.6, 0.0, -0.35), (0.6, 0.0, -0.3), (1.7, 0.0, 0.1)],                  # 8–9 keel, 10 beak
    [(0, 4, 1), (1, 4, 5, 2), (2, 5, 3), (0, 1, 6), (1, 2, 7, 6), (2, 3, 7),   # top
     (0, 8, 4), (4, 8, 9, 5), (5, 9, 3), (0, 6, 8), (6, 7, 9, 8), (7, 3, 9),   # belly
     (3, 5, 10), (3, 10, 7), (9, 10, 5), (9, 7, 10)],                          # beak
    colors=[FEATHER] * 6 + [BREAST] * 6 + [BEAK] * 4, name="body")


def wing(side: float) -> kg.Mesh:
    """One wing, a flat fan of three typed triangles from the shoulder (y = 0) out to
    y = 2.6·side, wound so that its top faces up."""
    tip = [(0.5, 0.0, 0.0), (-0.5, 0.0, 0.0), (-0.9, 1.2, 0.0), (0.1, 2.6, 0.0), (0.55, 1.4, 0.0)]
    pts = [(x, y * side, z) for x, y, z in tip]
    faces = [(0, 1, 2), (0, 2, 4), (4, 2, 3)]
    if side < 0:
        faces = [f[::-1] for f in faces]
    return kg.polyhedron(pts, faces, colors=[WING, WING, FEATHER], name="wing")


left = kg.Node("left_wing", mesh=wing(+1.0), translation=(0.0, 0.3, 0.15))
right = kg.Node("right_wing", mesh=wing(-1.0), translation=(0.0, -0.3, 0.15))
bird = kg.Node("bird", children=[kg.Node("body", mesh=body), left, right])
sky_floor = kg.Node("meadow", mesh=kg.grid(40.0, 24.0, 8, 5), translation=(0.0, 0.0, -2.0),
                    material=kg.Material(color=(0.45, 0.62, 0.35), specular=0.02, name="grass"))
scene = kg.Node("stage", children=[sky_floor, bird])

FLAP = np.radians(5.0)  # per frame: 12 frames up (60°), 12 down — one 24-frame beat
BEATS = 4


def flapping(sign: float) -> Increments:
    beats = Increments(rotation=(sign * FLAP, 0.0, 0.0), frames=12).then(
        frames=12, rotation=(-sign * FLAP, 0.0, 0.0))
    for _ in range(BEATS - 1):
        beats = beats.then(frames=12, rotation=(sign * FLAP, 0.0, 0.0)).then(
            frames=12, rotation=(-sign * FLAP, 0.0, 0.0))
    return beats


animation = kg.Animation(scene, duration=BEATS * 24 / 24, fps=24, view=(0.35, -1.0, 0.45),
                         background=((0.55, 0.72, 0.95), (0.95, 0.97, 1.0)))
animation.bind(left, "increments", flapping(+1.0))     # the left wing's tip rises first
animation.bind(right, "increments", flapping(-1.0))
flight = BSpline([[-14.0, -4.0, 1.0], [-7.0, 3.0, 3.5], [0.0, -2.0, 2.0], [7.0, 4.0, 4.5],
                  [14.0, -2.0, 3.0]])
animation.bind(bird, "path", FollowPath(flight, orient=True))
# The camera follows the bird, a little behind its moves (a critically damped spring).
animation.camera_follow(bird, smoothing=0.15, distance=16.0)
