"""The command line: scripts, one-line errors with exit code 2, info, stills, films."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def kinegraph(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "kinegraph", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def assert_one_line_error(result, *words):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_help_lists_commands_and_loads_nothing_heavy():
    result = kinegraph("--help")
    assert result.returncode == 0
    for command in ("render", "preview", "still", "info", "export", "storyboard", "conjugate"):
        assert command in result.stdout
    # fast start means no heavy module is imported just to parse the command line
    probe = subprocess.run([sys.executable, "-c", "import sys, kinegraph.cli.main as m; "
                            "m.build_parser(); print(sorted(k for k in ('numba', 'sympy', 'av', "
                            "'manifold3d', 'moderngl', 'trimesh') if k in sys.modules))"],
                           capture_output=True, text=True)
    assert probe.stdout.strip() == "[]"


def test_info_reports_nodes_dofs_frames_triangles():
    result = kinegraph("info", EXAMPLES / "arm.py", "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert info["frames"] == 72 and info["duration"] == 3.0
    assert set(info["dofs"]) == {"arm.a1", "arm.a2", "arm.a3"}
    from kinegraph.geometry import cylinder, disc

    # four rods of 12 triangles, the table and the hub
    table, hub = disc(80.0, 96), cylinder(2.5, 2.2, 32)
    assert info["triangles"] == 4 * 12 + table.triangle_count + hub.triangle_count
    assert info["drawn"] == 6


def test_script_with_syntax_error(tmp_path):
    script = tmp_path / "broken.py"
    script.write_text("import kinegraph as kg\nanimation = (\n")
    assert_one_line_error(kinegraph("info", script), "broken.py:", "syntax error")


def test_script_raising_reports_file_and_line(tmp_path):
    script = tmp_path / "raises.py"
    script.write_text("x = 1\n\nraise ValueError('no good')\n")
    assert_one_line_error(kinegraph("info", script), "raises.py:3", "ValueError", "no good")


def test_script_without_animation_lists_its_names(tmp_path):
    script = tmp_path / "empty.py"
    script.write_text("import kinegraph as kg\nscene = kg.Node('root')\nspeed = 3\n")
    assert_one_line_error(kinegraph("info", script), "no Animation named 'animation'", "scene", "speed")


def test_choose_among_several_animations(tmp_path):
    script = tmp_path / "two.py"
    script.write_text("import kinegraph as kg\na = kg.Animation(kg.Node('r'), duration=1)\n"
                      "b = kg.Animation(kg.Node('r'), duration=2)\n")
    assert_one_line_error(kinegraph("info", script), "defines the Animations a, b", "--name")
    result = kinegraph("info", script, "--name", "b", "--json")
    assert json.loads(result.stdout)["duration"] == 2


def test_missing_script():
    assert_one_line_error(kinegraph("info", "no/such/script.py"), "not found")


@pytest.mark.parametrize("args, words", [
    (["--size", "0x100"], ["--size", "positive"]),
    (["--size", "big"], ["--size", "WIDTHxHEIGHT"]),
    (["--shading", "toon"], ["toon", "flat, gouraud, phong, wireframe, hidden-line"]),
    (["--frames", "10:10"], ["--frames", "selects no frames", "0:72"]),
    (["--aa", "3"], ["--aa", "1, 4 and 16"]),
    (["--backend", "vulkan"], ["vulkan", "auto, cpu, gl"]),
])
def test_bad_render_options(args, words, tmp_path):
    result = kinegraph("render", EXAMPLES / "arm.py", "-o", tmp_path / "x.mp4", *args)
    assert_one_line_error(result, *words)


def test_unknown_option_is_one_line():
    assert_one_line_error(kinegraph("render", "--bogus"), "error")


def test_still_and_preview(tmp_path):
    import numpy as np
    from PIL import Image

    png = tmp_path / "arm.png"
    result = kinegraph("still", EXAMPLES / "arm.py", "--time", "1.5", "-o", png, "--size", "160x120")
    assert result.returncode == 0, result.stderr
    image = Image.open(png)
    assert image.size == (160, 120)
    assert len(np.unique(np.asarray(image.convert("RGB")).reshape(-1, 3), axis=0)) > 20  # shaded, not blank

    gif = tmp_path / "arm.gif"
    result = kinegraph("preview", EXAMPLES / "vase.py", "-o", gif, "--quiet")
    assert result.returncode == 0, result.stderr
    g = Image.open(gif)
    assert g.n_frames == 24 and g.info.get("loop") == 0

    assert_one_line_error(kinegraph("still", EXAMPLES / "arm.py", "--time", "99", "-o", png),
                          "--time 99", "0 to 3")


def test_render_film_reads_back(tmp_path):
    import av
    import numpy as np

    out = tmp_path / "arm.mp4"
    result = kinegraph("render", EXAMPLES / "arm.py", "-o", out, "--frames", "0:12",
                       "--size", "160x120", "--quiet", "--fps", "12")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("arm.mp4")
    with av.open(str(out)) as container:
        stream = container.streams.video[0]
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(stream)]
        assert float(stream.average_rate) == 12
    assert len(frames) == 12 and frames[0].shape == (120, 160, 3)
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 0.5  # the arm moved


def test_fps_resamples_the_whole_film_and_the_frame_range(tmp_path):
    """--fps changes the frame count (the film keeps its duration): the default range
    is the whole film at that rate, and --frames counts frames at that rate."""
    from kinegraph.io.video import read_video

    script = tmp_path / "tiny.py"
    script.write_text("import kinegraph as kg\n"
                      "box = kg.Node('box', mesh=kg.cuboid(1.0))\n"
                      "animation = kg.Animation(box, duration=1.0, fps=8)\n")
    slow = tmp_path / "slow.gif"
    result = kinegraph("render", script, "-o", slow, "--fps", "4", "--size", "32x24", "--quiet",
                       "--backend", "cpu")
    assert result.returncode == 0, result.stderr
    assert read_video(slow).count == 4
    fast = tmp_path / "fast"
    result = kinegraph("render", script, "-o", fast, "--fps", "16", "--frames", "10:", "--size",
                       "32x24", "--quiet", "--backend", "cpu")
    assert result.returncode == 0, result.stderr
    assert read_video(fast).count == 6


def test_conjugate_output_under_a_file_is_a_one_line_error_before_solving(tmp_path):
    """-o whose folder is a file: one line naming it, exit 2 (not a traceback after the
    solve)."""
    blocker = tmp_path / "notes.txt"
    blocker.write_text("a file, not a folder")
    result = kinegraph("conjugate", ROOT / "examples" / "conjugate" / "disc_cam.toml",
                       "-o", blocker / "cam.stl", "--grid", "8", "4")
    assert_one_line_error(result, "notes.txt", "is a file, not a folder")


# ------------------------------------------- output folders, bad targets, user errors
TINY = ("import kinegraph as kg\n"
        "box = kg.Node('box', mesh=kg.cuboid(1.0))\n"
        "animation = kg.Animation(box, duration=0.5, fps=8)\n")


def test_every_command_creates_a_missing_folder_and_says_so(tmp_path):
    script = tmp_path / "tiny.py"
    script.write_text(TINY)
    fast = ["--size", "32x24", "--backend", "cpu"]
    result = kinegraph("render", script, *fast, "--quiet", cwd=tmp_path)  # default out/tiny.mp4
    assert result.returncode == 0, result.stderr
    assert result.stderr == "kinegraph: created folder out/\n"
    assert (tmp_path / "out" / "tiny.mp4").is_file()
    for args, made in ((["still", script, "-o", tmp_path / "a" / "b" / "x.png", *fast], "a"),
                       (["preview", script, "-o", tmp_path / "p" / "x.gif", "--quiet", *fast], "p"),
                       (["render", script, "-o", tmp_path / "s" / "frames/", "--quiet", *fast], "s")):
        result = kinegraph(*args)
        assert result.returncode == 0, result.stderr
        assert result.stderr == f"kinegraph: created folder {tmp_path / made}/\n"
    assert len(list((tmp_path / "s" / "frames").glob("frame_*.png"))) == 4
    board = ROOT / "examples" / "luxo_storyboard.toml"
    result = kinegraph("storyboard", board, "--dot", tmp_path / "d" / "luxo.dot")
    assert result.returncode == 0, result.stderr
    assert result.stderr == f"kinegraph: created folder {tmp_path / 'd'}/\n"
    assert (tmp_path / "d" / "luxo.dot").read_text().startswith("digraph")


def test_an_unwritable_target_fails_before_the_first_frame(tmp_path):
    marker = tmp_path / "evaluated"
    script = tmp_path / "watch.py"
    script.write_text(TINY + f"def z(t):\n    open({str(marker)!r}, 'w').close()\n"
                      "    return [0, 0, t]\nanimation.bind(box, 'translation', z)\n")
    result = kinegraph("render", script, "-o", "/proc/x.mp4", "--size", "32x24", "--quiet",
                       "--backend", "cpu")
    assert_one_line_error(result, "cannot write '/proc/x.mp4'")
    assert not marker.exists()  # no frame was evaluated


def test_an_error_in_a_bound_function_is_one_line_with_time_frame_and_line(tmp_path):
    script = tmp_path / "bug.py"
    # at 10 fps (frame 3: t = 0.3 s); the automatic camera, framing every frame, leaves
    # out the times that fail, so the error is the film's own, at frame 3
    script.write_text(TINY.replace("fps=8", "fps=10") + "def z(t):\n    if abs(t - 0.3) < 1e-9:\n"
                      "        raise KeyError('wing')\n    return [0, 0, t]\n"
                      "animation.bind(box, 'translation', z)\n")
    out = tmp_path / "bug.mp4"
    result = kinegraph("render", script, "-o", out, "--size", "32x24", "--quiet", "--backend", "cpu")
    assert_one_line_error(result, "bug.py:6: t = 0.3 s (frame 3): KeyError: 'wing'",
                          "nothing written")
    assert not out.exists() and list(tmp_path.iterdir()) == [script]
    result = kinegraph("still", script, "--time", "0.3", "-o", tmp_path / "x.png",
                       "--size", "32x24", "--backend", "cpu")
    assert_one_line_error(result, "bug.py:6: t = 0.3 s: KeyError")
    debug = kinegraph("--debug", "info", tmp_path / "missing.py")
    assert debug.returncode == 2 and debug.stderr.startswith("Traceback")
    debug = kinegraph("still", script, "--time", "0.3", "-o", tmp_path / "x.png", "--debug",
                      "--size", "32x24", "--backend", "cpu")
    assert debug.returncode == 2 and "Traceback" in debug.stderr and "raise KeyError" in debug.stderr
