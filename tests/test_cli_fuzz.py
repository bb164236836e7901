"""The command line's option parsers on arbitrary text (hypothesis): each gives a valid
value or a KinegraphError, never another exception — so a typo is always one line."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinegraph.cli import common
from kinegraph.errors import KinegraphError
from kinegraph.validate import FPS_MAX

# text near each grammar (digits, signs, separators, exponents, Unicode digits, very
# long numbers) as well as anything at all
_NEAR = st.text(alphabet="0123456789-+.eE_ :xX×٣\t\n", max_size=40)
_LONG = st.builds(lambda a, sep, b: a + sep + b,
                  st.text(alphabet="0123456789", min_size=4000, max_size=4400),
                  st.sampled_from(["x", ":", "", "e"]), st.text(alphabet="0123456789", max_size=3))
TEXT = st.one_of(st.text(max_size=60), _NEAR, _LONG,
                 st.floats(allow_nan=True, allow_infinity=True).map(repr),
                 st.integers(min_value=-10**30, max_value=10**30).map(str))
FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def outcome(parse, *args):
    """What ``parse(*args)`` gives: its value, or None when it raised a KinegraphError
    (any other exception fails the test)."""
    try:
        return parse(*args)
    except KinegraphError as exc:
        assert exc.one_line()
        return None


@FUZZ
@given(TEXT)
def test_parse_size(text):
    value = outcome(common.parse_size, text)
    if value is not None:
        w, h = value
        assert isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0


@FUZZ
@given(TEXT, st.integers(min_value=1, max_value=10**6))
def test_parse_frames(text, count):
    value = outcome(common.parse_frames, text, count)
    if value is not None:
        start, stop = value
        assert 0 <= start < stop <= count


@FUZZ
@given(TEXT)
def test_parse_fps(text):
    value = outcome(common.parse_fps, text)
    if value is not None:
        assert math.isfinite(value) and 0 < value <= FPS_MAX


@FUZZ
@given(TEXT)
def test_parse_aa_shading_backend(text):
    assert outcome(common.parse_aa, text) in (None, 1, 4, 16)
    assert outcome(common.parse_shading, text) in (None, *common.SHADINGS)
    assert outcome(common.parse_backend, text) in (None, *common.BACKENDS)


@FUZZ
@given(TEXT)
def test_parse_count(text):
    value = outcome(common.parse_count, text, "--max-frames")
    if value is not None:
        assert isinstance(value, int) and value >= 1


def test_parsers_accept_what_the_help_shows():
    assert common.parse_size(" 640 x 480 ") == (640, 480)
    assert common.parse_frames("-24:", 72) == (48, 72)
    assert common.parse_fps("29.97") == 29.97
    assert common.parse_count("1e6", "--max-pixels") == common.parse_count("1_000_000", "x") \
        == 1_000_000
    assert outcome(common.parse_count, "0", "--max-grid") is None
    assert outcome(common.parse_frames, "-:3", 10) is None
    assert outcome(common.parse_size, "9" * 5000 + "x2") is None   # past int's digit limit
