"""``make demo``: render the example films into ``out/`` and print their paths.

Runs the same commands a user would type (``kinegraph render``, ``preview``,
``still``) in one process, so what the demo shows is what the CLI does.
"""

from __future__ import annotations

import sys
from pathlib import Path

from kinegraph.cli.main import main as cli

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

# (script, extra options for `render`)
FILMS = [
    ("luxo.py", ["--size", "960x540", "--aa", "4"]),
    ("arm.py", ["--size", "640x480", "--aa", "4"]),
    ("vase.py", ["--size", "640x480", "--aa", "4"]),
]


def main() -> int:
    out = Path("out")
    out.mkdir(exist_ok=True)
    made = []
    for script, options in FILMS:
        path = EXAMPLES / script
        if not path.exists():
            continue
        stem = path.stem
        steps = [
            ["render", str(path), "-o", str(out / f"{stem}.mp4"), *options],
            ["preview", str(path), "-o", str(out / f"{stem}-preview.gif")],
            ["still", str(path), "--time", "1.0", "-o", str(out / f"{stem}.png")],
        ]
        for argv in steps:
            print(f"$ kinegraph {' '.join(argv)}", file=sys.stderr)
            code = cli(argv)
            if code:
                return code
            made.append(argv[argv.index("-o") + 1])
    print("\nmade:")
    for m in made:
        print(f"  {m}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
