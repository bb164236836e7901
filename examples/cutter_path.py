"""The generic cutter moving between two positions given by 24 parameters
(linear in-betweening): a bull-nose end mill (d = 10, r = 2) goes from its start
to its end position while the blank turns 40°, cutting a curved pocket 4 deep in a
block; each frame is the block minus the volume swept so far.

    kinegraph render examples/cutter_path.py
"""

import math

from kinegraph.conjugate.animate import animate_cutting
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.conjugate.machining import cuboid_blank
from kinegraph.conjugate.symbolic import Motion

cutter = GenericCutter.bull_nose(10.0, 2.0, h=10.0, h1=2.0)
motion = Motion.linear(
    cutter_start={"a": 15.0, "b": -10.0, "c": 2.0}, cutter_end={"a": 15.0, "b": 10.0, "c": 2.0},
    blank_start={"psi": 0.0}, blank_end={"psi": math.radians(40)})
result = solve_envelope(cutter, motion, grid=(96, 48))
blank = cuboid_blank((-2.0, -22.0, -4.0), (32.0, 22.0, 6.0))
animation = animate_cutting(result, blank, cutter.to_mesh(48, 12), duration=4.0, fps=24,
                            view=(0.9, -0.5, 1.3))
animation.render_settings = {"shading": "flat"}   # sharp edges: no smoothing across them
