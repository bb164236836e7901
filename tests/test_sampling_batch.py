"""The bulk evaluation exporters sample with (``Animation.evaluate_many``) gives the
frames of ``Animation.evaluate`` at each time, to 1e-9, on every kind of source."""

from __future__ import annotations

import export_scenes as S
import numpy as np
import pytest

from kinegraph.animation import Animation, batch
from kinegraph.geometry import cuboid
from kinegraph.io import sampling
from kinegraph.motion import Channel, FollowPath, Increments
from kinegraph.motion.quaternion import quat_from_axis_angle
from kinegraph.scene import Material, Node, PerspectiveCamera, PointLight


def studio(name: str, edit=None) -> Animation:
    from kinegraph.studio.builder import Builder
    from kinegraph.studio.templates import template

    doc = template(name)
    if edit is not None:
        edit(doc)
    return Builder().build(doc).animation


def mixed_timings(doc):
    """Luxo's storyboard with segments timed their own ways and sub-timings."""
    segs = doc["storyboard"]["segments"]
    segs["look"]["timing"] = segs["turn"]["timing"] = "latest"
    segs["jump"]["subtiming"] = [0.0, 0.3, 0.7, 1.0]
    segs["roll"]["subtiming"] = [0.0, 0.6, 0.9, 1.0]


def sources() -> Animation:
    """Increments, a FollowPath with heading, a blinking function, a node with an
    explicit matrix, a channel switching to another, a material and a light."""
    spin = Node("spin", mesh=cuboid(0.5, center=True), translation=(0.0, 2.0, 0.0))
    walker = Node("walker", mesh=cuboid(0.2), children=[Node("hat", mesh=cuboid(0.1),
                                                              translation=(0, 0, 0.3))])
    blink = Node("blink", mesh=cuboid(0.3), translation=(2.0, 0.0, 0.0))
    stretched = Node("stretched", mesh=cuboid(0.3), matrix=np.diag([1.0, 2.0, 1.0, 1.0]))
    paint = Material(color=(0.2, 0.3, 0.4), name="paint")
    painted = Node("painted", mesh=cuboid(0.2), material=paint)
    lamp = PointLight(position=(0.0, 0.0, 3.0), name="lamp")
    root = Node("scene", children=[spin, walker, blink, stretched, painted])
    anim = Animation(root, duration=1.3, fps=10, lights=[lamp],
                     camera=PerspectiveCamera(position=(0, -8, 2), target=(0, 0, 0)))
    anim.bind(spin, "increments", Increments(rotation=(0.0, 0.0, 0.1), frames=10))
    anim.bind(spin, "scale", Channel([0.0, 1.0], [[1.0], [2.0]]))
    anim.bind(walker, "path", FollowPath(np.array([[0, 0, 0], [1, 1, 0], [2, 0, 1], [3, 1, 0]]),
                                         orient=True), end=1.2)
    anim.bind(blink, "visible", lambda t: t < 0.6)
    anim.bind(stretched, "scale", Channel([0.0, 1.0], [[1, 1, 1], [2, 2, 2]]))
    anim.bind(painted, "translation", Channel([0.0, 0.5], [[0, 0, 0], [1, 0, 0]]))
    anim.bind(painted, "translation", Channel([0.0, 0.5], [[1, 0, 0], [1, 1, 0]]), start=0.6,
              time_map=lambda u: u * u)
    anim.bind(painted, "material.opacity", Channel([0.0, 1.3], [[1.0], [0.4]]))
    anim.bind(paint, "color", Channel([0.0, 1.3], [[0.2, 0.3, 0.4], [0.9, 0.3, 0.1]]))
    anim.bind(lamp, "intensity", Channel([0.0, 1.3], [[1.0], [0.2]]))
    anim.bind("camera", "fov", Channel([0.0, 1.3], [[0.6], [0.8]]))
    return anim


def looking() -> Animation:
    """A turning rig whose child looks at a moving ball; the camera looks at it too."""
    eye = Node("eye", mesh=cuboid((0.2, 0.4, 0.2)))
    rig = Node("rig", children=[eye], translation=(1, 0, 0), scale=(1.0, 2.0, 0.5))
    ball = Node("ball", mesh=cuboid(0.3))
    cart = Node("cart", children=[ball], translation=(0, 3, 0))
    anim = Animation(Node("root", children=[rig, cart]), duration=2.0, fps=8,
                     camera=PerspectiveCamera(position=(0, -8, 2), target=(0, 0, 0)))
    anim.bind(rig, "rotation", lambda t: quat_from_axis_angle((0, 0, 1), 0.7 * t))
    anim.bind(cart, "translation", Channel([0.0, 2.0], [[0, 3, 0], [2, 3, 1]]))
    anim.bind(eye, "look_at", ball)
    anim.bind("camera", "look_at", ball)
    return anim


def luxo_film() -> Animation:
    from kinegraph.io import load

    return load(S.ROOT / "examples" / "luxo.kgproj")


SCENES = {
    "luxo": lambda: studio("luxo"),
    "luxo, mixed timings": lambda: studio("luxo", mixed_timings),
    "arm template": lambda: studio("arm"),
    "arm": S.arm_animation,
    "sources": sources,
    "look-at": looking,
    "morph": S.morph_animation,
}


def same_frames(fast, slow):
    assert len(fast) == len(slow)
    for a, b in zip(fast, slow):
        assert a.time == b.time
        assert list(a.instance_paths) == list(b.instance_paths)
        np.testing.assert_allclose(a.world_matrices, b.world_matrices, rtol=0, atol=1e-9)
        np.testing.assert_allclose(a.matrices, b.matrices, rtol=0, atol=1e-9)
        assert list(a.paths) == list(b.paths)
        assert all(x is y or sampling.mesh_key(x) == sampling.mesh_key(y) for x, y in zip(a.meshes, b.meshes))
        assert [m.to_dict() for m in a.materials] == [m.to_dict() for m in b.materials]
        assert [light.to_dict() for light in a.lights] == [light.to_dict() for light in b.lights]
        np.testing.assert_allclose(a.camera.world_matrix, b.camera.world_matrix, rtol=0, atol=1e-9)
        assert getattr(a.camera, "fov", 0.0) == pytest.approx(getattr(b.camera, "fov", 0.0), abs=1e-9)


@pytest.mark.parametrize("name", SCENES)
def test_bulk_frames_equal_frame_by_frame_evaluation(name):
    anim = SCENES[name]()
    times = sampling.sample_times(anim)
    fast = batch.evaluate_many(anim, times)
    assert fast is not None, "the bulk path should take this scene"
    same_frames(fast, [anim.evaluate(float(t)) for t in times])


def test_the_mixed_timings_really_differ_from_the_template():
    times = np.linspace(0.0, 20.0, 41)
    plain = studio("luxo").evaluate_many(times)
    mixed = studio("luxo", mixed_timings).evaluate_many(times)
    assert max(np.abs(a.world_matrices - b.world_matrices).max() for a, b in zip(plain, mixed)) > 0.1


def test_a_scene_with_models_is_evaluated_frame_by_frame():
    anim = S.model_animation()
    times = sampling.sample_times(anim)
    assert batch.evaluate_many(anim, times) is None
    same_frames(anim.evaluate_many(times), [anim.evaluate(float(t)) for t in times])


def test_a_bad_value_raises_the_per_frame_error():
    box = Node("box", mesh=cuboid(0.2))
    anim = Animation(Node("r", children=[box]), duration=1.0)
    anim.bind(box, "translation", lambda t: (0.0, float("nan") if t > 0.5 else 0.0, 0.0))
    with pytest.raises(Exception, match="box") as fast:
        anim.evaluate_many(np.linspace(0, 1, 5))
    with pytest.raises(Exception) as slow:
        anim.evaluate(1.0)
    assert str(fast.value) == str(slow.value)


@pytest.mark.parametrize("name", ["luxo, mixed timings", "sources", "look-at"])
def test_sampled_tree_equals_the_frame_by_frame_one(name, monkeypatch):
    anim = SCENES[name]()
    fast = sampling.sample(anim)
    monkeypatch.setattr(sampling, "evaluate_grid", lambda animation, times: None)
    slow = sampling.sample(anim)
    assert [n.path for n in fast.nodes] == [n.path for n in slow.nodes]
    for a, b in zip(fast.nodes, slow.nodes):
        for prop in ("translation", "rotation", "scale"):
            np.testing.assert_allclose(getattr(a, prop), getattr(b, prop), rtol=0, atol=1e-9)
        assert [m is None for m in a.meshes] == [m is None for m in b.meshes]
