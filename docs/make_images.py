"""Render the pictures the README and docs embed (docs/images/*.png).

    .venv/bin/python docs/make_images.py

Each picture is made by the command line a user would type, so the docs show what
kinegraph really draws.
"""

from __future__ import annotations

import sys
from pathlib import Path

from kinegraph.cli.main import main as kinegraph

ROOT = Path(__file__).resolve().parent.parent
IMAGES = ROOT / "docs" / "images"
EX = ROOT / "examples"

PICTURES = [
    ("luxo-storyboard.png", ["storyboard", EX / "luxo_storyboard.toml", "--dot"]),
    ("arm.png", ["still", EX / "arm.py", "--time", "1.5", "--size", "480x360"]),
    ("vase.png", ["still", EX / "vase.py", "--time", "1.2", "--size", "480x360"]),
    ("luxo.png", ["still", EX / "luxo.py", "--time", "8", "--size", "640x360"]),
    ("luxo-keyframes.png", ["still", EX / "luxo.py", "--superimpose", "--size", "640x360"]),
    ("arm-plasm-fig5b.png", ["still", EX / "arm_plasm.py", "--superimpose", "--size", "480x360"]),
    ("vase-paths.png", ["still", EX / "vase.py", "--time", "1.2", "--size", "480x360", "--show-paths"]),
    ("teapot.png", ["still", EX / "teapot.py", "--time", "1", "--size", "480x270"]),
    ("bird.png", ["still", EX / "bird.py", "--time", "1.3", "--size", "480x270"]),
    ("scissors.png", ["still", EX / "scissors.py", "--time", "1.1", "--size", "480x270", "--show-paths"]),
    ("arm-cs.png", ["still", EX / "arm_cs.py", "--time", "1.5", "--size", "480x270"]),
    ("puppet.png", ["still", EX / "puppet.py", "--time", "0.75", "--size", "480x270"]),
    ("cam2d.png", ["still", EX / "cam2d.py", "--time", "1.0", "--size", "480x360"]),
    ("barrel_cam.png", ["still", EX / "barrel_cam.py", "--time", "1.0", "--size", "480x360"]),
    ("cutter_path.png", ["still", EX / "cutter_path.py", "--time", "1.0", "--size", "480x360"]),
]


def groove_picture(path: Path) -> int:
    """The bull-nose groove solved by `kinegraph conjugate`, seen from below its end."""
    import tempfile

    import kinegraph as kg
    from kinegraph.io.video import write_image
    from kinegraph.render import render

    with tempfile.TemporaryDirectory() as tmp:
        stl = Path(tmp) / "groove.stl"
        code = kinegraph(["conjugate", str(EX / "conjugate" / "bullnose_groove.toml"), "-o", str(stl)])
        if code:
            return code
        mesh = kg.load_mesh(stl)
    node = kg.Node("groove", mesh=mesh, material=kg.Material(color=(0.85, 0.55, 0.2), specular=0.4))
    lights = [kg.AmbientLight(intensity=0.4), kg.DirectionalLight(direction=(-0.6, 1.0, 0.6)),
              kg.DirectionalLight(direction=(-1.0, 0.2, 0.1), intensity=0.4)]
    anim = kg.Animation(kg.Node("cut", children=[node]), view=(1.0, -0.8, -0.45), lights=lights)
    write_image(path, render(anim.evaluate(0.0), size=(480, 300), aa=4))
    return 0


def main() -> int:
    IMAGES.mkdir(parents=True, exist_ok=True)
    code = groove_picture(IMAGES / "groove.png")
    if code:
        return code
    for name, argv in PICTURES:
        script = Path(argv[1])
        if not script.exists():
            print(f"skipping {name}: {script.name} not found", file=sys.stderr)
            continue
        if argv[0] == "storyboard":  # a picture of the graph, not a render
            code = kinegraph([str(a) for a in argv] + [str(IMAGES / name)])
        else:
            code = kinegraph([str(a) for a in argv] + ["-o", str(IMAGES / name), "--aa", "4"])
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(main())
