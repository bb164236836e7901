"""``kinegraph info SCRIPT``: what a script's animation holds."""

from __future__ import annotations

import json

from kinegraph.cli import common


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    from kinegraph.cli.script import load_animation

    animation = load_animation(args.script, args.name)
    info = animation.info()
    if args.json:
        print(json.dumps(info, default=_jsonable))
        return 0
    print(f"animation  {info['name']}")
    print(f"duration   {info['duration']:g} s at {info['fps']:g} fps = {info['frames']} frames")
    print(f"nodes      {info['nodes']} ({info['drawn']} drawn)")
    print(f"triangles  {info['triangles']}")
    print(f"bindings   {info['bindings']}")
    if info["dofs"]:
        print("DOFs")
        for name, d in info["dofs"].items():
            lo, hi = d["range"]
            print(f"  {name:<16} [{lo:g}, {hi:g}] {d['unit']}  default {d['default']:g}")
    if info["segments"]:
        print("segments")
        for name, (a, b) in info["segments"].items():
            print(f"  {name:<16} {a:8.3f} – {b:8.3f} s")
    return 0


def _jsonable(value):
    # json.dumps asks only about what it cannot write itself (floats, np.float64 included,
    # never come here): numpy arrays and integers, units and the like
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)
