"""The bull-nose groove as a machined part: the problem file's block, cut by the
tool as it advances (each frame is the block minus the volume swept so far).

    kinegraph render examples/groove_part.py
    kinegraph conjugate examples/conjugate/bullnose_groove.toml --cut part.stl
"""

from pathlib import Path

from kinegraph.conjugate.animate import animate_cutting
from kinegraph.conjugate.problem import load_problem

problem = load_problem(Path(__file__).parent / "conjugate" / "bullnose_groove.toml")
result = problem.solve(grid=(96, 32))
animation = animate_cutting(result, problem.blank, problem.cutter.to_mesh(48, 12),
                            duration=4.0, fps=24, view=(-0.7, -1.0, 1.0), name="groove")
animation.render_settings = {"shading": "flat"}   # sharp edges: no smoothing across them
