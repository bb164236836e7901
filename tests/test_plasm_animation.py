"""DOF-bearing models, behaviours, MOVE, ANIMATION and the PLaSM++ paper's two examples."""

import numpy as np
import pytest
from conftest import load_example

from kinegraph.animation import Animation
from kinegraph.errors import PlasmError
from kinegraph.plasm import (
    AA,
    ANIMATION,
    BEZIER,
    CUBOID,
    DEF,
    MOVE,
    PI,
    STRUCT,
    Behaviour,
    R,
    Sampling,
    T,
    behaviour,
    keyframe_times,
)
from kinegraph.scene import Model, Node
from kinegraph.storyboard import Storyboard

rod = T([1, 2])([-1, -18])(CUBOID([2, 18, 1]))


@DEF(a1=(-180, 180), a2=(-180, 180), a3=(-180, 180))
def arm(a1, a2, a3):
    def dof(a):
        return T(2)(-18) @ R([1, 2])(PI / 180 * a)

    return STRUCT([rod, dof(a1), rod, dof(a2), rod, dof(a3), rod])


def tip(node):
    """World position of the last rod's origin (the wrist)."""
    last = [w for _, n, w in node.walk() if n.mesh is not None][-1]
    return last[:3, 3]


def test_def_makes_a_model_callable_with_a_configuration_list():
    assert isinstance(arm, Model)
    assert arm.dof_names == ("a1", "a2", "a3")
    assert arm.dof("a2").range == (-180.0, 180.0)
    straight = arm([0, 0, 0])
    assert isinstance(straight, Node)
    assert tip(straight) == pytest.approx([0, -54, 0])
    bent = arm(90, 0, 0)  # the second rod turns to +x after the first rod
    assert tip(bent) == pytest.approx([36, -18, 0], abs=1e-9)
    assert tip(arm(a1=90, a2=-90, a3=0)) == pytest.approx([18, -36, 0], abs=1e-9)
    with pytest.raises(PlasmError, match="a2.*200.*-180, 180"):
        arm([0, 200, 0])


def test_def_without_ranges_and_errors():
    @DEF
    def slab(height=1.0):
        return CUBOID([1, 1, height])

    assert slab.dofs[0].default == 1.0 and isinstance(slab(2.0), Node)
    with pytest.raises(PlasmError, match="not parameters"):
        DEF(b=(0, 1))(lambda a: CUBOID([a]))


def test_sampling_has_n_plus_one_points():
    s = Sampling(18)
    assert len(s) == 19 and s[0] == 0 and s[-1] == 1
    assert np.diff(s) == pytest.approx(np.full(18, 1 / 18))
    with pytest.raises(PlasmError, match="Sampling"):
        Sampling(0)


def test_behaviour_rejects_a_time_that_does_not_increase():
    with pytest.raises(PlasmError, match=r"sample 2 \(1\) is not after the time of sample 1 \(1\)"):
        Behaviour([[0, 0], [1, 5], [1, 6], [2, 7]])
    with pytest.raises(PlasmError, match="sample 3"):
        Behaviour([[0, 0], [1, 5], [2, 6], [1.5, 7]])
    with pytest.raises(PlasmError, match="at\\s+least 2 samples"):
        Behaviour([[0, 1]])
    # a Bézier whose time control values go back makes time run backwards somewhere
    backwards = BEZIER([[0, 0], [10, 1], [-10, 2], [1, 3]])
    with pytest.raises(PlasmError, match="strictly increase"):
        Behaviour.from_curve(backwards, Sampling(20))


def test_behaviour_from_a_bezier_in_state_space():
    motion = BEZIER([[0, 0, 0, 0], [10, 90, 0, 0], [15, 0, 90, 0], [20, 0, 0, 90]])
    b = Behaviour.from_curve(motion, Sampling(18))
    assert len(b) == 19 and b.dim == 3
    assert b.times[0] == 0 and b.times[-1] == 20
    assert b.configurations[-1] == pytest.approx([0, 0, 90])
    assert b.parameters[[0, -1]] == pytest.approx([0, 1])


def test_move_holds_the_sampled_configurations():
    b = Behaviour([[0, 0, 0, 0], [1, 10, 20, 30], [3, 40, 50, 60]])
    m = MOVE(arm, b)
    assert m.times == pytest.approx([0, 1, 3])
    assert m.configurations[1] == pytest.approx([10, 20, 30])
    assert len(m.nodes()) == 3
    assert len(m.superimposition().children) == 3
    assert MOVE(arm)(b).configurations.shape == (3, 3)
    with pytest.raises(PlasmError, match="2 configuration value.*3 DOFs"):
        MOVE(arm, Behaviour([[0, 1, 2], [1, 2, 3]]))
    with pytest.raises(PlasmError, match="sample 1.*'a3'.*400"):
        MOVE(arm, Behaviour([[0, 0, 0, 0], [1, 0, 0, 400]]))
    with pytest.raises(PlasmError, match="MOVE.*DEF"):
        MOVE(lambda a: a, b)


def test_the_superimposition_works_as_written():
    CSpath = BEZIER([[0, 0, 0], [90, -90, 45], [-45, 90, 90], [30, 30, 30]])
    picture = STRUCT(AA(arm)(AA(CSpath)(Sampling(18))))
    assert isinstance(picture, Node)
    assert len(picture.children) == 19  # Sampling(18) = [0, 1/18, …, 1]
    drawn = [n for _, n, _ in picture.walk() if n.mesh is not None]
    assert len(drawn) == 19 * 4
    # the last arm is the one at the curve's end point
    assert tip(picture.children[-1]) == pytest.approx(tip(arm([30, 30, 30])))


def test_animation_interpolates_the_samples_linearly():
    b = Behaviour([[0, 0, 0, 0], [2, 20, 40, 60], [6, 60, 0, 0]])
    anim = ANIMATION([MOVE(arm, b, name="reach")])
    assert isinstance(anim, Animation)
    assert anim.duration == pytest.approx(6.0)
    assert anim.segments == {"reach": (0.0, 6.0)}
    assert anim.sample(arm, "a1", [0, 1, 2, 4, 6]) == pytest.approx([0, 10, 20, 40, 60])
    frame = anim.evaluate(1.0)
    expected = arm([10, 20, 30])
    assert tip(Node("x", children=[expected])) == pytest.approx(
        frame.matrices[-1][:3, 3], abs=1e-9)


def test_animation_on_a_storyboard_timeline_with_subtiming():
    board = Storyboard(mode="average")
    board.segment(0, 1, 2.0, name="first")
    board.segment(1, 2, 4.0, name="second", subtiming=[0.0, 0.1, 0.6, 1.0])
    timeline = board.schedule()
    b1 = behaviour([0, 1], BEZIER([[0, 0, 0], [30, 0, 0]]), 4)
    b2 = behaviour([0, 1], BEZIER([[30, 0, 0], [30, 90, 0]]), 10)
    anim = ANIMATION([MOVE(arm, b1), MOVE(arm, b2)], timeline)
    assert anim.segments == {"first": (0.0, 2.0), "second": (2.0, 6.0)}
    second = [x for x in anim.bindings if x.segment == "second" and x.prop == "a2"][0]
    u = np.array(Sampling(10))
    # u = B(s): the sample with parameter u is reached at the fraction s of the segment
    # where the sub-timing's Bézier B gives u (the storyboard's local_time convention)
    s = np.asarray(second.source.times) / 4.0
    cubic = 3 * (1 - s) ** 2 * s * 0.1 + 3 * (1 - s) * s ** 2 * 0.6 + s ** 3
    assert second.start == 2.0
    assert cubic == pytest.approx(u, abs=1e-4)
    seg = timeline.segment("second")
    assert seg.local_time(2.0 + np.asarray(second.source.times)) == pytest.approx(u, abs=1e-4)
    assert keyframe_times(anim) == [0.0, 2.0, 6.0]
    with pytest.raises(PlasmError, match="3 MOVEs.*2 segments"):
        ANIMATION([MOVE(arm, b1)] * 3, timeline)


# ---------------------------------------------------------------- the examples
def test_arm_example():
    ns = load_example("arm_plasm")
    anim = ns["animation"]
    assert isinstance(anim, Animation) and anim.duration == pytest.approx(20.0)
    assert len(ns["superimposition"].children) == 19
    keys = [b for b in anim.bindings if b.prop == "a1"][0].source
    assert len(keys.times) == 19
    frame = anim.evaluate(7.5)
    assert [m.name for m in frame.materials] == ["red", "green", "blue", "white"]


def test_luxo_example_follows_the_average_timing_of_the_storyboard():
    ns = load_example("luxo")
    anim = ns["animation"]
    spans = anim.segments
    # docs/algorithms.md#luxo-storyboard: tm = t for every event but 2 (tm2 = 15)
    assert spans["luxo jumps in"] == (0.0, 3.0)
    assert spans["luxo looks around"] == (3.0, 15.0)
    assert spans["luxo turns to the friend"] == (15.0, 20.0)
    assert spans["luxo hops after the friend"] == (20.0, 24.0)
    assert spans["friend rolls in"] == (3.0, 13.0)
    assert spans["friend circles luxo"] == (13.0, 18.0)
    assert spans["friend bounces away"] == (18.0, 20.0)
    assert ns["keyframes"] == [0.0, 3.0, 13.0, 15.0, 18.0, 20.0, 24.0]
    assert anim.duration == pytest.approx(24.0)
    bounce = [b for b in anim.bindings if b.segment == "friend bounces away"][0]
    assert len(bounce.source.times) == 11  # 10 behaviour samples → 11 key samples
    assert not np.allclose(np.diff(bounce.source.times), 0.2)  # non-linear sub-timing
    for t in (0.0, 8.0, 19.0, 24.0):
        frame = anim.evaluate(t)
        assert frame.triangle_count > 1000


def test_animation_accepts_a_timeline_whose_subtiming_is_given_as_control_values():
    from dataclasses import replace

    from kinegraph.storyboard import Timeline

    board = Storyboard(mode="average")
    board.segment(0, 1, 4.0, name="only", subtiming=[0.0, 0.1, 0.6, 1.0])
    timeline = board.schedule()
    raw = Timeline(timeline.total, timeline.mode, timeline.critical_path, timeline.events,
                   [replace(timeline.segments[0], time_map=[0.0, 0.1, 0.6, 1.0])])
    move = MOVE(arm, behaviour([0, 1], BEZIER([[0, 0, 0], [30, 0, 0]]), 4))
    keys = [b for b in ANIMATION([move], raw).bindings if b.prop == "a1"][0].source.times
    same = [b for b in ANIMATION([move], timeline).bindings if b.prop == "a1"][0].source.times
    assert np.asarray(keys) == pytest.approx(np.asarray(same))


def test_a_misspelt_move_name_is_an_error_when_others_match_by_name():
    board = Storyboard(mode="average")
    board.segment(0, 1, 2.0, name="first")
    board.segment(1, 2, 2.0, name="second")
    timeline = board.schedule()
    b = behaviour([0, 1], BEZIER([[0, 0, 0], [30, 0, 0]]), 4)
    with pytest.raises(PlasmError, match="'secnod' names no segment.*first, second"):
        ANIMATION([MOVE(arm, b, name="first"), MOVE(arm, b, name="secnod")], timeline)
