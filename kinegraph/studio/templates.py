"""Documents a new studio project can start from (``POST /api/projects`` "template").

``TEMPLATES`` (empty, vase, luxo, arm) maps a template name to a function returning a fresh document (its JSON
form). ``None`` (no template) is an empty document.
"""

import numpy as np

from kinegraph.motion import Bezier, CatmullRom
from kinegraph.studio.document import Document, empty_document, key

DRAWN = [(0.9, 0.0), (1.0, 0.15), (1.5, 0.9), (1.6, 1.5), (1.2, 2.3), (0.7, 2.8),
         (0.75, 3.3), (0.95, 3.6)]


def vase() -> Document:
    """The vase of ``examples/vase.py``: a revolved profile spinning by increments along a
    B-spline path, over a floor grid, seen by a camera."""
    outline = CatmullRom(DRAWN)(np.linspace(0, len(DRAWN) - 1, 48))
    profile = [(0.0, 0.0), *map(tuple, np.round(outline, 6)), (0.0, 3.6)]
    doc = Document("vase", fps=24, background=[[0.98, 0.96, 0.92], [0.80, 0.78, 0.74]])
    stage = doc.node("stage", id="stage")
    doc.node("ground", {"type": "grid", "size_x": 16.0, "size_y": 10.0, "nx": 8, "ny": 5},
             parent=stage, id="ground",
             material={"color": [0.85, 0.82, 0.76], "specular": 0.05})
    pot = doc.node("vase", {"type": "revolve", "profile": profile, "segments": 64},
                   parent=stage, id="vase",
                   material={"color": [0.15, 0.45, 0.75], "specular": 0.6, "shininess": 60.0})
    # 7.5°/frame for 24 frames, then 15°/frame while growing 0.5 %/frame
    doc.increments(pot, [{"frames": 24, "rotation": [0.0, 0.0, 7.5]},
                         {"frames": 24, "rotation": [0.0, 0.0, 15.0],
                          "scale": [1.005, 1.005, 1.005]}], id="spin")
    doc.path(pot, [[-6.0, -2.0, 0.0], [-3.0, 2.0, 0.0], [-0.4, 0.3, 0.0], [0.0, 0.0, 0.0],
                   [0.4, -0.3, 0.0], [3.0, -2.0, 0.0], [6.0, 2.0, 0.0]],
             start=0.0, end=2.0, id="stroll")
    doc.node("camera", kind="camera", id="camera", translation=(0.0, -17.0, 8.0),
             camera={"fov": 40.0, "target": [0.0, 0.0, 1.4]})
    return doc





# ------------------------------------------------------------------------- Luxo
# The lamp and its friend of examples/luxo.py, rebuilt from studio parts: the same
# dimensions (decimetres), colours, storyboard (examples/luxo_storyboard.toml) and
# configuration-space Bézier paths, sampled at 11 key configurations per segment (the
# script's Sampling(10)). The hinge plates are plain boxes here (the script makes them
# from PLaSM cells), and joint angles are interpolated by slerp between samples.
ROD_LENGTH, JOINT_OFFSET = 7.0, 2.5
PIN_TO_PIN = ROD_LENGTH + 2 * JOINT_OFFSET
BASE_RADIUS, BASE_HEIGHT = 3.5, 0.8
BALL_RADIUS = 1.5
GREY, ORANGE, CREAM = [0.35, 0.35, 0.4], [0.95, 0.55, 0.15], [0.97, 0.95, 0.85]


def _roll(x0, x1):
    """Degrees a ball of BALL_RADIUS turns rolling from x0 to x1."""
    return float(np.degrees((x1 - x0) / BALL_RADIUS))


# luxo: x, y, z, heading, a1, a2, a3 (degrees); friend: x, y, z, spin (degrees)
LUXO_PATHS = {
    "jump": [[-14, 0, 0, 0, -25, 80, 80], [-11, 0, 9, 0, -5, 40, 60],
             [-7, 0, 9, 0, -5, 40, 60], [-4, 0, 0, 0, -25, 80, 80]],
    "look": [[-4, 0, 0, 0, -25, 80, 80], [-4, 0, 0, 70, -35, 95, 40],
             [-4, 0, 0, -70, -15, 60, 110], [-4, 0, 0, 0, -25, 80, 80]],
    "turn": [[-4, 0, 0, 0, -25, 80, 80], [-4, 0, 0, -30, -30, 90, 70],
             [-4, 0, 0, -50, -25, 80, 80]],
    "hop": [[-4, 0, 0, -50, -25, 80, 80], [-3, -1, 7, -50, -5, 40, 60],
            [-2, -3, 7, -50, -5, 40, 60], [-1, -4, 0, -50, -25, 80, 100]],
}
FRIEND_PATHS = {
    "roll": [[16, 5, 0, 0], [8, 5, 0, _roll(16, 8)], [3, 5, 0, _roll(16, 3)]],
    "circle": [[3, 5, 0, _roll(16, 3)], [-2, 11, 0, _roll(16, -5)],
               [-14, 4, 0, _roll(16, -16)], [-10, -5, 0, _roll(16, -24)]],
    "bounce": [[-10, -5, 0, _roll(16, -24)], [-6, -7, 6, _roll(16, -28)],
               [-1, -8, 6, _roll(16, -32)], [2, -9, 0, _roll(16, -36)]],
}
# segment id: (from, to, duration s, actor, behaviour, subtiming)
LUXO_SEGMENTS = {
    "jump": (0, 1, 3.0, "luxo", "jump", None),
    "look": (1, 2, 5.0, "luxo", "look", None),
    "turn": (2, 3, 3.0, "luxo", "turn", None),
    "hop": (3, 4, 4.0, "luxo", "hop", None),
    "after_landing": (1, 5, 0.0, None, None, None),
    "roll": (5, 6, 10.0, "friend", "roll", None),
    "circle": (6, 7, 5.0, "friend", "circle", None),
    "bounce": (7, 8, 2.0, "friend", "bounce", [0.0, 0.1, 0.6, 1.0]),
    "look_until_in": (6, 2, 0.0, None, None, None),
    "circle_until_looked": (2, 7, 0.0, None, None, None),
    "turn_after_bounce": (8, 3, 0.0, None, None, None),
}
SAMPLES = 10


def _about(axis: str, degrees: float) -> list:
    """The unit quaternion (w, x, y, z) of a rotation about a coordinate axis."""
    half = np.radians(degrees) / 2
    q = [float(np.cos(half)), 0.0, 0.0, 0.0]
    q["xyz".index(axis) + 1] = float(np.sin(half))
    return q


def _quaternion_keys(us, angles, axis):
    """Keys of a rotation track, the quaternions kept in one hemisphere so that slerp
    turns the way the angles do."""
    keys, previous = [], None
    for u, a in zip(us, angles):
        q = np.array(_about(axis, a))
        if previous is not None and q @ previous < 0:
            q = -q
        previous = q
        keys.append(key(u, q.tolist()))
    return keys


def _jointed_rod(doc: Document, parent: str) -> None:
    """The male hinge, the rod and the female hinge with its pin (pin to pin along z)."""
    plate = {"type": "cuboid", "size": [2.4, 0.5, JOINT_OFFSET]}
    doc.node("male_plate", plate, parent=parent, id="rod_male", translation=(-1.2, -0.25, 0))
    doc.node("rod", {"type": "cuboid", "size": [0.6, 0.6, ROD_LENGTH]}, parent=parent,
             id="rod_bar", translation=(-0.3, -0.3, JOINT_OFFSET))
    for side, y in (("a", -0.8), ("b", 0.3)):
        doc.node(f"female_plate_{side}", plate, parent=parent, id=f"rod_female_{side}",
                 translation=(-1.2, y, JOINT_OFFSET + ROD_LENGTH))
    doc.node("pin", {"type": "cylinder", "radius": 0.35, "height": 1.6, "segments": 12},
             parent=parent, id="rod_pin", translation=(0, 0.8, PIN_TO_PIN),
             rotation=_about("x", 90.0))


def luxo() -> Document:
    """The Luxo lamp and its friend, timed by the storyboard of examples/luxo.py."""
    doc = Document("luxo", fps=24, background=[[0.75, 0.85, 0.95], [1.0, 1.0, 1.0]])
    doc.node("floor", {"type": "cuboid", "size": [40.0, 26.0, 0.2]}, id="floor",
             translation=(-20.0, -13.0, -0.2), material={"color": [0.8, 0.78, 0.72]})
    lamp = doc.node("luxo", id="luxo")
    doc.node("base", {"type": "cylinder", "radius": BASE_RADIUS, "height": BASE_HEIGHT,
                      "segments": 32}, parent=lamp, id="base", material={"color": GREY})
    for side, y in (("a", -0.8), ("b", 0.3)):
        doc.node(f"base_plate_{side}", {"type": "cuboid", "size": [2.4, 0.5, JOINT_OFFSET]},
                 parent=lamp, id=f"base_plate_{side}", translation=(-1.2, y, BASE_HEIGHT),
                 material={"color": GREY})
    joint, z = lamp, BASE_HEIGHT + JOINT_OFFSET
    for n in (1, 2, 3):
        joint = doc.node(f"joint{n}", parent=joint, id=f"joint{n}", translation=(0, 0, z),
                         material={"color": CREAM if n == 3 else ORANGE})
        # the jointed rod is one atom shown twice: rod2 is an instance of rod1
        if n == 1:
            _jointed_rod(doc, doc.node("rod1", parent=joint, id="rod1"))
        elif n == 2:
            doc.instance("rod2", "rod1", parent=joint, id="rod2")
        z = PIN_TO_PIN
    head = joint
    doc.node("head_plate", {"type": "cuboid", "size": [2.4, 0.5, JOINT_OFFSET]}, parent=head,
             id="head_plate", translation=(-1.2, -0.25, 0))
    doc.node("neck", {"type": "cone", "radius": 1.0, "top_radius": 1.2, "height": 1.5,
                      "segments": 24}, parent=head, id="neck", translation=(0, 0, JOINT_OFFSET))
    doc.node("shade", {"type": "cone", "radius": 1.2, "top_radius": 3.4, "height": 3.0,
                       "segments": 32}, parent=head, id="shade",
             translation=(0, 0, JOINT_OFFSET + 1.5))
    doc.node("bulb", {"type": "sphere", "radius": 0.9, "segments": 16, "rings": 8},
             parent=head, id="bulb", translation=(0, 0, JOINT_OFFSET + 2.4))
    friend = doc.node("friend", id="friend")
    doc.node("ball", {"type": "sphere", "radius": BALL_RADIUS, "segments": 24, "rings": 12},
             parent=friend, id="ball", material={"color": [0.0, 0.0, 1.0]})
    doc.node("stripe", {"type": "torus", "major": BALL_RADIUS + 0.03, "minor": 0.15,
                        "segments": 32, "tube_segments": 6}, parent=friend, id="stripe",
             rotation=_about("y", -90.0), material={"color": [1.0, 0.0, 0.0]})
    doc.node("camera", kind="camera", id="camera", translation=(8.0, -56.0, 26.0),
             camera={"fov": float(np.degrees(0.7)), "target": [0.0, 0.0, 8.0]})

    us = [k / SAMPLES for k in range(SAMPLES + 1)]
    for sid, (source, target, duration, actor, name, subtiming) in LUXO_SEGMENTS.items():
        tracks = []
        if actor == "luxo":
            c = Bezier(LUXO_PATHS[name])(np.array(us))
            tracks.append(doc.track(lamp, "translation", [key(u, p[:3]) for u, p in zip(us, c)],
                                    id=f"{sid}_position"))
            tracks.append(doc.track(lamp, "rotation", _quaternion_keys(us, c[:, 3], "z"),
                                    id=f"{sid}_heading"))
            for n in (1, 2, 3):
                tracks.append(doc.track(f"joint{n}", "rotation",
                                        _quaternion_keys(us, c[:, 3 + n], "y"),
                                        id=f"{sid}_joint{n}"))
        elif actor == "friend":
            c = Bezier(FRIEND_PATHS[name])(np.array(us))
            tracks.append(doc.track(friend, "translation",
                                    [key(u, [p[0], p[1], p[2] + BALL_RADIUS]) for u, p in zip(us, c)],
                                    id=f"{sid}_position"))
            tracks.append(doc.track(friend, "rotation", _quaternion_keys(us, c[:, 3], "y"),
                                    id=f"{sid}_spin"))
        doc.segment(source, target, duration, tracks=tracks, actor=actor, subtiming=subtiming,
                    id=sid)
    return doc


# ------------------------------------------------------------------------- arm
# The planar arm of examples/arm_plasm.py: four 2 × 18 × 1 rods hanging down −y, joined
# by three joints turning about z (a1, a2, a3, degrees), moved along the script's cubic
# Bézier in [0, 20 s] × configuration space, sampled 19 times (its Sampling(18)) with
# slerp between samples.
ARM_MOTION = [[0, 0, 0, 0], [10, 150, -120, 90], [15, -90, 160, -150], [20, 60, 45, 135]]
ARM_COLOURS = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0])
ARM_SAMPLES = 18


def arm() -> Document:
    """The PLaSM++ paper's planar arm: links as cuboids in a parent chain, one rotation
    track per joint."""
    doc = Document("arm", fps=24)
    parent = doc.node("arm", id="arm")
    samples = Bezier(ARM_MOTION)(np.linspace(0.0, 1.0, ARM_SAMPLES + 1))
    times = samples[:, 0]
    for n, rgb in enumerate(ARM_COLOURS):
        if n:
            parent = doc.node(f"joint{n}", parent=parent, id=f"joint{n}",
                              translation=(0.0, -18.0, 0.0))
            doc.track(parent, "rotation", [dict(k, time=float(t)) for k, t in
                                           zip(_quaternion_keys(times, samples[:, n], "z"), times)],
                      id=f"a{n}")
        doc.node(f"rod{n}", {"type": "cuboid", "size": [2.0, 18.0, 1.0]}, parent=parent,
                 id=f"rod{n}", translation=(-1.0, -18.0, 0.0), material={"color": rgb})
    doc.node("camera", kind="camera", id="camera", translation=(19.0, -75.0, 120.0),
             camera={"fov": float(np.degrees(0.7)), "target": [19.0, -36.0, 0.0]})
    return doc


TEMPLATES = {"empty": lambda: empty_document(), "vase": lambda: vase().to_json(),
             "luxo": lambda: luxo().to_json(), "arm": lambda: arm().to_json()}


def template(name: str | None) -> dict:
    """A fresh document of template ``name`` (None: empty); KeyError for unknown names."""
    return TEMPLATES[name or "empty"]()
