"""Render the conjugate-surface pictures of docs/conjugate.md and the README.

    python examples/conjugate_pictures.py

Each still is made by the command line a user would type (``kinegraph still``);
the profile and envelope plots by their own example scripts.
"""

import runpy
import sys
from pathlib import Path

from kinegraph.cli.main import main as kinegraph

ROOT = Path(__file__).resolve().parent.parent
IMAGES, EX = ROOT / "docs" / "images", ROOT / "examples"
STILLS = [("groove_part.png", "groove_part.py", "4.0"), ("cam2d.png", "cam2d.py", "1.0"),
          ("barrel_cam.png", "barrel_cam.py", "1.0"), ("cutter_path.png", "cutter_path.py", "4.0"),
          ("eccentric_cam.png", "eccentric_cam.py", "1.0")]


def main() -> int:
    IMAGES.mkdir(parents=True, exist_ok=True)
    for name, script, time in STILLS:
        code = kinegraph(["still", str(EX / script), "--time", time, "--size", "480x360",
                          "--aa", "4", "-o", str(IMAGES / name)])
        if code:
            return code
    for name, script in (("cutter_profiles.png", "cutter_profiles.py"),
                         ("envelopes_2d.png", "envelopes_2d.py")):
        sys.argv = [script, str(IMAGES / name)]
        runpy.run_path(str(EX / script), run_name="__main__")
    return 0


if __name__ == "__main__":
    sys.exit(main())
