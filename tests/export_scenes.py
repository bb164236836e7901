"""Scenes the exporter tests write and read back (shared by tests/test_export_*.py).

Each builder returns a small Animation covering one thing the formats must carry:
a hierarchy with a shared node, an arm-like chain of rotations, a Model driven through
its DOFs, time-varying geometry with fixed and with changing topology, lights and a
camera. Kept small (tens of triangles, a second or two) so the real tools run fast.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

from kinegraph.animation import Animation
from kinegraph.geometry import cuboid, cylinder, sphere
from kinegraph.geometry.mesh import Mesh
from kinegraph.motion import Bezier, Channel
from kinegraph.motion.quaternion import quat_from_axis_angle as axis_angle_quaternion
from kinegraph.scene import (
    AmbientLight,
    DirectionalLight,
    Material,
    Model,
    Node,
    PerspectiveCamera,
    PointLight,
    SpotLight,
)

ROOT = Path(__file__).resolve().parent.parent
RED = Material(color=(0.9, 0.1, 0.1), name="red")
GREEN = Material(color=(0.1, 0.8, 0.2), shininess=80.0, name="green")
BLUE = Material(color=(0.1, 0.2, 0.9), flat=True, name="blue")
GLASS = Material(color=(0.6, 0.8, 1.0), opacity=0.5, emissive=(0.1, 0.1, 0.0), name="glass")

LIGHTS = (AmbientLight(intensity=0.3),
          DirectionalLight(direction=(-0.4, -0.6, -1.0), intensity=0.8, name="key"),
          PointLight(position=(2.0, -3.0, 4.0), intensity=0.5, name="bulb"),
          SpotLight(position=(-2.0, -2.0, 5.0), direction=(0.3, 0.3, -1.0), angle=0.5, blend=0.2,
                    name="spot"))
CAMERA = PerspectiveCamera(position=(4.0, -6.0, 3.0), target=(0.0, 0.0, 0.8), near=0.1, far=50.0)


def _q(axis, angles):
    return np.array([axis_angle_quaternion(axis, a) for a in angles])


def arm_animation() -> Animation:
    """A base that slides, an upper arm and a forearm rotating (keyframed), a shared
    bolt under both arm links, a glass marker on a cubic (TCB) path; two segments."""
    bolt = Node("bolt", mesh=cylinder(0.08, 0.3, segments=8, name="bolt_mesh"), material=BLUE,
                rotation=axis_angle_quaternion((1, 0, 0), np.pi / 2))
    hand = Node("hand", mesh=sphere(0.15, segments=8, rings=4, name="hand_mesh"), material=GREEN,
                translation=(1.0, 0.0, 0.0))
    fore = Node("fore", mesh=cuboid((1.0, 0.2, 0.2), name="fore_mesh"), material=RED,
                translation=(1.0, 0.0, 0.0), children=[bolt, hand])
    upper = Node("upper", mesh=cuboid((1.0, 0.25, 0.25), name="upper_mesh"), material=GREEN,
                 translation=(0.0, 0.0, 0.5), children=[fore, bolt])
    base = Node("base", mesh=cylinder(0.4, 0.5, segments=12, name="base_mesh"), material=RED,
                children=[upper])
    marker = Node("marker", mesh=cuboid(0.2, center=True, name="marker_mesh"), material=GLASS,
                  translation=(0.0, 1.0, 0.0))
    root = Node("arm_scene", children=[base, marker])
    anim = Animation(root, duration=2.0, fps=12, camera=CAMERA, lights=LIGHTS, name="arm")
    anim.bind(base, "translation", Channel([0.0, 1.0, 2.0], [[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0]],
                                           interpolation="step"))
    anim.bind(upper, "rotation", Channel([0.0, 1.0], _q((0, 1, 0), [0.0, -0.8]), rotation=True),
              segment="lift")
    anim.bind(fore, "rotation", Channel([0.0, 1.0], _q((0, 0, 1), [0.0, 1.2]), rotation=True),
              start=1.0, segment="swing")
    anim.bind(marker, "translation",
              Channel([0.0, 0.7, 1.4, 2.0], [[0, 1, 0], [0.5, 1.2, 0.3], [1.0, 1.0, 0.6], [1.5, 1.1, 0.2]],
                      interpolation="tcb"))
    return anim


def planar_arm(a1=0.0, a2=0.0):
    """PLaSM's planar arm: two links rotated by a1 and a2 (radians) about z."""
    tip = Node("link2", mesh=cuboid((1.0, 0.15, 0.15), name="link2_mesh"), material=BLUE,
               translation=(1.0, 0.0, 0.0), rotation=axis_angle_quaternion((0, 0, 1), a2))
    return Node("link1", mesh=cuboid((1.0, 0.2, 0.2), name="link1_mesh"), material=RED,
                rotation=axis_angle_quaternion((0, 0, 1), a1), children=[tip])


def model_animation() -> Animation:
    """A Model with two DOFs moved along Bézier curves in configuration space."""
    model = Model("planar", planar_arm)
    root = Node("model_scene", children=[model])
    anim = Animation(root, duration=1.5, fps=12, camera=CAMERA, lights=LIGHTS, name="model")
    anim.bind(model, "a1", Bezier([[0.0], [0.5], [1.2]]), start=0.0, end=1.5, segment="move")
    anim.bind(model, "a2", Bezier([[0.0], [-1.0], [0.4], [0.9]]), start=0.0, end=1.5, segment="move")
    return anim


def wave_mesh(t: float) -> Mesh:
    """A 6×6 grid whose height is a travelling wave: fixed topology, moving vertices."""
    n = 6
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    z = 0.2 * np.sin(3.0 * x + 4.0 * t)
    v = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    i = np.arange(n - 1)
    a = (i[:, None] * n + i[None, :]).ravel()
    tri = np.concatenate([np.column_stack([a, a + 1, a + n + 1]), np.column_stack([a, a + n + 1, a + n])])
    return Mesh(v, tri, name="wave")


def growing_mesh(t: float) -> Mesh:
    """A sphere whose tessellation changes with time: the topology changes."""
    segments = 4 + 2 * int(np.floor(t * 2.0))
    return sphere(0.3, segments=segments, rings=3, name=f"ball{segments}")


def morph_animation() -> Animation:
    """Time-varying geometry: a rippling sheet (morph) and a re-tessellated ball (flipbook),
    the ball also moving so renderers see motion."""
    sheet = Node("sheet", mesh=wave_mesh(0.0), material=GREEN)
    ball = Node("ball", mesh=growing_mesh(0.0), material=RED, translation=(-1.0, 0.0, 0.6))
    root = Node("morph_scene", children=[sheet, ball])
    anim = Animation(root, duration=1.0, fps=8, camera=CAMERA, lights=LIGHTS, name="morph")
    anim.bind(sheet, "mesh", wave_mesh)
    anim.bind(ball, "mesh", growing_mesh)
    anim.bind(ball, "translation", Channel([0.0, 1.0], [[-1.0, 0.0, 0.6], [1.0, 0.0, 0.6]]))
    return anim


def mover_animation() -> Animation:
    """One bright box crossing the view from left to right (for screenshot checks)."""
    box = Node("box", mesh=cuboid(0.6, center=True, name="box_mesh"),
               material=Material(color=(1.0, 0.1, 0.1), ambient=0.6, emissive=(0.6, 0.0, 0.0), name="hot"))
    root = Node("mover_scene", children=[box])
    cam = PerspectiveCamera(position=(0.0, -8.0, 0.0), target=(0.0, 0.0, 0.0), near=0.1, far=50.0)
    anim = Animation(root, duration=2.0, fps=10, camera=cam, lights=LIGHTS, name="mover",
                     background=(0.0, 0.0, 0.0))
    anim.bind(box, "translation", Channel([0.0, 2.0], [[-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]]))
    return anim


def boxes(n=3.0):
    """A row of int(n) boxes: a DOF that changes the structure, not only transforms."""
    return Node("row", children=[Node(f"b{i}", mesh=cuboid(0.2, name="small_box"), translation=(i * 0.3, 0, 0))
                                 for i in range(int(n))])


def misc_animation() -> Animation:
    """The other sources: Puppet Theater increments, a B-spline path with heading, a
    blinking node, a node with an explicit matrix, a Model whose structure changes; an
    orthographic camera and the default lights."""
    from kinegraph.motion import FollowPath, Increments
    from kinegraph.scene import OrthographicCamera

    row = Model("row", boxes)
    spin = Node("spin", mesh=cuboid(0.5, center=True, name="spin_box").with_color((0.0, 1.0, 0.0)),
                translation=(0.0, 2.0, 0.0))
    walker = Node("walker", mesh=sphere(0.2, segments=6, rings=3, name="walker_ball"), material=BLUE)
    blink = Node("blink", mesh=cuboid(0.3, name="box3"), translation=(2.0, 0.0, 0.0))
    stretched = Node("stretched", mesh=cuboid(0.3, name="box3"), matrix=np.diag([1.0, 2.0, 1.0, 1.0]))
    root = Node("misc_scene", children=[row, spin, walker, blink, stretched])
    anim = Animation(root, duration=1.3, fps=10, name="misc",
                     camera=OrthographicCamera(height=6.0, position=(0.0, -10.0, 3.0)))
    anim.bind(spin, "increments", Increments(rotation=(0.0, 0.0, 0.1), frames=10))
    anim.bind(walker, "path", FollowPath(np.array([[0, 0, 0], [1, 1, 0], [2, 0, 1], [3, 1, 0]]), orient=True))
    anim.bind(blink, "visible", lambda t: t < 0.6)
    anim.bind(row, "n", lambda t: 1.0 + 2.0 * t)
    anim.bind(stretched, "scale", Channel([0.0, 1.0], [[1, 1, 1], [2, 2, 2]]))
    return anim


def oddly_named_animation() -> Animation:
    """Quotes and a backslash in the names, and scene nodes named like the DEFs the
    VRML writer makes itself (CLOCK, CAMERA); not in ALL."""
    clock, camera = Node("CLOCK", mesh=cuboid(0.2)), Node("CAMERA", mesh=cuboid(0.2))
    cam = PerspectiveCamera(position=(5, -5, 3), target=(0, 0, 0), name='cam "1"')
    anim = Animation(Node("r", children=[clock, camera]), duration=2.0, fps=4,
                     name='my "arm" \\ x', camera=cam)
    anim.bind(clock, "translation", Channel([0, 2], [[0, 0, 0], [1, 0, 0]]))
    return anim


ALL = {"arm": arm_animation, "model": model_animation, "morph": morph_animation, "mover": mover_animation,
       "misc": misc_animation}


def tool(name: str) -> str:
    """The path of a command-line tool; fails the test (never skips) when missing."""
    found = shutil.which(name)
    assert found, (f"the tool {name!r} is not installed; the export tests need it "
                   "(Debian: assimp-utils, view3dscene, inventor-clients, xvfb, xauth)")
    return found


def run(cmd, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=120, **kw)


def copy_for(path: Path, tag: str) -> Path:
    """A private copy of a file for one tool (the tools lock the files they read)."""
    out = path.with_name(f"{path.stem}.{tag}{path.suffix}")
    shutil.copyfile(path, out)
    return out
