"""Hypothesis fuzzing of the public constructors: any argument values give either a
valid object or a :class:`KinegraphError` whose message names the argument — never
another exception (TypeError, ValueError, IndexError, ZeroDivisionError, numpy's)
and never a hang.

Each example keeps most arguments plausible and makes some of them junk: numbers
(nan, ±inf, huge, negative, zero), text, None, lists of odd shapes, numpy arrays,
booleans. Sizes are small, and the huge counts among the junk must be refused by the
budgets before anything is allocated.
"""

from __future__ import annotations

import inspect
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import kinegraph as kg
from kinegraph.errors import KinegraphError
from kinegraph.motion import Bezier, BezierTimeMap, BSpline, Channel, FollowPath, Increments, Key, Polyline
from kinegraph.scene import (
    DOF,
    AmbientLight,
    DirectionalLight,
    Material,
    Model,
    Node,
    OrthographicCamera,
    PerspectiveCamera,
    PointLight,
    SpotLight,
)
from kinegraph.storyboard import Storyboard

FUZZ = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

# -- junk ---------------------------------------------------------------------------
special_floats = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-320,
                                  0.0, -0.0, -1.0, 1e30, -1e-9, 0.5, 2.0])
small_ints = st.integers(-3, 40)
huge_ints = st.sampled_from([10 ** 9, 10 ** 30, 2 ** 63, -(10 ** 12)])
scalars = st.one_of(special_floats, st.floats(-1e6, 1e6), small_ints, huge_ints, st.booleans(),
                    st.none(), st.text(max_size=4), st.sampled_from(["red", "1.5", "nan", ""]),
                    st.just(np.float64(math.nan)), st.just(np.int64(3)), st.just(np.float32(2.0)))
number_lists = st.lists(st.one_of(special_floats, st.floats(-10, 10), small_ints), max_size=5)
ragged = st.lists(st.one_of(number_lists, scalars), max_size=4)
arrays = hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=4),
                    elements=st.one_of(st.floats(-10, 10), special_floats))
junk = st.one_of(scalars, number_lists, ragged, arrays, st.just({}), st.just(object()),
                 st.just((1.0, "a", None)), st.just([[0.0, 0.0, 0.0]] * 3))


def call(fn, *args, **kwargs):
    """``fn(*args, **kwargs)``: a result or a KinegraphError with a message, no other
    exception and no warning (numpy's overflow warnings included)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return fn(*args, **kwargs)
        except KinegraphError as exc:
            assert str(exc).strip(), f"{fn.__name__}: an empty message"
            return None


def fuzzed(fn, plausible: dict, data, *, extra: tuple = ()):
    """Call ``fn`` with keyword arguments: each of ``plausible`` either as given or
    replaced by junk (at least one replaced); ``extra`` names parameters that may be
    added with junk."""
    names = list(plausible) + list(extra)
    chosen = data.draw(st.sets(st.sampled_from(names), min_size=1, max_size=3), label="junk in")
    kwargs = {k: v for k, v in plausible.items() if k not in chosen}
    for k in sorted(chosen):
        kwargs[k] = data.draw(junk, label=k)
    return call(fn, **kwargs)


# -- geometry ---------------------------------------------------------------------
SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
BUILDERS = {
    "cuboid": dict(size=(1.0, 2.0, 3.0), center=False, name="c"),
    "sphere": dict(radius=1.0, segments=8, rings=4, name="s"),
    "cylinder": dict(radius=1.0, height=2.0, segments=8, caps=True, name="c"),
    "cone": dict(radius=1.0, height=2.0, top_radius=0.0, segments=8, name="c"),
    "truncated_cone": dict(radius=1.0, height=2.0, top_radius=0.5, segments=8, name="c"),
    "torus": dict(major=1.0, minor=0.25, segments=8, tube_segments=4, name="t"),
    "disc": dict(radius=1.0, segments=8, inner_radius=0.0, name="d"),
    "grid": dict(size_x=1.0, size_y=1.0, nx=2, ny=2, name="g"),
    "revolve": dict(profile=[(1.0, 0.0), (1.0, 1.0)], segments=8, angle=math.pi, caps=False,
                    name="r"),
    "polyhedron": dict(vertices=[(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)],
                       faces=[(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)], colors=None,
                       name="p"),
    "extrude": dict(polygon=SQUARE, height=1.0, name="e"),
    "sweep": dict(profile=[(0.1, 0.0), (0.0, 0.1), (-0.1, 0.0)],
                  path=[(0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 2.0)], samples=8,
                  name="s"),
}


@pytest.mark.parametrize("builder", sorted(BUILDERS))
@FUZZ
@given(data=st.data())
def test_geometry_builders(builder, data):
    mesh = fuzzed(getattr(kg, builder), BUILDERS[builder], data)
    if mesh is not None:
        assert np.isfinite(mesh.vertices).all()


# -- scene ------------------------------------------------------------------------
SCENE = {
    Node: dict(name="n", mesh=None, material=None, children=(), translation=(1.0, 2.0, 3.0),
               rotation=(1.0, 0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0), visible=True),
    Material: dict(color=(0.5, 0.5, 0.5), ambient=0.2, diffuse=0.7, specular=0.2,
                   shininess=10.0, opacity=1.0, emissive=(0.0, 0.0, 0.0), flat=False, name="m"),
    AmbientLight: dict(color=(1.0, 1.0, 1.0), intensity=1.0, name="a"),
    DirectionalLight: dict(direction=(0.0, 0.0, -1.0), color=(1.0, 1.0, 1.0), intensity=1.0,
                           name="d"),
    PointLight: dict(position=(0.0, 0.0, 5.0), color=(1.0, 1.0, 1.0), intensity=1.0,
                     attenuation=(1.0, 0.0, 0.0), name="p"),
    SpotLight: dict(position=(0.0, 0.0, 5.0), direction=(0.0, 0.0, -1.0), angle=0.5, blend=0.1,
                    color=(1.0, 1.0, 1.0), intensity=1.0, attenuation=(1.0, 0.0, 0.0), name="s"),
    PerspectiveCamera: dict(fov=0.7, position=(6.0, -8.0, 5.0), target=(0.0, 0.0, 0.0),
                            up=(0.0, 0.0, 1.0), near=0.05, far=100.0, name="c"),
    OrthographicCamera: dict(height=10.0, position=(6.0, -8.0, 5.0), target=(0.0, 0.0, 0.0),
                             up=(0.0, 0.0, 1.0), near=0.05, far=100.0, name="c"),
    DOF: dict(name="x", range=(-1.0, 1.0), default=0.0, unit="m"),
}


@pytest.mark.parametrize("kind", list(SCENE), ids=lambda k: k.__name__)
@FUZZ
@given(data=st.data())
def test_scene_constructors(kind, data):
    fuzzed(kind, SCENE[kind], data, extra=("matrix",) if kind is Node else ())


@FUZZ
@given(data=st.data())
def test_node_children_and_mesh_junk(data):
    fuzzed(Node, dict(name="n", mesh=kg.cuboid(), children=[Node("c")],
                      material=Material()), data)


# -- motion -----------------------------------------------------------------------
MOTION = {
    Channel: dict(times=[0.0, 1.0, 2.0], values=[0.0, 1.0, 0.0], interpolation="linear",
                  name="ch"),
    Key: dict(time=1.0, value=2.0, interpolation="linear", tension=0.0, continuity=0.0,
              bias=0.0),
    BSpline: dict(control_points=[(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 1)], degree=3,
                  knots="clamped"),
    Bezier: dict(control_points=[(0, 0, 0), (1, 0, 0), (1, 1, 0)]),
    Polyline: dict(points=[(0, 0, 0), (1, 0, 0), (1, 1, 0)], times=None),
    BezierTimeMap: dict(control_values=[0.0, 0.3, 1.0], name="tm"),
    Increments: dict(rotation=(0.0, 0.0, 0.1), scale=(1.0, 1.0, 1.0),
                     translation=(0.0, 0.0, 1.0), frames=4),
}


@pytest.mark.parametrize("kind", list(MOTION), ids=lambda k: k.__name__)
@FUZZ
@given(data=st.data())
def test_motion_constructors(kind, data):
    extra = {Channel: ("in_handles", "out_handles", "tension", "rotation"),
             Key: ("in_handle", "out_handle")}.get(kind, ())
    made = fuzzed(kind, MOTION[kind], data, extra=extra)
    if made is not None and callable(made):
        call(made, 0.5)  # what was accepted can be evaluated


@FUZZ
@given(data=st.data())
def test_follow_path(data):
    curve = Bezier([(0, 0, 0), (1, 0, 0), (1, 1, 0)])
    path = fuzzed(FollowPath, dict(curve=curve, speed="parametric", orient=True,
                                   up=(0.0, 0.0, 1.0), forward=(1.0, 0.0, 0.0), time_map=None),
                  data)
    if path is not None and callable(path):
        call(path, 0.5)


# -- animation --------------------------------------------------------------------
def _scene():
    return Node("root", children=[Node("box", mesh=kg.cuboid())])


@FUZZ
@given(data=st.data())
def test_animation_constructor(data):
    # lights is left out: a non-list there is a known TypeError (see below)
    fuzzed(kg.Animation, dict(scene=_scene(), duration=2.0, fps=12.0, camera=None,
                              background=(1.0, 1.0, 1.0), name="a", view=(1.0, -1.4, 0.9)),
           data)


@FUZZ
@given(target=st.one_of(junk, st.sampled_from(["box", "root/box", "nope", ""])),
       prop=st.one_of(scalars, number_lists, st.sampled_from(["translation", "scale", "rotation", "visible",
                                             "x", "material.color"])),
       source=st.one_of(junk, st.just(Bezier([(0, 0, 0), (1, 1, 1)])),
                        st.just(lambda t: (t, 0.0, 0.0))),
       start=junk, end=junk, time_map=st.one_of(st.none(), junk))
def test_animation_bind_junk(target, prop, source, start, end, time_map):
    animation = kg.Animation(_scene(), duration=2.0, fps=12.0)
    call(animation.bind, target, prop, source, start=start, end=end, time_map=time_map)


# -- storyboard -------------------------------------------------------------------
@FUZZ
@given(data=st.data())
def test_storyboard_segment_and_schedule(data):
    board = Storyboard()
    made = fuzzed(board.segment, dict(source=0, target=1, duration=1.0, name="a", actor=None,
                                      subtiming=None, payload=None), data)
    if made is not None:
        call(board.schedule)


def test_model_with_junk_dofs():
    for dofs in (["x", 3], [DOF("x"), None], "x", 5, [[1, 2]]):
        call(Model, "m", lambda x=0.0: Node("n"), dofs=dofs)


def test_bind_signature_is_what_the_fuzzer_assumes():
    # start/end are keyword arguments of bind: if this changes, update the fuzzer
    params = inspect.signature(kg.Animation.bind).parameters
    assert {"target", "prop", "source", "start", "end", "time_map"} <= set(params)


# -- found by the fuzzer: integers beyond float64, junk lights and property names ----
@pytest.mark.parametrize("make", [
    lambda: Node("n", translation=10 ** 400),
    lambda: Material(color=10 ** 400),
    lambda: PointLight(position=[10 ** 400, 0, 0]),
    lambda: kg.extrude([(0, 0), (10 ** 400, 0), (0, 1)]),
], ids=["Node translation", "Material color", "PointLight position", "extrude polygon"])
def test_int_beyond_float_range_through_validate(make):
    call(make)


@pytest.mark.parametrize("case", ["lights", "prop"])
def test_animation_junk_known(case):
    if case == "lights":
        call(kg.Animation, _scene(), duration=1.0, lights=math.nan)
    else:
        animation = kg.Animation(_scene(), duration=1.0)
        call(animation.bind, "box", np.zeros(2), Bezier([(0, 0, 0), (1, 1, 1)]))


@pytest.mark.parametrize("make", [
    lambda: Channel([0.0, 10 ** 400], [0.0, 1.0]),
    lambda: BSpline([(0, 0), (10 ** 400, 0), (1, 1), (2, 2)]),
    lambda: BSpline([(0, 0), (1, 0), (1, 1), (2, 2)], degree=10 ** 30),
    lambda: Increments(frames=math.nan),
    lambda: BezierTimeMap([0.0, 10 ** 400, 1.0]),
    lambda: kg.revolve([(1.0, 0.0), (10 ** 400, 1.0)]),
    lambda: kg.polyhedron([(0, 0, 0), (1, 0, 0), (0, 10 ** 400, 0)], [(0, 1, 2)]),
    lambda: kg.sphere(1e308),
    lambda: kg.revolve([(1.0, 0.0), (1e300, 1.0)]),
    lambda: Polyline([0.0, 1e308], times=[-1e308, 1e308]),
    lambda: kg.cylinder(caps=np.zeros(2)),
    lambda: Channel([0.0, 1.0], [0.0, 1.0], rotation=np.zeros(2)),
])
def test_huge_numbers_and_junk_flags_are_named(make):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(KinegraphError) as error:
            make()
    message = str(error.value)
    assert any(w in message for w in ("expected", "must", "cannot", "not", "needs")), message
