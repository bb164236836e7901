"""A light that moves with a node is exported on an animated glTF node: its sampled
translation and rotation give kinegraph's light placement at every time."""

from __future__ import annotations

import numpy as np
from test_export_gltf import validate

from kinegraph.animation import Animation
from kinegraph.geometry import cuboid
from kinegraph.io.gltf import _accessor, read_gltf, save_gltf
from kinegraph.motion import Channel
from kinegraph.motion.quaternion import quat_from_axis_angle, quat_rotate
from kinegraph.scene import AmbientLight, Node, PerspectiveCamera, SpotLight


def lamp_animation():
    """A head that slides and turns; a spot light in it, bound to follow it."""
    head = Node("head", mesh=cuboid(0.4, center=True))
    floor = Node("floor", mesh=cuboid((4.0, 4.0, 0.1)), translation=(-2.0, -2.0, -0.6))
    anim = Animation(Node("lamp", children=[head, floor]), duration=2.0, fps=10,
                     camera=PerspectiveCamera(position=(3.0, -6.0, 3.0), target=(0.0, 0.0, 0.0)))
    anim.bind(head, "translation", Channel([0.0, 2.0], [[-1.0, 0.0, 0.5], [1.0, 0.5, 1.0]]))
    anim.bind(head, "rotation", Channel([0.0, 2.0], [quat_from_axis_angle((1, 0, 0), 0.0),
                                                    quat_from_axis_angle((1, 0, 0), 0.8)],
                                        rotation=True))
    # the head's pose read from a copy without lights, as examples/luxo.py does (a light
    # binding is evaluated before the pose it would follow)
    pose = Animation(anim.scene, duration=2.0)
    for b in anim.bindings:
        pose.bind(b.target, b.prop, b.source)

    def world(t):
        return pose.evaluate(t).world("head")

    spot = SpotLight(position=(-1.0, 0.0, 0.5), direction=(0.0, 0.0, -1.0), angle=0.6, name="bulb")
    anim.lights = (AmbientLight(intensity=0.3), spot)
    anim.bind(spot, "position", lambda t: tuple(world(min(t, 2.0))[:3, 3]))
    anim.bind(spot, "direction", lambda t: tuple(-world(min(t, 2.0))[:3, 2]))
    return anim


def _track(doc, blobs, film, node, path):
    for c in film["channels"]:
        if c["target"] == {"node": node, "path": path}:
            sampler = film["samplers"][c["sampler"]]
            return (_accessor(doc, blobs, sampler["input"]).ravel(),
                    _accessor(doc, blobs, sampler["output"]))
    raise AssertionError(f"no {path} track on node {node}")


def test_a_light_following_a_node_is_an_animated_light_node(tmp_path):
    anim = lamp_animation()
    path = save_gltf(anim, tmp_path / "lamp.glb")
    report = validate(path)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, report
    doc, blobs = read_gltf(path)
    light_nodes = [i for i, n in enumerate(doc["nodes"])
                   if "KHR_lights_punctual" in n.get("extensions", {})]
    assert len(light_nodes) == 1
    node = light_nodes[0]
    film = next(a for a in doc["animations"] if a["name"] == "film")
    times, positions = _track(doc, blobs, film, node, "translation")
    rtimes, quats = _track(doc, blobs, film, node, "rotation")
    for t in (0.5, 1.5):
        light = next(x for x in anim.evaluate(t).lights if x.name == "bulb")
        k = int(np.argmin(np.abs(times - t)))
        assert abs(times[k] - t) < 1e-6
        np.testing.assert_allclose(positions[k], light.position, atol=1e-5)
        k = int(np.argmin(np.abs(rtimes - t)))
        q = quats[k][[3, 0, 1, 2]]                    # glTF keeps x y z w
        facing = quat_rotate(q / np.linalg.norm(q), np.array([[0.0, 0.0, -1.0]]))[0]
        np.testing.assert_allclose(facing, light.direction, atol=1e-5)
    # it really moves: two times, two places
    assert np.linalg.norm(positions[5] - positions[15]) > 0.5
