"""The seeds' own scenes as examples: the Utah teapot from its 32 Bézier patches,
Puppet Theater's bird, scissors and puppet (typed polygons, comps, increments)."""

from __future__ import annotations

import runpy

import numpy as np
import pytest
from conftest import EXAMPLES

from kinegraph.cli.script import load_animation, run_script
from kinegraph.render.film import render_still


def relative_angle(frame, parent: str, child: str, axis: int) -> float:
    """The rotation (degrees) of ``child`` in ``parent``'s frame about ``axis``."""
    m = np.linalg.inv(frame.world(parent)) @ frame.world(child)
    r = m[:3, :3]
    a, b = [(1, 2), (2, 0), (0, 1)][axis]
    return float(np.degrees(np.arctan2(r[b, a], r[a, a])))


def test_the_teapot_is_newells_32_patches():
    names = runpy.run_path(str(EXAMPLES / "teapot.py"))
    parts, patches = names["read_patches"]()
    assert patches.shape == (32, 4, 4, 3)
    assert {p: parts.count(p) for p in set(parts)} == {"rim": 4, "body": 8, "lid": 8,
                                                        "handle": 4, "spout": 4, "bottom": 4}
    f = names["patch_surface"](patches[5])
    for (u, v), corner in [((0, 0), (0, 0)), ((1, 0), (3, 0)), ((0, 1), (0, 3)), ((1, 1), (3, 3))]:
        assert f(np.array([u * 1.0]), np.array([v * 1.0]))[0] == pytest.approx(patches[5][corner])
    mesh = names["TEAPOT"]
    # the teapot's well-known extent: handle at x = −3, spout tip near 3.43, belly radius 2, knob top 3.15
    assert mesh.bounds[0] == pytest.approx([-3.0, -2.0, 0.0], abs=1e-6)
    assert mesh.bounds[1] == pytest.approx([3.434, 2.0, 3.15], abs=5e-3)
    assert mesh.vertex_count < 32 * 13 * 13   # the sheets were welded along shared edges


def test_the_birds_wings_flap_by_increments_in_24_frame_beats():
    animation = load_animation(EXAMPLES / "bird.py")
    body_faces = runpy.run_path(str(EXAMPLES / "bird.py"))["body"]
    assert len(np.unique(body_faces.face_colors, axis=0)) == 3   # typed polygons, three colours
    for frame, up in [(0, 0.0), (12, 60.0), (24, 0.0), (36, 60.0), (42, 30.0)]:
        f = animation.evaluate(frame / 24, index=frame)
        assert relative_angle(f, "stage/bird", "stage/bird/left_wing", 0) == pytest.approx(up, abs=1e-6)
        assert relative_angle(f, "stage/bird", "stage/bird/right_wing", 0) == pytest.approx(-up, abs=1e-6)
    # the bird flies: the camera follows it
    a, b = animation.evaluate(0.5), animation.evaluate(3.5)
    assert np.linalg.norm(np.subtract(b.position("stage/bird"), a.position("stage/bird"))) > 10
    assert b.camera.target != a.camera.target


def test_the_scissors_open_and_close_while_walking():
    animation = load_animation(EXAMPLES / "scissors.py")
    for frame, opening in [(0, 0.0), (3, 18.0), (6, 36.0), (12, 0.0), (18, 36.0)]:
        f = animation.evaluate(frame / 24, index=frame)
        up = relative_angle(f, "stage/scissors", "stage/scissors/upper", 2)
        down = relative_angle(f, "stage/scissors", "stage/scissors/lower", 2)
        assert up - down == pytest.approx(opening, abs=1e-6)
    start, end = (animation.evaluate(t).position("stage/scissors") for t in (0.0, animation.duration))
    assert start[0] == pytest.approx(-6.0) and end[0] == pytest.approx(6.0)


def test_the_puppets_parts_move_together_and_apart():
    animation = load_animation(EXAMPLES / "puppet.py")
    f = animation.evaluate(6 / 24, index=6)   # half a swing from rest: arms and legs apart
    left_arm = relative_angle(f, "stage/puppet", "stage/puppet/left_arm", 1)
    left_leg = relative_angle(f, "stage/puppet", "stage/puppet/left_leg", 1)
    assert left_arm == pytest.approx(7.5) and left_leg == pytest.approx(-7.5)
    head = relative_angle(animation.evaluate(1.0, index=24), "stage/puppet", "stage/puppet/head", 2)
    assert head == pytest.approx(36.0)
    walked = animation.evaluate(2.0).position("stage/puppet")[0]   # the comp carries every part
    assert walked == pytest.approx(0.05 * 48)


@pytest.mark.parametrize("name", ["teapot", "bird", "scissors", "puppet"])
def test_each_scene_renders(name):
    animation = load_animation(EXAMPLES / f"{name}.py")
    image = render_still(animation, animation.duration / 2, size=(96, 64), backend="cpu")
    background = image[0, 0].astype(int)
    assert (np.abs(image.astype(int) - background).sum(axis=2) > 60).mean() > 0.02


def test_the_arms_configuration_point_follows_its_behaviour():
    names = run_script(EXAMPLES / "arm_cs.py")   # it imports its neighbour arm.py
    animation, path_in_cs, to_cube = names["animation"], names["path_in_cs"], names["to_cube"]
    for t in (0.0, 1.2, 3.0):
        config = path_in_cs(np.array([t / 3.0]))[0]
        frame = animation.evaluate(t)
        assert frame.position("configuration") == pytest.approx(to_cube(config))
        # the arm takes the same configuration: its first joint turns by a1 about z
        joint = frame.world("joint1")[:3, :3]
        assert np.degrees(np.arctan2(joint[1, 0], joint[0, 0])) == pytest.approx(config[0], abs=1e-6)
