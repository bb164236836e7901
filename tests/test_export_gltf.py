"""glTF 2.0 export and import, checked by the Khronos validator and assimp."""

from __future__ import annotations

import contextlib
import json
import re

import export_scenes as S
import numpy as np
import pytest

from kinegraph.errors import FormatError
from kinegraph.io.gltf import load_gltf, read_gltf, save_gltf
from kinegraph.io.sampling import sample_times
from kinegraph.scene import flatten

VALIDATOR = S.ROOT / "tools" / "node" / "validate.mjs"


def validate(path) -> dict:
    node = S.tool("node")
    assert (S.ROOT / "tools" / "node" / "node_modules" / "gltf-validator").is_dir(), \
        "the glTF validator is not installed: run `npm ci --prefix tools/node` (or npm install)"
    r = S.run([node, VALIDATOR, path])
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """Every example written as .glb and .gltf, plus a still."""
    folder = tmp_path_factory.mktemp("gltf")
    files = {}
    for name, build in S.ALL.items():
        anim = build()
        files[name, ".glb"] = (anim, save_gltf(anim, folder / f"{name}.glb"))
        files[name, ".gltf"] = (anim, save_gltf(anim, folder / f"{name}.gltf"))
    anim = S.arm_animation()
    files["still", ".glb"] = (anim, save_gltf(anim, folder / "still.glb", time=1.5))
    return files


def test_validator_reports_no_errors_and_no_warnings(exported):
    for (name, ext), (_, path) in exported.items():
        report = validate(path)
        issues = report["issues"]
        messages = [f"{m['code']}: {m['message']} at {m.get('pointer')}" for m in issues["messages"]]
        assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, (name, ext, messages)
        assert report["info"]["version"] == "2.0"
    assert validate(exported["morph", ".glb"][1])["info"]["hasMorphTargets"] is True
    assert validate(exported["arm", ".glb"][1])["info"]["animationCount"] == 3   # film, lift, swing
    assert "animationCount" not in validate(exported["still", ".glb"][1])["info"] or \
        validate(exported["still", ".glb"][1])["info"]["animationCount"] == 0


def _assimp_counts(path):
    r = S.run([S.tool("assimp"), "info", S.copy_for(path, "assimp")])
    assert r.returncode == 0, r.stdout + r.stderr
    counts = {}
    for key in ("Nodes", "Meshes", "Animations", "Cameras", "Lights"):
        m = re.search(rf"^{key}:\s+(\d+)", r.stdout, re.M)
        assert m, f"assimp info printed no {key} count:\n{r.stdout}"
        counts[key] = int(m.group(1))
    return counts


def test_assimp_loads_each_file_with_expected_counts(exported):
    # nodes: the Z-up root + one per instance (+ flipbook pages) + camera + 3 punctual lights
    arm_instances = len(flatten(S.arm_animation().scene))          # 8: bolt is there twice
    assert arm_instances == 8
    expected = {
        "arm": {"Nodes": 1 + 8 + 1 + 3, "Meshes": 6, "Animations": 3, "Cameras": 1, "Lights": 3},
        "model": {"Nodes": 1 + 3 + 1 + 3, "Meshes": 2, "Animations": 2, "Cameras": 1, "Lights": 3},
        # the ball has three tessellations over 1 s (8, 6, 4 segments): three flipbook pages
        "morph": {"Nodes": 1 + 3 + 3 + 1 + 3, "Meshes": 1 + 3, "Animations": 1, "Cameras": 1, "Lights": 3},
        "mover": {"Nodes": 1 + 2 + 1 + 3, "Meshes": 1, "Animations": 1, "Cameras": 1, "Lights": 3},
        "still": {"Nodes": 1 + 8 + 1 + 3, "Meshes": 6, "Animations": 0, "Cameras": 1, "Lights": 3},
        # misc: root, row + b0..b2 (the Model grows from 1 to 3 boxes), spin, walker, blink,
        # stretched; b1, b2 and blink come and go: one flipbook page each; default lights
        # are ambient (not a glTF light) + 2 directional. Equal boxes share one mesh.
        "misc": {"Nodes": 1 + 9 + 3 + 1 + 2, "Meshes": 4, "Animations": 1, "Cameras": 1, "Lights": 2},
    }
    for (name, ext), (_, path) in exported.items():
        assert _assimp_counts(path) == expected[name], (name, ext)


@pytest.mark.parametrize("name", list(S.ALL))
def test_round_trip_world_transforms_within_1e6(exported, name):
    original, path = exported[name, ".glb"]
    back = load_gltf(path)
    assert back.duration == pytest.approx(original.duration, abs=1e-6)
    times = sample_times(original)
    for t in times:
        fa, fb = original.evaluate(t), back.evaluate(t)
        for p in fa.instance_paths:
            assert np.abs(fa.world(p) - fb.world(p)).max() < 1e-6, (name, p, t)


def test_round_trip_of_gltf_json_and_time_varying_geometry(exported):
    original, path = exported["morph", ".gltf"]
    assert path.with_suffix(".bin").is_file()
    doc, _ = read_gltf(path)
    wave = next(m for m in doc["meshes"] if m["name"] == "wave")
    # the sheet changes shape at every one of the 9 samples: 8 targets over the first shape
    assert len(wave["primitives"][0]["targets"]) == len(sample_times(original)) - 1 == 8
    back = load_gltf(path)

    def world_vertices(frame):
        out = []
        for m, mesh in zip(frame.matrices, frame.meshes):
            if abs(np.linalg.det(m[:3, :3])) > 1e-12:     # hidden flipbook pages have scale 0
                out.append(mesh.vertices @ m[:3, :3].T + m[:3, 3])
        return np.unique(np.concatenate(out).round(5), axis=0)

    for t in sample_times(original):
        a, b = world_vertices(original.evaluate(t)), world_vertices(back.evaluate(t))
        assert a.shape == b.shape, t
        assert np.abs(a - b).max() < 1e-5, t


def test_segment_clips_start_at_zero_and_hold_their_nodes(exported):
    doc, _ = read_gltf(exported["arm", ".glb"][1])
    anims = {a["name"]: a for a in doc["animations"]}
    assert list(anims) == ["film", "lift", "swing"]
    names = {a: {doc["nodes"][c["target"]["node"]]["name"] for c in anims[a]["channels"]} for a in anims}
    assert names["lift"] == {"upper"} and names["swing"] == {"fore"}
    swing = load_gltf(exported["arm", ".glb"][1], animation="swing")
    assert swing.duration == pytest.approx(1.0)
    q = swing.evaluate(1.0).world("fore")
    # at the end of the swing the forearm has turned 1.2 rad about z relative to the upper arm
    film = load_gltf(exported["arm", ".glb"][1])
    up = film.evaluate(2.0).world("upper")
    rel = np.linalg.inv(swing.evaluate(1.0).world("upper")) @ q
    rel_film = np.linalg.inv(up) @ film.evaluate(2.0).world("fore")
    assert np.allclose(rel[:3, :3], rel_film[:3, :3], atol=1e-6)
    with pytest.raises(FormatError, match="no animation 'jump'"):
        load_gltf(exported["arm", ".glb"][1], animation="jump")


def test_channels_keep_their_own_keys_and_interpolation(exported):
    doc, blobs = read_gltf(exported["arm", ".glb"][1])
    film = next(a for a in doc["animations"] if a["name"] == "film")
    by_target = {(doc["nodes"][c["target"]["node"]]["name"], c["target"]["path"]): film["samplers"][c["sampler"]]
                 for c in film["channels"]}
    from kinegraph.io.gltf import _accessor

    base = by_target["base", "translation"]
    assert base["interpolation"] == "STEP"
    assert np.allclose(_accessor(doc, blobs, base["input"]).ravel(), [0.0, 1.0, 2.0])
    upper = by_target["upper", "rotation"]
    assert upper["interpolation"] == "LINEAR"
    assert np.allclose(_accessor(doc, blobs, upper["input"]).ravel(), [0.0, 1.0])
    marker = by_target["marker", "translation"]           # a TCB channel: cubic Hermite keys
    assert marker["interpolation"] == "CUBICSPLINE"
    assert _accessor(doc, blobs, marker["output"]).shape == (4 * 3, 3)
    assert by_target["fore", "rotation"]["interpolation"] == "LINEAR"
    assert np.allclose(_accessor(doc, blobs, by_target["fore", "rotation"]["input"]).ravel(), [1.0, 2.0])
    # the Model's DOFs animate its links' rotations directly, sampled
    mdoc, mblobs = read_gltf(exported["model", ".glb"][1])
    mfilm = next(a for a in mdoc["animations"] if a["name"] == "film")
    targets = {(mdoc["nodes"][c["target"]["node"]]["name"], c["target"]["path"]) for c in mfilm["channels"]}
    assert targets == {("link1", "rotation"), ("link2", "rotation")}


def test_z_up_root_and_materials(exported):
    doc, blobs = read_gltf(exported["arm", ".glb"][1])
    root = doc["nodes"][doc["scenes"][0]["nodes"][0]]
    x, y, z, w = root["rotation"]
    # −90° about X: (0, 0, 1) in kinegraph is (0, 1, 0) in glTF
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    assert np.allclose(r @ [0, 0, 1], [0, 1, 0], atol=1e-7)
    mats = {m["name"]: m for m in doc["materials"]}
    green = mats["green"]["pbrMetallicRoughness"]
    assert green["metallicFactor"] == 0.0
    assert green["roughnessFactor"] == pytest.approx((2 / 82) ** 0.25)
    assert mats["glass"]["alphaMode"] == "BLEND"
    assert mats["glass"]["pbrMetallicRoughness"]["baseColorFactor"][3] == pytest.approx(0.5)
    # flat shading: the bolt's triangles have their own corners, normals = face normals
    bolt = next(m for m in doc["meshes"] if m["name"] == "bolt_mesh")["primitives"][0]
    assert "indices" not in bolt
    from kinegraph.io.gltf import _accessor

    pos = _accessor(doc, blobs, bolt["attributes"]["POSITION"]).reshape(-1, 3, 3)
    nrm = _accessor(doc, blobs, bolt["attributes"]["NORMAL"]).reshape(-1, 3, 3)
    face = np.cross(pos[:, 1] - pos[:, 0], pos[:, 2] - pos[:, 0])
    good = np.linalg.norm(face, axis=1) > 1e-9
    face = face[good] / np.linalg.norm(face[good], axis=1, keepdims=True)
    assert np.allclose(nrm[good][:, 0], face, atol=1e-5) and np.allclose(nrm[:, 0], nrm[:, 2])
    lights = doc["extensions"]["KHR_lights_punctual"]["lights"]
    assert sorted(light["type"] for light in lights) == ["directional", "point", "spot"]
    assert doc["scenes"][0]["extras"]["kinegraph"]["ambient"][0]["intensity"] == pytest.approx(0.3)


def test_shared_node_is_instanced_not_copied(exported):
    doc, _ = read_gltf(exported["arm", ".glb"][1])
    bolts = [n for n in doc["nodes"] if n["name"] == "bolt"]
    assert len(bolts) == 2 and bolts[0]["mesh"] == bolts[1]["mesh"]
    assert sum(m["name"] == "bolt_mesh" for m in doc["meshes"]) == 1


def test_import_of_a_foreign_y_up_file(tmp_path):
    """A hand-written Y-up glTF: a triangle 1 m up (+Y) comes back 1 m up (+Z)."""
    import base64

    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 0, -1]], dtype=np.float32)
    blob = pos.tobytes()
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
           "nodes": [{"name": "tri", "mesh": 0, "translation": [0, 1, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "buffers": [{"byteLength": len(blob),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
           "bufferViews": [{"buffer": 0, "byteLength": len(blob)}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "min": [0, 0, -1], "max": [1, 0, 0]}]}
    path = tmp_path / "foreign.gltf"
    path.write_text(json.dumps(doc))
    anim = load_gltf(path)
    frame = anim.evaluate(0.0)
    assert np.allclose(frame.position("tri"), [0, 0, 1], atol=1e-12)
    world = frame.meshes[0].vertices @ frame.matrices[0][:3, :3].T + frame.matrices[0][:3, 3]
    # glTF −Z (towards the viewer's back) is kinegraph +Y
    assert np.allclose(world, [[0, 0, 1], [1, 0, 1], [0, 1, 1]], atol=1e-6)


def test_bad_paths_are_clear_errors(tmp_path):
    anim = S.mover_animation()
    with pytest.raises(FormatError, match=r"\.glb or \.gltf"):
        save_gltf(anim, tmp_path / "x.gltz")
    with pytest.raises(FormatError, match="does not exist"):
        save_gltf(anim, tmp_path / "missing" / "x.glb")
    (tmp_path / "junk.glb").write_bytes(b"not a gltf at all")
    with pytest.raises(FormatError, match="neither a .glb nor glTF JSON"):
        load_gltf(tmp_path / "junk.glb")
    with pytest.raises(FormatError, match="cannot read"):
        load_gltf(tmp_path / "nothing.glb")


def test_cubic_sources_become_exact_cubicspline_keys(tmp_path):
    """Bézier and TCB channels and a Catmull–Rom curve are written as CUBICSPLINE keys,
    which reproduce the motion between keys too (not only at sample times)."""
    from kinegraph.animation import Animation
    from kinegraph.geometry import cuboid
    from kinegraph.motion import CatmullRom, Channel
    from kinegraph.scene import Node

    pts = [[0, 0, 0], [1, 2, 0], [2, 0, 1], [3, 1, 0]]
    nodes = [Node(n, mesh=cuboid(0.2, name=f"{n}_box")) for n in "abcd"]
    anim = Animation(Node("r", children=nodes), duration=3.0, fps=4)
    anim.bind(nodes[0], "translation", Channel([0, 1, 2, 3], pts, interpolation="bezier"))
    anim.bind(nodes[1], "translation", CatmullRom(pts), start=0.5, end=2.5)
    anim.bind(nodes[2], "translation", Channel([0, 0.5, 2, 3], pts, interpolation="tcb", tension=0.3, bias=0.2))
    anim.bind(nodes[3], "scale", Channel([0, 1, 3], [1, 2, 0.5], interpolation="tcb"))
    path = save_gltf(anim, tmp_path / "cubic.glb")
    issues = validate(path)["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]
    doc, _ = read_gltf(path)
    assert [s["interpolation"] for s in doc["animations"][0]["samplers"]] == ["CUBICSPLINE"] * 4
    back = load_gltf(path)
    for t in np.linspace(0.0, 3.0, 61):          # 4 samples per second would miss these
        fa, fb = anim.evaluate(t), back.evaluate(t)
        for n in "abcd":
            assert np.abs(fa.world(n) - fb.world(n)).max() < 1e-6, (n, t)


def test_channel_cut_short_by_its_binding_end_is_not_written_past_it(tmp_path):
    """A channel bound with an ``end`` before its last key holds there in kinegraph;
    its own keys would play on in the file, so it is sampled instead."""
    from kinegraph.animation import Animation
    from kinegraph.geometry import cuboid
    from kinegraph.motion import Channel
    from kinegraph.scene import Node

    a = Node("a", mesh=cuboid(0.2, name="a_box"))
    anim = Animation(Node("r", children=[a]), duration=3.0, fps=4)
    anim.bind(a, "translation", Channel([0, 1, 2, 3], [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]),
              start=0.0, end=1.5)
    back = load_gltf(save_gltf(anim, tmp_path / "cut.glb"))
    for t in (1.0, 1.5, 2.0, 3.0):
        assert np.abs(anim.evaluate(t).world("a") - back.evaluate(t).world("a")).max() < 1e-6, t


def test_damaged_files_are_format_errors_naming_the_file(tmp_path):
    """A truncated .glb, JSON that is not an object, a dangling accessor index: each a
    FormatError naming the file, not a traceback from deep inside the reader."""
    good = save_gltf(S.arm_animation(), tmp_path / "arm.glb").read_bytes()
    cases = {"cut_json.glb": good[:200], "cut_bin.glb": good[:-len(good) // 3],
             "list.gltf": b"[1, 2]",
             "dangling.gltf": json.dumps({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
                                          "nodes": [{"mesh": 0}], "meshes": [
                                              {"primitives": [{"attributes": {"POSITION": 3}}]}]
                                          }).encode()}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(FormatError, match=re.escape(name)):
            load_gltf(tmp_path / name)


def test_materials_and_lights_are_written_in_gltf_terms(tmp_path):
    """Linear base colours with the diffuse weight folded in, doubleSided exactly on
    open surfaces, photometric lights, the ambient light for players in the scene
    extras — and kinegraph's own values back on import."""
    from kinegraph.animation import Animation
    from kinegraph.geometry import cuboid
    from kinegraph.geometry.mesh import Mesh
    from kinegraph.io.gltf.look import srgb_to_linear
    from kinegraph.scene import AmbientLight, DirectionalLight, Material, Node, PerspectiveCamera, PointLight

    sheet = Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]], name="sheet")
    paint = Material(color=(0.8, 0.4, 0.2), diffuse=0.6, name="paint")
    root = Node("r", children=[Node("box", mesh=cuboid(0.5, name="box_mesh"), material=paint),
                               Node("sheet", mesh=sheet, material=paint)])
    lights = [AmbientLight(intensity=0.3), DirectionalLight(direction=(-0.3, -0.4, -0.85), intensity=0.9, name="sun"),
              PointLight(position=(2, -3, 4), intensity=2.0, attenuation=(1.0, 0.1, 0.0), name="bulb")]
    cam = PerspectiveCamera(position=(3, -4, 2), target=(0.5, 0.5, 0))
    anim = Animation(root, duration=1.0, camera=cam, lights=lights)
    path = save_gltf(anim, tmp_path / "look.glb")
    issues = validate(path)["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]
    doc, _ = read_gltf(path)
    by_mesh = {m["name"]: doc["materials"][m["primitives"][0]["material"]] for m in doc["meshes"]}
    assert by_mesh["sheet"]["doubleSided"] is True               # open: its back is seen
    assert "doubleSided" not in by_mesh["box_mesh"]               # closed: its inside is not
    base = by_mesh["sheet"]["pbrMetallicRoughness"]["baseColorFactor"]
    assert np.allclose(base[:3], srgb_to_linear(np.array([0.8, 0.4, 0.2]) * 0.6 / 0.75))
    specs = {s["name"]: s for s in doc["extensions"]["KHR_lights_punctual"]["lights"]}
    # photometric: lux and candela, several times kinegraph's unit-free levels
    assert specs["sun"]["intensity"] > 1.0 and specs["bulb"]["intensity"] > 2.0
    extras = doc["scenes"][0]["extras"]["kinegraph"]
    assert extras["ambient_light"][0]["intensity"] > 0
    assert extras["ambient"] == [{"color": [1.0, 1.0, 1.0], "intensity": 0.3}]
    back = load_gltf(path)
    got = {type(light).__name__: light for light in back.lights}
    assert got["DirectionalLight"].intensity == pytest.approx(0.9)
    assert got["PointLight"].intensity == pytest.approx(2.0)
    assert got["PointLight"].attenuation == pytest.approx((1.0, 0.1, 0.0))
    assert got["AmbientLight"].intensity == pytest.approx(0.3)
    assert back.evaluate(0.0).materials[0].diffuse == pytest.approx(0.6)


def test_fitted_light_levels_bring_a_viewer_near_kinegraph():
    """A viewer's linear-space Lambert shading with the fitted levels, encoded to
    sRGB, lies within a few levels of kinegraph's display-space shading on the
    surfaces fitted for — much nearer than converting each term on its own."""
    from kinegraph.io.gltf.look import fit_light_levels, linear_to_srgb, srgb_to_linear

    rng = np.random.default_rng(5)
    towards = np.array([[0.3, 0.4, 0.87], [-0.8, -0.45, 0.35]])
    towards /= np.linalg.norm(towards, axis=1, keepdims=True)
    levels = np.array([0.85, 0.3])
    normals = rng.normal(size=(800, 3)) + [0, 0, 1.5]              # mostly facing up, to the key
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    colors = rng.uniform(0.1, 1.0, size=(800, 3))
    ka, kd = np.full(800, 0.25), np.full(800, 0.75)
    g0, g = fit_light_levels(0.35, towards, levels, (normals, colors, ka, kd))
    cos = np.clip(normals @ towards.T, 0, None)
    kinegraph = colors * (0.25 * 0.35 + 0.75 * cos @ levels)[:, None]

    def viewer(a, k):
        return linear_to_srgb(srgb_to_linear(colors) * (a + cos @ np.asarray(k))[:, None])

    fitted = np.abs(viewer(g0, g) - kinegraph).mean() * 255
    termwise = np.abs(viewer(srgb_to_linear(0.25 * 0.35), srgb_to_linear(0.75 * levels)) - kinegraph).mean() * 255
    assert fitted < 6.0 and fitted < termwise / 2, (fitted, termwise)
    assert np.allclose(srgb_to_linear(linear_to_srgb(np.linspace(0, 1, 11))), np.linspace(0, 1, 11))


def _foreign_triangle() -> dict:
    import base64

    blob = np.array([[0, 0, 0], [1, 0, 0], [0, 0, -1]], dtype=np.float32).tobytes()
    return {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
            "nodes": [{"name": "tri", "mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "buffers": [{"byteLength": len(blob),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
            "bufferViews": [{"buffer": 0, "byteLength": len(blob)}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]}


@pytest.mark.parametrize("damage, message", [
    (lambda d: d["accessors"][0].update(bufferView=9), "accessor 0: bufferView 9 does not exist (1 buffer views)"),
    (lambda d: d["accessors"][0].update(count=4),
     "accessor 0: 4 × VEC3 of float32 need 48 bytes; buffer view 0 has 36"),
    (lambda d: d["nodes"][0].update(mesh=2), "node 0: mesh 2 does not exist (1 meshes)"),
    (lambda d: d["nodes"][0].update(translation=[0, "up", 0]), "node 0: translation is [0, 'up', 0]; expected 3"),
    (lambda d: d["meshes"][0]["primitives"][0].update(indices=0), "expected SCALAR unsigned integers"),
    (lambda d: d["nodes"][0].update(children=[0]), "node 0 is reached twice"),
    (lambda d: d.update(accessors={"0": 1}), "accessors is a dict; expected a list"),
])
def test_damaged_items_are_named(tmp_path, damage, message):
    doc = _foreign_triangle()
    damage(doc)
    path = tmp_path / "damaged.gltf"
    path.write_text(json.dumps(doc))
    with pytest.raises(FormatError, match=re.escape("'" + str(path) + "'")) as err:
        load_gltf(path)
    assert message in str(err.value)


def test_a_bug_in_the_reader_is_not_reported_as_a_damaged_file(tmp_path, monkeypatch):
    """Only the file's faults become FormatErrors: a TypeError from kinegraph's own
    code comes out as it is, not as "the file is damaged"."""
    from kinegraph.io.gltf import read

    path = tmp_path / "fine.gltf"
    path.write_text(json.dumps(_foreign_triangle()))
    load_gltf(path)

    def broken(*args, **kwargs):
        raise TypeError("a bug in the mesh builder")

    monkeypatch.setattr(read, "primitive_mesh", broken)
    with pytest.raises(TypeError, match="a bug in the mesh builder"):
        load_gltf(path)


def test_randomly_damaged_documents_are_read_or_refused_as_format_errors(tmp_path):
    """Fields of a real export deleted or replaced by values of the wrong kind: each
    document is read, or refused with a FormatError — never another exception."""
    import copy
    import random

    source = json.loads(save_gltf(S.arm_animation(), tmp_path / "arm.gltf").read_text())

    def places(value, at=()):
        if at:
            yield at
        items = value.items() if isinstance(value, dict) else enumerate(value[:2]) if isinstance(value, list) else ()
        for key, child in items:
            yield from places(child, at + (key,))

    every = list(places(source))
    rng = random.Random(11)
    junk = [None, "x", 99, -1, 1.5, True, {"a": 1}, [1, 2]]
    for _ in range(150):
        doc = copy.deepcopy(source)
        at = rng.choice(every)
        parent = doc
        for key in at[:-1]:
            parent = parent[key]
        if rng.random() < 0.3:
            parent.pop(at[-1])
        else:
            parent[at[-1]] = rng.choice(junk)
        path = tmp_path / "t.gltf"
        path.write_text(json.dumps(doc))
        with contextlib.suppress(FormatError):
            load_gltf(path)


def test_colour_factors_outside_the_unit_range_are_clamped_when_read(tmp_path):
    """glTF keeps colour factors in [0, 1]; a file that breaks the rule is read with
    them clamped, as viewers do, not refused."""
    path = save_gltf(S.arm_animation(), tmp_path / "arm.gltf")
    doc = json.loads(path.read_text())
    for material in doc["materials"]:
        material.pop("extras", None)                   # read the PBR terms, not kinegraph's own
        material["emissiveFactor"] = [4.0, -1.0, 0.5]
    path.write_text(json.dumps(doc))
    frame = load_gltf(path).evaluate(0.0)
    emissive = np.array([m.emissive for m in frame.materials])
    assert np.all((emissive >= 0) & (emissive <= 1)) and np.allclose(emissive[:, :2], [1.0, 0.0])


@pytest.mark.parametrize("number", ["1" + "0" * 400, "1" + "0" * 5000])
def test_numbers_too_big_for_a_double_are_a_damaged_file(tmp_path, number):
    path = save_gltf(S.arm_animation(), tmp_path / "arm.gltf")
    text = path.read_text()
    doc = json.loads(text)
    doc["materials"][0].pop("extras", None)   # read the PBR terms, not kinegraph's own
    doc["materials"][0].setdefault("pbrMetallicRoughness", {})["roughnessFactor"] = 0.123456
    text = json.dumps(doc).replace("0.123456", number)
    path.write_text(text)
    with pytest.raises(FormatError):
        load_gltf(path)
