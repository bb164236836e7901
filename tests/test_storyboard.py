"""Storyboards: the Luxo numbers, validation, TOML, hierarchy, sub-timing, CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLES

from kinegraph.errors import FormatError, KinegraphError, StoryboardError
from kinegraph.motion import BezierTimeMap
from kinegraph.storyboard import MODES, Storyboard, critical_path_method, timeline_to_dot

EXAMPLE = EXAMPLES / "luxo_storyboard.toml"
KINEGRAPH = Path(sys.executable).parent / "kinegraph"

LUXO_ARCS = [(0, 1, 3), (1, 2, 5), (2, 3, 3), (3, 4, 4), (1, 5, 0), (5, 6, 10), (6, 7, 5),
             (7, 8, 2), (6, 2, 0), (2, 7, 0), (8, 3, 0)]
EXPECTED_t = {0: 0, 1: 3, 5: 3, 6: 13, 2: 13, 7: 18, 8: 20, 3: 20, 4: 24}
EXPECTED_T = {0: 0, 1: 3, 5: 3, 6: 13, 2: 17, 7: 18, 8: 20, 3: 20, 4: 24}
EXPECTED_SLACK = {(1, 2): 9, (2, 3): 4, (6, 2): 4, (2, 7): 5}
EXPECTED_PATH = [0, 1, 5, 6, 7, 8, 3, 4]


def luxo(mode="average") -> Storyboard:
    board = Storyboard(mode=mode, name="luxo")
    for i, j, d in LUXO_ARCS:
        board.segment(i, j, float(d), subtiming=[0.0, 0.1, 0.6, 1.0] if (i, j) == (7, 8)
                      else None)
    return board


def check_luxo_numbers(timeline):
    assert timeline.total == 24
    assert timeline.critical_path == EXPECTED_PATH
    assert {e: v.t for e, v in timeline.events.items()} == EXPECTED_t
    assert {e: v.T for e, v in timeline.events.items()} == EXPECTED_T
    assert {e: v.tm for e, v in timeline.events.items()} == {**EXPECTED_t, 2: 15}
    for s in timeline.segments:
        expected = EXPECTED_SLACK.get((s.source, s.target), 0)
        assert s.slack == expected, (s.source, s.target)
        assert s.critical == (expected == 0)


# -- the Luxo storyboard (docs/algorithms.md#luxo-storyboard) --------------------------
def test_luxo_reference_numbers_from_python():
    check_luxo_numbers(luxo().schedule())


def test_luxo_reference_numbers_from_the_example_file():
    board = Storyboard.from_toml(EXAMPLE)
    assert board.mode == "average"
    timeline = board.schedule()
    check_luxo_numbers(timeline)
    assert timeline.segments[7].time_map.control_values.tolist() == [0.0, 0.1, 0.6, 1.0]
    assert {s.actor for s in timeline.segments} == {"luxo", "friend", None}


@pytest.mark.parametrize("mode, expected", [
    ("earliest", {(1, 2): (3, 8), (2, 3): (13, 16), (6, 2): (13, 13), (2, 7): (13, 13)}),
    ("latest", {(1, 2): (12, 17), (2, 3): (17, 20), (6, 2): (17, 17), (2, 7): (18, 18)}),
    ("fluid", {(1, 2): (3, 17), (2, 3): (13, 20), (6, 2): (13, 17), (2, 7): (13, 18)}),
    ("average", {(1, 2): (3, 15), (2, 3): (15, 20), (6, 2): (13, 15), (2, 7): (15, 18)}),
])
def test_luxo_intervals_in_every_mode(mode, expected):
    timeline = luxo().schedule(mode)
    assert timeline.mode == mode
    for s in timeline.segments:
        key = (s.source, s.target)
        if key in expected:
            assert (s.start, s.end) == expected[key], key
        else:  # critical: the same interval in every mode
            assert s.critical
            assert (s.start, s.end) == (EXPECTED_t[s.source], EXPECTED_t[s.target])


def test_to_dict_has_exactly_the_cli_json_shape():
    data = luxo().schedule().to_dict()
    assert set(data) == {"total", "critical_path", "events", "segments"}
    assert data["total"] == 24.0
    assert data["critical_path"] == EXPECTED_PATH
    assert data["events"]["2"] == {"t": 13.0, "T": 17.0, "tm": 15.0}
    assert len(data["segments"]) == len(LUXO_ARCS)
    first = data["segments"][1]
    assert first == {"name": first["name"], "from": 1, "to": 2, "duration": 5.0, "slack": 9.0,
                     "critical": False, "timing": "average", "start": 3.0, "end": 15.0}
    json.dumps(data)  # serializable as it is


def test_to_dict_reports_a_nested_storyboard_in_global_seconds():
    inner = Storyboard(mode="earliest")
    inner.segment("a", "b", 1.0, name="crouch")
    inner.segment("b", "c", 3.0, name="leap")
    outer = Storyboard(mode="earliest")
    outer.segment(0, 1, 2.0, name="wait")
    outer.segment(1, 2, 8.0, name="jump", storyboard=inner)  # 8 s for a 4 s board: ×2
    data = outer.schedule().to_dict()
    jump = data["segments"][1]
    nested = jump["storyboard"]
    assert (jump["start"], jump["end"]) == (2.0, 10.0)
    assert nested["total"] == 4.0  # its own seconds
    assert nested["events"]["b"] == {"t": 4.0, "T": 4.0, "tm": 4.0}
    leap = nested["segments"][1]
    assert (leap["name"], leap["start"], leap["end"], leap["duration"]) == ("leap", 4.0, 10.0, 6.0)
    assert "storyboard" not in data["segments"][0]
    json.dumps(data)


def test_array_solver_matches_the_luxo_numbers():
    src, dst, dur = (np.array(c) for c in zip(*LUXO_ARCS))
    cp = critical_path_method(src, dst, dur, 9)
    assert cp.total == 24 and cp.path.tolist() == EXPECTED_PATH
    assert cp.t.tolist() == [EXPECTED_t[k] for k in range(9)]
    assert cp.T.tolist() == [EXPECTED_T[k] for k in range(9)]


def test_array_solver_rejects_bad_arrays():
    with pytest.raises(StoryboardError, match="one length"):
        critical_path_method([0, 1], [1], [1.0], 3)
    with pytest.raises(StoryboardError, match="outside 0 … 1"):
        critical_path_method([0], [2], [1.0], 2)
    with pytest.raises(StoryboardError, match="durations must be finite"):
        critical_path_method([0], [1], [-1.0], 2)
    with pytest.raises(StoryboardError, match="exactly one source"):
        critical_path_method([0, 2], [1, 1], [1.0, 1.0], 3)
    with pytest.raises(StoryboardError, match="cycle"):
        critical_path_method([0, 1, 2, 2], [1, 2, 1, 3], [1.0] * 4, 4)


def test_string_event_ids_give_the_same_schedule():
    names = ["start", "landed", "turned", "looked", "end", "rolled", "arrived", "circled", "bounced"]
    board = Storyboard()
    for i, j, d in LUXO_ARCS:
        board.segment(names[i], names[j], d)
    timeline = board.schedule()
    assert timeline.critical_path == [names[k] for k in EXPECTED_PATH]
    assert timeline.events["turned"].tm == 15


# -- validation -------------------------------------------------------------------------
def error_of(board: Storyboard) -> str:
    with pytest.raises(StoryboardError) as info:
        board.validate()
    return str(info.value)


def test_several_sources_and_sinks_are_listed():
    board = Storyboard()
    board.segment("a", "m", 1)
    board.segment("b", "m", 1)
    board.segment("m", "x", 1)
    board.segment("m", "y", 1)
    message = error_of(board)
    assert "2 source events ('a', 'b')" in message
    assert "2 sink events ('x', 'y')" in message


def test_a_cycle_is_named_with_its_events_in_order():
    board = Storyboard()
    for i, j in [(0, 1), (1, 2), (2, 3), (3, 1), (3, 4)]:
        board.segment(i, j, 1.0)
    message = error_of(board)
    assert "cycle 1 → 2 → 3 → 1" in message


def test_a_self_loop_is_a_cycle():
    board = Storyboard()
    board.segment(0, 1, 1.0)
    board.segment(1, 1, 1.0)
    board.segment(1, 2, 1.0)
    assert "cycle 1 → 1" in error_of(board)


def test_missing_negative_and_bad_durations_name_the_segment():
    board = Storyboard()
    board.segment(0, 1, name="jump")
    board.segment(1, 2, -2.0, name="land")
    board.segment(2, 3, float("nan"))
    board.segment(3, 4, "long")
    message = error_of(board)
    assert "4 problems" in message
    assert "segment 'jump' (0→1) has no duration" in message
    assert "segment 'land' (1→2) has negative duration -2" in message
    assert "segment 2→3 has duration nan" in message
    assert "segment 3→4 has duration 'long', which is not a number" in message


def test_an_unreachable_segment_is_named():
    board = Storyboard()
    board.segment(0, 1, 1.0)
    board.segment("p", "q", 1.0)  # an island cycle: no source or sink of its own
    board.segment("q", "p", 1.0, name="back")
    message = error_of(board)
    assert "segment 'p'→'q'" not in message  # ids are shown as written
    assert "segment p→q cannot be reached from the source event 0" in message
    assert "segment 'back' (q→p) cannot be reached" in message
    assert "cycle" in message


def test_unknown_modes_list_the_valid_ones():
    with pytest.raises(StoryboardError, match="valid modes are earliest, latest, fluid, "
                                              "average"):
        Storyboard(mode="fast")
    board = luxo()
    with pytest.raises(StoryboardError, match="unknown timing mode 'asap'"):
        board.schedule("asap")
    board.mode = "quick"
    assert "unknown timing mode 'quick'" in error_of(board)


def test_a_non_monotone_subtiming_says_where():
    board = Storyboard()
    board.segment(0, 1, 2.0, name="bounce", subtiming=[0.0, 0.7, 0.2, 0.1, 1.0])
    message = error_of(board)
    assert "segment 'bounce' (0→1): sub-timing" in message
    assert "turns back at t = 0.3284" in message


def test_a_subtiming_may_have_unordered_controls_if_its_map_is_monotone():
    board = Storyboard()
    board.segment(0, 1, 2.0, subtiming=[0.0, 0.6, 0.3, 1.0])
    u = board.schedule().segments[0].local_time(np.linspace(0, 2, 201))
    assert np.all(np.diff(u) > 0)


@pytest.mark.parametrize("values, fragment", [
    ([0.2, 1.0], "must start at 0 and end at 1"),
    ([0.0], "needs at least two"),
    ([0.0, float("inf"), 1.0], "must be finite"),
    ("fast", "not a list of numbers"),
    ([0.0, "x", 1.0], "not a list of numbers"),
])
def test_bad_subtimings(values, fragment):
    board = Storyboard()
    board.segment(0, 1, 1.0, subtiming=values)
    assert fragment in error_of(board)


def test_empty_storyboard_duplicate_names_and_ambiguous_ids():
    assert "no segments" in error_of(Storyboard())
    board = Storyboard()
    board.segment(0, 1, 1.0, name="walk")
    board.segment(1, 2, 1.0, name="walk")
    assert "segment name 'walk' is used by 2 segments (0→1, 1→2)" in error_of(board)
    board = Storyboard()
    board.segment(0, "0", 1.0)
    assert "event ids 0 and '0' read the same" in error_of(board)


@pytest.mark.parametrize("bad", [1.5, True, None, (1, 2)])
def test_event_ids_must_be_integers_or_strings(bad):
    with pytest.raises(StoryboardError, match="not a valid event id"):
        Storyboard().segment(bad, 1, 1.0)


def test_an_actor_must_be_a_chain():
    board = Storyboard()
    board.segment(0, 1, 1.0, actor="luxo", name="hop")
    board.segment(0, 2, 1.0, actor="luxo", name="spin")  # parallel to "hop"
    board.segment(1, 3, 1.0)
    board.segment(2, 3, 1.0)
    message = error_of(board)
    assert "actor 'luxo' is not a chain" in message
    assert "segment 'hop' (0→1)" in message and "segment 'spin' (0→2)" in message


def test_an_actor_chain_may_wait_between_segments():
    board = Storyboard()
    board.segment(0, 1, 1.0, actor="luxo")
    board.segment(1, 2, 4.0)  # the actor waits while this happens
    board.segment(2, 3, 1.0, actor="luxo")
    board.segment(0, 3, 1.0, actor="friend")
    board.actor("luxo", model="lamp model")
    timeline = board.schedule()
    assert timeline.actors == {"luxo": "lamp model", "friend": None}


def test_storyboard_and_subtiming_together_are_refused():
    inner = Storyboard()
    inner.segment(0, 1, 1.0)
    board = Storyboard()
    board.segment(0, 1, 2.0, name="outer", storyboard=inner, subtiming=[0, 0.5, 1])
    assert "has both a storyboard and a sub-timing" in error_of(board)


def test_errors_in_a_nested_storyboard_say_where():
    inner = Storyboard()
    inner.segment(0, 1, -1.0, name="bad")
    board = Storyboard()
    board.segment(0, 1, 2.0, name="outer", storyboard=inner)
    message = error_of(board)
    assert "in the storyboard of segment 'outer' (0→1)" in message
    assert "'bad' (0→1) has negative duration" in message


def test_a_storyboard_nested_inside_itself_is_refused():
    outer, inner = Storyboard(name="outer"), Storyboard(name="inner")
    outer.segment(0, 1, storyboard=inner)
    inner.segment(0, 1, storyboard=outer)
    message = error_of(outer)
    assert "storyboard 'outer' is nested inside itself" in message


def test_errors_are_kinegraph_errors_on_one_line():
    board = Storyboard()
    board.segment(0, 1)
    board.segment(2, 1, 1.0)
    with pytest.raises(KinegraphError) as info:
        board.schedule()
    assert "\n" not in info.value.one_line()


# -- hierarchy ----------------------------------------------------------------------------
def test_a_nested_storyboard_is_scaled_into_its_interval():
    inner = Storyboard(mode="earliest")
    inner.segment("a", "b", 1.0, name="crouch", behaviour="crouch curve")
    inner.segment("b", "c", 3.0, name="leap", actor="luxo")
    inner.segment("a", "c", 1.0, name="blink")
    board = Storyboard(mode="average")
    board.segment(0, 1, None, name="jump", actor="lamp", storyboard=inner)
    board.segment(1, 2, 2.0, name="rest")
    board.segment(0, 2, 8.0, name="long")  # gives the jump slack: tm_1 = 5
    timeline = board.schedule()
    jump = timeline.segment("jump")
    assert jump.duration == 4.0  # the inner total
    assert (jump.start, jump.end) == (0.0, 5.0)
    leaves = {leaf.name: leaf for leaf in timeline.flatten()}
    assert set(leaves) == {"jump/crouch", "jump/leap", "jump/blink", "rest", "long"}
    scale = 5.0 / 4.0
    assert (leaves["jump/crouch"].start, leaves["jump/crouch"].end) == (0.0, 1.25)
    assert (leaves["jump/leap"].start, leaves["jump/leap"].end) == (1.25, 5.0)
    assert (leaves["jump/blink"].start, leaves["jump/blink"].end) == (0.0, 1.25)
    assert leaves["jump/blink"].slack == 3.0 * scale
    assert leaves["jump/leap"].actor == "luxo" and leaves["jump/crouch"].actor == "lamp"
    assert leaves["jump/crouch"].behaviour == "crouch curve"
    assert not leaves["jump/leap"].critical  # the jump itself has slack
    assert leaves["long"].critical


def test_flatten_leaves_out_dummies_unless_asked():
    timeline = luxo().schedule()
    assert len(timeline.flatten()) == 7
    assert len(timeline.flatten(dummies=True)) == 11


# -- sub-timing ----------------------------------------------------------------------------
def test_subtiming_reshapes_local_time_and_is_monotone():
    timeline = luxo().schedule()
    bounce = timeline.segments[7]
    assert (bounce.start, bounce.end) == (18.0, 20.0)
    assert isinstance(bounce.time_map, BezierTimeMap)
    t = np.linspace(17.0, 21.0, 4001)
    u = bounce.local_time(t)
    assert np.all(np.diff(u) >= 0) and np.all(np.diff(u[(t > 18) & (t < 20)]) > 0)
    assert u[t < 18].max() == 0.0 and u[t > 20].min() == 1.0
    # halfway in time: B(1/2) = (0 + 3·0.1 + 3·0.6 + 1) / 8 = 0.3875 of the behaviour
    assert bounce.local_time(19.0) == pytest.approx(0.3875, abs=1e-12)
    # slow first part, fast second part (B'(0) = 0.3, B'(1) = 1.2)
    assert bounce.local_time(18.2) < 0.1 and bounce.local_time(19.8) > 0.8
    linear = timeline.segments[6]
    assert linear.time_map is None  # no sub-timing: linear, as Animation.bind expects
    assert linear.local_time(15.5) == pytest.approx(0.5)
    assert linear.local_time(np.array([13.0, 18.0])).tolist() == [0.0, 1.0]


def test_active_is_the_closed_interval():
    seg = luxo().schedule().segments[0]
    assert seg.active(np.array([-0.1, 0.0, 1.5, 3.0, 3.1])).tolist() == [
        False, True, True, True, False]


def test_an_instantaneous_segment_jumps_from_0_to_1():
    dummy = luxo().schedule().segments[4]
    assert dummy.local_time([2.9, 3.0, 3.1]).tolist() == [0.0, 1.0, 1.0]


# -- TOML --------------------------------------------------------------------------------
def test_toml_with_string_and_integer_ids():
    board = Storyboard.from_toml("""
mode = "earliest"
[[segment]]
from = "start"
to = 1
duration = 2
name = "go"
[[segment]]
from = 1
to = "end"
duration = 1.5
payload = { pose = "crouch" }
""")
    timeline = board.schedule()
    assert timeline.mode == "earliest" and timeline.total == 3.5
    assert timeline.critical_path == ["start", 1, "end"]
    assert timeline.segments[1].payload == {"pose": "crouch"}


def test_toml_mode_defaults_to_average():
    board = Storyboard.from_toml("[[segment]]\nfrom = 0\nto = 1\nduration = 1\n")
    assert board.mode == "average"


@pytest.mark.parametrize("text, fragment", [
    ("[[segment]]\nto = 1\nduration = 1\n", "segment 1 has no 'from' key"),
    ("[[segment]]\nfrom = 0\nduration = 1\n", "segment 1 has no 'to' key"),
    ("mode = 'average'\n", "no [[segment]] tables"),
    ("[[segment]]\nfrom = 0\nto = 1\nduraton = 1\n", "unknown key 'duraton'"),
    ("speed = 2\n[[segment]]\nfrom = 0\nto = 1\n", "unknown key 'speed'"),
    ("[[segment]]\nfrom = 0.5\nto = 1\nduration = 1\n", "not a valid event id"),
    ("mode = 3\n[[segment]]\nfrom = 0\nto = 1\n", "unknown mode = 3; valid modes are"),
    ("mode = 'slow'\n[[segment]]\nfrom = 0\nto = 1\n", "unknown mode = 'slow'"),
    ("segment = [1, 2]\n", "array of tables"),
    ("[[segment]\nfrom = 0\n", "not valid TOML"),
])
def test_toml_structural_errors(text, fragment):
    with pytest.raises(FormatError) as info:
        Storyboard.from_toml(text)
    assert fragment in str(info.value)


def test_toml_missing_duration_is_reported_when_scheduled():
    board = Storyboard.from_toml("[[segment]]\nfrom = 0\nto = 1\nname = 'jump'\n")
    with pytest.raises(StoryboardError, match="segment 'jump' \\(0→1\\) has no duration"):
        board.schedule()


def test_toml_missing_file():
    with pytest.raises(FormatError, match="does not exist"):
        Storyboard.from_toml("no_such_storyboard.toml")


def test_toml_nested_storyboards_inline_and_from_a_file(tmp_path):
    (tmp_path / "jump.toml").write_text(
        "mode = 'earliest'\n[[segment]]\nfrom = 0\nto = 1\nduration = 2\nname = 'up'\n"
        "[[segment]]\nfrom = 1\nto = 2\nduration = 2\nname = 'down'\n", encoding="utf-8")
    main = tmp_path / "main.toml"
    main.write_text("""
[[segment]]
from = 0
to = 1
name = "jump"
storyboard = "jump.toml"

[[segment]]
from = 1
to = 2
duration = 1
name = "spin"

[segment.storyboard]
mode = "latest"
[[segment.storyboard.segment]]
from = "a"
to = "b"
duration = 3
name = "turn"
""", encoding="utf-8")
    timeline = Storyboard.from_toml(main).schedule()
    assert timeline.total == 5.0
    leaves = {s.name: (s.start, s.end) for s in timeline.flatten()}
    assert leaves == {"jump/up": (0.0, 2.0), "jump/down": (2.0, 4.0),
                      "spin/turn": (4.0, 5.0)}
    # round trip: writing and reading back gives the same schedule
    again = Storyboard.from_toml(Storyboard.from_toml(main).to_toml()).schedule()
    assert again.to_dict() == timeline.to_dict()
    assert {s.name: (s.start, s.end) for s in again.flatten()} == leaves


def test_toml_round_trip_of_the_example(tmp_path):
    board = Storyboard.from_toml(EXAMPLE)
    path = tmp_path / "copy.toml"
    board.save_toml(path)
    copy = Storyboard.from_toml(path)
    assert copy.name == "luxo" and copy.mode == "average"
    assert copy.schedule().to_dict() == board.schedule().to_dict()
    assert [s.name for s in copy.segments] == [s.name for s in board.segments]
    assert copy.segments[7].subtiming == (0.0, 0.1, 0.6, 1.0)


def test_toml_writer_escapes_and_refuses_what_it_cannot_store():
    board = Storyboard(name='say "hi"\n')
    board.segment("a\\b", "c", 1.0, payload={"odd key": [1, 2.5, True]})
    copy = Storyboard.from_toml(board.to_toml())
    assert copy.name == 'say "hi"\n'
    assert copy.segments[0].source == "a\\b"
    assert copy.segments[0].payload == {"odd key": [1, 2.5, True]}
    board.segment("c", "d", 1.0, payload={"model": object()})
    with pytest.raises(FormatError, match="cannot write"):
        board.to_toml()


# -- DOT ---------------------------------------------------------------------------------
def test_dot_draws_the_critical_path_bold():
    dot = timeline_to_dot(luxo().schedule(), name="luxo")
    assert dot.startswith('digraph "luxo" {') and dot.rstrip().endswith("}")
    lines = {tuple(line.split(" [")[0].split(" -> ")): line
             for line in dot.splitlines() if " -> " in line}
    for a, b in zip(EXPECTED_PATH, EXPECTED_PATH[1:]):
        assert "bold" in lines[(f'  "{a}"', f'"{b}"')]
    assert "bold" not in lines[('  "1"', '"2"')]
    assert "dashed" in lines[('  "6"', '"2"')]
    assert dot.count("penwidth=3") == 7 + 8  # critical arcs and critical events


# -- command line -------------------------------------------------------------------------
def run_cli(*args):
    return subprocess.run([str(KINEGRAPH), "storyboard", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_cli_json_is_the_timeline_object(tmp_path):
    dot = tmp_path / "luxo.dot"
    result = run_cli(EXAMPLE, "--json", "--dot", dot)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    expected = luxo().schedule().to_dict()
    for a, b in zip(data["segments"], expected["segments"]):  # the file names its segments
        assert a.pop("name") == b.pop("name") or b["from"] == a["from"]
    assert data == expected
    assert data["critical_path"] == EXPECTED_PATH
    assert "penwidth=3" in dot.read_text(encoding="utf-8")


def test_cli_table_and_mode_override():
    result = run_cli(EXAMPLE, "--mode", "latest")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "total 24 s, latest timing" in out
    assert "critical path: 0 -> 1 -> 5 -> 6 -> 7 -> 8 -> 3 -> 4" in out
    row = next(line for line in out.splitlines() if "luxo looks around" in line)
    assert row.split()[-4:] == ["9", "no", "12", "17"]


def test_cli_errors_are_one_line_with_exit_code_2(tmp_path):
    bad = tmp_path / "cycle.toml"
    bad.write_text("[[segment]]\nfrom = 0\nto = 1\nduration = 1\n"
                   "[[segment]]\nfrom = 1\nto = 0\nduration = 1\n", encoding="utf-8")
    for target in (bad, tmp_path / "missing.toml"):
        result = run_cli(target)
        assert result.returncode == 2
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("kinegraph: error: ")
        assert result.stdout == ""
    assert "cycle" in run_cli(bad).stderr
    unwritable = run_cli(EXAMPLE, "--dot", "/proc/x.dot")
    assert unwritable.returncode == 2 and "cannot write DOT file" in unwritable.stderr


def test_importing_the_storyboard_and_cli_help_load_no_numba():
    code = ("import sys, contextlib, io\n"
            "import kinegraph.storyboard\n"
            "from kinegraph.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['storyboard', '--help'])\n"
            "    except SystemExit:\n        pass\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr


def test_modes_are_the_four_timing_modes():
    assert MODES == ("earliest", "latest", "fluid", "average")


def test_a_chosen_name_equal_to_another_segments_default_name_is_reported():
    board = Storyboard()
    board.segment(0, 1, 1.0)  # named "0->1" by default
    board.segment(1, 2, 1.0, name="0->1")
    with pytest.raises(StoryboardError, match=r"segment name '0->1' is used by 2 segments "
                                              r"\(0→1, 1→2\).*0→1 has it by default"):
        board.schedule()


def test_array_level_duration_error_prints_a_plain_number():
    with pytest.raises(StoryboardError, match=r"segment 0 has duration nan; durations must"):
        critical_path_method([0], [1], [float("nan")], 2)


def test_a_file_path_with_an_equals_sign_is_read_as_a_file(tmp_path):
    folder = tmp_path / "take=2"
    folder.mkdir()
    path = folder / "board.toml"
    path.write_text('mode = "earliest"\n[[segment]]\nfrom = 0\nto = 1\nduration = 2.5\n')
    board = Storyboard.from_toml(str(path))
    assert board.mode == "earliest" and board.schedule().total == 2.5
    assert Storyboard.from_toml('mode = "latest"\n[[segment]]\nfrom = 0\nto = 1\n'
                                'duration = 1.0\n').mode == "latest"


def test_cli_draws_the_storyboard_with_graphviz(tmp_path):
    svg = tmp_path / "luxo.svg"
    proc = run_cli(EXAMPLE, "--dot", svg)
    assert proc.returncode == 0, proc.stderr
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text
    assert 'stroke-width="3"' in text  # the critical path is drawn bold
    proc = run_cli(EXAMPLE, "--dot", tmp_path / "luxo.jpg")
    assert proc.returncode == 2 and "valid: .dot, .gv, .svg, .png, .pdf" in proc.stderr
