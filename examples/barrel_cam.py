"""A cylindrical (barrel) cam and its offset translating roller, as a part.

The cam (radius 50) turns about z; the roller (radius 5, axis 6 off the cam's axis)
rises by 15 with a 3-4-5 polynomial law, dwells, and returns. The drum is drawn with
its groove cut in it (kinegraph.conjugate.barrel.grooved_drum); the generated flanks
grow on the groove's walls as it turns.

    kinegraph render examples/barrel_cam.py
"""

import math

from kinegraph.conjugate.animate import animate_cam
from kinegraph.conjugate.barrel import grooved_drum
from kinegraph.conjugate.cams import LiftLaw, barrel_cam

lift = LiftLaw.rise_dwell_return(15.0, "polynomial345", rise=math.radians(120),
                                 dwell=math.radians(60), ret=math.radians(120))
cam = barrel_cam(lift, cam_radius=50.0, roller_radius=5.0, roller_length=12.0, grid=(6, 240),
                 offset=6.0)
cam.parts["cam"] = grooved_drum(cam, poses=180)
animation = animate_cam(cam, duration=4.0, fps=24, solid=True, view=(1.63, -0.55, 0.9))
animation.render_settings = {"shading": "flat"}   # sharp edges: no smoothing across them
