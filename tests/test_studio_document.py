"""The studio document and its builder: recipes, tracks, DAGs, hostile documents."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinegraph as kg
from kinegraph.motion import BSpline, Channel, FollowPath, Increments
from kinegraph.studio import Builder, DocumentError, build
from kinegraph.studio.document import Document, dumps, key, load, loads
from kinegraph.studio.migrate import migrate

RECIPES = [
    {"type": "cuboid", "size": [1, 2, 3]},
    {"type": "sphere", "radius": 2, "segments": 12, "rings": 6},
    {"type": "cylinder", "radius": 1, "height": 2, "segments": 10},
    {"type": "cone", "radius": 1, "height": 2, "top_radius": 0.5, "segments": 10},
    {"type": "torus", "major": 2, "minor": 0.5, "segments": 12, "tube_segments": 6},
    {"type": "disc", "radius": 1, "segments": 10, "inner_radius": 0.3},
    {"type": "grid", "size_x": 4, "size_y": 2, "nx": 4, "ny": 2},
    {"type": "revolve", "profile": [[0, 0], [1, 0], [1, 1], [0, 1]], "segments": 8, "caps": True},
    {"type": "polyhedron", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
     "faces": [{"vertices": [0, 2, 1], "color": [1, 0, 0]}, [0, 1, 3], [0, 3, 2], [1, 2, 3]]},
    {"type": "extrude", "outline": [[0, 0], [2, 0], [2, 1], [0, 1]], "height": 0.5},
]
BY_HAND = [
    lambda: kg.cuboid((1, 2, 3)), lambda: kg.sphere(2, 12, 6), lambda: kg.cylinder(1, 2, 10),
    lambda: kg.cone(1, 2, 0.5, 10), lambda: kg.torus(2, 0.5, 12, 6),
    lambda: kg.disc(1, 10, 0.3), lambda: kg.grid(4, 2, 4, 2),
    lambda: kg.revolve([[0, 0], [1, 0], [1, 1], [0, 1]], 8, caps=True),
    lambda: kg.polyhedron([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                          [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
                          colors=[(1, 0, 0)] + [(0.8, 0.8, 0.8)] * 3),
    lambda: kg.extrude([[0, 0], [2, 0], [2, 1], [0, 1]], 0.5),
]


def one_node(recipe, **node):
    return {"meta": {"schema_version": 1}, "nodes": {"a": {"kind": "mesh", "recipe": recipe, **node}}}


@pytest.mark.parametrize("recipe, hand", list(zip(RECIPES, BY_HAND)), ids=[r["type"] for r in RECIPES])
def test_every_recipe_builds_the_same_mesh_as_kinegraph(recipe, hand):
    result = build(one_node(recipe))
    assert result.errors == {}
    mesh, expected = result.nodes["a"].mesh, hand()
    np.testing.assert_allclose(mesh.vertices, expected.vertices)
    np.testing.assert_array_equal(mesh.triangles, expected.triangles)


def test_a_plasm_recipe_builds_its_program_and_reports_errors_with_line_and_column():
    doc = one_node({"type": "plasm", "source": "DEF box = CUBOID:<2, 3, 4>;\nT:1:5:box"})
    doc["nodes"]["b"] = {"kind": "mesh", "recipe": {"type": "plasm", "source": "DEF x = 1;\nCubid:<1, 1, 1>"}}
    doc["nodes"]["c"] = {"kind": "mesh", "recipe": {"type": "plasm", "source": "#:1e12:0"}}
    doc["nodes"]["d"] = {"kind": "mesh", "recipe": {"type": "plasm", "source": "CUBOID:<1,1,1>", "budget": 1e9}}
    result = build(doc)
    assert "a" not in result.errors
    assert result.nodes["a"].mesh.bounds.tolist() == [[5.0, 0.0, 0.0], [7.0, 3.0, 4.0]]
    assert ":2:1:" in result.errors["b"] and "CUBOID" in result.errors["b"]   # line 2, column 1
    assert result.errors["c"]           # a sandbox limit, not a hang or a crash
    assert "budget" in result.errors["d"]
    assert result.nodes["b"].mesh is None


@pytest.mark.parametrize("recipe, field", [
    ({"type": "grid", "nx": 10**6}, "nx"),
    ({"type": "sphere", "segments": 100000}, "segments"),
    ({"type": "cuboid", "size": [1, -1, 1]}, "size[1]"),
    ({"type": "revolve", "profile": "abc"}, "profile"),
    ({"type": "teapot"}, "type"),
    ({"type": "polyhedron", "vertices": [[0, 0, 0]] * 3, "faces": [[0, 1, 7]]}, "faces[0][2]"),
])
def test_bad_recipes_name_the_field(recipe, field):
    result = build(one_node(recipe))
    assert field in result.errors["a"] and "expected" in result.errors["a"]


def test_a_failed_recipe_keeps_the_last_good_mesh_and_edits_rebuild_one_mesh():
    builder = Builder()
    doc = {"nodes": {n: {"kind": "mesh", "recipe": {"type": "sphere", "radius": r, "segments": 8}}
                     for n, r in (("a", 1), ("b", 2), ("c", 3))}}
    first = builder.build(doc)
    assert builder.mesh_builds == 3
    doc["nodes"]["b"]["recipe"] = {"type": "sphere", "radius": 5, "segments": 8}
    builder.build(doc)
    assert builder.mesh_builds == 4  # one edited node, one new mesh
    good = builder.build(doc).nodes["b"].mesh
    doc["nodes"]["b"]["recipe"] = {"type": "sphere", "radius": -1}
    broken = builder.build(doc)
    assert "radius" in broken.errors["b"]
    assert broken.nodes["b"].mesh is good
    assert first.animation is not broken.animation  # a fresh Animation per build


def test_the_triangle_budget_is_per_document(monkeypatch):
    from kinegraph.studio import schema

    monkeypatch.setattr(schema, "MAX_TRIANGLES", int(3.5 * len(kg.sphere(1, 12, 6).triangles)))
    sphere = {"type": "sphere", "segments": 12, "rings": 6}
    doc = {"nodes": {f"n{k}": {"kind": "mesh", "recipe": {**sphere, "radius": k + 1}}
                     for k in range(5)}}
    doc["nodes"]["same"] = {"kind": "mesh", "recipe": {**sphere, "radius": 1}}
    result = build(doc)
    assert set(result.errors) == {"n3", "n4"} and "triangles" in result.errors["n4"]
    assert result.nodes["same"].mesh is result.nodes["n0"].mesh


def test_instances_share_a_subtree_and_cycles_are_errors_not_crashes():
    doc = {"nodes": {
        "atom": {"kind": "mesh", "recipe": {"type": "cuboid"}},
        "i1": {"kind": "instance", "instance_of": "atom", "translation": [3, 0, 0]},
        "i2": {"kind": "instance", "instance_of": "atom", "translation": [6, 0, 0]},
        "loop": {"kind": "instance", "instance_of": "g"},
        "g": {"kind": "group", "parent": "h"}, "h": {"kind": "group", "parent": "g"},
        "self": {"kind": "group"}, "inner": {"kind": "instance", "parent": "self",
                                              "instance_of": "self"},
    }}
    result = build(doc)
    assert set(result.errors) == {"loop", "g", "h", "inner"}
    assert "cycle" in result.errors["g"] and "cycle" in result.errors["inner"]
    frame = result.animation.evaluate(0.0)
    xs = sorted(float(item.matrix[0, 3]) for item in frame.items)
    assert xs == [0.0, 3.0, 6.0]


def test_parent_order_and_missing_parent():
    result = build({"nodes": {"b": {"order": 1}, "a": {"order": 2}, "c": {"parent": "zz", "order": 3}}})
    assert "placed at the root" in result.errors["c"]
    assert [n.name for n in result.animation.scene.children] == ["b", "a", "c"]


def channel_doc(prop, keys):
    return {"nodes": {"a": {"kind": "mesh", "recipe": {"type": "cuboid"}}},
            "tracks": {"t": {"target": "a", "property": prop, "keys": keys}}}


@pytest.mark.parametrize("interp", ["step", "linear", "bezier", "tcb"])
def test_track_interpolations_equal_the_same_channel_built_by_hand(interp):
    keys = [{"time": 0, "value": [0, 0, 0], "interpolation": interp, "tension": 0.3, "bias": -0.2},
            {"time": 1, "value": [2, 1, 0], "interpolation": interp,
             "out_handle": [0.2, [1, 0, 0]], "continuity": 0.5},
            {"time": 2.5, "value": [3, -1, 2], "interpolation": interp}]
    result = build(channel_doc("translation", keys))
    assert result.errors == {}
    hand = Channel([0, 1, 2.5], [[0, 0, 0], [2, 1, 0], [3, -1, 2]], interp,
                   out_handles=[None, (0.2, [1, 0, 0]), None], tension=[0.3, 0, 0],
                   continuity=[0, 0.5, 0], bias=[-0.2, 0, 0])
    node = kg.Node("a", mesh=kg.cuboid())
    anim = kg.Animation(kg.Node("scene", children=[node]))
    anim.bind(node, "translation", hand)
    for t in (0.0, 0.4, 1.3, 2.0, 3.0):
        np.testing.assert_allclose(result.animation.evaluate(t).world("scene/a"),
                                   anim.evaluate(t).world("scene/a"), atol=1e-12)


def test_rotation_and_material_tracks():
    q = [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]
    result = build({**channel_doc("rotation", [{"time": 0, "value": [1, 0, 0, 0]},
                                               {"time": 1, "value": q}]),
                    "tracks": {"r": {"target": "a", "property": "rotation",
                                     "keys": [{"time": 0, "value": [1, 0, 0, 0]},
                                              {"time": 1, "value": q}]},
                               "c": {"target": "a", "property": "material.color",
                                     "keys": [{"time": 0, "value": [1, 0, 0]},
                                              {"time": 1, "value": [0, 0, 1]}]}}})
    assert result.errors == {}
    frame = result.animation.evaluate(1.0)
    np.testing.assert_allclose(frame.world("scene/a")[:3, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(frame.items[0].material.color, [0, 0, 1])


def test_paths_increments_and_storyboard_segments_match_hand_built_motion():
    cp = [[0, 0, 0], [1, 2, 0], [3, 2, 0], [4, 0, 1]]
    doc = {"nodes": {"a": {"kind": "mesh", "recipe": {"type": "cuboid"}},
                     "b": {"kind": "mesh", "recipe": {"type": "cuboid"}}},
           "paths": {"p": {"target": "a", "control_points": cp, "start": 0.5, "end": 2.5}},
           "increments": {"i": {"target": "b", "sequences": [{"frames": 12, "rotation": [0, 0, 10]},
                                                            {"frames": 12, "scale": [1.01, 1, 1]}]}},
           "tracks": {"t": {"target": "b", "property": "translation",
                            "keys": [{"time": 0, "value": [0, 0, 0]}, {"time": 1, "value": [0, 0, 4]}]}},
           "storyboard": {"mode": "average", "segments": {
               "s1": {"from": 0, "to": 1, "duration": 1.0},
               "s2": {"from": 1, "to": 2, "duration": 2.0, "tracks": ["t"],
                      "subtiming": [0, 0.1, 0.6, 1]}}}}
    result = build(doc)
    assert result.errors == {}
    a, b = kg.Node("a", mesh=kg.cuboid()), kg.Node("b", mesh=kg.cuboid())
    anim = kg.Animation(kg.Node("scene", children=[a, b]))
    anim.bind(a, "path", FollowPath(BSpline(cp, degree=3)), start=0.5, end=2.5)
    anim.bind(b, "increments", Increments(rotation=(0, 0, np.radians(10)), frames=12).then(
        frames=12, scale=(1.01, 1, 1)))
    seg = result.timeline.segment("s2")
    assert (seg.start, seg.end) == (1.0, 3.0)
    anim.bind(b, "translation", Channel([0, 2], [[0, 0, 0], [0, 0, 4]]), start=1.0, end=3.0,
              time_map=seg.time_map)
    for t in (0.0, 0.7, 1.5, 2.2, 3.5):
        mine, hand = result.animation.evaluate(t), anim.evaluate(t)
        for path in ("scene/a", "scene/b"):
            np.testing.assert_allclose(mine.world(path), hand.world(path), atol=1e-12)


def test_a_segment_driving_a_missing_track_is_an_error():
    result = build({"storyboard": {"segments": {"s": {"from": 0, "to": 1, "duration": 1,
                                                      "tracks": ["ghost"]}}}})
    assert "'ghost' is not a track" in result.errors["s"]


def test_frames_timing_mode_divides_times_by_fps():
    doc = channel_doc("translation", [{"time": 0, "value": [0, 0, 0]}, {"time": 24, "value": [1, 0, 0]}])
    doc["meta"] = {"fps": 24, "timing": "frames"}
    result = build(doc)
    assert result.animation.duration == pytest.approx(1.0)


@pytest.mark.parametrize("track, field", [
    ({"target": "nope", "property": "translation", "keys": [{"time": 0, "value": [0, 0, 0]}]}, "target"),
    ({"target": "a", "property": "colour", "keys": []}, "property"),
    ({"target": "a", "property": "translation", "keys": [{"time": 1, "value": [0, 0, 0]},
                                                         {"time": 1, "value": [1, 0, 0]}]}, "keys[1].time"),
    ({"target": "a", "property": "rotation", "keys": [{"time": 0, "value": [0, 0, 0, 0]}]}, "keys[0].value"),
    ({"target": "a", "property": "translation",
      "keys": [{"time": 0, "value": [0, 0, 0], "interpolation": "cubic"}]}, "interpolation"),
])
def test_bad_tracks_name_the_field_and_the_rest_builds(track, field):
    doc = channel_doc("translation", [{"time": 0, "value": [0, 0, 0]}])
    doc["tracks"]["bad"] = track
    result = build(doc)
    assert set(result.errors) == {"bad"} and field in result.errors["bad"]
    assert len(result.animation.bindings) == 1


def test_newer_documents_are_refused_and_old_ones_migrated():
    result = build({"meta": {"schema_version": 99}, "nodes": {"a": {}}})
    assert "newer kinegraph" in result.errors["meta"]
    assert migrate({"nodes": {}})["meta"]["schema_version"] == 1
    steps = {0: lambda d: {**d, "meta": {"schema_version": 1}},
             1: lambda d: {**d, "meta": {"schema_version": 2}, "extra": True}}
    assert migrate({"meta": {"schema_version": 0}}, steps, target=2)["extra"] is True
    with pytest.raises(DocumentError, match="no migration"):
        migrate({"meta": {"schema_version": 0}}, {}, target=1)


def test_python_writer_round_trips_through_kgproj(tmp_path):
    doc = Document("t", fps=30)
    n = doc.node("box", {"type": "cuboid"}, translation=(1, 2, 3))
    g = doc.node("grp")
    doc.instance("copy", n, parent=g, translation=(0, 5, 0))
    t = doc.track(n, "scale", [key(0, [1, 1, 1]), key(1, [2, 2, 2], "bezier")])
    doc.segment(0, 1, 2.0, tracks=[t])
    path = doc.save(tmp_path / "t.kgproj")
    again = load(path)
    assert again == loads(dumps(doc.data)) and again["nodes"] == doc.to_json()["nodes"]
    result = build(again)
    assert result.errors == {} and result.animation.fps == 30


def test_the_yjs_form_round_trips():
    pycrdt = pytest.importorskip("pycrdt")
    from kinegraph.studio import ydoc
    from kinegraph.studio.templates import vase

    doc = vase().to_json()
    y = pycrdt.Doc()
    ydoc.write(y, doc)
    other = pycrdt.Doc()
    other.apply_update(y.get_update())
    again = ydoc.read(other)
    assert again == doc  # Yjs numbers are doubles, and 8.0 == 8
    assert build(again).errors == {}
    nodes = other.get("nodes", type=pycrdt.Map)
    assert isinstance(nodes["vase"], pycrdt.Map)  # items are maps: fields merge one by one


def test_project_namespace_for_the_command_line(tmp_path):
    from kinegraph.errors import FormatError
    from kinegraph.studio.document import project_namespace

    doc = Document("cli")
    doc.node("bad", {"type": "sphere", "radius": "big"})
    names = project_namespace(doc.save(tmp_path / "p.kgproj"))
    assert isinstance(names["animation"], kg.Animation) and "radius" in names["errors"][
        next(iter(doc.data["nodes"]))]
    (tmp_path / "broken.kgproj").write_text("{")
    with pytest.raises(FormatError, match="broken.kgproj.*not a JSON project"):
        project_namespace(tmp_path / "broken.kgproj")


def test_vase_example_builds_and_matches_the_script():
    from pathlib import Path

    root = Path(__file__).parent.parent / "examples"
    result = build(load(root / "vase.kgproj"))
    assert result.errors == {}
    import runpy

    script = runpy.run_path(str(root / "vase.py"))
    mine, theirs = result.animation.evaluate(1.5), script["animation"].evaluate(1.5)
    np.testing.assert_allclose(mine.world("scene/stage/vase"), theirs.world("stage/vase"),
                               atol=1e-6)


JSONISH = st.recursive(
    st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats(allow_nan=True)
    | st.text(max_size=6) | st.sampled_from(["a", "b", "mesh", "instance", "cuboid", "sphere",
                                             "translation", "rotation", "group"]),
    lambda children: st.lists(children, max_size=4)
    | st.dictionaries(st.sampled_from(["a", "b", "type", "kind", "recipe", "parent", "target",
                                       "keys", "time", "value", "instance_of", "property",
                                       "segments", "from", "to", "tracks", "radius", "nx"]),
                      children, max_size=5),
    max_leaves=25)


@settings(max_examples=150, deadline=None)
@given(st.dictionaries(st.sampled_from(["meta", "nodes", "tracks", "paths", "increments",
                                        "storyboard", "status", "x"]), JSONISH, max_size=6))
def test_hostile_documents_never_raise(doc):
    result = build(doc)
    assert isinstance(result.errors, dict)
    assert all(isinstance(m, str) and "\n" not in m for m in result.errors.values())
    json.dumps(result.errors)
    result.animation.evaluate(0.0)


def _paths(tree, prefix=()):
    yield prefix
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree[:6]):
            yield from _paths(v, prefix + (i,))


def _replace(tree, path, value):
    if not path:
        return value
    tree = json.loads(json.dumps(tree))
    node = tree
    for step in path[:-1]:
        node = node[step]
    node[path[-1]] = value
    return tree


def _sample_document():
    doc = Document("m")
    a = doc.node("a", {"type": "revolve", "profile": [[0, 0], [1, 0], [1, 1], [0, 1]]},
                 material={"color": [1, 0, 0]})
    g = doc.node("g", translation=(1, 0, 0))
    doc.instance("i", a, parent=g)
    t = doc.track(a, "rotation", [key(0, [1, 0, 0, 0], "tcb"), key(1, [0, 0, 0, 1], "bezier")])
    doc.path(g, [[0, 0, 0], [1, 1, 0], [2, 0, 0], [3, 1, 1]], orient=True)
    doc.increments(a, [{"frames": 4, "rotation": [0, 0, 5]}])
    doc.segment(0, 1, 1.0, tracks=[t], subtiming=[0, 0.2, 0.8, 1])
    doc.node("cam", kind="camera", camera={"fov": 30}, translation=(0, -5, 2))
    doc.node("sun", kind="light", light={"type": "spot"})
    return doc.to_json()


SAMPLE = _sample_document()
SAMPLE_PATHS = list(_paths(SAMPLE))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(SAMPLE_PATHS), JSONISH)
def test_a_valid_document_with_one_part_replaced_by_junk_never_raises(path, junk):
    result = build(_replace(SAMPLE, path, junk))
    assert all(isinstance(m, str) and "\n" not in m for m in result.errors.values())
    result.animation.evaluate(0.5)


def test_the_sample_document_itself_is_valid():
    assert build(SAMPLE).errors == {}


def _centre(frame, ends_with, contains=""):
    """Bounding-box centre (world) of the one draw item whose path matches."""
    (item,) = [i for i in frame.items if i.path.endswith(ends_with) and contains in i.path]
    v = item.mesh.vertices @ item.matrix[:3, :3].T + item.matrix[:3, 3]
    return (v.min(axis=0) + v.max(axis=0)) / 2


def test_luxo_template_moves_like_the_luxo_script():
    import runpy
    from pathlib import Path

    from kinegraph.studio.templates import luxo

    result = build(luxo().to_json())
    assert result.errors == {}
    script = runpy.run_path(str(Path(__file__).parent.parent / "examples" / "luxo.py"))
    theirs = script["animation"]
    assert result.animation.duration == pytest.approx(theirs.duration)
    # rod2 is an instance of rod1: one atom, two places
    assert result.nodes["rod2"].children == (result.nodes["rod1"],)
    for t in (0.9, 1.5, 2.1, 8.0, 16.0, 22.0):  # times of behaviour samples
        mine, ref = result.animation.evaluate(t), theirs.evaluate(t)
        np.testing.assert_allclose(_centre(mine, "bulb"), _centre(ref, "sphere", "head"), atol=1e-6)
        np.testing.assert_allclose(_centre(mine, "friend/ball"), _centre(ref, "ball/0_sphere"),
                                   atol=1e-6)


@pytest.mark.parametrize("name", ["vase", "luxo"])
def test_the_example_projects_are_up_to_date(name):
    from pathlib import Path

    from kinegraph.studio.templates import template

    path = Path(__file__).parent.parent / "examples" / f"{name}.kgproj"
    assert load(path) == loads(dumps(template(name))), "run python examples/make_kgproj.py"


def test_once_the_triangle_budget_is_spent_no_further_recipe_is_built(monkeypatch):
    """Thousands of distinct big recipes cost one refused build, not thousands."""
    from kinegraph.studio import schema
    from kinegraph.studio.builder import Builder

    monkeypatch.setattr(schema, "MAX_TRIANGLES", int(1.5 * len(kg.sphere(1, 12, 6).triangles)))
    sphere = {"type": "sphere", "segments": 12, "rings": 6}
    doc = {"nodes": {f"n{k}": {"kind": "mesh", "recipe": {**sphere, "radius": k + 1}}
                     for k in range(50)}}
    builder = Builder()
    result = builder.build(doc)
    assert builder.mesh_builds == 2 and len(result.errors) == 49


def test_a_segments_own_timing_places_it():
    from kinegraph.studio.document import Document

    doc = Document()
    doc.node("box", recipe={"type": "cuboid"})
    doc.segment(0, 1, 3.0, actor="a", id="first")
    doc.segment(1, 3, 2.0, actor="a", id="second", timing="latest")
    doc.segment(0, 2, 8.0, id="long")
    doc.segment(2, 3, 1.0, id="end")
    assert not build(doc.to_json()).errors
    from kinegraph.studio.builder import Builder

    timeline, errors = Builder().storyboard(doc.to_json())
    assert not errors
    second = timeline.segment("second")
    assert (second.start, second.end, second.timing) == (7.0, 9.0, "latest")   # T3 = 9, − 2 s
    doc.data["storyboard"]["segments"]["first"]["timing"] = "latest"            # [4, 7]
    doc.data["storyboard"]["segments"]["second"]["timing"] = "earliest"         # [3, 5]: overlaps
    assert "overlaps" in build(doc.to_json()).errors["storyboard"]
    doc.data["storyboard"]["segments"]["second"]["timing"] = "soon"
    assert "timing = 'soon'" in build(doc.to_json()).errors["second"]
