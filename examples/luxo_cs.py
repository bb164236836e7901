"""The PLaSM++ paper's Figure 9: the Luxo storyboard projected into a plane of the
configuration space.

The lamp and its friend of examples/luxo.py, with the units of their degrees of
freedom named (positions in decimetres, angles in degrees) so that the axes say
them. Each actor is a point of its configuration space (the lamp's x, y, z, heading,
a1, a2, a3; the ball's x, y, z, spin); each storyboard segment it plays is an arc of
its behaviour curve there and each event a point. Projected into the plane of two
DOFs, the storyboard's two chains appear: the lamp's events 0-1-2-3-4 and the ball's
5-6-7-8, with the behaviour's key samples marked along the arcs.

    kinegraph storyboard examples/luxo_cs.py --plot-cs x y -o out/luxo_cs.png
    kinegraph storyboard examples/luxo_cs.py --plot-cs a1 a2      # the lamp's hinges
    kinegraph storyboard examples/luxo_cs.py --plot-cs luxo.x friend.x

``x`` names each actor's own x; ``luxo.x`` the lamp's, whoever acts. The script is
also the Luxo film (``kinegraph render examples/luxo_cs.py``).
"""

from dataclasses import replace

import luxo as film

LENGTHS = {"x", "y", "z"}                       # the lamp's and the ball's places, dm
for model in (film.luxo, film.friend):
    model.dofs = [replace(d, unit="dm" if d.name in LENGTHS else "deg") for d in model.dofs]

animation = film.animation
storyboard = film.storyboard
timeline = film.timeline
keyframes = film.keyframes
