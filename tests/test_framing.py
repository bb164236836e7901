"""Cameras that keep the action in frame: the automatic camera frames the whole film,
Framed cameras frame chosen nodes, camera_follow tracks a node (critically damped)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES

import kinegraph as kg
from kinegraph.animation import Framed
from kinegraph.cli.script import load_animation
from kinegraph.errors import AnimationError


def projected_extent(frame, width=640, height=480, prefixes=None) -> float:
    """Largest |x| or |y| in normalized device coordinates of the drawn vertices
    (under ``prefixes``): at most 1 when all of it is inside the picture."""
    cam = frame.camera
    pts = [mesh.vertices @ m[:3, :3].T + m[:3, 3]
           for path, m, mesh in zip(frame.paths, frame.matrices, frame.meshes)
           if prefixes is None or path.startswith(prefixes)]
    pts = np.concatenate(pts)
    clip = np.c_[pts, np.ones(len(pts))] @ (cam.projection_matrix(width / height) @ cam.view_matrix).T
    if not (clip[:, 3] > 0).all():
        return float("inf")  # some of it is behind the camera
    return float(np.abs(clip[:, :2] / clip[:, 3:4]).max())


def spiking_ball() -> kg.Animation:
    """A ball that shoots up 40 units for one frame near the start and comes back."""
    ball = kg.Node("ball", mesh=kg.sphere(0.5, segments=12, rings=6))
    scene = kg.Node("stage", children=[ball, kg.Node("box", mesh=kg.cuboid((1, 1, 1)),
                                                     translation=(3, 0, 0))])
    animation = kg.Animation(scene, duration=1.0, fps=24)
    animation.bind(ball, "translation", lambda t: (0.0, 0.0, 40.0 if abs(t - 1 / 24) < 1e-9 else 0.0))
    return animation


def test_the_automatic_camera_frames_every_frame_of_the_film():
    animation = spiking_ball()
    extents = [projected_extent(animation.evaluate(i / 24, index=i)) for i in range(25)]
    assert max(extents) <= 1.0
    assert int(np.argmax(extents)) == 1  # the spike is what the framing had to fit
    animation.camera = animation.framing(samples=9)   # nine samples miss the spike
    assert projected_extent(animation.evaluate(1 / 24, index=1)) > 1.0


def test_the_luxo_film_keeps_the_lamp_and_the_ball_in_frame_at_every_frame():
    animation = load_animation(EXAMPLES / "luxo.py")
    actors = ("luxo/luxo", "luxo/friend")
    for size in ((640, 480), (1280, 720)):
        worst = max(projected_extent(animation.evaluate(i / animation.fps, index=i), *size,
                                     prefixes=actors)
                    for i in range(animation.frame_count + 1))
        assert worst <= 1.0, size
    assert worst > 0.5  # framed, not lost in the distance


def test_framed_nodes_only_and_recomputed_after_an_edit():
    a = kg.Node("a", mesh=kg.cuboid((1, 1, 1)))
    b = kg.Node("b", mesh=kg.cuboid((1, 1, 1)), translation=(30, 0, 0))
    animation = kg.Animation(kg.Node("stage", children=[a, b]), duration=1.0,
                             camera=Framed(["stage/a"]))
    frame = animation.evaluate(0.5)
    assert projected_extent(frame, prefixes=("stage/a",)) <= 1.0
    assert projected_extent(frame) > 1.0   # b is not framed
    first = animation.camera.position
    a.translation = (0, 10, 0)            # an edit moves what is framed
    assert animation.camera.position != first
    assert projected_extent(animation.evaluate(0.5), prefixes=("stage/a",)) <= 1.0
    camera = animation.framing([b], samples=3)
    assert camera.target == pytest.approx((30.5, 0.5, 0.5))
    with pytest.raises(AnimationError, match="cannot frame a int"):
        animation.framing([3])


def stepping_box() -> tuple:
    box = kg.Node("box", mesh=kg.cuboid((1, 1, 1), center=True))
    animation = kg.Animation(kg.Node("stage", children=[box]), duration=4.0, fps=24)
    animation.bind(box, "translation", lambda t: (0.0 if t < 1.0 else 10.0, 0.0, 0.0))
    return animation, box


def test_camera_follow_is_critically_damped_and_pure():
    animation, box = stepping_box()
    follow = animation.camera_follow(box, smoothing=0.25)
    times = np.linspace(0, 4, 97)
    xs = np.array([animation.evaluate(t).camera.target[0] for t in times])
    assert xs[times < 1.0] == pytest.approx(0.0)
    assert np.all(np.diff(xs) >= -1e-12)      # no oscillation
    assert xs.max() <= 10.0 + 1e-9           # no overshoot
    assert xs[-1] == pytest.approx(10.0, abs=1e-3)   # settled: 3 s is 12 time constants
    assert 0.5 < xs[np.searchsorted(times, 1.25)] < 9.5   # smooth, not a jump
    # any order of evaluation gives the same camera
    late = animation.evaluate(3.0).camera.position
    assert animation.evaluate(1.5).camera.position == follow.at(animation, 1.5)["position"]
    assert animation.evaluate(3.0).camera.position == late
    offset = np.subtract(late, animation.evaluate(3.0).camera.target)
    assert np.linalg.norm(offset) > 1.0     # a fixed viewing offset
    rigid = stepping_box()
    rigid[0].camera_follow(rigid[1], smoothing=0.0)
    assert rigid[0].evaluate(1.5).camera.target[0] == pytest.approx(10.0)


def test_assigning_a_camera_stops_following():
    animation, box = stepping_box()
    animation.camera_follow(box)
    fixed = kg.PerspectiveCamera(position=(0, -20, 5), target=(0, 0, 0))
    animation.camera = fixed
    assert animation.evaluate(2.0).camera == fixed


def test_bad_follow_arguments_name_the_field():
    animation, box = stepping_box()
    with pytest.raises(AnimationError, match="smoothing"):
        animation.camera_follow(box, smoothing=-1)
    with pytest.raises(AnimationError, match="distance"):
        animation.camera_follow(box, distance=0)
    with pytest.raises(AnimationError, match="not in its scene"):
        animation.camera_follow(kg.Node("elsewhere"))
