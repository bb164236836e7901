"""The storyboard projected into a plane of the configuration space (the PLaSM++
paper's Figure 9): ``kinegraph storyboard SCRIPT --plot-cs DOF_X DOF_Y``."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES
from PIL import Image

from kinegraph.animation.cs_plot import dof_names, plot_projection, project_storyboard
from kinegraph.cli.main import main
from kinegraph.cli.script import load_namespace_and_animation
from kinegraph.errors import AnimationError

SCRIPT = EXAMPLES / "luxo_cs.py"


@pytest.fixture(scope="module")
def luxo():
    namespace, animation = load_namespace_and_animation(SCRIPT)
    return animation, namespace["timeline"]


def _model(animation, name):
    return next(b.target for b in animation.bindings if getattr(b.target, "name", None) == name
                and b.prop in getattr(b.target, "dof_names", ()))


def test_events_stand_at_the_configurations_of_their_times(luxo):
    animation, timeline = luxo
    cs = project_storyboard(animation, timeline, "x", "y")
    assert cs.labels == ("x (dm)", "y (dm)") and cs.units == ("dm", "dm")
    assert cs.actors == ["luxo", "friend"]
    points = {(e.actor, e.event): e for e in cs.events}
    assert sorted(points) == sorted([("luxo", k) for k in range(5)] +
                                    [("friend", k) for k in range(5, 9)])
    for (actor, event), e in points.items():
        # average timing: every event happens at its tm
        assert e.time == pytest.approx(timeline.events[event].tm)
        model = _model(animation, actor)
        expected = [animation.sample(model, d, [e.time])[0] for d in ("x", "y")]
        assert np.allclose(e.point, expected)
    # the ends of the CS paths of examples/luxo.py
    assert np.allclose(points["luxo", 0].point, [-14, 0]) and np.allclose(points["luxo", 4].point, [-1, -4])
    assert np.allclose(points["friend", 5].point, [16, 5]) and np.allclose(points["friend", 8].point, [2, -9])


def test_arcs_follow_the_segments_and_mark_their_key_frames(luxo):
    animation, timeline = luxo
    cs = project_storyboard(animation, timeline, "x", "heading", samples=40)
    assert len(cs.arcs) == 4 and {a.actor for a in cs.arcs} == {"luxo"}   # the ball has no heading
    for arc in cs.arcs:
        seg = timeline.segment(arc.segment)
        assert (arc.source, arc.target, arc.start, arc.end) == (seg.source, seg.target, seg.start, seg.end)
        assert arc.points.shape == (40, 2) and arc.times[0] == seg.start and arc.times[-1] == seg.end
        assert len(arc.key_times) == 11                          # 10 behaviour samples: 11 keys
        model = _model(animation, "luxo")
        assert np.allclose(arc.key_points[:, 1], animation.sample(model, "heading", arc.key_times))
    # "looks around" turns the head to 70° and back through −70°
    look = next(a for a in cs.arcs if a.segment == "luxo looks around")
    assert look.points[:, 1].max() > 20 and look.points[:, 1].min() < -20
    assert np.allclose(look.points[[0, -1], 1], 0.0)


def test_named_dofs_of_two_models_make_one_curve_of_the_scene(luxo):
    animation, timeline = luxo
    cs = project_storyboard(animation, timeline, "luxo.x", "friend.x")
    luxo_model, friend_model = _model(animation, "luxo"), _model(animation, "friend")
    for arc in cs.arcs:                         # every segment of both actors, one plane
        assert np.allclose(arc.points[:, 0], animation.sample(luxo_model, "x", arc.times))
        assert np.allclose(arc.points[:, 1], animation.sample(friend_model, "x", arc.times))
    assert len(cs.arcs) == 7


def test_an_unknown_dof_lists_the_valid_ones(luxo):
    animation, timeline = luxo
    assert "luxo.a1" in dof_names(animation) and "spin" in dof_names(animation)
    with pytest.raises(AnimationError, match=r"'knee'.*valid DOFs: luxo\.x, .*spin"):
        project_storyboard(animation, timeline, "knee", "y")


def test_the_picture_is_written(luxo, tmp_path):
    animation, timeline = luxo
    out = plot_projection(project_storyboard(animation, timeline, "a1", "a2"), tmp_path / "a.png",
                          size=(4, 3), dpi=50)
    with Image.open(out) as picture:
        assert picture.size == (200, 150)


def test_cli_plot_cs(tmp_path, capsys):
    out = tmp_path / "plots" / "luxo_cs.png"
    assert main(["storyboard", str(SCRIPT), "--plot-cs", "x", "y", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "critical path: 0 -> 1" in printed and printed.strip().endswith(str(out))
    with Image.open(out) as picture:
        assert picture.format == "PNG" and min(picture.size) > 300
    # a bad DOF: one line naming the valid ones, exit 2, no picture
    bad = tmp_path / "bad.png"
    assert main(["storyboard", str(SCRIPT), "--plot-cs", "x", "elbow", "-o", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'elbow'" in err and "luxo.a2" in err
    assert not bad.exists()


def test_cli_plot_cs_needs_a_script_and_a_picture_name(tmp_path, capsys):
    toml = EXAMPLES / "luxo_storyboard.toml"
    assert main(["storyboard", str(toml), "--plot-cs", "x", "y", "-o", str(tmp_path / "a.png")]) == 2
    assert "needs a script" in capsys.readouterr().err
    assert main(["storyboard", str(toml), "-o", str(tmp_path / "a.png")]) == 2
    assert "--plot-cs" in capsys.readouterr().err
    assert main(["storyboard", str(SCRIPT), "--plot-cs", "x", "y", "-o", str(tmp_path / "a.gif")]) == 2
    assert ".png, .svg, .pdf" in capsys.readouterr().err
