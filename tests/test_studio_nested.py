"""Nested storyboards in the studio document: a segment's ``storyboard`` (the same shape
as the top-level board) is scheduled by kinegraph's core, its total replacing the
segment's duration; items its segments drive follow their global intervals; the timing
answer reports every nested segment in global seconds; depth and self-nesting are
refused with the segment named."""

from __future__ import annotations

import numpy as np
import pytest

from kinegraph.storyboard import Storyboard
from kinegraph.studio import build
from kinegraph.studio.builder_motion import MAX_NESTING
from kinegraph.studio.evaluate import EvaluationError, storyboard_timing

INNER = {"mode": "earliest", "segments": {
    "crouch": {"from": 0, "to": 1, "duration": 1.0},
    "leap": {"from": 1, "to": 2, "duration": 3.0, "tracks": ["t"]},
    "side": {"from": 0, "to": 2, "duration": 1.5}}}


def nested_doc(inner=INNER, duration=99.0) -> dict:
    return {"nodes": {"a": {"kind": "mesh", "recipe": {"type": "cuboid"}}},
            "tracks": {"t": {"target": "a", "property": "translation",
                             "keys": [{"time": 0, "value": [0, 0, 0]}, {"time": 1, "value": [4, 0, 0]}]}},
            "storyboard": {"mode": "average", "segments": {
                "intro": {"from": 0, "to": 1, "duration": 2.0},
                "jump": {"from": 1, "to": 2, "duration": duration, "storyboard": inner},
                "wait": {"from": 0, "to": 2, "duration": 1.0}}}}


def core_board() -> Storyboard:
    inner = Storyboard(mode="earliest")
    inner.segment(0, 1, 1.0, name="crouch")
    inner.segment(1, 2, 3.0, name="leap")
    inner.segment(0, 2, 1.5, name="side")
    outer = Storyboard(mode="average")
    outer.segment(0, 1, 2.0, name="intro")
    outer.segment(1, 2, name="jump", storyboard=inner)
    outer.segment(0, 2, 1.0, name="wait")
    return outer


def test_the_nested_total_replaces_the_duration_and_drives_items_in_global_time():
    result = build(nested_doc())
    assert result.errors == {}
    expected = core_board().schedule()
    assert result.timeline.total == pytest.approx(expected.total) == pytest.approx(6.0)
    leap = {s.name: s for s in expected.flatten()}["jump/leap"]
    assert (leap.start, leap.end) == pytest.approx((3.0, 6.0))
    # the track the nested segment drives: its keys are fractions of [3, 6] s
    node = result.nodes["a"]
    xs = result.animation.sample(node, "translation", [2.0, 3.0, 4.5, 6.0])[:, 0]
    np.testing.assert_allclose(xs, [0, 0, 2, 4], atol=1e-12)


def test_timing_reports_nested_segments_and_events_in_global_seconds():
    timing = storyboard_timing(nested_doc())
    jump = next(s for s in timing["segments"] if s["id"] == "jump")
    assert (jump["start"], jump["end"]) == pytest.approx((2.0, 6.0))
    inner = jump["storyboard"]
    assert inner["mode"] == "earliest" and inner["total"] == pytest.approx(4.0)
    assert inner["critical_path"] == [0, 1, 2]
    by_id = {s["id"]: s for s in inner["segments"]}
    assert (by_id["leap"]["start"], by_id["leap"]["end"]) == pytest.approx((3.0, 6.0))
    assert by_id["side"]["slack"] == pytest.approx(2.5)
    events = {e["id"]: e for e in inner["events"]}
    assert events[1]["earliest"] == pytest.approx(3.0)
    assert events[2]["latest"] == pytest.approx(6.0)
    # the top board's own entries are unchanged in shape
    assert "storyboard" not in next(s for s in timing["segments"] if s["id"] == "intro")


def test_a_nested_board_scaled_into_a_longer_interval():
    # "wait" makes the top board 10 s long; average timing stretches "jump" over its slack
    doc = nested_doc()
    doc["storyboard"]["segments"]["wait"]["duration"] = 10.0
    timing = storyboard_timing(doc)
    jump = next(s for s in timing["segments"] if s["id"] == "jump")
    inner = {s["id"]: s for s in jump["storyboard"]["segments"]}
    span = jump["end"] - jump["start"]
    assert span > 4.0
    assert inner["leap"]["end"] == pytest.approx(jump["end"])
    assert inner["crouch"]["end"] == pytest.approx(jump["start"] + span / 4)


def test_errors_inside_a_nested_board_name_the_path_under_the_top_segment():
    bad = {"segments": {"x": {"from": 0, "to": 1, "duration": -1}}}
    errors = build(nested_doc(bad)).errors
    assert "segment 'jump' / 'x' duration" in errors["jump"]
    cycle = {"segments": {"x": {"from": 0, "to": 1, "duration": 1}, "y": {"from": 1, "to": 0, "duration": 1}}}
    errors = build(nested_doc(cycle)).errors
    assert "cycle" in errors["storyboard"] and "jump" in errors["storyboard"]
    with pytest.raises(EvaluationError, match="cycle"):
        storyboard_timing(nested_doc(cycle))
    empty = build(nested_doc({"segments": {}})).errors
    assert "has no segments" in empty["jump"]


def test_depth_is_limited_and_a_board_inside_itself_is_refused():
    board = {"segments": {"leaf": {"from": 0, "to": 1, "duration": 1}}}
    for _ in range(MAX_NESTING + 1):
        board = {"segments": {"s": {"from": 0, "to": 1, "storyboard": board}}}
    errors = build({"storyboard": board}).errors
    assert f"more than {MAX_NESTING} levels" in errors["s"]
    ok = {"segments": {"leaf": {"from": 0, "to": 1, "duration": 1}}}
    for _ in range(MAX_NESTING):
        ok = {"segments": {"s": {"from": 0, "to": 1, "storyboard": ok}}}
    result = build({"storyboard": ok})
    assert result.errors == {} and result.timeline.total == pytest.approx(1.0)
    selfish = {"segments": {"s": {"from": 0, "to": 1, "duration": 1}}}
    selfish["segments"]["s"]["storyboard"] = selfish   # only a Python caller can do this
    assert "nested inside itself" in build({"storyboard": selfish}).errors["s"]
