"""``kinegraph info SCRIPT``: what a script's animation holds.

``--json`` prints one strict JSON object (no ``NaN`` or ``Infinity``): a number
that is not finite is written as ``null``, which in a DOF's ``range`` means that
side has no bound (``[0, null]``: 0 and up).
"""

from __future__ import annotations

from kinegraph.cli import common


def add_arguments(parser):
    common.add_script(parser)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object; null in a DOF range: no bound")


def run(args) -> int:
    from kinegraph.cli.script import load_animation

    animation = load_animation(args.script, args.name)
    info = animation.info()
    if args.json:
        print(common.json_text(info, f"{args.script}: info", null_for_nonfinite=True))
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

