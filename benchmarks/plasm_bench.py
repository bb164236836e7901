"""PLaSM evaluation speed: one large model, the same program in kinegraph.plasm and in
pyplasm, each in its own process; prints both times and their ratio.

The model is a tower in the style of the examples pyplasm ships: every floor is a
hollow box with its windows cut out (a DIFF of the shell and a row of windows
replicated with DIESIS), joined to its floor slab (a SUM); hundreds of Booleans in
all. Columns and railings are DOUBLE_DIESIS-replicated parts in a STRUCT. Target:
kinegraph no slower than pyplasm.

    .venv/bin/python benchmarks/plasm_bench.py [--floors N]

pyplasm runs where a Python 3.10 with pyplasm exists (``make pyplasm-venv`` makes
.venv310; ``KINEGRAPH_PYPLASM_PYTHON`` names another) and ``xvfb-run`` is on the
PATH; otherwise only kinegraph's time is printed. This file runs under both
Pythons, so it keeps to Python 3.10 and imports neither library at the top.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

PROGRAM = """
def floor(k):
    shell = DIFF([CUBOID([12, 12, 3]), T([1, 2, 3])([0.4, 0.4, 0.4])(CUBOID([11.2, 11.2, 3]))])
    window = T([1, 3])([0.8, 1.0])(CUBOID([1.2, 0.8, 1.4]))
    row = [T(1)(1.6 * i)(window) for i in range(WINDOWS)]
    front = DIFF([shell] + row)
    back = DIFF([front] + [T(2)(11.6)(w) for w in row])
    side = [R([1, 2])(PI / 2)(T(2)(-0.4)(w)) for w in row]
    cut = DIFF([back] + [T(1)(0.4 + 11.6 * (i % 2))(w) for i, w in enumerate(side)])
    slab = T([1, 2])([-0.5, -0.5])(CUBOID([13, 13, 0.3]))
    return SUM([cut, slab])

column = CYLINDER([0.25, 3])(12)
colonnade = STRUCT(DOUBLE_DIESIS(7)([column, T(1)(2)]))
railing = STRUCT(DOUBLE_DIESIS(24)([CUBOID([0.05, 0.05, 1]), T(1)(0.5)]))
storey = [STRUCT([floor(k), T(2)(-1.5)(colonnade), T([2, 3])([-1.2, 3])(railing)]) for k in range(FLOORS)]
out = STRUCT(CAT([[s, T(3)(3.3)] for s in storey])[:-1])
"""


def _volume_and_box(value, backend):
    if backend == "pyplasm":
        import pyplasm

        box = pyplasm.Plasm.limits(value)
        return [[box.p1[i] for i in (1, 2, 3)], [box.p2[i] for i in (1, 2, 3)]]
    from kinegraph.plasm.values import bounds3

    return bounds3(value, "bench").tolist()


def run(backend: str, floors: int, windows: int) -> dict:
    """Evaluate the program once in this process: seconds and the model's bounding box."""
    names = {"FLOORS": floors, "WINDOWS": windows}
    if backend == "pyplasm":
        exec("from pyplasm import *", names)
    else:
        exec("from kinegraph.plasm import *", names)
    start = time.perf_counter()
    exec(PROGRAM, names)
    seconds = time.perf_counter() - start
    booleans = floors * (2 + 3 * windows + 1)
    return {"backend": backend, "seconds": seconds, "booleans": booleans,
            "bbox": _volume_and_box(names["out"], backend)}


def _pyplasm_python():
    candidate = os.environ.get("KINEGRAPH_PYPLASM_PYTHON") or str(ROOT / ".venv310" / "bin" / "python")
    return candidate if Path(candidate).exists() and shutil.which("xvfb-run") else None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", type=int, default=12)
    parser.add_argument("--windows", type=int, default=7)
    parser.add_argument("--backend", choices=["kinegraph", "pyplasm"], help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.backend:  # a child process: one backend, its result as JSON in a file
        result = run(args.backend, args.floors, args.windows)
        Path(args.out).write_text(json.dumps(result))
        return 0
    results = {}
    python = _pyplasm_python()
    runs = [("kinegraph", [sys.executable])] + ([("pyplasm", ["xvfb-run", "-a", python])] if python else [])
    for backend, command in runs:
        out = ROOT / "out" / f"plasm_bench_{backend}.json"
        out.parent.mkdir(exist_ok=True)
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        subprocess.run(command + [__file__, "--backend", backend, "--floors", str(args.floors),
                                  "--windows", str(args.windows), "--out", str(out)],
                       check=True, env=env, stdout=subprocess.DEVNULL)
        results[backend] = json.loads(out.read_text())
    k = results["kinegraph"]
    print(f"tower of {args.floors} floors, {k['booleans']} booleans, "
          f"{args.floors * 31} DOUBLE_DIESIS parts")
    for backend, r in results.items():
        print(f"  {backend:9s} {r['seconds']:8.2f} s   bounding box {r['bbox']}")
    if "pyplasm" in results:
        ratio = results["pyplasm"]["seconds"] / k["seconds"]
        print(f"  kinegraph is {ratio:.2f}× pyplasm's speed (pyplasm time / kinegraph time)")
    else:
        print("  (no Python 3.10 with pyplasm and xvfb-run: pyplasm not run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
