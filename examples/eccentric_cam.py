"""The thesis's two-dimensional cam: an eccentric circular disc cam (radius 20,
offset 5) turning about z pushes a translating flat-faced follower. In the
follower's frame the disc generates the flat face y2 = 0, its contact points
running over x2 = ±k·cos u (k the offset, u the angle on the disc from its y axis).

    kinegraph render examples/eccentric_cam.py          # the film
    kinegraph still examples/eccentric_cam.py --time 1  # the picture
"""

from kinegraph.conjugate.animate import animate_cam
from kinegraph.conjugate.cams import eccentric_cam

cam = eccentric_cam(radius=20.0, offset=5.0, thickness=8.0, grid=(3, 181))
animation = animate_cam(cam, duration=4.0, fps=24, name="eccentric cam")
