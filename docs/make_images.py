"""Render the pictures the README and docs embed (docs/images/*.png).

    .venv/bin/python docs/make_images.py

Each picture is made by the command line a user would type, so the docs show what
kinegraph really draws.
"""

from __future__ import annotations

import runpy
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
    ("textured-torus.png", ["still", EX / "textured_torus.py", "--time", "1", "--size", "480x270"]),
]


def main() -> int:
    IMAGES.mkdir(parents=True, exist_ok=True)
    # the conjugate-surface pictures (parts being cut) are made by their own script
    code = runpy.run_path(str(EX / "conjugate_pictures.py"))["main"]()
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
