"""The generic cutter moving between two positions given by 24 parameters
(linear in-betweening): a bull-nose end mill (d = 10, r = 2) goes from its start
to its end position by linear in-betweening while the blank turns 40°; the surface
it generates grows frame by frame, trimmed at both ends, inside a translucent blank.

    kinegraph render examples/cutter_path.py
"""

import math

from kinegraph.conjugate.animate import animate_generation
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.conjugate.symbolic import Motion

cutter = GenericCutter.bull_nose(10.0, 2.0, h=10.0, h1=2.0)
motion = Motion.linear(
    cutter_start={"a": 15.0, "b": -10.0, "c": 2.0}, cutter_end={"a": 15.0, "b": 10.0, "c": 2.0},
    blank_start={"psi": 0.0}, blank_end={"psi": math.radians(40)})
result = solve_envelope(cutter, motion, grid=(96, 48))
animation = animate_generation(result, cutter.to_mesh(48, 12), duration=4.0, fps=24)
