"""Motions given by kinegraph motion curves (spline in-betweening)."""

import numpy as np
import pytest

from kinegraph.conjugate.curves import PiecewiseMotion
from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import solve_envelope
from kinegraph.errors import ConjugateError
from kinegraph.motion import BSpline, Polyline

PATH = BSpline([[0, 0], [8, 6], [16, -4], [24, 4], [30, 0]], degree=3)


def test_bspline_path_is_followed_exactly_and_the_cut_closes():
    motion = PiecewiseMotion.from_sources(cutter={"a": (PATH, 0), "b": (PATH, 1)},
                                          t_range=(0.0, 2.0))
    assert len(motion.pieces) == 2              # the cubic B-spline's two spans
    cutter = GenericCutter.bull_nose(10, 2, h=8, h1=2)
    res = solve_envelope(cutter, motion, grid=(64, 48))
    times = np.linspace(0, 2, 9)
    placed = np.array([res.transform(x)[:2, 3] for x in times])
    assert np.abs(placed - PATH(times / 2)).max() < 1e-9
    assert res.mesh.is_watertight and res.mesh.volume > 0
    d = res.diagnostics()
    assert d["max_residual"] < 1e-9 and d["boundary_edges"] == 0
    half = res.partial_mesh(0.5)
    assert half.is_watertight and 0 < half.volume < res.mesh.volume


def test_a_kink_in_the_motion_is_rejected():
    with pytest.raises(ConjugateError, match="velocity jumps from 2 to 4 at t = 0.5"):
        PiecewiseMotion.from_sources(cutter={"a": Polyline([[0.0], [1.0], [3.0]])})
    with pytest.raises(ConjugateError, match="component 2 of a 2-D BSpline"):
        PiecewiseMotion.from_sources(cutter={"a": (PATH, 2)})


def test_piecewise_motion_checks_the_grid_like_a_smooth_one():
    import pytest

    from kinegraph.conjugate.curves import PiecewiseMotion
    from kinegraph.conjugate.cutter import GenericCutter
    from kinegraph.conjugate.envelope import solve_envelope
    from kinegraph.errors import ConjugateError
    from kinegraph.motion import BSpline

    path = BSpline([[0.0], [4.0], [12.0], [16.0]], degree=2)
    motion = PiecewiseMotion.from_sources({"a": path}, {}, (0.0, 1.0))
    assert len(motion.pieces) == 2
    for grid in ((16, 1), (1, 16), ("x", 4)):
        with pytest.raises(ConjugateError, match=r"grid .*(too small|two integers)"):
            solve_envelope(GenericCutter.ball(10.0, 20.0), motion, grid=grid)
