"""VRML97 export, read by tovrmlx3d and rendered by view3dscene; the .motion files."""

from __future__ import annotations

import os
import re

import export_scenes as S
import numpy as np
import pytest

from kinegraph.errors import FormatError
from kinegraph.io.vrml import load_motion_file, save_vrml, to_vrml

# view3dscene 4.2 logs this about its own start-up on every run, whatever the file:
# it says nothing about the scene read, so it is the one warning allowed.
STARTUP_WARNING = "Using ApplicationConfig('view3dscene.conf') before the Application.OnInitialize"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("vrml")
    files = {name: (build(), None) for name, build in S.ALL.items()}
    files = {name: (anim, save_vrml(anim, folder / f"{name}.wrl")) for name, (anim, _) in files.items()}
    still = S.arm_animation()
    files["still"] = (still, save_vrml(still, folder / "still.wrl", time=1.0))
    return files


def test_tovrmlx3d_reads_every_file_with_empty_stderr(exported):
    exe = S.tool("tovrmlx3d")
    for name, (_, path) in exported.items():
        r = S.run([exe, S.copy_for(path, "tovrmlx3d"), "--encoding=classic"])
        assert r.returncode == 0 and r.stderr == "", (name, r.stderr)
        assert "Transform" in r.stdout


def _screenshot(path, time, folder, tag):
    """view3dscene under xvfb-run: a screenshot at ``time`` s; returns (image, log)."""
    from PIL import Image

    S.tool("xvfb-run")
    exe = S.tool("view3dscene")
    config = folder / f"config_{tag}"
    config.mkdir()
    png = folder / f"{tag}.png"
    env = {**os.environ, "XDG_CONFIG_HOME": str(config)}
    r = S.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", exe, S.copy_for(path, tag),
               "--screenshot", f"{time:g}", png, "--geometry", "320x240"], env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    log = (config / "view3dscene" / "view3dscene.log").read_text()
    return np.asarray(Image.open(png).convert("RGB")).astype(float), log


def _warnings(log: str) -> list[str]:
    return [line for line in log.splitlines() if re.search(r"warning|error", line, re.I)
            and STARTUP_WARNING not in line]


def test_view3dscene_sees_the_box_move(exported, tmp_path):
    _, path = exported["mover"]
    centroids = []
    for k, t in enumerate((0.2, 1.8)):
        image, log = _screenshot(path, t, tmp_path, f"shot{k}")
        assert _warnings(log) == [], log
        assert "Loaded" in log
        red = (image[..., 0] > 100) & (image[..., 1] < 80) & (image[..., 2] < 80)
        assert red.sum() > 100, "the red box is not in the picture"
        centroids.append(np.argwhere(red).mean(axis=0))   # (row, column)
    # the box crosses from left to right: its centroid moves right by a good part of the view
    assert centroids[1][1] - centroids[0][1] > 60
    assert abs(centroids[1][0] - centroids[0][0]) < 10


def test_view3dscene_log_has_no_warnings_for_every_example(exported, tmp_path):
    for name in ("arm", "model", "morph", "misc"):
        image, log = _screenshot(exported[name][1], 0.5, tmp_path, name)
        assert _warnings(log) == [], (name, log)
        assert image.std() > 5, f"{name}: the screenshot is blank"


def test_animation_nodes_and_routes(exported):
    arm = exported["arm"][1].read_text()
    assert arm.startswith("#VRML V2.0 utf8\n")
    assert arm.count("DEF bolt Transform") == 1 and arm.count("USE bolt") == 1
    assert "DEF CLOCK TimeSensor { cycleInterval 2 loop TRUE }" in arm
    for kind in ("PositionInterpolator", "OrientationInterpolator"):
        assert kind in arm
    assert "ROUTE upper_rotation.value_changed TO upper.set_rotation" in arm
    # the base's step channel: each key time twice, so the value jumps
    base = re.search(r"DEF base_translation PositionInterpolator \{\n key \[ ([^\]]*)\]", arm).group(1)
    assert [float(x) for x in base.split()] == [0.0, 0.5, 0.5, 1.0, 1.0]
    for light in ("DirectionalLight", "PointLight", "SpotLight", "Viewpoint"):
        assert light in arm
    morph = exported["morph"][1].read_text()
    assert "CoordinateInterpolator" in morph and "set_point" in morph
    model = exported["model"][1].read_text()
    assert "DEF planar_a1 ScalarInterpolator" in model and "DEF planar_a2 ScalarInterpolator" in model
    still = exported["still"][1].read_text()
    assert "TimeSensor" not in still and "ROUTE" not in still


def test_motion_files_per_segment(exported):
    anim, path = exported["arm"]
    lift = path.with_name("arm.lift.motion")
    swing = path.with_name("arm.swing.motion")
    assert lift.is_file() and swing.is_file()
    header, columns, table = load_motion_file(swing)
    assert header["segment"] == ["swing", "1", "2"]
    assert columns == ["fore.rotation.w", "fore.rotation.x", "fore.rotation.y", "fore.rotation.z"]
    assert table[0, 0] == pytest.approx(1.0) and table[-1, 0] == pytest.approx(2.0)
    assert np.allclose(table[:, 1:], anim.sample("fore", "rotation", table[:, 0]), atol=1e-8)
    model, mpath = exported["model"]
    _, mcols, mtable = load_motion_file(mpath.with_name("model.move.motion"))
    assert mcols == ["planar.a1", "planar.a2"]
    from kinegraph.motion import Bezier

    u = mtable[:, 0] / 1.5
    assert np.allclose(mtable[:, 1], Bezier([[0.0], [0.5], [1.2]])(u)[:, 0], atol=1e-8)
    assert np.allclose(mtable[:, 2], Bezier([[0.0], [-1.0], [0.4], [0.9]])(u)[:, 0], atol=1e-8)
    # no segments: one file for the whole film
    assert exported["mover"][1].with_name("mover.film.motion").is_file()


def test_errors(tmp_path):
    anim = S.mover_animation()
    with pytest.raises(FormatError, match=r"must end in \.wrl"):
        save_vrml(anim, tmp_path / "x.vrml")
    with pytest.raises(FormatError, match="does not exist"):
        save_vrml(anim, tmp_path / "no" / "x.wrl")
    (tmp_path / "bad.motion").write_text("# nothing\n")
    with pytest.raises(FormatError, match="no column header"):
        load_motion_file(tmp_path / "bad.motion")
    assert to_vrml(anim, time=0.0).count("Shape {") == 1


def test_channel_keys_past_the_end_of_the_film_are_not_squeezed_onto_it():
    """A channel whose last key lies after the film's end: its own keys, clipped to the
    clock's fraction 1, would put the value of t = 4 s at t = 3 s; it is sampled."""
    from kinegraph.animation import Animation
    from kinegraph.geometry import cuboid
    from kinegraph.motion import Channel
    from kinegraph.scene import Node

    c = Node("c", mesh=cuboid(0.2, name="c_box"))
    anim = Animation(Node("r", children=[c]), duration=3.0, fps=4)
    anim.bind(c, "translation", Channel([0, 2, 4], [[0, 0, 0], [2, 0, 0], [4, 0, 0]]))
    text = to_vrml(anim)
    block = text[text.index("PositionInterpolator"):]
    keys = [float(k) for k in re.search(r"key \[([^\]]*)\]", block).group(1).split()]
    values = re.search(r"keyValue \[([^\]]*)\]", block).group(1).replace(",", " ").split()
    values = np.asarray(values, dtype=float).reshape(-1, 3)
    assert keys[-1] == 1.0 and keys.count(1.0) == 1
    assert np.allclose(values[-1], anim.evaluate(3.0).world("c")[:3, 3])


def test_quotes_in_names_and_nodes_named_like_the_writers_own_defs(tmp_path):
    """Names with quotes and backslashes are escaped in string fields; scene nodes
    called CLOCK or CAMERA do not redefine the TimeSensor or the Viewpoint."""
    path = save_vrml(S.oddly_named_animation(), tmp_path / "odd.wrl")
    text = path.read_text()
    assert 'title "my \\"arm\\" \\\\ x"' in text and 'description "cam \\"1\\""' in text
    defs = re.findall(r"DEF (\S+)", text)
    assert len(defs) == len(set(defs)), defs
    r = S.run([S.tool("tovrmlx3d"), S.copy_for(path, "tovrmlx3d"), "--encoding=classic"])
    assert r.returncode == 0 and r.stderr == "", r.stderr
