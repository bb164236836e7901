"""Open Inventor export, read by ivcat and ivinfo (Debian's inventor-clients)."""

from __future__ import annotations

import re

import export_scenes as S
import pytest

from kinegraph.errors import FormatError
from kinegraph.io.inventor import save_inventor, to_inventor


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("iv")
    files = {}
    for name, build in S.ALL.items():
        anim = build()
        files[name] = (anim, save_inventor(anim, folder / f"{name}.iv"), None)
        files[name + "_still"] = (anim, save_inventor(anim, folder / f"{name}_still.iv", time=0.5), 0.5)
    return files


def _ivinfo_count(path) -> int:
    r = S.run([S.tool("ivinfo"), S.copy_for(path, "ivinfo")])
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"number of nodes under root is (\d+)", r.stdout)
    assert m, r.stdout
    return int(m.group(1))


def test_ivcat_and_ivinfo_read_every_file(exported):
    ivcat = S.tool("ivcat")
    for name, (anim, path, time) in exported.items():
        r = S.run([ivcat, "-o", "/dev/null", S.copy_for(path, "ivcat")])
        assert r.returncode == 0 and "error" not in r.stderr.lower(), (name, r.stderr)
        _, expected = to_inventor(anim, time=time)
        assert _ivinfo_count(path) == expected, name


def test_node_count_of_a_known_scene(exported):
    # root Separator, Info, camera, Environment (ambient), 3 lights;
    # mover_scene: Separator + Transform; box: Separator + Transform + Material + ShapeHints
    # + Coordinate3 + Normal + NormalBinding + IndexedFaceSet
    assert _ivinfo_count(exported["mover_still"][1]) == 4 + 3 + 2 + 8
    # animated, the box's translation is an engine: engines are not nodes
    assert _ivinfo_count(exported["mover"][1]) == 17


def test_engines_drive_the_animation(exported):
    arm = exported["arm"][1].read_text()
    assert arm.startswith("#Inventor V2.1 ascii\n")
    assert arm.count("ElapsedTime") == 1 and "SelectOne" in arm and "MFRotation" in arm
    assert arm.count("DEF bolt Separator") == 1 and arm.count("USE bolt") == 1
    morph = exported["morph"][1].read_text()
    assert "Switch { whichChild 0 = USE KINEGRAPH_SAMPLE . oa" in morph \
        or "Switch { whichChild 0 = DEF KINEGRAPH_SAMPLE" in morph
    still = exported["arm_still"][1].read_text()
    assert "SelectOne" not in still and "ElapsedTime" not in still
    assert exported["arm"][1].with_name("arm.lift.motion").is_file()


def test_errors(tmp_path):
    anim = S.mover_animation()
    with pytest.raises(FormatError, match=r"must end in \.iv"):
        save_inventor(anim, tmp_path / "x.ivx")
    with pytest.raises(FormatError, match="does not exist"):
        save_inventor(anim, tmp_path / "nowhere" / "x.iv")


def test_quotes_in_the_animation_name_are_escaped(tmp_path):
    path = save_inventor(S.oddly_named_animation(), tmp_path / "odd.iv")
    assert 'animation my \\"arm\\" \\\\ x' in path.read_text()
    r = S.run([S.tool("ivcat"), "-o", "/dev/null", S.copy_for(path, "ivcat")])
    assert r.returncode == 0, r.stdout + r.stderr
