"""The last frame: films are half-open by default (loops), and include_end adds the
closing pose at t = duration — in Animation.frames, render_film and the CLI."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

import kinegraph as kg
from kinegraph.io.video import read_video
from kinegraph.motion import Channel
from kinegraph.render.api import render
from kinegraph.render.film import film_frame_count, render_film
from kinegraph.scene import Node, PerspectiveCamera

SCRIPT = """import kinegraph as kg
from kinegraph.motion import Channel
box = kg.Node('box', mesh=kg.cuboid(1.0))
animation = kg.Animation(kg.Node('root', children=[box]), duration=1.0, fps=4,
                         camera=kg.scene.PerspectiveCamera(position=(0, -12, 2)))
animation.bind(box, 'translation', Channel([0, 1], [[-3, 0, 0], [3, 0, 0]]))
"""


def sliding_box(duration=1.0, fps=4):
    box = Node("box", mesh=kg.cuboid(1.0))
    anim = kg.Animation(Node("root", children=[box]), duration=duration, fps=fps,
                        camera=PerspectiveCamera(position=(0, -12, 2)))
    anim.bind(box, "translation", Channel([0, duration], [[-3, 0, 0], [3, 0, 0]]))
    return anim


def test_frames_are_half_open_unless_the_end_is_included():
    anim = sliding_box()
    loop = list(anim.frames())
    assert [f.time for f in loop] == [0.0, 0.25, 0.5, 0.75]
    assert np.isclose(loop[-1].position("box")[0], 1.5)
    closed = list(anim.frames(include_end=True))
    assert [f.time for f in closed] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert closed[-1].index == 4 and np.isclose(closed[-1].position("box")[0], 3.0)


def test_the_closing_frame_never_shows_a_time_past_the_duration():
    anim = sliding_box(duration=0.9, fps=4)   # 3.6 frames: rounded to 4
    assert anim.frame_count == 4
    times = [f.time for f in anim.frames(include_end=True)]
    assert len(times) == 5 and times[-1] == 0.9
    assert film_frame_count(anim) == 4 and film_frame_count(anim, include_end=True) == 5


def test_render_film_ends_on_the_last_pose_with_include_end(tmp_path):
    anim = sliding_box()
    loop = render_film(anim, tmp_path / "loop", size=(32, 24), backend="cpu", progress=False)
    closed = render_film(anim, tmp_path / "closed", size=(32, 24), backend="cpu", progress=False,
                         include_end=True)
    assert read_video(loop).count == 4
    video = read_video(closed)
    assert video.count == 5
    last = list(video.frames)[-1]
    expected = render(anim.evaluate(1.0), size=(32, 24), backend="cpu")
    assert np.array_equal(last, expected)
    assert not np.array_equal(list(read_video(loop).frames)[-1], expected)


def test_the_cli_takes_include_end_for_render_and_preview(tmp_path):
    script = tmp_path / "slide.py"
    script.write_text(SCRIPT)
    for command, out in (("render", tmp_path / "film"), ("preview", tmp_path / "p.gif")):
        for extra, count in (((), 4), (("--include-end",), 5)):
            result = subprocess.run([sys.executable, "-m", "kinegraph", command, str(script), "-o",
                                     str(out), "--size", "32x24", "--quiet", "--backend", "cpu",
                                     *extra], capture_output=True, text=True, timeout=600)
            assert result.returncode == 0, result.stderr
            assert read_video(out).count == count, (command, extra)
