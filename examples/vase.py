"""Puppet Theater's volume sweeping and incremental motion (docs/algorithms.md#incremental-motion).

A profile drawn beside the axis — (radius, height) points — is revolved into a vase.
The vase then spins by per-frame increments over two 24-frame sequences (the second
spins faster and starts to grow), while it follows a cubic B-spline path whose
crowded control points slow it down near the middle of the stage.

    kinegraph render examples/vase.py -o out/vase.mp4
"""

import numpy as np

import kinegraph as kg
from kinegraph.motion import BSpline, CatmullRom, FollowPath, Increments

# The drawn points: foot, belly, neck and lip. A Catmull–Rom spline through them gives
# a smooth outline; the profile starts and ends on the axis, so the revolved surface is
# closed (a solid vase).
DRAWN = [(0.9, 0.0), (1.0, 0.15), (1.5, 0.9), (1.6, 1.5), (1.2, 2.3), (0.7, 2.8),
         (0.75, 3.3), (0.95, 3.6)]
outline = CatmullRom(DRAWN)(np.linspace(0, len(DRAWN) - 1, 48))
PROFILE = [(0.0, 0.0), *map(tuple, outline), (0.0, 3.6)]
vase_mesh = kg.revolve(PROFILE, segments=64, name="vase")

glaze = kg.Material(color=(0.15, 0.45, 0.75), specular=0.6, shininess=60.0, name="glaze")
floor = kg.Material(color=(0.85, 0.82, 0.76), specular=0.05, name="floor")

vase = kg.Node("vase", mesh=vase_mesh, material=glaze)
ground = kg.Node("ground", mesh=kg.grid(16.0, 10.0, 8, 5),
                 material=floor)
scene = kg.Node("stage", children=[ground, vase])

# Two 24-frame sequences: 7.5°/frame, then 15°/frame while growing 0.5 %/frame.
spin = Increments(rotation=(0.0, 0.0, np.radians(7.5)), frames=24).then(
    frames=24, rotation=(0.0, 0.0, np.radians(15.0)), scale=(1.005, 1.005, 1.005))

# Control points crowd near the middle: the vase slows down there.
path = BSpline([[-6.0, -2.0, 0.0], [-3.0, 2.0, 0.0], [-0.4, 0.3, 0.0], [0.0, 0.0, 0.0],
                [0.4, -0.3, 0.0], [3.0, -2.0, 0.0], [6.0, 2.0, 0.0]], degree=3)

camera = kg.PerspectiveCamera(fov=np.radians(40), position=(0.0, -17.0, 8.0),
                              target=(0.0, 0.0, 1.4))
animation = kg.Animation(scene, fps=24, camera=camera,
                         background=((0.98, 0.96, 0.92), (0.80, 0.78, 0.74)))
animation.bind(vase, "increments", spin, start=0.0)                  # 48 frames = 2 s
animation.bind(vase, "path", FollowPath(path), start=0.0, end=2.0)
