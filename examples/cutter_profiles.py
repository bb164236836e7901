"""Two generic cutter profiles drawn with their named points: a convex corner
(d = 12, r = 1.5, α = 10°, β = 8°) and a concave one (d = 12, r = −4, α = 60°,
β = 45°). R is where the bottom and side lines meet; the diameter there is d.

    python examples/cutter_profiles.py docs/images/cutter_profiles.png
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from kinegraph.conjugate.cutter import GenericCutter  # noqa: E402

TOOLS = [GenericCutter.from_degrees(12, 1.5, alpha=10, beta=8, h=10, h1=3, name="convex"),
         GenericCutter.from_degrees(12, -4, alpha=60, beta=45, h=16, h1=3, name="concave")]


def draw(path: str) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(6.4, 3.6), dpi=80)
    for ax, tool in zip(axes, TOOLS):
        p = tool.profile(per_arc=32)
        ax.fill_betweenx(p[:, 1], 0, p[:, 0], color="0.85")
        ax.fill_betweenx(p[:, 1], 0, -p[:, 0], color="0.92")
        ax.plot(p[:, 0], p[:, 1], "k", lw=1.5)
        ax.axvline(0, color="0.5", lw=0.6, ls="-.")
        (rx, rz), (sx, sz) = tool.R, tool.S
        ax.plot([0, rx], [0, rz], "C0--", lw=0.8)           # the bottom line up to R
        ax.plot([rx, sx], [rz, sz], "C0--", lw=0.8)         # the side line from R
        for key, (x, z) in tool.points.items():
            ax.plot(x, z, "o", ms=3, color="C3" if key in ("R", "A") else "k")
            ax.annotate(key, (x, z), textcoords="offset points", xytext=(4, -9), fontsize=8)
        ax.set_title(f"{tool.name}: r = {tool.r:g}", fontsize=9)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    draw(sys.argv[1] if len(sys.argv) > 1 else "cutter_profiles.png")
