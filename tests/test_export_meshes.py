"""Mesh files of a frame (OBJ+MTL, STL, PLY), mesh import, and `kinegraph export`."""

from __future__ import annotations

import sys
from pathlib import Path

import export_scenes as S
import numpy as np
import pytest
import trimesh

from kinegraph.cli.main import main
from kinegraph.errors import FormatError
from kinegraph.io.gltf import read_gltf, save_gltf
from kinegraph.io.meshfiles import frame_mesh, gltf_meshes, import_mesh, save_frame


def world_bounds(frame) -> np.ndarray:
    """Tight (2, 3) bounds of every drawn vertex (Frame.bounds is a looser box)."""
    pts = np.concatenate([mesh.vertices @ m[:3, :3].T + m[:3, 3]
                          for m, mesh in zip(frame.matrices, frame.meshes)])
    return np.stack([pts.min(axis=0), pts.max(axis=0)])


@pytest.fixture(scope="module")
def arm():
    return S.arm_animation()


@pytest.mark.parametrize("ext,ascii", [(".obj", False), (".stl", False), (".stl", True), (".ply", False),
                                       (".ply", True)])
def test_frame_files_read_by_trimesh(arm, tmp_path, ext, ascii):
    frame = arm.evaluate(1.0)
    path = save_frame(arm, tmp_path / f"arm{ext}", time=1.0, ascii=ascii)
    if ext == ".stl":
        head = path.read_bytes()[:5]
        assert (head == b"solid") == ascii
    loaded = trimesh.load(path, force="mesh", process=False)
    assert len(loaded.faces) == frame.triangle_count
    assert np.allclose(loaded.bounds, world_bounds(frame), atol=1e-5)
    back = import_mesh(path)
    assert back.triangle_count == frame.triangle_count
    if ext != ".stl":
        # the red base is there as a colour: the material became face colours
        colors = np.round(np.asarray(back.face_colors), 2)
        assert any(np.allclose(c, (0.9, 0.1, 0.1), atol=0.01) for c in colors)


def test_obj_writes_its_mtl(arm, tmp_path):
    path = save_frame(arm, tmp_path / "arm.obj")
    mtl = path.with_suffix(".mtl")
    assert mtl.is_file() and "Kd 0.9" in mtl.read_text()
    assert f"mtllib {mtl.name}" in path.read_text()


def test_frame_mesh_is_in_world_coordinates(arm):
    for t in (0.0, 2.0):
        mesh = frame_mesh(arm, t)
        assert np.allclose(mesh.bounds, world_bounds(arm.evaluate(t)))
    assert not np.allclose(frame_mesh(arm, 0.0).bounds, frame_mesh(arm, 2.0).bounds)


def test_import_gltf_meshes_as_typed_objects(arm, tmp_path):
    from kinegraph.geometry import Mesh

    path = save_gltf(arm, tmp_path / "arm.glb")
    meshes = gltf_meshes(path, time=1.0)
    frame = arm.evaluate(1.0)
    assert set(meshes) == set(frame.paths)
    assert all(isinstance(m, Mesh) for m in meshes.values())
    for p, m, mesh in zip(frame.paths, frame.matrices, frame.meshes):
        assert meshes[p].triangle_count == mesh.triangle_count
        assert np.allclose(meshes[p].bounds, mesh.transformed(m).bounds, atol=1e-5)
    merged = import_mesh(path)
    assert merged.triangle_count == frame_mesh(arm, 0.0).triangle_count
    with pytest.raises(FormatError, match="unknown mesh format"):
        import_mesh(tmp_path / "arm.fbx")


SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
import export_scenes as S
animation = S.arm_animation()
mover = S.mover_animation()
"""


@pytest.fixture()
def script(tmp_path):
    path = tmp_path / "scene.py"
    path.write_text(SCRIPT.format(tests=str(S.ROOT / "tests")))
    return path


def test_cli_exports_every_format(script, tmp_path, capsys):
    for ext in (".glb", ".gltf", ".wrl", ".iv", ".obj", ".stl", ".ply"):
        out = tmp_path / f"out{ext}"
        assert main(["export", str(script), "-o", str(out)]) == 0, ext
        assert out.is_file() and out.stat().st_size > 100
        assert f"wrote {out}" in capsys.readouterr().out
    doc, _ = read_gltf(tmp_path / "out.glb")
    assert [a["name"] for a in doc["animations"]] == ["film", "lift", "swing"]
    assert (tmp_path / "out.lift.motion").is_file()


def test_cli_still_samples_and_name(script, tmp_path, capsys):
    out = tmp_path / "still.glb"
    assert main(["export", str(script), "-o", str(out), "--time", "1.5"]) == 0
    doc, _ = read_gltf(out)
    assert "animations" not in doc
    out = tmp_path / "coarse.glb"
    assert main(["export", str(script), "-o", str(out), "--samples", "2", "--name", "mover"]) == 0
    doc, _ = read_gltf(out)
    assert doc["scenes"][0]["name"] == "mover"
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize("args,message", [
    (["-o", "{tmp}/x.fbx"], "unknown format '.fbx'"),
    (["-o", "{tmp}/x.glb", "--time", "-1"], "--time = '-1': expected a finite time in seconds ≥ 0"),
    (["-o", "{tmp}/x.glb", "--time", "9"], "lasts 2 s"),
    (["-o", "{tmp}/x.glb", "--samples", "0"], "--samples = '0': expected a finite number of samples per second > 0"),
    (["-o", "{tmp}/x.glb", "--name", "nobody"], "no Animation named 'nobody'"),
])
def test_cli_errors_are_one_line_exit_2(script, tmp_path, capsys, args, message):
    argv = ["export", str(script)] + [a.format(tmp=tmp_path) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("kinegraph: error: ") and err.count("\n") == 1 and message in err, err


def test_cli_unwritable_target_is_an_error(script, tmp_path, capsys):
    folder = tmp_path / "dir.glb"
    folder.mkdir()
    assert main(["export", str(script), "-o", str(folder)]) == 2
    assert "cannot write there" in capsys.readouterr().err


def test_real_command_line(script, tmp_path):
    out = tmp_path / "cli.wrl"
    r = S.run([sys.executable, "-m", "kinegraph", "export", script, "-o", out])
    assert r.returncode == 0, r.stderr
    assert out.read_text().startswith("#VRML V2.0 utf8")
    r = S.run([sys.executable, "-m", "kinegraph", "export", script, "-o", tmp_path / "x.dae"])
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "unknown format '.dae'" in r.stderr


def test_cli_creates_a_missing_folder_and_says_so(script, tmp_path, capsys):
    """The folder rule of every command: made, and one line on stderr."""
    out = tmp_path / "no" / "such" / "x.glb"
    assert main(["export", str(script), "-o", str(out)]) == 0
    assert out.is_file()
    assert capsys.readouterr().err == f"kinegraph: created folder {tmp_path / 'no'}/\n"


# ------------------------------------------------- the library's export by extension
@pytest.mark.parametrize("ext", [".glb", ".gltf", ".wrl", ".iv", ".obj", ".stl", ".ply"])
def test_export_picks_the_writer_by_extension(arm, tmp_path, ext):
    import kinegraph.io

    out = kinegraph.io.export(arm, tmp_path / f"arm{ext}")
    assert out == tmp_path / f"arm{ext}" and out.stat().st_size > 100
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left
    if ext == ".gltf":  # its .bin beside it, referred to by its final name
        doc, blobs = read_gltf(out)
        assert doc["buffers"][0]["uri"] == "arm.bin" and len(blobs[0]) > 0
    if ext in (".wrl", ".iv"):
        assert (tmp_path / "arm.lift.motion").is_file()


def test_export_a_scene_and_the_table(tmp_path):
    import kinegraph.io
    from kinegraph.geometry.meshio import FORMATS as MESHES
    from kinegraph.io.formats import FORMATS

    out = kinegraph.io.export(S.planar_arm(0.3, 0.2), tmp_path / "arm.stl")
    assert len(trimesh.load(out).faces) > 0
    assert set(MESHES) <= set(FORMATS) and not FORMATS[".stl"].animated
    with pytest.raises(FormatError) as info:
        kinegraph.io.export(S.planar_arm(), tmp_path / "arm.fbx")
    assert "'.fbx'" in str(info.value) and all(ext in str(info.value) for ext in FORMATS)
    with pytest.raises(FormatError, match="expected an Animation"):
        kinegraph.io.export(42, tmp_path / "x.glb")


def _then_fail(write):
    """A write that does its work, then fails as a full disk would."""
    def failing(self, data):
        write(self, data)
        raise OSError(28, "No space left on device")
    return failing


@pytest.mark.parametrize("ext", [".gltf", ".obj", ".stl"])
def test_a_failed_export_leaves_the_old_files(arm, tmp_path, ext, monkeypatch):
    import kinegraph.io
    import kinegraph.io.meshfiles

    out = kinegraph.io.export(S.mover_animation(), tmp_path / f"arm{ext}")  # another scene
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert len(before) == (2 if ext in (".gltf", ".obj") else 1)

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    import kinegraph.io.gltf.write

    monkeypatch.setattr(kinegraph.io.gltf.write, "_write_glb", broken)
    monkeypatch.setattr(kinegraph.io.gltf.write.json, "dumps", broken)  # .gltf: after the .bin
    monkeypatch.setattr(trimesh.exchange.stl, "export_stl", lambda mesh: b"half a file")
    monkeypatch.setattr(Path, "write_bytes", _then_fail(Path.write_bytes))
    from kinegraph.geometry import meshio

    monkeypatch.setattr(meshio, "_write_obj", lambda mesh, path: (
        path.with_suffix(".mtl").write_text("half"), broken()))
    with pytest.raises((FormatError, OSError)):
        kinegraph.io.export(arm, out)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
