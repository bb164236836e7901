"""Look-at (a track-to constraint): a node's −Y axis, or the camera's target, on a node."""

from __future__ import annotations

import numpy as np
import pytest
from render_scenes import box

from kinegraph.animation import Animation
from kinegraph.errors import AnimationError, KinegraphError
from kinegraph.io.gltf import load_gltf, read_gltf, save_gltf
from kinegraph.io.sampling import sample
from kinegraph.motion import Channel, euler_to_quaternion
from kinegraph.render import render
from kinegraph.scene import Material, Node, PerspectiveCamera

TIMES = (0.0, 0.4, 1.1, 1.7)


def front(matrix) -> np.ndarray:
    """The world direction of a node's local −Y axis (its front)."""
    v = -matrix[:3, 1]
    return v / np.linalg.norm(v)


def aims_at(frame, looker: str, target: str) -> float:
    """How far (1 − cos) the looker's front is from the direction to the target."""
    a, b = frame.world(looker), frame.world(target)
    d = b[:3, 3] - a[:3, 3]
    return float(1.0 - front(a) @ (d / np.linalg.norm(d)))


def moving_pair():
    """A looker under a turning, unevenly scaled parent, and a target under another
    moving parent: both move at once."""
    eye = Node("eye", mesh=box((0.2, 0.4, 0.2)))
    rig = Node("rig", children=[eye], translation=(1, 0, 0), scale=(1.0, 2.0, 0.5))
    ball = Node("ball", mesh=box((0.3, 0.3, 0.3)))
    cart = Node("cart", children=[ball], translation=(0, 3, 0))
    root = Node("root", children=[rig, cart])
    anim = Animation(root, duration=2.0)
    anim.bind(rig, "rotation", lambda t: euler_to_quaternion((0.0, 0.0, 0.7 * t)))
    anim.bind(eye, "translation", lambda t: (0.2 * t, 0.1, 0.3))
    anim.bind(cart, "translation", lambda t: (np.sin(t), 3.0 - t, 0.5 * t))
    anim.bind(ball, "translation", lambda t: (0.0, 0.0, np.cos(3 * t)))
    return anim, eye, ball


@pytest.mark.parametrize("by_name", [False, True])
def test_the_front_points_at_the_target_while_both_move(by_name):
    anim, eye, ball = moving_pair()
    anim.bind(eye, "look_at", "cart/ball" if by_name else ball)
    for t in TIMES:
        frame = anim.evaluate(t)
        assert aims_at(frame, "root/rig/eye", "root/cart/ball") < 1e-9, t
        # its translation is its own still: look_at only turns it
        local_origin = np.linalg.solve(frame.world("root/rig"), frame.world("root/rig/eye")[:, 3])
        assert np.allclose(local_origin[:3], (0.2 * t, 0.1, 0.3), atol=1e-12)


def test_up_is_kept_and_straight_up_or_down_falls_back():
    eye, ball = Node("eye"), Node("ball")
    anim = Animation(Node("root", children=[eye, ball]), duration=1.0)
    anim.bind(ball, "translation", lambda t: (2.0, 1.0, 0.5))
    anim.bind(eye, "look_at", ball)
    m = anim.evaluate(0.0).world("root/eye")
    assert np.allclose(m[:3, :3].T @ m[:3, :3], np.eye(3), atol=1e-12)
    assert np.linalg.det(m[:3, :3]) == pytest.approx(1.0)
    assert m[:3, 2] @ (0, 0, 1) > 0 and abs(m[:3, 0] @ (0, 0, 1)) < 1e-12  # no roll
    for z, lean in ((-3.0, (0, -1, 0)), (3.0, (0, 1, 0))):
        anim.bindings.clear()
        anim.bind(ball, "translation", (0.0, 0.0, z))
        anim.bind(eye, "look_at", ball)
        m = anim.evaluate(0.0).world("root/eye")
        assert np.allclose(front(m), (0, 0, np.sign(z)), atol=1e-12)
        assert np.allclose(m[:3, 2], lean, atol=1e-12)


def test_look_at_replaces_a_bound_rotation_and_keeps_packed_channels_moving():
    eye, ball = Node("eye"), Node("ball", translation=(0, 5, 0))
    anim = Animation(Node("root", children=[eye, ball]), duration=1.0)
    anim.bind(eye, "translation", Channel([0.0, 1.0], [(0, 0, 0), (4, 0, 0)]))
    anim.bind(eye, "rotation", Channel([0.0, 1.0], [(1, 0, 0, 0), (0, 0, 0, 1)]))
    anim.bind(eye, "look_at", ball)
    for t in TIMES[:3]:
        frame = anim.evaluate(t)
        assert np.allclose(frame.world("root/eye")[:3, 3], (4 * min(t, 1.0), 0, 0))
        assert aims_at(frame, "root/eye", "root/ball") < 1e-9


def test_two_nodes_may_look_at_each_other():
    a, b = Node("a"), Node("b")
    anim = Animation(Node("root", children=[a, b]), duration=1.0)
    anim.bind(a, "translation", lambda t: (t, 0, 0))
    anim.bind(b, "translation", lambda t: (0, 2, t))
    anim.bind(a, "look_at", b)
    anim.bind(b, "look_at", a)
    for t in TIMES[:3]:
        frame = anim.evaluate(t)
        assert aims_at(frame, "root/a", "root/b") < 1e-9
        assert aims_at(frame, "root/b", "root/a") < 1e-9


def test_a_target_carried_by_another_looker_is_resolved_after_it():
    # b stands on a turning arm that itself looks at c; a looks at b
    b, c = Node("b", translation=(0, -2, 0)), Node("c")
    arm = Node("arm", children=[b], translation=(1, 1, 0))
    a = Node("a", translation=(-3, 0, 0))
    anim = Animation(Node("root", children=[a, arm, c]), duration=1.0)
    anim.bind(c, "translation", lambda t: (4 * np.cos(t), 4 * np.sin(t), 1.0))
    anim.bind(a, "look_at", b)       # bound first: still evaluated after the arm
    anim.bind(arm, "look_at", c)
    for t in TIMES[:3]:
        frame = anim.evaluate(t)
        assert aims_at(frame, "root/arm", "root/c") < 1e-9
        assert aims_at(frame, "root/a", "root/arm/b") < 1e-9


def test_bad_look_ats_are_refused_naming_them():
    child = Node("child")
    a = Node("a", children=[child])
    b = Node("b")
    anim = Animation(Node("root", children=[a, b]), duration=1.0)
    with pytest.raises(KinegraphError, match="nope"):
        anim.bind(a, "look_at", "nope")
    with pytest.raises(AnimationError, match="'a' cannot look at itself"):
        anim.bind(a, "look_at", a)
    with pytest.raises(AnimationError, match="'a' cannot look at 'child', which it carries"):
        anim.bind(a, "look_at", child)
    with pytest.raises(AnimationError, match="look_at: the source is a tuple"):
        anim.bind(a, "look_at", (1, 2, 3))
    stray = Node("stray")
    anim.bind(a, "look_at", stray)
    with pytest.raises(AnimationError, match="'stray', which is not in the scene"):
        anim.evaluate(0.0)


def test_a_cycle_through_two_lookers_is_refused():
    # each looks at the other's child: turning one moves what the other aims at
    pa, pb = Node("pa"), Node("pb")
    a = Node("a", children=[pa], translation=(-1, 0, 0))
    b = Node("b", children=[pb], translation=(1, 0, 0))
    pa.translation = pb.translation = (0, -1, 0)
    anim = Animation(Node("root", children=[a, b]), duration=1.0)
    anim.bind(a, "look_at", pb)
    anim.bind(b, "look_at", pa)
    with pytest.raises(AnimationError, match="look-at cycle: 'a', 'b'"):
        anim.evaluate(0.0)


def test_a_shared_target_must_be_named_by_its_path():
    ball = Node("ball")
    left, right = Node("left", children=[ball], translation=(-2, 0, 0)), \
        Node("right", children=[ball], translation=(2, 0, 0))
    eye = Node("eye", translation=(0, -3, 0))
    anim = Animation(Node("root", children=[left, right, eye]), duration=1.0)
    anim.bind(eye, "look_at", ball)
    with pytest.raises(AnimationError, match="stands at 2 places"):
        anim.evaluate(0.0)
    anim.bindings.clear()
    anim.bind(eye, "look_at", "root/right/ball")
    assert aims_at(anim.evaluate(0.0), "root/eye", "root/right/ball") < 1e-9


def test_the_camera_keeps_a_moving_node_at_the_image_centre():
    ball = Node("ball", mesh=box((0.8, 0.8, 0.8)),
                material=Material(color=(0, 0, 0), ambient=0, diffuse=0, specular=0,
                                  emissive=(1, 0, 0)))
    cam = PerspectiveCamera(position=(0, -10, 2), target=(0, 0, 0), fov=np.radians(30))
    anim = Animation(Node("root", children=[ball]), duration=2.0, camera=cam,
                     background=(0, 0, 0))
    anim.bind(ball, "translation", lambda t: (3 * t - 2.5, 2 * t, 1.5 - t))
    anim.bind(cam, "look_at", ball)
    for t in (0.0, 0.8, 1.6):
        frame = anim.evaluate(t)
        assert np.allclose(frame.camera.target, frame.world("root/ball")[:3, 3])
        image = render(frame, size=(81, 61), backend="cpu")
        red = np.argwhere((image[..., 0] > 200) & (image[..., 1] < 50))
        assert len(red) > 20
        centre = red.mean(axis=0)
        assert np.abs(centre - (30, 40)).max() < 1.0, (t, centre)
    # "camera" names whatever camera the animation has
    anim.bindings.pop()
    anim.bind("camera", "look_at", "ball")
    assert np.allclose(anim.evaluate(1.0).camera.target, (0.5, 2.0, 0.5))


def test_exported_motion_carries_the_constrained_rotation(tmp_path):
    anim, eye, ball = moving_pair()
    anim.bind(eye, "look_at", ball)
    sampled = sample(anim, samples=4)
    node = next(n for n in sampled.nodes if n.path == "root/rig/eye")
    assert node.animated("rotation")  # no rotation is bound: it is the constraint's
    back = load_gltf(save_gltf(anim, tmp_path / "look.glb"))
    for t in (0.0, 0.5, 1.0, 1.5):  # sample times of 24 samples over 2 s fall on these
        assert aims_at(back.evaluate(t), "root/rig/eye", "root/cart/ball") < 1e-6, t


def test_exported_camera_motion_follows_the_node(tmp_path):
    ball = Node("ball", mesh=box((0.3, 0.3, 0.3)))
    anim = Animation(Node("root", children=[ball]), duration=1.0,
                     camera=PerspectiveCamera(position=(0, -8, 3)))
    anim.bind(ball, "translation", lambda t: (2 * t, 0.0, t))
    anim.bind("camera", "look_at", ball)
    sampled = sample(anim, samples=4)
    for t, cam in zip(sampled.times, sampled.cameras):
        assert np.allclose(cam.target, (2 * t, 0.0, t))
    doc, _ = read_gltf(save_gltf(anim, tmp_path / "cam.gltf"))
    camera = next(i for i, n in enumerate(doc["nodes"]) if "camera" in n)
    assert {"node": camera, "path": "rotation"} in [c["target"] for a in doc["animations"]
                                                    for c in a["channels"]]
