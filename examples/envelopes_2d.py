"""Envelopes in the plane, as the thesis opens: a circle is the envelope of a moving
line, and a line is the envelope of a moving circle. Both are solved by kinegraph's
envelope solver (the plane curves extruded along z) and drawn with their families.

* A line at distance ρ = 10 from the origin turning about it: x·cos t + y·sin t = ρ.
  Its envelope is the circle x² + y² = ρ².
* A circle of radius 4 rolling along x with its centre at height 4: its envelopes
  are the lines y = 0 and y = 8.

    python examples/envelopes_2d.py docs/images/envelopes_2d.png
"""

import math
import sys

import numpy as np

from kinegraph.conjugate import Motion, solve_envelope
from kinegraph.conjugate.symbolic import Surface

RHO, RADIUS = 10.0, 4.0


def circle_from_lines(samples: int = 90):
    """Envelope points (K, 3) of the turning line, and the solution."""
    line = Surface.from_expressions("u", "0", "v", (-30.0, 30.0), (0.0, 1.0), name="line")
    motion = Motion.of(cutter={"psi": "t", "a": f"-{RHO}*sin(t)", "b": f"{RHO}*cos(t)"})
    res = solve_envelope(line, motion, grid=(3, samples), t_range=(0.0, 2 * math.pi),
                         solve="u", trim=False)
    return res.contact_points(), res


def lines_from_circle(samples: int = 40):
    """Envelope points (K, 3) of the rolling circle, and the solution."""
    circle = Surface.from_expressions(f"{RADIUS}*cos(v)", f"{RADIUS}*sin(v)", "u",
                                      (0.0, 1.0), (0.0, 2 * math.pi), periodic_v=True,
                                      flip_normal=True, name="circle")
    motion = Motion.of(cutter={"a": "20*t", "b": f"{RADIUS}"})
    res = solve_envelope(circle, motion, grid=(3, samples), t_range=(0.0, 1.0), trim=False)
    return res.contact_points(), res


def draw(path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(7.2, 3.4), dpi=64)
    pts, _ = circle_from_lines(48)
    s = np.linspace(-16, 16, 2)
    for t in np.linspace(0, 2 * math.pi, 24, endpoint=False):
        foot = RHO * np.array([-math.sin(t), math.cos(t)])
        d = np.array([math.cos(t), math.sin(t)])
        left.plot(foot[0] + s * d[0], foot[1] + s * d[1], color="0.7", lw=0.7)
    left.plot(pts[:, 0], pts[:, 1], ".", color="C1", ms=4)
    left.set_title("circle: envelope of a turning line", fontsize=9)
    pts, _ = lines_from_circle(21)
    ang = np.linspace(0, 2 * math.pi, 60)
    for x in np.linspace(0, 20, 11):
        right.plot(x + RADIUS * np.cos(ang), RADIUS + RADIUS * np.sin(ang), color="0.7", lw=0.7)
    right.plot(pts[:, 0], pts[:, 1], ".", color="C1", ms=4)
    right.set_title("lines: envelope of a moving circle", fontsize=9)
    for ax in (left, right):
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    left.set_xlim(-16, 16)
    left.set_ylim(-16, 16)
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    draw(sys.argv[1] if len(sys.argv) > 1 else "envelopes_2d.png")
