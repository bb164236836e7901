"""Each segment timed its own way: ``timing`` per segment, overriding the storyboard's
mode, checked by hand against the Luxo critical-path numbers (t, T of each event)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import EXAMPLES

from kinegraph.errors import FormatError, StoryboardError
from kinegraph.storyboard import Storyboard

KINEGRAPH = Path(sys.executable).parent / "kinegraph"
ARCS = [(0, 1, 3), (1, 2, 5), (2, 3, 3), (3, 4, 4), (1, 5, 0), (5, 6, 10), (6, 7, 5),
        (7, 8, 2), (6, 2, 0), (2, 7, 0), (8, 3, 0)]
# earliest t and latest T of events 1, 2, 3 (the Luxo numbers): t1 = T1 = 3,
# t2 = 13, T2 = 17, t3 = T3 = 20; tm2 = 15.
LOOKS, TURNS = (1, 2), (2, 3)   # luxo's two non-critical segments, slack 9 and 4


def board(timings: dict, mode: str = "average") -> Storyboard:
    sb = Storyboard(mode=mode, name="luxo")
    for i, j, d in ARCS:
        actor = "luxo" if (i, j) in [(0, 1), (1, 2), (2, 3), (3, 4)] else None
        sb.segment(i, j, float(d), name=f"{i}-{j}", actor=actor, timing=timings.get((i, j)))
    return sb


def interval(timeline, arc) -> tuple:
    seg = timeline.segment(f"{arc[0]}-{arc[1]}")
    return seg.start, seg.end, seg.timing


@pytest.mark.parametrize("timing, looks, turns", [
    ("earliest", (3.0, 8.0), (13.0, 16.0)),    # start at t_i, last the duration
    ("latest", (12.0, 17.0), (17.0, 20.0)),    # end at T_j
    ("average", (3.0, 15.0), (15.0, 20.0)),    # tm_i to tm_j
])
def test_one_timing_for_both_segments_matches_the_mode(timing, looks, turns):
    by_segment = board({LOOKS: timing, TURNS: timing}).schedule()
    by_mode = board({}, mode=timing).schedule()
    assert interval(by_segment, LOOKS) == (*looks, timing) == interval(by_mode, LOOKS)
    assert interval(by_segment, TURNS) == (*turns, timing) == interval(by_mode, TURNS)


def test_fluid_for_one_segment():
    # fluid stretches over the slack: [t1, T2] = [3, 17]; the next, average, starts at tm2 = 15
    with pytest.raises(StoryboardError, match="'2-3' .* overlaps segment '1-2'"):
        board({LOOKS: "fluid"}).schedule()
    timeline = board({LOOKS: "fluid", TURNS: "latest"}).schedule()
    assert interval(timeline, LOOKS) == (3.0, 17.0, "fluid")
    assert interval(timeline, TURNS) == (17.0, 20.0, "latest")
    # the fluid mode for the whole storyboard overlaps them, as it always has
    whole = board({}, mode="fluid").schedule()
    assert interval(whole, LOOKS)[:2] == (3.0, 17.0) and interval(whole, TURNS)[:2] == (13.0, 20.0)


def test_mixed_timings_by_hand():
    timeline = board({LOOKS: "earliest", TURNS: "latest"}).schedule()
    assert interval(timeline, LOOKS) == (3.0, 8.0, "earliest")   # t1 = 3, + 5 s
    assert interval(timeline, TURNS) == (17.0, 20.0, "latest")   # T3 = 20, − 3 s
    assert interval(timeline, (0, 1)) == (0.0, 3.0, "average")   # critical: every mode agrees
    assert interval(timeline, (3, 4)) == (20.0, 24.0, "average")
    # the storyboard's mode (here overridden at schedule time) still times the others
    latest = board({LOOKS: "earliest"}).schedule(mode="latest")
    assert interval(latest, LOOKS) == (3.0, 8.0, "earliest")
    assert interval(latest, TURNS) == (17.0, 20.0, "latest")


def test_a_choice_that_makes_an_actor_overlap_names_both_segments():
    sb = board({LOOKS: "latest", TURNS: "earliest"})   # [12, 17] then [13, 16]
    with pytest.raises(StoryboardError) as caught:
        sb.schedule()
    message = caught.value.one_line()
    assert "actor 'luxo'" in message
    assert "segment '2-3' (2→3) (timing 'earliest', from 13 s)" in message
    assert "segment '1-2' (1→2) (timing 'latest', until 17 s)" in message
    with pytest.raises(StoryboardError, match="overlaps"):
        sb.validate()


def test_unknown_timing_is_refused():
    with pytest.raises(StoryboardError, match="unknown timing 'soon'; valid timings are earliest"):
        Storyboard().segment(0, 1, 1.0, timing="soon")


TOML = """
mode = "average"
[[segment]]
from = 0
to = 1
duration = 3.0
actor = "a"
[[segment]]
from = 1
to = 3
duration = 2.0
actor = "a"
timing = "latest"
[[segment]]
from = 0
to = 2
duration = 8.0
[[segment]]
from = 2
to = 3
duration = 1.0
"""


def test_toml_timing_round_trips_and_json_reports_the_effective_intervals(tmp_path):
    sb = Storyboard.from_toml(TOML)
    assert [s.timing for s in sb.segments] == [None, "latest", None, None]
    again = Storyboard.from_toml(sb.to_toml())
    assert [s.timing for s in again.segments] == [None, "latest", None, None]
    # t: 0, 1: 3, 2: 8, 3: 9; T1 = 7: 0→1 average [0, (3 + 7)/2 = 5], 1→3 latest [9 − 2, 9]
    path = tmp_path / "sb.toml"
    path.write_text(TOML)
    result = subprocess.run([str(KINEGRAPH), "storyboard", str(path), "--json"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    segments = json.loads(result.stdout)["segments"]
    assert [(s["timing"], s["start"], s["end"]) for s in segments] == [
        ("average", 0.0, 5.0), ("latest", 7.0, 9.0), ("average", 0.0, 8.0), ("average", 8.0, 9.0)]


def test_overlap_from_a_toml_file_is_one_line_exit_2(tmp_path):
    # 0→1 at its latest end [4, 7], 1→3 at its earliest start [3, 5]
    bad = TOML.replace('timing = "latest"', 'timing = "earliest"').replace(
        "duration = 3.0\nactor", 'duration = 3.0\ntiming = "latest"\nactor')
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    result = subprocess.run([str(KINEGRAPH), "storyboard", str(path)], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "overlaps" in result.stderr


def test_bad_timing_in_toml_names_the_segment():
    with pytest.raises(FormatError, match="segment 2: unknown timing = 'early'"):
        Storyboard.from_toml(TOML.replace('"latest"', '"early"'))


def test_the_example_storyboard_is_unchanged():
    timeline = Storyboard.from_toml(EXAMPLES / "luxo_storyboard.toml").schedule()
    assert {s.timing for s in timeline.segments} == {"average"}
