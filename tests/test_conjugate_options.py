"""The envelope solver's options: checked once, with errors naming the option and
its valid range; the same solution whichever door the options come in by."""

import dataclasses

import numpy as np
import pytest

from kinegraph.conjugate.cutter import GenericCutter
from kinegraph.conjugate.envelope import EnvelopeOptions, solve_envelope, solve_with
from kinegraph.conjugate.symbolic import Motion
from kinegraph.errors import ConjugateError, KinegraphError

BALL = GenericCutter.ball(8, 6)
ALONG_X = Motion.of(cutter={"a": "10*t"})


@pytest.mark.parametrize("option, value, message", [
    ("grid", (1, 8), r"grid \(1, 8\) is empty or too small"),
    ("grid", ("x", 8), r"grid .* must be two integers"),
    ("grid", 8, r"grid 8 must be two integers"),
    ("t_range", (1.0, 0.0), r"time range \[1.0, 0.0\] must be finite with start < end"),
    ("t_range", (0.0, float("inf")), r"must be finite with start < end"),
    ("t_range", "soon", r"t_range 'soon' must be two numbers \(start, end\) in seconds"),
    ("solve", "w", r"solve = 'w': .* 'u' or 'v'"),
    ("scan", 3, r"scan = 3: .*valid: an integer ≥ 4"),
    ("scan", "many", r"scan = 'many' must be an integer ≥ 4"),
    ("trim", "yes", r"trim = 'yes' must be true or false"),
    ("kinds", ("corner", "tip"), r"kinds = .*unknown segment kind\(s\) \['tip'\]; valid: one or "
                                 r"more of bottom, corner, side, shank, top"),
    ("kinds", (), r"kinds = \(\): no segment kind"),
    ("slide_tol", -1e-9, r"slide_tol = -1e-09: valid: a finite relative tolerance ≥ 0"),
    ("singular_tol", float("nan"), r"singular_tol = nan: valid: a finite relative tolerance"),
    ("trim_samples", 0, r"trim_samples = 0: .*valid: an integer ≥ 1"),
    ("use_disk_cache", None, r"use_disk_cache = None must be true or false"),
    ("trim_ends", (True,), r"trim_ends = \(True,\) must be two booleans"),
])
def test_a_bad_option_is_refused_by_name_with_its_valid_range(option, value, message):
    with pytest.raises(ConjugateError, match=message) as caught:
        EnvelopeOptions(**{option: value})
    assert isinstance(caught.value, KinegraphError)
    # solve_envelope checks the same way, before any work
    if option not in ("trim_ends",):
        with pytest.raises(ConjugateError, match=message):
            solve_envelope(BALL, ALONG_X, **{option: value})


def test_options_are_normalized_once_and_frozen():
    opts = EnvelopeOptions(grid=(np.int64(16), 8.0), t_range=(0, 2), scan=np.int32(12),
                           kinds="corner", trim=np.bool_(False), slide_tol=0)
    assert opts.grid == (16, 8) and all(type(n) is int for n in opts.grid)
    assert opts.t_range == (0.0, 2.0) and all(type(x) is float for x in opts.t_range)
    assert opts.scan == 12 and type(opts.scan) is int
    assert opts.kinds == ("corner",)
    assert opts.trim is False and opts.slide_tol == 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.scan = 64
    # a changed copy is checked again
    with pytest.raises(ConjugateError, match="scan = 2"):
        dataclasses.replace(opts, scan=2)


def test_solve_with_options_gives_the_same_surface_as_the_keywords():
    kw = dict(grid=(24, 10), t_range=(0.0, 0.5), scan=16, trim_samples=8)
    a = solve_envelope(BALL, ALONG_X, **kw)
    b = solve_with(BALL, ALONG_X, EnvelopeOptions(**kw))
    assert a.mesh.triangle_count > 0
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
    assert np.array_equal(a.mesh.triangles, b.mesh.triangles)
    assert np.array_equal(a.patches[0].roots, b.patches[0].roots, equal_nan=True)
    with pytest.raises(ConjugateError, match="options must be EnvelopeOptions, not dict"):
        solve_with(BALL, ALONG_X, kw)


def test_a_kind_the_cutter_lacks_is_still_reported_by_the_cutter():
    flat = GenericCutter.flat(10, 5)
    kinds = [s.kind for s in flat.segments]
    missing = next(k for k in ("corner", "shank", "bottom") if k not in kinds)
    with pytest.raises(ConjugateError, match=rf"has no segment of kind\(s\) \('{missing}',\)"):
        solve_envelope(flat, ALONG_X, grid=(8, 8), kinds=(missing,))


def test_the_public_names_stay_where_they_were():
    import kinegraph.conjugate as conjugate
    from kinegraph.conjugate import envelope

    for name in ("solve_envelope", "EnvelopeResult", "EnvelopeOptions"):
        assert getattr(conjugate, name) is getattr(envelope, name)
    for name in ("CompositeEnvelopeResult", "PatchSolution", "Sheet", "assemble",
                 "ENVELOPE_COLOR", "TRIM_COLOR"):
        assert hasattr(envelope, name)
    assert issubclass(envelope.CompositeEnvelopeResult, envelope.EnvelopeResult)


@pytest.mark.parametrize("options, message", [
    ({"grid": (float("inf"), 10)}, "must be two integers"),
    ({"grid": (2.9, 10)}, "must be two integers"),
    ({"scan": float("inf")}, "must be an integer"),
    ({"scan": 2.9}, "must be an integer"),
    ({"scan": 10**9}, "at most 1024"),
    ({"trim_samples": 10**9}, "at most 100000"),
])
def test_sizes_that_are_not_whole_or_too_big_are_refused_in_one_line(options, message):
    from kinegraph.conjugate.envelope.options import EnvelopeOptions

    with pytest.raises(ConjugateError, match=message):
        EnvelopeOptions(**options)
