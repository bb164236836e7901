"""A cylindrical (barrel) cam and its translating roller.

The cam (radius 50) turns about z; the roller (radius 5) on the fixed x axis rises
by 15 with a 3-4-5 polynomial law, dwells, and returns. The groove flanks grow on
the drum as it turns.

    kinegraph render examples/barrel_cam.py
"""

import math

from kinegraph.conjugate.animate import animate_cam
from kinegraph.conjugate.cams import LiftLaw, barrel_cam

lift = LiftLaw.rise_dwell_return(15.0, "polynomial345", rise=math.radians(120),
                                 dwell=math.radians(60), ret=math.radians(120))
cam = barrel_cam(lift, cam_radius=50.0, roller_radius=5.0, roller_length=12.0, grid=(6, 240))
animation = animate_cam(cam, duration=4.0, fps=24)
