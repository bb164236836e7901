"""Wrong values and wrong types are refused where they are given (constructor, setter,
``bind``), naming the item and what is valid — not at render time."""

import numpy as np
import pytest

import kinegraph.scene
from kinegraph import validate
from kinegraph.animation import Animation
from kinegraph.errors import AnimationError, KinegraphError, SceneError
from kinegraph.geometry import cuboid
from kinegraph.motion import Bezier, Channel, FollowPath, Increments
from kinegraph.render import render
from kinegraph.scene import (
    AmbientLight,
    DirectionalLight,
    Material,
    Node,
    OrthographicCamera,
    PerspectiveCamera,
    PointLight,
    SpotLight,
)


def _box(name="box"):
    return Node(name, mesh=cuboid(2.0, center=True))


def _anim(**kw):
    box = _box()
    return Animation(Node("root", children=[box]), duration=1.0, **kw), box


# ------------------------------------------------------------------ one colour rule
def test_material_colour_follows_the_one_rule():
    with pytest.raises(SceneError, match=r"material 'm' color = \(2, 0, 0\): expected an RGB colour, "
                                         r"three numbers in \[0, 1\]"):
        Material(color=(2, 0, 0), name="m")
    with pytest.raises(SceneError, match="emissive"):
        Material(emissive=(0, 0, float("nan")))
    with pytest.raises(SceneError, match="shininess = 0: expected a finite exponent in \\(0, 10000\\]"):
        Material(shininess=0)
    with pytest.raises(SceneError, match="opacity = nan"):
        Material(opacity=float("nan"))
    assert Material(color="Red").color == (1.0, 0.0, 0.0)
    assert kinegraph.scene.COLORS is validate.COLORS


@pytest.mark.parametrize("make, words", [
    (lambda: DirectionalLight(direction=(0, 0, 0)), "DirectionalLight direction .*non-zero"),
    (lambda: PointLight(position=(0, np.inf, 0)), r"PointLight position = \(0, inf, 0\): expected 3 finite"),
    (lambda: SpotLight(angle=2.0), "SpotLight angle = 2.0: expected a finite half-angle"),
    (lambda: SpotLight(blend=float("nan")), "SpotLight blend = nan"),
    (lambda: AmbientLight(intensity=-1), "AmbientLight intensity = -1"),
    (lambda: AmbientLight(color=(1, 1, 1.5)), "AmbientLight color"),
    (lambda: PerspectiveCamera(fov="wide"), "PerspectiveCamera fov = 'wide' is not a number"),
])
def test_lights_and_cameras_name_the_bad_field(make, words):
    with pytest.raises(SceneError, match=words):
        make()


# ------------------------------------------------------------------ node types
def test_a_node_refuses_a_mesh_that_is_no_mesh():
    with pytest.raises(SceneError, match=r"node 'n' mesh = 'cube' is a str; expected a kinegraph Mesh"):
        Node("n", mesh="cube")
    node = _box("n")
    with pytest.raises(SceneError, match="node 'n' mesh"):
        node.mesh = np.zeros((3, 3))
    assert node.mesh is not None  # unchanged by the refused assignment
    node.mesh = None  # None stays valid: a node without geometry


def test_a_node_refuses_a_material_that_is_no_material():
    with pytest.raises(SceneError, match=r"node 'n' material = 'red' is a str; expected a kinegraph Material"):
        Node("n", material="red")
    node = Node("n")
    with pytest.raises(SceneError, match="material"):
        node.material = (1, 0, 0)
    node.material = Material(color="red")


def test_a_node_refuses_children_that_are_not_nodes():
    with pytest.raises(SceneError, match="child 'leaf' is a str; expected a Node or a Model"):
        Node("n", children=["leaf"])
    with pytest.raises(SceneError, match="children = 5: expected a sequence"):
        Node("n", children=5)
    with pytest.raises(SceneError, match="child"):
        Node("n").add(cuboid(1.0))
    leaf = Node("leaf")
    assert Node("n", children=leaf).children == (leaf,)  # one node for a list of one


@pytest.mark.parametrize("bad", ["no", 0, 1.0, None])
def test_visible_takes_booleans_only(bad):
    with pytest.raises(SceneError, match="visible = .*expected True or False"):
        Node("n", visible=bad)
    node = Node("n")
    with pytest.raises(SceneError, match="visible"):
        node.visible = bad
    assert node.visible is True


def test_visible_takes_numpy_booleans():
    node = Node("n", visible=np.bool_(False))
    assert node.visible is False
    node.visible = np.float64(2.0) > 1.5
    assert node.visible is True
    with pytest.raises(SceneError, match="visible"):
        node.visible = np.array([1, 2]) > 1.5  # many booleans are not one


# --------------------------------------------------------------- bind-time checks
def test_a_bare_curve_bound_to_path_is_followed():
    anim, box = _anim()
    curve = Bezier([[0, 0, 0], [1, 2, 0], [3, 0, 1]])
    binding = anim.bind(box, "path", curve)
    assert isinstance(binding.source, FollowPath) and binding.source.curve is curve
    reference = FollowPath(curve)
    for t in (0.0, 0.3, 1.0):
        want = reference.evaluate(np.array([t]))["translation"][0]
        assert np.allclose(anim.evaluate(t).position("box"), want)


def test_a_path_source_that_is_no_curve_is_refused():
    anim, box = _anim()
    with pytest.raises(AnimationError, match="node 'box' path: the source is a tuple; expected a FollowPath"):
        anim.bind(box, "path", (1, 2, 3))


def test_a_curve_bound_to_increments_is_refused():
    anim, box = _anim()
    with pytest.raises(AnimationError, match="node 'box' increments: the source is a Bezier; "
                                             "expected an Increments"):
        anim.bind(box, "increments", Bezier([[0, 0, 0], [1, 0, 0]]))
    anim.bind(box, "increments", Increments(translation=(0.1, 0, 0), frames=4))


def test_visible_bound_to_text_is_refused():
    anim, box = _anim()
    with pytest.raises(AnimationError, match="visible = 'no'.*expected True or False"):
        anim.bind(box, "visible", "no")


@pytest.mark.parametrize("step", [0, -1, 1.5])
def test_frames_step_must_be_a_positive_whole_number(step):
    anim, _ = _anim()
    with pytest.raises(AnimationError, match="frames: step"):
        list(anim.frames(step=step))


@pytest.mark.parametrize("kw, words", [
    ({"start": float("nan")}, r"start = nan: expected a finite time"),
    ({"start": float("inf")}, r"start = inf: expected a finite time"),
    ({"end": float("nan")}, r"end = nan: expected a finite time"),
    ({"start": 0.5, "end": 0.25}, "end 0.25 is before start 0.5"),
])
def test_bind_times_are_checked(kw, words):
    anim, box = _anim()
    with pytest.raises(AnimationError, match=words):
        anim.bind(box, "translation", Channel([0, 1], [[0, 0, 0], [1, 0, 0]]), **kw)
    assert anim.bindings == []


def test_fps_and_duration_use_the_one_rule():
    with pytest.raises(AnimationError, match=r"fps = 0: expected a finite number of frames per second in \(0, 1000\]"):
        Animation(_box(), fps=0)
    with pytest.raises(AnimationError, match="fps = 24000"):
        Animation(_box(), fps=24000)
    with pytest.raises(AnimationError, match="duration = nan"):
        Animation(_box(), duration=float("nan"))
    anim = Animation(_box())
    with pytest.raises(AnimationError, match="duration = -1"):
        anim.duration = -1


# ---------------------------------------------------------------- named views
def _looking_from(cam):
    d = np.subtract(cam.position, cam.target)
    return d / np.linalg.norm(d)


@pytest.mark.parametrize("name, direction, up", [
    ("front", (0, -1, 0), (0, 0, 1)), ("back", (0, 1, 0), (0, 0, 1)),
    ("left", (-1, 0, 0), (0, 0, 1)), ("right", (1, 0, 0), (0, 0, 1)),
    ("top", (0, 0, 1), (0, 1, 0)), ("bottom", (0, 0, -1), (0, -1, 0)),
    ("iso", np.array([1, -1, 1]) / np.sqrt(3), (0, 0, 1)),
])
def test_a_named_view_frames_the_scene_from_there(name, direction, up):
    anim, _ = _anim(camera=name)
    cam = anim.camera
    assert np.allclose(_looking_from(cam), direction)
    assert np.allclose(cam.target, 0, atol=1e-9)  # the box is centred at the origin
    screen_up = cam.world_matrix[:3, 1]
    assert np.dot(screen_up, up) > 0.7
    # the picture's right is +X seen from the front, above, below and the iso corner
    if name in ("front", "top", "bottom", "iso"):
        assert cam.world_matrix[0, 0] > 0.5


def test_a_view_name_can_be_set_later_and_a_bad_one_is_refused():
    anim, _ = _anim()
    anim.camera = "top"
    assert np.allclose(_looking_from(anim.camera), (0, 0, 1))
    with pytest.raises(AnimationError, match="camera = 'sideways' is not a named view; expected one of "
                                             "front, back, left, right, top, bottom, iso"):
        anim.camera = "sideways"
    with pytest.raises(AnimationError, match="camera = 5 is a int; expected a PerspectiveCamera"):
        Animation(_box(), camera=5)
    with pytest.raises(AnimationError, match="view"):
        Animation(_box(), view=(0, 0, 0))


# --------------------------------------------- camera and light bindings render
_LIGHTS = dict(
    amb=lambda: AmbientLight(intensity=0.3, name="amb"),
    sun=lambda: DirectionalLight(direction=(-0.3, -0.5, -1.0), intensity=0.5, name="sun"),
    bulb=lambda: PointLight(position=(2.0, -3.0, 3.0), intensity=0.6, name="bulb"),
    spot=lambda: SpotLight(position=(0.0, 0.0, 5.0), direction=(0, 0, -1), angle=0.3, blend=0.15,
                           intensity=0.8, name="spot"),
)

_LIGHT_CHANGES = [
    ("amb", "color", (1.0, 0.0, 0.0)), ("amb", "intensity", 0.0),
    ("sun", "color", (1.0, 0.0, 0.0)), ("sun", "intensity", 0.0), ("sun", "direction", (0.3, 0.5, -1.0)),
    ("bulb", "color", (1.0, 0.0, 0.0)), ("bulb", "intensity", 0.0), ("bulb", "position", (-3.0, 3.0, -3.0)),
    ("bulb", "attenuation", (1.0, 0.0, 1.0)),
    ("spot", "color", (1.0, 0.0, 0.0)), ("spot", "intensity", 0.0), ("spot", "position", (5.0, 0.0, 0.0)),
    ("spot", "direction", (1.0, 0.0, -0.2)), ("spot", "angle", 0.05), ("spot", "blend", 1.0),
    ("spot", "attenuation", (1.0, 0.0, 1.0)),
]

_CAMERA_CHANGES = [
    ("perspective", "fov", 0.3), ("perspective", "position", (8.0, -3.0, 2.0)),
    ("perspective", "target", (0.8, 0.0, 0.0)), ("perspective", "up", (1.0, 0.0, 1.0)),
    ("perspective", "near", 11.0), ("perspective", "far", 10.8),
    ("orthographic", "height", 4.0), ("orthographic", "position", (8.0, -3.0, 2.0)),
]


def _lit_scene(kind="perspective"):
    lights = [make() for make in _LIGHTS.values()]
    cls = PerspectiveCamera if kind == "perspective" else OrthographicCamera
    cam = cls(position=(6.0, -8.0, 5.0), name="cam1")
    anim, _ = _anim(camera=cam, lights=lights)
    return anim, cam, lights


def _picture(anim):
    return render(anim.evaluate(0.5), size=(64, 48), shading="phong", backend="cpu")


@pytest.mark.parametrize("via", ["object", "name"])
@pytest.mark.parametrize("light, field, value", _LIGHT_CHANGES)
def test_every_light_field_bound_changes_the_picture(light, field, value, via):
    anim, _, lights = _lit_scene()
    before = _picture(anim)
    target = next(x for x in lights if x.name == light) if via == "object" else light
    anim.bind(target, field, value)
    seen = getattr(next(x for x in anim.evaluate(0.5).lights if x.name == light), field)
    assert np.allclose(seen, validate.vector(value, field, unit=True) if field == "direction" else value)
    assert not np.array_equal(_picture(anim), before), f"{light}.{field} bound through its {via}"


@pytest.mark.parametrize("via", ["object", "name", "camera"])
@pytest.mark.parametrize("kind, field, value", _CAMERA_CHANGES)
def test_every_camera_field_bound_changes_the_picture(kind, field, value, via):
    anim, cam, _ = _lit_scene(kind)
    before = _picture(anim)
    target = {"object": cam, "name": "cam1", "camera": "camera"}[via]
    anim.bind(target, field, value)
    seen = getattr(anim.evaluate(0.5).camera, field)
    assert np.allclose(seen, validate.vector(value, field, unit=True) if field == "up" else value)
    assert not np.array_equal(_picture(anim), before), f"camera {field} bound through its {via}"


def test_a_camera_or_light_the_animation_does_not_have_is_refused_at_bind():
    anim, _, _ = _lit_scene()
    with pytest.raises(AnimationError, match="PerspectiveCamera 'other' is not the camera"):
        anim.bind(PerspectiveCamera(name="other"), "fov", 0.5)
    with pytest.raises(AnimationError, match="PointLight 'lamp' is not one of the lights.*'amb', 'sun'"):
        anim.bind(PointLight(), "intensity", 0.5)
    with pytest.raises(KinegraphError, match="nobody"):
        anim.bind("nobody", "intensity", 0.5)


def test_a_light_removed_after_binding_is_named_at_evaluation():
    anim, _, lights = _lit_scene()
    anim.bind(lights[1], "intensity", 0.0)
    anim.lights = lights[:1]
    with pytest.raises(AnimationError, match="DirectionalLight 'sun' is animated but is not one of the lights"):
        anim.evaluate(0.5)
