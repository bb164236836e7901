"""An edit to the scene after an evaluation is always seen.

Nodes and Models are mutable and every setter bumps the scene revision that an
Animation's caches are keyed on; materials, lights and cameras are immutable values
replaced on their holder. Each case edits an animation that has already been
evaluated, rendered and exported, and checks that the next evaluation, render and
every exporter give exactly what an animation built with the edit from the start
gives — and something different from before the edit.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import kinegraph as kg
from kinegraph.errors import SceneError
from kinegraph.io.gltf import save_gltf
from kinegraph.io.inventor import save_inventor
from kinegraph.io.meshfiles import save_frame
from kinegraph.io.sampling import mesh_key
from kinegraph.io.vrml import save_vrml
from kinegraph.motion import Channel, quat_from_axis_angle
from kinegraph.render.api import render
from kinegraph.scene import DOF, AmbientLight, Material, Model, Node, PerspectiveCamera, PointLight

T = 0.5  # the time every check looks at (s)


def make():
    """A small scene: a packed channel on `a`, a static subtree under `b`, a Model."""
    a = Node("a", mesh=kg.cuboid((1, 1, 1)), material=Material(color=(1, 0, 0)))
    c = Node("c", mesh=kg.cuboid((0.5, 0.5, 0.5)), translation=(0, 0, 1))
    b = Node("b", mesh=kg.cuboid((1, 1, 1)), translation=(2, 0, 0), children=[c])
    model = Model("m", lambda k=1.0: Node("arm", mesh=kg.cuboid((0.3, 0.3, 0.3)),
                                          translation=(0, k, 0)),
                  dofs=[DOF("k", (0, 4), default=1.0)])
    root = Node("root", children=[a, b, model])
    anim = kg.Animation(root, fps=8, duration=1)
    turn = quat_from_axis_angle((0, 0, 1), 1.0)
    anim.bind(a, "rotation", Channel([0, 1], [[1, 0, 0, 0], list(turn)]))
    return anim, {"root": root, "a": a, "b": b, "c": c, "m": model}


EDITS = {
    "translation of a packed node": lambda an, p: setattr(p["a"], "translation", (0, 3, 0)),
    "translation": lambda an, p: setattr(p["b"], "translation", (5, 0, 0)),
    "rotation": lambda an, p: setattr(p["b"], "rotation", quat_from_axis_angle((1, 0, 0), 0.7)),
    "scale": lambda an, p: setattr(p["b"], "scale", (1, 2, 3)),
    "matrix": lambda an, p: setattr(p["c"], "matrix", kg.scene.trs_matrix((1, 1, 1), scale=(2, 2, 2))),
    "matrix of a packed node": lambda an, p: setattr(p["a"], "matrix", kg.scene.trs_matrix((0, 0, 2))),
    "visible": lambda an, p: setattr(p["b"], "visible", False),
    "mesh": lambda an, p: setattr(p["c"], "mesh", kg.cuboid((2, 0.2, 0.2))),
    "mesh removed": lambda an, p: setattr(p["b"], "mesh", None),
    "material": lambda an, p: setattr(p["b"], "material", Material(color=(0, 0, 1))),
    "material changed copy": lambda an, p: setattr(p["a"], "material",
                                                   p["a"].material.with_(opacity=0.5, color=(0, 1, 0))),
    "child added": lambda an, p: p["b"].add(Node("d", mesh=kg.cuboid((1, 1, 1)), translation=(0, 3, 0))),
    "child removed": lambda an, p: p["b"].remove(p["c"]),
    "children assigned": lambda an, p: setattr(p["root"], "children", (p["a"], p["m"])),
    "name": lambda an, p: setattr(p["c"], "name", "renamed"),
    "model dofs": lambda an, p: setattr(p["m"], "dofs", (DOF("k", (0, 4), default=3.0),)),
    "lights": lambda an, p: setattr(an, "lights", (AmbientLight(intensity=0.9),
                                                   PointLight(position=(3, -3, 4), intensity=0.5))),
    "camera": lambda an, p: setattr(an, "camera", PerspectiveCamera(position=(9, -7, 6))),
    "view of the framing camera": lambda an, p: setattr(an, "view", (0.0, -1.0, 0.2)),
    "scene": lambda an, p: setattr(an, "scene", Node("other", children=[p["a"], p["b"]])),
}


def outputs(anim, folder: Path) -> dict:
    """Everything the edit must reach: a frame, a picture and every exporter's files."""
    folder.mkdir(parents=True, exist_ok=True)
    frame = anim.evaluate(T)
    out = {
        "paths": tuple(frame.paths),
        "matrices": np.round(frame.matrices, 9).tobytes(),
        "meshes": tuple(mesh_key(m) for m in frame.meshes),
        "materials": tuple(frame.materials),
        "camera": frame.camera,
        "lights": frame.lights,
        "picture": render(frame, size=(40, 30), backend="cpu").tobytes(),
    }
    save_gltf(anim, folder / "scene.gltf", samples=4)
    save_vrml(anim, folder / "scene.wrl", samples=4)
    save_inventor(anim, folder / "scene.iv", samples=4)
    save_frame(anim, folder / "scene.ply", time=T)
    for f in sorted(folder.iterdir()):
        out[f.name] = f.read_bytes()
    return out


@pytest.mark.parametrize("what", list(EDITS))
def test_an_edit_after_evaluation_is_seen_by_evaluate_render_and_every_exporter(what, tmp_path):
    edit = EDITS[what]
    anim, parts = make()
    before = outputs(anim, tmp_path / "before")  # fills every cache
    edit(anim, parts)
    after = outputs(anim, tmp_path / "after")

    fresh, fresh_parts = make()
    edit(fresh, fresh_parts)  # the same edit before anything was evaluated
    expected = outputs(fresh, tmp_path / "fresh")

    assert after.keys() == expected.keys()
    for key in expected:
        assert after[key] == expected[key], f"{what}: {key} is stale after the edit"
    assert after != before, f"{what}: the edit changed nothing (a useless case)"


def test_the_example_of_a_moved_node():
    a = Node("a", mesh=kg.cuboid((1, 1, 1)))
    b = Node("b", mesh=kg.cuboid((1, 1, 1)), translation=(2, 0, 0))
    anim = kg.Animation(Node("root", children=[a, b]), fps=24, duration=1)
    assert anim.evaluate(0.5).position("b")[0] == 2
    b.translation = (5, 0, 0)
    assert anim.evaluate(0.5).position("b")[0] == 5


def test_a_moved_node_is_seen_by_the_sampled_values_and_info():
    anim, parts = make()
    anim.info()
    parts["b"].add(Node("extra"))
    assert anim.info()["nodes"] == 6
    assert "root/b/extra" in anim.evaluate(T).instance_paths


def test_arrays_handed_out_are_read_only_and_inputs_are_copied():
    values = np.array([1.0, 2.0, 3.0])
    node = Node("n", translation=values)
    values[0] = 99.0  # the caller's array is not the node's
    assert node.translation[0] == 1.0
    for prop in ("translation", "rotation", "scale"):
        with pytest.raises(ValueError):
            getattr(node, prop)[0] = 5.0
    node.matrix = np.eye(4)
    with pytest.raises(ValueError):
        node.matrix[0, 3] = 1.0


def test_children_change_only_through_the_node():
    child = Node("child")
    node = Node("n", children=[child])
    assert node.children == (child,)
    assert not hasattr(node.children, "append")
    with pytest.raises(SceneError, match="'other' is not one of its children"):
        node.remove(Node("other"))
    with pytest.raises(SceneError, match="expected a Node or a Model"):
        node.children = [child, "text"]
    assert node.children == (child,)


def test_materials_lights_and_cameras_are_immutable_values():
    for record, key in ((Material(), "color"), (AmbientLight(), "intensity"),
                        (PerspectiveCamera(), "fov")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(record, key, getattr(record, key))


def test_every_setter_bumps_the_revision_and_constructors_do_not():
    from kinegraph.scene import revision

    start = revision.current()
    node = Node("n", children=[Node("k")])
    model = Model("m", lambda a=0.0: Node("x"))
    assert revision.current() == start
    for prop, value in (("name", "n2"), ("mesh", None), ("material", Material()), ("visible", False),
                        ("translation", (1, 2, 3)), ("rotation", (0, 1, 0, 0)), ("scale", (2, 2, 2)),
                        ("matrix", None), ("children", ())):
        before = revision.current()
        setattr(node, prop, value)
        assert revision.current() > before, prop
    for change in (lambda: node.add(Node("y")), lambda: node.remove(node.children[0]),
                   lambda: setattr(model, "name", "m2"), lambda: setattr(model, "dofs", ["b"])):
        before = revision.current()
        change()
        assert revision.current() > before
    assert model.dof_names == ("b",)


def test_a_models_own_edits_while_building_do_not_replan_every_frame():
    def build(a=0.0):
        node = Node("built")
        node.translation = (a, 0, 0)  # a setter inside the generating function
        return node.add(Node("leaf", mesh=kg.cuboid((1, 1, 1))))

    model = Model("m", build, dofs=[DOF("a", (0, 2))])
    anim = kg.Animation(Node("root", children=[model, Node("box", mesh=kg.cuboid((1, 1, 1)))]),
                        camera=PerspectiveCamera())
    anim.bind(model, "a", lambda t: t)
    anim.evaluate(0.0)
    plan = anim._plan
    assert np.allclose(anim.evaluate(0.5).position("leaf"), [0.5, 0, 0])
    assert anim._plan is plan


def test_an_edit_from_another_thread_during_an_evaluation_is_seen_next_time():
    """The caches are stamped before an evaluation, not after it: an edit another
    thread makes while a frame is being evaluated is not absorbed."""
    import threading

    a = kg.Node("a", mesh=kg.cuboid((1, 1, 1)))
    b = kg.Node("b", mesh=kg.cuboid((1, 1, 1)), translation=(2, 0, 0))
    anim = kg.Animation(kg.Node("root", children=[a, b]), fps=24, duration=1)
    anim.evaluate(0.5)

    def moves_b_elsewhere(t):
        worker = threading.Thread(target=lambda: setattr(b, "translation", (5, 0, 0)))
        worker.start()
        worker.join()
        return (0.0, 0.0, float(t))

    anim.bind(a, "translation", moves_b_elsewhere)
    anim.evaluate(0.5)                         # b is moved while this frame is evaluated
    assert np.allclose(anim.evaluate(0.5).position("b"), (5, 0, 0))
