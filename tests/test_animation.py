"""Animation: bindings, evaluation, determinism, packed evaluation, errors."""

import numpy as np
import pytest

import kinegraph as kg
from kinegraph.animation import Animation
from kinegraph.errors import AnimationError, SceneError
from kinegraph.geometry import cuboid, sphere
from kinegraph.motion import Bezier, Channel, FollowPath, Increments, quat_from_axis_angle
from kinegraph.scene import DOF, Material, Model, Node, PointLight


def _box(name="box", **kw):
    return Node(name, mesh=cuboid(1.0, center=True), **kw)


def test_channel_drives_translation_and_holds_ends():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "translation", Channel([0.0, 1.0, 2.0], [[0, 0, 0], [2, 0, 0], [2, 4, 0]]))
    assert anim.duration == 2.0 and anim.frame_count == 48
    assert np.allclose(anim.evaluate(0.5).position("box"), [1, 0, 0])
    assert np.allclose(anim.evaluate(1.5).position("box"), [2, 2, 0])
    assert np.allclose(anim.evaluate(5.0).position("box"), [2, 4, 0])  # held after the end


def test_evaluate_is_pure_and_deterministic():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "rotation", Channel([0, 1], [[1, 0, 0, 0], list(quat_from_axis_angle((0, 0, 1), 2.0))],
                                       rotation=True))
    a = anim.evaluate(0.37)
    anim.evaluate(0.9)
    b = anim.evaluate(0.37)
    assert np.array_equal(a.matrices, b.matrices)
    assert np.array_equal(box.rotation, [1, 0, 0, 0])  # the scene itself is untouched


def test_packed_evaluation_matches_one_node_at_a_time():
    rng = np.random.default_rng(3)
    root = Node("root")
    nodes = [root.add(_box(f"n{i}")) and root.children[-1] for i in range(50)]
    anim = Animation(root)
    channels = []
    for n in nodes:
        times = np.sort(rng.uniform(0, 3, 4))
        ch = Channel(times, rng.normal(size=(4, 3)))
        channels.append(ch)
        anim.bind(n, "translation", ch)
    frame = anim.evaluate(1.3)
    for n, ch in zip(nodes, channels):
        assert np.allclose(frame.position(n.name), ch(np.array([1.3]))[0])


def test_consecutive_bindings_hand_over():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "translation", Bezier([[0, 0, 0], [1, 0, 0]]), start=0, end=1)
    anim.bind(box, "translation", Bezier([[1, 0, 0], [1, 5, 0]]), start=1, end=2)
    assert np.allclose(anim.evaluate(0.5).position("box"), [0.5, 0, 0])
    assert np.allclose(anim.evaluate(1.5).position("box"), [1, 2.5, 0])


def test_model_dofs_follow_a_configuration_space_curve():
    def build(a=0.0, b=0.0):
        return Node("m", children=[Node("j", rotation=quat_from_axis_angle((0, 0, 1), a),
                                        children=[_box("tip", translation=(1 + b, 0, 0))])])

    model = Model("m", build, dofs=[DOF("a", (-4, 4)), DOF("b", (0, 1))])
    anim = Animation(Node("root", children=[model]))
    anim.bind(model, ("a", "b"), Bezier([[0, 0], [np.pi / 2, 1]]), start=0, end=1)
    assert np.allclose(anim.evaluate(1.0).position("tip"), [0, 2, 0])
    assert np.allclose(anim.evaluate(0.0).position("tip"), [1, 0, 0])
    with pytest.raises(SceneError, match="no DOF 'c'"):
        anim.bind(model, "c", 1.0)


def test_increments_and_path_apply_together():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "increments", Increments(rotation=(0, 0, np.pi / 24), frames=24))
    anim.bind(box, "path", FollowPath(Bezier([[0, 0, 0], [4, 0, 0]])), start=0, end=1)
    frame = anim.evaluate(0.5)  # frame 12: 90° turned, halfway along
    assert np.allclose(frame.position("box"), [2, 0, 0])
    assert np.allclose(frame.world("box")[:3, 0], [0, 1, 0], atol=1e-9)


def test_time_varying_mesh_visibility_material_light_camera():
    small, big = sphere(0.5, 8, 4), sphere(2.0, 8, 4)
    ball = Node("ball", mesh=small, material=Material(color=(1, 0, 0)))
    hidden = _box("hidden")
    lamp = PointLight(position=(0, 0, 5))
    anim = Animation(Node("root", children=[ball, hidden]), duration=2.0, lights=[lamp],
                     camera=kg.PerspectiveCamera(position=(0, -9, 0)))
    anim.bind(ball, "mesh", lambda t: small if t < 1 else big)
    anim.bind(hidden, "visible", lambda t: t < 1)
    anim.bind(ball, "material.opacity", Channel([0, 2], [1.0, 0.0]))
    anim.bind(lamp, "intensity", Channel([0, 2], [1.0, 3.0]))
    anim.bind("camera", "fov", Channel([0, 2], [0.5, 1.0]))
    early, late = anim.evaluate(0.5), anim.evaluate(1.5)
    assert early.meshes[early.paths.index("root/ball")] is small
    assert late.meshes[late.paths.index("root/ball")] is big
    assert "root/hidden" in early.paths and "root/hidden" not in late.paths
    assert np.isclose(late.materials[0].opacity, 0.25)
    assert np.isclose(late.lights[0].intensity, 2.5)
    assert np.isclose(late.camera.fov, 0.875)


def test_auto_camera_sees_the_motion():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "translation", Channel([0, 1], [[0, 0, 0], [10, 0, 0]]))
    cam = anim.camera
    assert 0 < cam.target[0] < 10


@pytest.mark.parametrize("call, words", [
    (lambda a, n: a.bind(n, "colour", 1), "no animatable property 'colour'"),
    (lambda a, n: a.bind("nobody", "translation", (0, 0, 0)), "no node named 'nobody'"),
    (lambda a, n: a.bind(n, "translation", Bezier([[0, 0, 0], [1, 0, 0]]), start=2, end=1),
     "end 1.0 is before start 2.0"),
    (lambda a, n: a.evaluate(float("nan")), "time = nan: expected a finite number of seconds"),
])
def test_animation_errors(call, words):
    box = _box()
    anim = Animation(Node("root", children=[box]))
    with pytest.raises((AnimationError, SceneError), match=words):
        call(anim, box)


def test_bad_animation_arguments():
    with pytest.raises(AnimationError, match="fps"):
        Animation(Node("r"), fps=0)
    with pytest.raises(AnimationError, match="duration"):
        Animation(Node("r"), duration=-1)
    with pytest.raises(AnimationError, match="expected a Node"):
        Animation("scene")


def test_packed_channel_and_separately_evaluated_rotation_compose():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "translation", Channel([0, 1], [[0, 0, 0], [2, 0, 0]]))
    turn = quat_from_axis_angle((0, 0, 1), 1.0)
    # a curve is evaluated on its own, so the node leaves the packed batch
    anim.bind(box, "rotation", Bezier([[1, 0, 0, 0], list(turn)]), end=1)
    frame = anim.evaluate(0.5)
    assert np.allclose(frame.position("box"), [1, 0, 0])
    assert not anim._plan[1].keys


def test_every_interpolation_takes_the_packed_path_and_agrees_with_the_channels():
    rng = np.random.default_rng(11)
    root = Node("root")
    anim = Animation(root)
    channels = []
    for i, kind in enumerate(["step", "linear", "bezier", "tcb"] * 5):
        node = root.add(_box(f"n{i}")).children[-1]
        times = np.sort(rng.uniform(0, 3, 4)) + np.arange(4) * 1e-2
        tr = Channel(times, rng.normal(size=(4, 3)), kind)
        q = rng.normal(size=(4, 4))
        rot = Channel(times, q / np.linalg.norm(q, axis=1, keepdims=True), kind, rotation=True)
        anim.bind(node, "translation", tr)
        anim.bind(node, "rotation", rot)
        channels.append((node, tr, rot))
    for t in (0.0, 0.7, 1.9, 3.5):
        frame = anim.evaluate(t)
        for node, tr, rot in channels:
            expected = kg.scene.trs_matrix(tr(np.array([t]))[0], rot(np.array([t]))[0], (1, 1, 1))
            assert np.allclose(frame.world(node.name), expected, atol=1e-12)
    assert len(anim._plan[1].keys) == 40


def test_explicit_end_holds_a_channel_in_the_fast_path_too():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "translation", Channel([0, 2], [[0, 0, 0], [2, 0, 0]]), end=1.0)
    assert np.allclose(anim.evaluate(1.5).position("box"), [1, 0, 0])
    assert np.allclose(anim.sample(box, "translation", [1.5])[0], [1, 0, 0])


def test_visibility_binding_can_show_a_hidden_subtree():
    child = _box("child")
    group = Node("group", children=[child], visible=False)
    anim = Animation(Node("root", children=[group]), duration=2.0)
    anim.bind(group, "visible", lambda t: t > 1)
    assert "root/group/child" not in anim.evaluate(0.5).paths
    assert "root/group/child" in anim.evaluate(1.5).paths


def test_animated_material_starts_from_the_inherited_one_and_passes_down():
    leaf = _box("leaf")
    parent = Node("parent", children=[leaf], material=Material(color=(1, 0, 0)))
    anim = Animation(Node("root", children=[parent]))
    anim.bind(parent, "material.opacity", Channel([0, 1], [1.0, 0.0]))
    mat = anim.evaluate(0.5).materials[0]
    assert mat.color == (1.0, 0.0, 0.0) and np.isclose(mat.opacity, 0.5)
    with pytest.raises(AnimationError, match="no animatable property 'opactiy'"):
        anim.bind(parent, "material.opactiy", 1.0)


def test_binding_a_node_inside_a_model_touches_only_that_node():
    def build(a=0.0):
        return Node("m", children=[Node("arm", translation=(a, 0, 0), mesh=cuboid(1.0))])

    model = Model("m", build, dofs=[DOF("a", (0, 5))])
    other = Node("arm", translation=(10, 0, 0), mesh=cuboid(1.0))
    scene = Node("root", children=[model, Node("side", children=[other])])
    anim = Animation(scene)
    anim.bind(model, "a", Bezier([[0.0], [4.0]]), end=1)
    anim.bind("m/arm", "scale", (2.0, 2.0, 2.0))
    frame = anim.evaluate(1.0)
    assert np.allclose(frame.world("root/m/arm")[:3, :3], 2 * np.eye(3))
    assert np.allclose(frame.position("root/m/arm"), [4, 0, 0])
    assert np.allclose(frame.world("root/side/arm")[:3, :3], np.eye(3))


def test_packed_nodes_and_a_model_in_one_scene():
    box = _box()
    model = Model("m", lambda a=0.0: Node("mr", children=[_box("tip", translation=(a, 0, 0))]),
                  dofs=[DOF("a", (0, 5))])
    anim = Animation(Node("root", children=[box, model]))
    anim.bind(box, "translation", Channel([0, 2], [[0, 0, 0], [4, 0, 0]]))
    anim.bind(model, "a", Bezier([[0.0], [5.0]]), end=2)
    frame = anim.evaluate(1.0)
    assert anim._plan[1].keys  # the box takes the packed path despite the Model
    assert np.allclose(frame.position("box"), [2, 0, 0])
    assert np.allclose(frame.position("tip"), [2.5, 0, 0])
    assert frame.instance_paths[:2] == ["root", "root/box"]
    with pytest.raises(AnimationError, match="not in the scene"):
        anim.bind(_box("stray"), "translation", (1, 2, 3))
        anim.evaluate(0.0)


@pytest.mark.parametrize("prop, source, words", [
    ("translation", (1, 2), "translation: its source gave 2 value"),
    ("rotation", (0, 0, 1.0), "euler_to_quaternion"),
    ("mesh", lambda t: "cube", "expected a kinegraph Mesh"),
])
def test_a_source_of_the_wrong_shape_is_named(prop, source, words):
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, prop, source)
    with pytest.raises(AnimationError, match=words):
        anim.evaluate(0.0)


def test_packed_channel_also_moves_the_node_inside_a_model_build():
    shared = _box("shared")
    model = Model("arm", lambda a=0.0: Node("arm", children=[shared]), dofs=[DOF("a", (0, 1))])
    anim = Animation(Node("root", children=[Node("static", children=[shared]), model]))
    anim.bind(shared, "translation", Channel([0, 1], [[0, 0, 0], [5, 0, 0]]))
    frame = anim.evaluate(1.0)
    assert np.allclose(frame.position("root/static/shared"), [5, 0, 0])
    assert np.allclose(frame.position("root/arm/shared"), [5, 0, 0])


def test_keys_before_zero_are_not_played_before_the_start():
    box = _box()
    anim = Animation(Node("root", children=[box]))
    anim.bind(box, "translation", Channel([-1, 1], [[0, 0, 0], [2, 0, 0]]), start=1.0)
    assert np.allclose(anim.evaluate(0.5).position("box"), anim.sample(box, "translation", [0.5])[0])


def test_a_model_inside_a_model_is_bound_by_name():
    hand = Model("hand", lambda g=0.0: Node("palm", children=[_box("finger", translation=(g, 0, 0))]),
                 dofs=[DOF("g", (0, 1))])
    arm = Model("arm", lambda a=0.0: Node("arm", children=[hand]), dofs=[DOF("a", (0, 1))])
    anim = Animation(Node("root", children=[arm]))
    anim.bind("hand", "g", Bezier([[0.0], [1.0]]), end=1)
    assert np.allclose(anim.evaluate(1.0).position("finger"), [1, 0, 0])


def test_every_source_is_read_through_one_motion_protocol():
    from kinegraph.animation.binding import (
        ChannelMotion,
        ConstantMotion,
        CurveMotion,
        FunctionMotion,
        IncrementsMotion,
        PathMotion,
    )

    box = _box()
    anim = Animation(Node("root", children=[box]), duration=2.0)
    sources = {
        ChannelMotion: ("translation", Channel([0, 1], [[0, 0, 0], [2, 0, 0]])),
        CurveMotion: ("scale", Bezier([[1.0], [3.0]])),
        IncrementsMotion: ("increments", Increments(rotation=(0, 0, 0.1), frames=12)),
        PathMotion: ("path", FollowPath(Bezier([[0, 0, 0], [4, 0, 0]]))),
        FunctionMotion: ("visible", lambda t: t < 1.5),
        ConstantMotion: ("material", Material(color=(0, 0, 1))),
    }
    times = np.array([0.0, 0.3, 1.0, 1.7, 2.5])
    for kind, (prop, source) in sources.items():
        b = anim.bind(box, prop, source, start=0.2)
        assert type(b.motion) is kind
        many = b.values_at(times, anim.duration)
        assert len(many) == len(times)
        for t, v in zip(times, many):
            one = b.value_at(t, anim.duration)
            if isinstance(one, dict):
                assert all(np.allclose(one[k], v[k]) for k in one)
            elif isinstance(one, Material):
                assert one is v
            else:
                assert np.allclose(one, v)
    # natural ends: a channel's last key, increments' frames at the animation's rate
    assert anim.bindings[0].end == pytest.approx(1.2)
    assert anim.bindings[2].end == pytest.approx(0.2 + 12 / anim.fps)
    assert anim.bindings[1].end is None and anim.bindings[4].end is None


def test_the_packed_path_and_the_exporters_direct_keys_follow_one_rule():
    from kinegraph.animation.plan import node_properties, packable
    from kinegraph.io.sampling import direct_tracks

    nodes = [_box(f"n{i}") for i in range(6)]
    anim = Animation(Node("root", children=nodes), duration=2.0)
    key = Channel([0, 1], [[0, 0, 0], [1, 0, 0]])
    anim.bind(nodes[0], "translation", key)                                  # packed, direct
    anim.bind(nodes[1], "translation", key, time_map=lambda u: u ** 2)       # a time map: neither
    anim.bind(nodes[2], "translation", key)
    anim.bind(nodes[2], "translation", key, start=1.0)                       # two bindings: neither
    anim.bind(nodes[3], "translation", key)
    anim.bind(nodes[3], "path", FollowPath(Bezier([[0, 0, 0], [0, 1, 0]])))  # composed: neither
    anim.bind(nodes[4], "scale", kg.motion.CatmullRom([[1, 1, 1], [2, 2, 2], [1, 1, 1]]), end=1.0)
    nodes[5].matrix = np.eye(4)
    anim.bind(nodes[5], "rotation", Channel([0, 1], [[1, 0, 0, 0], [0, 0, 0, 1]]))  # a matrix: neither
    anim.evaluate(0.5)
    groups: dict = {}
    for b in anim.bindings:
        groups.setdefault((id(b.target), b.prop), []).append(b)
    props = node_properties(anim.bindings)
    allowed = {k for k, g in groups.items() if packable(g, props)}
    assert allowed == {(id(nodes[0]), "translation"), (id(nodes[4]), "scale")}
    assert anim._plan[1].keys == {(id(nodes[0]), "translation")}  # the curve is not a channel
    assert set(direct_tracks(anim)) == allowed


def test_frame_and_draw_item_are_dataclasses():
    import dataclasses

    from kinegraph.animation import DrawItem, Frame

    names = [f.name for f in dataclasses.fields(Frame)]
    assert names[:10] == ["time", "index", "paths", "matrices", "meshes", "materials", "nodes",
                          "camera", "lights", "background"]
    assert {"instance_paths", "world_matrices"} <= set(names)
    frame = Animation(Node("root", children=[_box()])).evaluate(0.0)
    item = frame.items[0]
    assert isinstance(item, DrawItem) and item.path == "root/box" and item.node.name == "box"
    assert dataclasses.replace(frame, time=2.0).position("box").tolist() == [0, 0, 0]
