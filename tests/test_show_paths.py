"""--show-paths: motion paths drawn over the picture — the curve, its control points
and polygon, and a tick per frame — the same overlay from both backends."""

from __future__ import annotations

import numpy as np
from conftest import require_gl

import kinegraph as kg
from kinegraph.cli.main import main
from kinegraph.motion import BSpline, FollowPath
from kinegraph.render import overlay
from kinegraph.render.film import render_still
from kinegraph.render.onion import superimpose

# three control points crowd in the middle: the node slows down there
CONTROL = [[-6, -2, 0], [-3, 2, 0], [-2.5, 1.6, 0], [-2, 1.2, 0], [3, -2, 0], [6, 2, 0]]

SCRIPT = f"""
import kinegraph as kg
from kinegraph.motion import BSpline, FollowPath
box = kg.Node("box", mesh=kg.cuboid((0.6, 0.6, 0.6), center=True))
stage = kg.Node("stage", children=[kg.Node("lift", translation=(0, 0, 1), children=[box])])
animation = kg.Animation(stage, fps=12, duration=2.0,
                         camera=kg.PerspectiveCamera(position=(0, -14, 10), target=(0, 0, 0)))
animation.bind(box, "path", FollowPath(BSpline({CONTROL})))
"""


def scene():
    box = kg.Node("box", mesh=kg.cuboid((0.6, 0.6, 0.6), center=True))
    lift = kg.Node("lift", translation=(0, 0, 1), children=[box])   # the path is in lift's space
    animation = kg.Animation(kg.Node("stage", children=[lift]), fps=12, duration=2.0,
                             camera=kg.PerspectiveCamera(position=(0, -14, 10), target=(0, 0, 0)))
    animation.bind(box, "path", FollowPath(BSpline(CONTROL)))
    return animation


def pixel_of(animation, point, size=(320, 240)):
    cam = animation.camera
    clip = cam.projection_matrix(size[0] / size[1]) @ cam.view_matrix @ np.append(point, 1.0)
    ndc = clip[:2] / clip[3]
    return int((ndc[0] * 0.5 + 0.5) * size[0]), int((0.5 - ndc[1] * 0.5) * size[1])


def test_the_overlay_holds_the_curve_control_points_and_a_tick_per_frame():
    animation = scene()
    (path,) = overlay.path_overlays(animation)
    assert path.parent_paths == ("stage/lift",)
    assert path.control.tolist() == CONTROL
    assert len(path.ticks) == 25                      # frames 0 … 24 at 12 fps over 2 s
    assert path.ticks[0].tolist() == CONTROL[0] and path.ticks[-1].tolist() == CONTROL[-1]
    steps = np.linalg.norm(np.diff(path.ticks, axis=0), axis=1)
    near_cluster = np.linalg.norm(path.ticks[1:] - [-2.5, 1.6, 0], axis=1).argmin()
    assert steps[near_cluster] < 0.6 * steps.max()    # the ticks crowd where the points do


def test_a_still_shows_the_control_points_where_they_project():
    animation = scene()
    plain = render_still(animation, 1.0, size=(320, 240), backend="cpu")
    shown = render_still(animation, 1.0, size=(320, 240), backend="cpu", show_paths=True)
    for point in CONTROL:
        x, y = pixel_of(animation, np.add(point, (0, 0, 1)))   # lifted by the parent
        assert tuple(shown[y, x]) == overlay.POINT_COLOR
    changed = np.any(shown != plain, axis=2)
    assert 0.005 < changed.mean() < 0.2                 # lines and dots, not a flood
    colours = {overlay.CURVE_COLOR, overlay.POLYGON_COLOR, overlay.POINT_COLOR, overlay.TICK_COLOR}
    assert {tuple(c) for c in shown[changed].tolist()} <= colours   # drawn over, in its colours


def test_both_backends_draw_the_same_overlay():
    require_gl()
    animation = scene()
    images = [render_still(animation, 0.5, size=(320, 240), backend=b, show_paths=True)
              for b in ("cpu", "gl")]
    masks = [np.all(img == overlay.POINT_COLOR, axis=2) | np.all(img == overlay.CURVE_COLOR, axis=2)
             for img in images]
    assert masks[0].sum() > 100 and np.array_equal(masks[0], masks[1])


def test_superimposed_key_frames_show_the_paths():
    animation = scene()
    plain = superimpose(animation, [0.0, 1.0, 2.0], size=(320, 240), backend="cpu")
    shown = superimpose(animation, [0.0, 1.0, 2.0], size=(320, 240), backend="cpu", show_paths=True)
    x, y = pixel_of(animation, np.add(CONTROL[4], (0, 0, 1)))
    assert tuple(shown[y, x]) == overlay.POINT_COLOR and tuple(plain[y, x]) != overlay.POINT_COLOR


def test_cli_show_paths_on_render_and_still(tmp_path):
    script = tmp_path / "walk.py"
    script.write_text(SCRIPT)
    assert main(["still", str(script), "--time", "1", "--show-paths", "--size", "160x120",
                 "--backend", "cpu", "-o", str(tmp_path / "s.png")]) == 0
    assert main(["render", str(script), "--show-paths", "--size", "160x120", "--backend", "cpu",
                 "--frames", "0:3", "--quiet", "-o", str(tmp_path) + "/film/"]) == 0
    assert main(["render", str(script), "--size", "160x120", "--backend", "cpu",
                 "--frames", "0:3", "--quiet", "-o", str(tmp_path) + "/plain/"]) == 0
    from PIL import Image

    a = np.asarray(Image.open(tmp_path / "film" / "frame_0001.png"))
    b = np.asarray(Image.open(tmp_path / "plain" / "frame_0001.png"))
    assert np.any(np.all(a == overlay.CURVE_COLOR, axis=2)) and not np.any(np.all(b == overlay.CURVE_COLOR, axis=2))
