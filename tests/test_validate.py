"""kinegraph.validate: one rule for each kind of number, and messages that name the thing."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kinegraph import validate
from kinegraph.errors import GeometryError, KinegraphError, RenderError, SceneError
from kinegraph.geometry import polyhedron
from kinegraph.scene.material import COLORS as MATERIAL_COLORS


@pytest.mark.parametrize("value, shown", [(float("nan"), "nan"), (float("inf"), "inf"),
                                          (np.float64("-inf"), "-inf")])
def test_fps_names_non_finite_values(value, shown):
    with pytest.raises(KinegraphError) as info:
        validate.fps(value)
    assert str(info.value) == (f"fps = {shown}: expected a finite number of frames per second "
                               "in (0, 1000]")


@pytest.mark.parametrize("value", [0, -24, 1000.5, 24000, "fast", None, True, [24]])
def test_fps_outside_the_one_bound_is_refused(value):
    with pytest.raises(RenderError, match=r"--fps = .*frames per second in \(0, 1000\]"):
        validate.fps(value, "--fps", RenderError)


@pytest.mark.parametrize("value, rate", [(24, 24.0), ("29.97", 29.97), (1000, 1000.0), (0.5, 0.5)])
def test_fps_accepts_rates_up_to_the_bound(value, rate):
    assert validate.fps(value) == rate


def test_text_that_is_no_number_is_named_as_such():
    with pytest.raises(GeometryError, match="sphere: radius = 'big' is not a number; expected a "
                                            "finite length > 0"):
        validate.positive("big", "sphere: radius", GeometryError, kind="length")


@pytest.mark.parametrize("kwargs, ok, bad, phrase", [
    (dict(low=0.0), 0.0, -1e-9, "≥ 0"),
    (dict(low=0.0, low_open=True), 1e-9, 0.0, "> 0"),
    (dict(high=1.0, high_open=True), 0.5, 1.0, "< 1"),
    (dict(low=-1.0, high=1.0), -1.0, 1.5, "in [-1, 1]"),
])
def test_number_bounds_and_their_wording(kwargs, ok, bad, phrase):
    assert validate.number(ok, "x", **kwargs) == ok
    with pytest.raises(KinegraphError) as info:
        validate.number(bad, "x", **kwargs)
    assert str(info.value).endswith(phrase)


def test_vectors_and_directions():
    assert validate.vector([1, 2, 3], "position") == (1.0, 2.0, 3.0)
    assert validate.vector((0, 0, 2), "direction", unit=True) == (0.0, 0.0, 1.0)
    assert validate.vector((1, 2), "offset", length=2) == (1.0, 2.0)
    with pytest.raises(SceneError, match=r"light direction = \(0, 0, 0\): expected a non-zero"):
        validate.vector((0, 0, 0), "light direction", SceneError, nonzero=True)
    for bad in [(1, 2), (1, 2, float("nan")), "up", None]:
        with pytest.raises(SceneError, match="position = .*: expected 3 finite numbers"):
            validate.vector(bad, "position", SceneError)


def test_points_name_the_first_bad_point():
    p = validate.points([[0, 0, 0], [1, 2, 3]], "outline")
    assert p.shape == (2, 3) and p.dtype == np.float64
    with pytest.raises(GeometryError, match=r"outline: point 1 = \[1.0, nan, 0.0\] is not finite"):
        validate.points([[0, 0, 0], [1, float("nan"), 0]], "outline", GeometryError)
    with pytest.raises(GeometryError, match=r"outline has shape \(2, 2\)"):
        validate.points([[0, 0], [1, 1]], "outline", GeometryError)


def test_one_colour_rule_for_names_and_rgb():
    assert validate.color("Red", "c") == (1.0, 0.0, 0.0)
    assert validate.color((0, 0.5, 1), "c") == (0.0, 0.5, 1.0)
    for bad in [(2, 0, 0), (-0.1, 0, 0), (0, 0), (float("nan"), 0, 0), 7]:
        with pytest.raises(SceneError, match=r"three numbers in \[0, 1\], or a colour name"):
            validate.color(bad, "material 'steel' color", SceneError)
    with pytest.raises(SceneError, match="'rouge' is not a colour name.*red"):
        validate.color("rouge", "material color", SceneError)


def test_the_colour_names_are_the_ones_material_accepts():
    assert set(MATERIAL_COLORS) <= set(validate.COLORS)
    for name, rgb in MATERIAL_COLORS.items():
        assert validate.color(name, "c") == tuple(rgb)


def test_per_face_colours():
    one = validate.colors("blue", "colors", 3)
    np.testing.assert_array_equal(one, np.tile((0, 0, 1), (3, 1)))
    mixed = validate.colors(["red", (0, 1, 0)], "colors", 2)
    np.testing.assert_array_equal(mixed, [(1, 0, 0), (0, 1, 0)])
    with pytest.raises(GeometryError, match=r"colors: face 1 colour = \[0.0, 2.0, 0.0\]"):
        validate.colors([(0, 0, 0), (0, 2, 0)], "colors", 2, GeometryError)
    with pytest.raises(GeometryError, match=r"colors: 3 colours for 2 faces; expected one colour "
                                            "for all, or one per face"):
        validate.colors(["red", "red", "red"], "colors", 2, GeometryError)


def test_polyhedron_and_material_share_the_colour_rule():
    tri = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    mesh = polyhedron(tri, [[0, 1, 2]], colors=["red"])
    np.testing.assert_array_equal(mesh.face_colors, [(1, 0, 0)])
    with pytest.raises(GeometryError, match=r"\[0, 1\]"):
        polyhedron(tri, [[0, 1, 2]], colors=[(2, 0, 0)])


def test_counts_take_whole_numbers_only():
    assert validate.count(np.int32(3), "segments", low=3) == 3
    assert validate.count(24.0, "frames") == 24
    for bad in [2, 3.5, True, "4", float("nan"), None]:
        with pytest.raises(GeometryError, match=r"cylinder: segments = .*: expected a whole number ≥ 3"):
            validate.count(bad, "cylinder: segments", GeometryError, low=3)


def test_sizes():
    assert validate.size((640, 480)) == (640, 480)
    assert validate.size((640.0, np.int64(480))) == (640, 480)
    for bad in [(0, 480), (-1, 1), (1.5, 2), (float("nan"), 1), "640x480", 5, (True, 2)]:
        with pytest.raises(RenderError, match="size = "):
            validate.size(bad, "size", RenderError)
    with pytest.raises(RenderError, match="more than the 100 "):
        validate.size((20, 20), "size", RenderError, max_pixels=100)


finite = st.floats(allow_nan=False, allow_infinity=False)


@given(st.one_of(st.floats(), st.integers(-10**6, 10**6), st.text(max_size=5), st.none()))
def test_fps_accepts_exactly_the_finite_rates_in_the_bound(value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = None
    inside = v is not None and math.isfinite(v) and 0 < v <= validate.FPS_MAX
    if inside:
        assert validate.fps(value) == v
    else:
        with pytest.raises(KinegraphError, match=r"^fps = .*in \(0, 1000\]$"):
            validate.fps(value)


@given(st.lists(st.floats(), min_size=0, max_size=4))
def test_colour_accepts_exactly_three_components_in_the_unit_interval(rgb):
    good = len(rgb) == 3 and all(0 <= c <= 1 for c in rgb)  # NaN fails both comparisons
    if good:
        assert validate.color(rgb, "c") == tuple(rgb)
    else:
        with pytest.raises(KinegraphError, match="^c = "):
            validate.color(rgb, "c")


@given(finite, finite, finite)
def test_unit_vectors_have_length_one(x, y, z):
    n = math.sqrt(x * x + y * y + z * z) if max(abs(x), abs(y), abs(z)) < 1e150 else math.inf
    if not 1e-150 < n < math.inf:
        return  # zero (refused) or too long to square: not this property's concern
    assert math.isclose(np.linalg.norm(validate.vector((x, y, z), "d", unit=True)), 1.0,
                        rel_tol=1e-12)
