"""Bad input gets one line that names what the user did and what would be valid:
exit code 2, no traceback, nothing written."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kinegraph.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "examples" / "arm.py"


def one_line_error(capsys, argv, *words):
    """Run the CLI in-process; it must exit 2 with one stderr line holding ``words``."""
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    for w in words:
        assert w in err[0], err[0]
    return err[0]


# ----------------------------------------------------------------- scripts
def test_animation_that_is_not_an_animation_says_what_it_is(tmp_path, capsys):
    script = tmp_path / "int.py"
    script.write_text("import kinegraph as kg\nanimation = 42\n")
    line = one_line_error(capsys, ["info", script], "`animation` is an int (42)",
                          "not an Animation", "kg.Animation(")
    assert "names it defines" not in line


def test_a_node_given_as_the_animation_is_named_as_a_node(tmp_path, capsys):
    script = tmp_path / "node.py"
    script.write_text("import kinegraph as kg\nanimation = kg.Node('r')\n")
    one_line_error(capsys, ["info", script], "`animation` is a Node", "not an Animation")


def test_a_folder_given_as_the_script_is_called_a_folder(tmp_path, capsys):
    folder = tmp_path / "scene.py"
    folder.mkdir()
    line = one_line_error(capsys, ["info", folder], "is a folder", ".py")
    assert "not found" not in line


def test_a_binary_file_given_as_the_script_is_not_a_syntax_error(tmp_path, capsys):
    script = tmp_path / "garbage.py"
    script.write_bytes(bytes(range(256)) * 8)
    line = one_line_error(capsys, ["info", script], "garbage.py", "not a text Python file")
    assert "None" not in line and "syntax error" not in line


def test_a_script_that_is_not_utf8_is_not_a_text_python_file(tmp_path, capsys):
    script = tmp_path / "latin.py"
    script.write_bytes(b"x = 1\nname = '\xe9t\xe9'\n")
    one_line_error(capsys, ["info", script], "latin.py", "not a text Python file", "UTF-8")


def test_a_script_declaring_its_encoding_still_loads(tmp_path, capsys):
    script = tmp_path / "latin.py"
    script.write_bytes(b"# -*- coding: latin-1 -*-\nimport kinegraph as kg\n"
                       b"animation = kg.Animation(kg.Node('\xe9t\xe9'), duration=1)\n")
    assert main(["info", str(script)]) == 0


# ------------------------------------------------------------------ still
def test_still_into_a_folder_suggests_a_png(tmp_path, capsys):
    folder = tmp_path / "somedir"
    folder.mkdir()
    line = one_line_error(capsys, ["still", ARM, "-o", folder], "is a folder", "arm.png")
    assert ".mp4" not in line
    assert list(folder.iterdir()) == []


def test_still_to_a_trailing_slash_makes_no_folder(tmp_path, capsys):
    target = tmp_path / "new"
    one_line_error(capsys, ["still", ARM, "-o", str(target) + os.sep], "is a folder", ".png")
    assert not target.exists()


@pytest.mark.parametrize("name, words", [("film.mp4", [".mp4 is not a picture format", "film.png"]),
                                         ("frame", ["no extension", "frame.png"])])
def test_still_to_a_name_that_is_not_a_picture(tmp_path, capsys, name, words):
    one_line_error(capsys, ["still", ARM, "-o", tmp_path / name], *words)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------ mesh files
def test_random_bytes_as_stl_say_it_is_not_an_stl(tmp_path):
    import kinegraph as kg
    from kinegraph.errors import FormatError

    path = tmp_path / "noise.stl"
    path.write_bytes(np.random.default_rng(1).bytes(2000))
    with pytest.raises(FormatError) as info:
        kg.load_mesh(path)
    message = info.value.one_line()
    assert "noise.stl" in message and "binary STL" in message and "ASCII STL" in message
    assert ".obj" in message and ".ply" in message  # what is read
    assert "charset" not in message and "module" not in message


def test_random_bytes_as_obj_say_it_is_not_text(tmp_path):
    import kinegraph as kg
    from kinegraph.errors import FormatError

    path = tmp_path / "noise.obj"
    path.write_bytes(b"\x9c\xff" + np.random.default_rng(2).bytes(500))
    with pytest.raises(FormatError, match="not a text file"):
        kg.load_mesh(path)


def test_a_valid_stl_still_loads(tmp_path):
    import kinegraph as kg

    for ascii in (False, True):
        path = tmp_path / f"box{int(ascii)}.stl"
        kg.save_mesh(kg.cuboid((1.0, 2.0, 3.0)), path, ascii=ascii)
        assert kg.load_mesh(path).triangle_count == 12


def test_a_script_loading_a_bad_stl_is_one_line(tmp_path):
    (tmp_path / "noise.stl").write_bytes(np.random.default_rng(3).bytes(1000))
    script = tmp_path / "uses.py"
    script.write_text("import kinegraph as kg\nmesh = kg.load_mesh('noise.stl')\n")
    result = subprocess.run([sys.executable, "-m", "kinegraph", "info", str(script)],
                            cwd=tmp_path, capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "uses.py:2" in lines[0] and "not" in lines[0], lines
    assert "charset_normalizer" not in lines[0]


# --------------------------------------------------------- huge numbers
def test_a_huge_translation_names_the_node_not_a_camera(tmp_path, capsys):
    script = tmp_path / "far.py"
    script.write_text("import kinegraph as kg\n"
                      "box = kg.Node('box', mesh=kg.cuboid((1.0, 1.0, 1.0)), "
                      "translation=(1e300, 0, 0))\n"
                      "animation = kg.Animation(kg.Node('root', children=[box]), duration=1)\n")
    line = one_line_error(capsys, ["still", script, "-o", tmp_path / "far.png"], "box",
                          "translation")
    assert "Camera" not in line
    assert not (tmp_path / "far.png").exists()

