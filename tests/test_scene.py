"""Scene graph: shared nodes, transforms, models, materials, lights, cameras."""

import numpy as np
import pytest

from kinegraph.errors import SceneError
from kinegraph.geometry import cuboid
from kinegraph.motion import quat_from_axis_angle
from kinegraph.scene import (DOF, Material, Model, Node, OrthographicCamera, PerspectiveCamera,
                             PointLight, SpotLight, decompose, flatten,
                             trs_matrix)


def test_node_shared_by_two_parents_has_one_world_transform_per_path():
    atom = Node("atom", mesh=cuboid(1.0), translation=(1, 0, 0))
    left = Node("left", children=[atom], translation=(0, 2, 0))
    right = Node("right", children=[atom], translation=(0, 0, 3),
                 rotation=quat_from_axis_angle((0, 0, 1), np.pi / 2))
    root = Node("root", children=[left, right])
    worlds = {path: m for path, _, m in root.walk()}
    assert np.allclose(worlds["root/left/atom"][:3, 3], [1, 2, 0])
    # rotated 90° about z, the atom's x offset becomes +y
    assert np.allclose(worlds["root/right/atom"][:3, 3], [0, 1, 3])
    assert len([p for p in worlds if p.endswith("/atom")]) == 2


def test_trs_composes_scale_then_rotate_then_translate():
    m = trs_matrix((1, 2, 3), quat_from_axis_angle((0, 0, 1), np.pi / 2), (2, 1, 1))
    p = m @ np.array([1.0, 0, 0, 1])
    assert np.allclose(p[:3], [1, 4, 3])
    t, q, s = decompose(m)
    assert np.allclose(t, [1, 2, 3]) and np.allclose(s, [2, 1, 1])
    assert np.allclose(trs_matrix(t, q, s), m)


def test_cycle_is_named():
    a = Node("a")
    b = Node("b", children=[a])
    a.add(b)
    with pytest.raises(SceneError, match="own ancestor"):
        flatten(a)


def test_find_by_name_and_path_and_errors():
    leaf = Node("leaf")
    root = Node("root", children=[Node("mid", children=[leaf])])
    assert root.find("leaf") is leaf
    assert root.find("mid/leaf") is leaf
    with pytest.raises(SceneError, match="no node named 'nope'"):
        root.find("nope")
    twin = Node("root2", children=[Node("x"), Node("x")])
    with pytest.raises(SceneError, match="2 different nodes"):
        twin.find("x")


@pytest.mark.parametrize("kwargs, words", [
    (dict(name="a/b"), "without '/'"),
    (dict(rotation=(0, 0, 0, 0)), "must not be zero"),
    (dict(translation=(1, 2)), "3 finite numbers"),
    (dict(matrix=np.eye(3)), "4×4"),
])
def test_bad_nodes(kwargs, words):
    with pytest.raises(SceneError, match=words):
        Node(**{"name": "n", **kwargs})


def test_model_configuration_and_dependencies():
    def build(angle=0.0, length=1.0):
        tip = Node("tip", mesh=cuboid((length, 1, 1)),
                   rotation=quat_from_axis_angle((0, 0, 1), angle))
        return Node("m", children=[Node("base"), tip])

    model = Model("m", build, dofs=[DOF("angle", (-np.pi, np.pi), 0.0, "rad"),
                                    DOF("length", (0.5, 2.0), 1.0, "m")])
    assert model.configuration(0.5) == {"angle": 0.5, "length": 1.0}
    deps = model.dependencies()
    assert deps["angle"]["transform"] == ["m/tip"] and deps["angle"]["geometry"] == []
    assert deps["length"]["geometry"] == ["m/tip"] and deps["length"]["transform"] == []
    with pytest.raises(SceneError, match=r"'length' = 5.*\[0.5, 2\]"):
        model.build(length=5)
    with pytest.raises(SceneError, match="no DOF 'width'; its DOFs are angle, length"):
        model.build(width=1)
    # DOFs read from the function's signature when not given
    assert Model("auto", build).dof_names == ("angle", "length")


def test_materials_lights_cameras_validate():
    with pytest.raises(SceneError, match="opacity"):
        Material(opacity=2)
    with pytest.raises(SceneError, match="RGB"):
        Material(color=(1, 0))
    with pytest.raises(SceneError, match="half-angle"):
        SpotLight(angle=3.0)
    with pytest.raises(SceneError, match="attenuation"):
        PointLight(attenuation=(0, 0, 0))
    with pytest.raises(SceneError, match="target away"):
        PerspectiveCamera(position=(1, 1, 1), target=(1, 1, 1))
    assert Material().with_(opacity=0.5).opacity == 0.5
    with pytest.raises(SceneError, match="no property 'shine'"):
        Material().with_(shine=3)


def test_camera_matrices_follow_opengl_conventions():
    cam = PerspectiveCamera(fov=np.pi / 2, position=(0, -5, 0), target=(0, 0, 0), near=1, far=10)
    view = cam.view_matrix
    p = view @ np.array([0, 0, 0, 1.0])  # the target is straight ahead, on −z
    assert np.allclose(p[:3], [0, 0, -5])
    up = view @ np.array([0, 0, 1, 1.0])  # world up is camera up (+y)
    assert up[1] > 0
    clip = cam.projection_matrix(1.0) @ np.array([0, 0, -1.0, 1])  # on the near plane
    assert np.isclose(clip[2] / clip[3], -1.0)
    ortho = OrthographicCamera(height=4, position=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0))
    edge = ortho.projection_matrix(2.0) @ ortho.view_matrix @ np.array([4.0, 2.0, 0, 1])
    assert np.allclose(edge[:2], [1, 1])
