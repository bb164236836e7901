"""Write web/test/fixtures/animate_reference.json: values kinegraph computes, for the
browser's own evaluation of channels, B-spline paths and increments to be checked
against (web/test/animate_*.test.ts).

Run from the repository root:  python tools/animate_fixture.py
The cases are fixed (no randomness), so the file only changes when kinegraph does.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from kinegraph.motion import BSpline, Channel, FollowPath, Increments

OUT = Path(__file__).resolve().parent.parent / "web" / "test" / "fixtures" / \
    "animate_reference.json"


def _channel_case(name: str, keys: list[dict], rotation: bool = False) -> dict:
    """Keys in the studio document's form → the case with kinegraph's values."""
    def handle(key, side):
        h = key.get(f"{side}_handle")
        return None if h is None else (h[0], h[1])

    channel = Channel([k["time"] for k in keys], [k["value"] for k in keys],
                      [k.get("interpolation", "linear") for k in keys], rotation=rotation,
                      in_handles=[handle(k, "in") for k in keys],
                      out_handles=[handle(k, "out") for k in keys],
                      tension=[k.get("tension", 0.0) for k in keys],
                      continuity=[k.get("continuity", 0.0) for k in keys],
                      bias=[k.get("bias", 0.0) for k in keys], name=name)
    first, last = keys[0]["time"], keys[-1]["time"]
    times = np.linspace(first - 0.25, last + 0.25, 61)
    times = np.concatenate([times, [k["time"] for k in keys]])
    return {"name": name, "rotation": rotation, "keys": keys, "times": times.tolist(),
            "values": channel(times).tolist()}


def channels() -> list[dict]:
    lin = [{"time": 0.0, "value": [0, 0, 0]}, {"time": 1.0, "value": [1, 2, -1]},
           {"time": 2.5, "value": [0.5, 2, 3]}]
    step = [dict(k, interpolation="step") for k in lin]
    bez = [dict(k, interpolation="bezier") for k in lin]
    bez_extra = [{"time": 0.0, "value": 0.0, "interpolation": "bezier"},
                 {"time": 0.5, "value": 2.0, "interpolation": "bezier"},
                 {"time": 1.0, "value": 1.0, "interpolation": "bezier"},
                 {"time": 2.0, "value": 3.0, "interpolation": "bezier"},
                 {"time": 3.0, "value": -1.0, "interpolation": "linear"}]
    handles = [{"time": 0.0, "value": 0.0, "interpolation": "bezier",
                "out_handle": [0.9, 2.0]},
               {"time": 1.0, "value": 1.0, "interpolation": "bezier",
                "in_handle": [-0.8, -1.5], "out_handle": [0.1, 0.0]},
               {"time": 2.0, "value": 0.0, "interpolation": "step",
                "in_handle": [-0.2, 0.5]}]
    tcb = [{"time": 0.0, "value": [0, 0, 0], "interpolation": "tcb"},
           {"time": 0.7, "value": [1, 3, 0], "interpolation": "tcb", "tension": 0.4,
            "continuity": -0.3, "bias": 0.5},
           {"time": 1.5, "value": [2, -1, 1], "interpolation": "tcb", "tension": -0.5,
            "continuity": 0.6, "bias": -0.2},
           {"time": 3.0, "value": [0, 0, 4], "interpolation": "linear"}]
    mixed = [{"time": 0.0, "value": 1.0, "interpolation": "step"},
             {"time": 0.5, "value": 2.0, "interpolation": "linear"},
             {"time": 1.0, "value": 0.0, "interpolation": "tcb"},
             {"time": 2.0, "value": 4.0, "interpolation": "bezier"},
             {"time": 2.25, "value": 3.0, "interpolation": "linear"}]
    c, s = np.cos(np.radians(60)), np.sin(np.radians(60))
    rot = [{"time": 0.0, "value": [1, 0, 0, 0]},
           {"time": 1.0, "value": [float(c), 0, 0, float(s)]},
           {"time": 2.0, "value": [0, 1, 0, 0], "interpolation": "bezier"},
           {"time": 3.0, "value": [-0.5, 0.5, 0.5, 0.5], "interpolation": "tcb"},
           {"time": 4.0, "value": [0.6, 0, 0.8, 0]}]
    single = [{"time": 0.5, "value": [2, 3, 4]}]
    return [_channel_case("linear", lin), _channel_case("step", step),
            _channel_case("bezier_auto", bez), _channel_case("bezier_extrema", bez_extra),
            _channel_case("bezier_handles", handles), _channel_case("tcb", tcb),
            _channel_case("mixed", mixed), _channel_case("rotation", rot, rotation=True),
            _channel_case("single", single)]


def paths() -> list[dict]:
    cases = []
    controls = [
        ("cubic", [[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [6, 1, 2]], 3),
        ("crowded", [[0, 0, 0], [1, 0, 0], [1.05, 0.05, 0], [1.1, 0, 0], [4, 0, 0]], 3),
        ("quadratic", [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 1]], 2),
        ("linear", [[0, 0, 0], [1, 1, 0], [3, 1, 0]], 1),
        ("quintic", [[0, 0, 0], [1, 1, 0], [2, 0, 1], [3, 1, 1], [4, 0, 0], [5, 2, 0],
                     [6, 0, 0]], 5),
    ]
    u = np.linspace(0, 1, 41)
    for name, pts, degree in controls:
        curve = BSpline(pts, degree=degree)
        parametric = FollowPath(curve, speed="parametric").evaluate(u)["translation"]
        arc = FollowPath(curve, speed="arc_length").evaluate(u)["translation"]
        cases.append({"name": name, "control_points": pts, "degree": degree,
                      "u": u.tolist(), "parametric": parametric.tolist(),
                      "arc_length": arc.tolist(), "length": float(curve.length())})
    return cases


def increments() -> list[dict]:
    seqs = [{"frames": 24, "rotation": [0, 0, 5], "scale": [1.01, 1, 1],
             "translation": [0.1, 0, 0]},
            {"frames": 12, "rotation": [2, 0, -3]},
            {"frames": 6, "translation": [0, 0.2, 0.05], "scale": [1, 0.98, 1]}]
    parts = []
    for seq in seqs:
        part = {"frames": seq["frames"]}
        if "rotation" in seq:
            part["rotation"] = tuple(np.radians(seq["rotation"]))
        for key in ("scale", "translation"):
            if key in seq:
                part[key] = seq[key]
        parts.append(part)
    inc = Increments.sequence(parts)
    frames = np.array([0, 1, 12, 23.5, 24, 30, 36, 37, 41.25, 42, 50, -1], dtype=float)
    pose = inc.evaluate(frames)
    return [{"sequences": seqs, "frames": frames.tolist(),
             "translation": pose["translation"].tolist(),
             "rotation": pose["rotation"].tolist(), "scale": pose["scale"].tolist(),
             "euler_degrees": np.degrees(pose["euler"]).tolist()}]


def main() -> int:
    data = {"channels": channels(), "paths": paths(), "increments": increments()}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
