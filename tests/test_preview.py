"""``kinegraph preview``: which moments of the film the preview shows."""

import numpy as np
import pytest
from PIL import Image

from kinegraph.cli.main import main

SCRIPT = """\
import kinegraph as kg

LOG = {log!r}


def rise(t):
    with open(LOG, "a") as f:  # the times the preview evaluates, one a line
        f.write(f"{{t!r}}\\n")
    return [0.0, 0.0, t]


box = kg.Node("box", mesh=kg.cuboid((1.0, 1.0, 1.0)))
# a fixed camera: the automatic one would evaluate the motion at times of its own
camera = kg.PerspectiveCamera(fov=0.8, position=(0.0, -40.0, 5.0), target=(0.0, 0.0, 5.0))
animation = kg.Animation(kg.Node("root", children=[box]), duration={duration}, fps=24,
                         camera=camera)
animation.bind(box, "translation", rise)
"""


def preview_times(tmp_path, duration, *options):
    log = tmp_path / "times.txt"
    script = tmp_path / "rise.py"
    script.write_text(SCRIPT.format(log=str(log), duration=duration))
    gif = tmp_path / "rise.gif"
    assert main(["preview", str(script), "-o", str(gif), "--quiet", "--size", "64x48",
                 *options]) == 0
    with Image.open(gif) as g:
        frames = g.n_frames
    return sorted({float(t) for t in log.read_text().split()}), frames


def test_span_all_samples_24_frames_across_the_whole_film(tmp_path):
    times, frames = preview_times(tmp_path, 10.0, "--span", "all")
    assert frames == 24 and len(times) == 24
    assert times[0] == 0.0 and times[-1] > 9.0  # the end of the film is shown
    steps = np.diff(times)
    assert np.allclose(steps, 10.0 / 24, rtol=1e-3)  # evenly spread


def test_the_default_span_stays_the_first_24_frames(tmp_path):
    times, frames = preview_times(tmp_path, 10.0)
    assert frames == 24 and len(times) == 24
    assert np.allclose(times, np.arange(24) / 24)


def test_span_all_of_a_short_film_is_every_frame(tmp_path):
    times, frames = preview_times(tmp_path, 0.5, "--span", "all")
    assert frames == 12 and np.allclose(times, np.arange(12) / 24)


@pytest.mark.parametrize("option", [["--frames", "0:10"], ["--fps", "12"]])
def test_span_all_with_its_own_frame_choice_is_one_line(tmp_path, capsys, option):
    script = tmp_path / "none.py"
    script.write_text("raise SystemExit('the script must not run')\n")
    assert main(["preview", str(script), "--span", "all", *option]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option[0] in err[0] and "--span all" in err[0], err
