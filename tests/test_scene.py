"""Scene graph: shared nodes, transforms, models, materials, lights, cameras."""

import numpy as np
import pytest

from kinegraph.errors import SceneError
from kinegraph.geometry import cuboid
from kinegraph.motion import quat_from_axis_angle
from kinegraph.scene import (
    DOF,
    Material,
    Model,
    Node,
    OrthographicCamera,
    PerspectiveCamera,
    PointLight,
    SpotLight,
    compose,
    decompose,
    flatten,
    framing_camera,
    trs_matrix,
)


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


def test_a_camera_far_from_the_origin_is_not_taken_for_one_at_its_target():
    # np.allclose's relative tolerance once refused a camera 3 units from a target at 10⁶
    cam = PerspectiveCamera(position=(1e6, 1e6, 1e6), target=(1e6 + 3, 1e6, 1e6))
    assert np.allclose(cam.view_matrix @ np.array([1e6 + 3, 1e6, 1e6, 1.0]), [0, 0, -3, 1])
    with pytest.raises(SceneError, match="target away"):
        PerspectiveCamera(position=(1e6, 1e6, 1e6), target=(1e6, 1e6, 1e6))


def _in_view(cam, points, aspect=4 / 3):
    p = np.c_[np.asarray(points, dtype=float), np.ones(len(points))] @ cam.view_matrix.T
    depth = -p[:, 2]
    tan_v = np.tan(cam.fov / 2)
    return bool(np.all(depth > cam.near) and np.all(depth < cam.far)
                and np.all(np.abs(p[:, 1]) <= tan_v * depth)
                and np.all(np.abs(p[:, 0]) <= tan_v * aspect * depth))


@pytest.mark.parametrize("points", [[[1.0, 2.0, 3.0]],                  # one point
                                    [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]],  # a box of no size
                                    [[0, 0, 0], [2, 0, 0], [0, 3, 0]],   # flat
                                    [[1e6, 1e6, 1e6]]])                  # one point, far out
def test_framing_camera_frames_a_point_or_a_flat_scene(points):
    cam = framing_camera(np.array(points, dtype=float))
    assert np.allclose(cam.target, np.mean([np.min(points, 0), np.max(points, 0)], axis=0))
    assert _in_view(cam, points)
    assert np.linalg.norm(np.subtract(cam.position, cam.target)) > 0.5


def test_framing_camera_errors_name_what_is_wrong():
    with pytest.raises(SceneError, match="no points"):
        framing_camera(np.zeros((0, 3)))
    with pytest.raises(SceneError, match=r"point 0 = \[0.0, 0.0, nan\] is not finite"):
        framing_camera([[0, 0, np.nan], [1, 1, 1]])
    with pytest.raises(SceneError, match="direction"):
        framing_camera([[0, 0, 0], [1, 1, 1]], direction=(0, 0, 0))


def test_a_model_that_builds_itself_is_an_error_not_a_recursion():
    from kinegraph.scene.flatten import expand

    fractal = Model("fractal", lambda a=0.0: Node("branch", children=[fractal]))
    root = Node("root", children=[Node("trunk", children=[fractal])])
    with pytest.raises(SceneError, match="model 'fractal' contains itself"):
        flatten(root)
    with pytest.raises(SceneError, match="model 'fractal' contains itself"):
        expand(flatten(root, defer_models=True))
    # a loop back to a node outside the Model reads the same deferred or not
    loop_root = Node("top")
    loop_root.add(Model("back", lambda a=0.0: Node("inner", children=[loop_root])))
    messages = []
    for make in (lambda: flatten(loop_root), lambda: expand(flatten(loop_root, defer_models=True))):
        with pytest.raises(SceneError, match="its own ancestor") as caught:
            make()
        messages.append(str(caught.value))
    assert messages[0] == messages[1] and "top → inner → top" in messages[0]


def test_scene_modules_import_each_other_only_at_the_top():
    """node ← model (and the instance table in node) form no cycle: no scene module
    needs an import inside a function to dodge one."""
    import ast
    from pathlib import Path

    import kinegraph.scene

    for path in Path(kinegraph.scene.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                inner = [n for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))]
                assert not inner, f"{path.name}: {node.name} imports inside the function"


def test_one_decomposition_for_one_matrix_and_for_a_stack():
    from kinegraph.io.sampling import decompose_many

    rng = np.random.default_rng(3)
    q = rng.normal(size=(5, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    t, s = rng.normal(size=(5, 3)), rng.uniform(0.5, 2, size=(5, 3))
    s[1, 0] *= -1  # a mirror comes back as a negative x scale
    m = compose(t, q, s)
    for got in (decompose(m), decompose_many(m)):
        assert np.allclose(got[0], t) and np.allclose(got[2], s)
        assert np.allclose(compose(*got), m)
    one = decompose(m[2])
    assert one[0].shape == (3,) and one[1].shape == (4,) and np.allclose(one[1], q[2])
    flat = decompose(compose((1, 2, 3), (1, 0, 0, 0), (0, 1, 1)))  # a zero scale: no rotation to read
    assert np.allclose(flat[1], [1, 0, 0, 0]) and np.allclose(flat[2], [0, 1, 1])
