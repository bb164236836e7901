"""The command line reads studio projects saved as JSON (.kgproj) as it reads scripts."""

import json

import numpy as np
from conftest import EXAMPLES
from PIL import Image

from kinegraph.cli.main import main


def test_info_and_still_read_a_project(tmp_path, capsys):
    assert main(["info", str(EXAMPLES / "vase.kgproj")]) == 0
    assert "vase" in capsys.readouterr().out
    out = tmp_path / "vase.png"
    assert main(["still", str(EXAMPLES / "vase.kgproj"), "--time", "0.5", "--size", "64x48",
                 "--backend", "cpu", "-o", str(out)]) == 0
    image = np.asarray(Image.open(out))
    assert image.shape == (48, 64, 3) and image.std() > 1   # something was drawn


def test_a_project_with_a_bad_node_names_it_and_renders_the_rest(tmp_path, capsys):
    doc = json.loads((EXAMPLES / "vase.kgproj").read_text(encoding="utf-8"))
    nid = next(k for k, n in doc["nodes"].items() if n["kind"] == "mesh")
    doc["nodes"]["broken"] = dict(doc["nodes"][nid], name="broken",
                                  recipe={"type": "primitive", "shape": "no-such-shape"})
    path = tmp_path / "bad.kgproj"
    path.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["info", str(path)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "broken" in err


def test_a_project_that_is_not_json_is_one_line(tmp_path, capsys):
    path = tmp_path / "garbage.kgproj"
    path.write_bytes(b"\x00\x01 not json")
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "garbage.kgproj" in err[0]
