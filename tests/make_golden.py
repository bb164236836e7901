"""Write the renderer's golden images: ``python tests/make_golden.py --regen``.

Renders each scene of ``render_scenes.GOLDEN`` with the CPU backend and saves it as
a PNG in ``tests/golden/``. Run it only when a change to the picture is intended,
and look at the new images before committing them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from render_scenes import GOLDEN, GOLDEN_SIZE  # noqa: E402

from kinegraph.render import render  # noqa: E402


def golden_path(name: str) -> Path:
    return HERE / "golden" / f"render-{name}.png"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--regen", action="store_true", help="overwrite the golden images")
    args = parser.parse_args(argv)
    for name, (build, kwargs) in GOLDEN.items():
        image = render(build(), size=GOLDEN_SIZE, backend="cpu", **kwargs)
        path = golden_path(name)
        if path.exists() and not args.regen:
            same = np.array_equal(np.asarray(Image.open(path)), image)
            print(f"{path.name}: {'unchanged' if same else 'DIFFERS (use --regen)'}")
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image).save(path)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
