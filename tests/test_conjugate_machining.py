"""Material removal: the blank minus the volume the tool swept."""

import math
import warnings

import numpy as np
import pytest

from kinegraph.conjugate import GenericCutter, Motion, solve_envelope
from kinegraph.conjugate.machining import cuboid_blank, cut, cylinder_blank, machine, swept_by_poses
from kinegraph.errors import ConjugateError
from kinegraph.geometry.booleans import intersection
from kinegraph.geometry.mesh import Mesh

BULL = GenericCutter.bull_nose(10, 2, h=12, h1=4)
ARC_PATH = Motion.of(cutter={"a": "12 + 3*t"}, blank={"psi": "0.8*t"})


@pytest.fixture(scope="module")
def groove():
    return solve_envelope(BULL, Motion.of(cutter={"a": "20*t"}), grid=(200, 6),
                          trim_samples=64)


def test_bull_nose_groove_matches_its_closed_form(groove):
    # the block's top is at z = 3, above the corner (z ≤ 2): the groove's cross-section
    # is 2·∫ρ(z)dz over [0, 3] = 22 + 2π, and the two end caps make one tool's volume
    # below z = 3: π∫ρ(z)²dz = π(18 + 6π + 16/3 + 25)
    blank = cuboid_blank((-15, -12, -5), (35, 12, 3))
    part = machine(blank, groove)
    assert part.method == "envelope" and part.poses == 0
    assert part.mesh.is_watertight
    closed = (22 + 2 * math.pi) * 20 + math.pi * (18 + 6 * math.pi + 16 / 3 + 25)
    assert part.removed_volume == pytest.approx(closed, rel=5e-3)
    assert blank.volume - part.mesh.volume == pytest.approx(closed, rel=5e-3)
    # the groove's floor is at z = 0 between the corners: no material left there
    inside = part.mesh.vertices
    assert not np.any((np.abs(inside[:, 1]) < 2.9) & (inside[:, 0] > 1) & (inside[:, 0] < 19)
                      & (inside[:, 2] > 1e-6) & (inside[:, 2] < 3 - 1e-6))


def test_cut_volume_is_blank_minus_its_intersection_with_the_brute_force_sweep():
    cutter = GenericCutter.bull_nose(10, 2, h=5, h1=0)
    res = solve_envelope(cutter, ARC_PATH, grid=(64, 48))
    blank = cuboid_blank((-20, -20, -4), (20, 20, 3))
    part = cut(blank, res)
    # an independent swept volume: 100 tool poses along the motion, unioned
    swept = swept_by_poses(res, cutter.to_mesh(48, 8), poses=100)
    expected = blank.volume - intersection(blank, swept).volume
    assert part.is_watertight
    assert part.volume == pytest.approx(expected, rel=5e-3)
    assert part.volume < blank.volume * 0.999


def test_open_envelope_falls_back_to_tool_poses_with_a_warning(groove):
    res = solve_envelope(BULL, Motion.of(cutter={"a": "20*t"}), grid=(64, 6), trim=False)
    blank = cuboid_blank((-15, -12, -5), (35, 12, 3))
    with pytest.warns(RuntimeWarning, match="union of 30 tool poses"):
        part = machine(blank, res, max_poses=30)
    assert part.method == "poses" and part.poses == 30 and part.mesh.is_watertight
    exact = machine(blank, groove).removed_volume
    assert part.removed_volume == pytest.approx(exact, rel=0.01)
    with pytest.raises(ConjugateError, match="envelope solid cannot be subtracted"):
        machine(blank, res, method="envelope")


def test_partial_cut_grows_with_the_motion(groove):
    blank = cuboid_blank((-15, -12, -5), (35, 12, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        removed = [machine(blank, groove, fraction=f).removed_volume for f in (0.0, 0.4, 1.0)]
    cap = math.pi * (18 + 6 * math.pi + 16 / 3 + 25)
    area = 22 + 2 * math.pi
    assert removed == pytest.approx([cap, cap + 8 * area, cap + 20 * area], rel=5e-3)


def test_blanks_and_their_errors():
    drum = cylinder_blank(20, 30, base=(0, 0, -15), axis="x", segments=64)
    assert drum.is_watertight
    assert drum.bounds == pytest.approx(np.array([(0, -20, -35), (30, 20, 5)]), abs=1e-9)
    with pytest.raises(ConjugateError, match="max > min on every axis"):
        cuboid_blank((0, 0, 0), (1, -1, 1))
    with pytest.raises(ConjugateError, match="axis = 'w'; valid"):
        cylinder_blank(1, 1, axis="w")
    with pytest.raises(ConjugateError, match="the blank must be a closed"):
        cut(Mesh(drum.vertices, drum.triangles[:-1]), None)
