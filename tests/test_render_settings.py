"""Render settings declared by a script (fades, size, shading, …), the command line
overriding them, and the wireframe that draws every triangle edge."""

import numpy as np
import pytest
from PIL import Image

import kinegraph as kg
from kinegraph.cli.main import main
from kinegraph.errors import RenderError
from kinegraph.io.video import read_video
from kinegraph.render import Renderer, RenderSettings, render
from kinegraph.render.film import render_film, render_still

SCRIPT = """\
import kinegraph as kg

box = kg.Node("box", mesh=kg.cuboid((1.0, 1.0, 1.0), center=True))
animation = kg.Animation(kg.Node("root", children=[box]), duration=1.0, fps=12,
                         background=(1.0, 1.0, 1.0), {settings})
animation.bind(box, "translation", lambda t: [0.0, 0.0, 0.2 * t])
"""


def script_file(tmp_path, settings):
    path = tmp_path / "lit.py"
    path.write_text(SCRIPT.format(settings=settings))
    return path


def frames_of(path):
    return list(read_video(path).frames)


def scene_animation(**settings):
    box = kg.Node("box", mesh=kg.cuboid((1.0, 1.0, 1.0), center=True))
    return kg.Animation(kg.Node("root", children=[box]), duration=1.0, fps=12,
                        background=(1.0, 1.0, 1.0), **settings)


# ------------------------------------------------------------- declaring
def test_an_animation_keeps_its_settings_checked():
    a = scene_animation(size=[96.0, 64], shading="flat", fade_in=3,
                        render_settings=RenderSettings(aa=4, fade_in=1))
    s = a.render_settings
    assert s.size == (96, 64) and s.shading == "flat" and s.aa == 4
    assert s.fade_in == 3  # the keyword is laid over the object
    assert s.resolved(aa=1)["aa"] == 1 and s.resolved()["fade_out"] == 0
    assert scene_animation().render_settings == RenderSettings()


@pytest.mark.parametrize("settings, words", [
    ({"size": (0, 10)}, ["size", "positive"]),
    ({"aa": 3}, ["aa", "1, 4 and 16"]),
    ({"shading": "toon"}, ["shading", "wireframe"]),
    ({"fade_in": -2}, ["fade_in", "frames"]),
    ({"fade_color": "mauve"}, ["fade_color", "colour"]),
    ({"edges": "some"}, ["edges", "feature, all"]),
    ({"fadein": 3}, ["'fadein'", "fade_in"]),
    ({"render_settings": 5}, ["render_settings", "RenderSettings"]),
])
def test_invalid_settings_fail_at_construction_in_one_line(settings, words):
    with pytest.raises(RenderError) as info:
        scene_animation(**settings)
    message = str(info.value)
    assert "\n" not in message and "animation 'animation'" in message
    for w in words:
        assert w in message, message


# ------------------------------------------------------------- honoured
def test_render_film_honours_the_script_settings_unless_given(tmp_path):
    a = scene_animation(size=(48, 32), fade_in=4, shading="flat")
    out = render_film(a, tmp_path / "f", progress=False)
    frames = frames_of(out)
    assert len(frames) == 12 and frames[0].shape == (32, 48, 3)
    assert frames[0].max() == 0               # a fade-in from black starts black
    assert frames[5].max() == 255             # past the fade: the white background
    given = frames_of(render_film(a, tmp_path / "g", size=(40, 30), fade_in=0, progress=False))
    assert given[0].shape == (30, 40, 3) and given[0].max() == 255


def test_render_still_honours_the_script_size():
    a = scene_animation(size=(36, 20), shading="wireframe")
    assert render_still(a, 0.5).shape == (20, 36, 3)
    assert render_still(a, 0.5, size=(10, 8)).shape == (8, 10, 3)


def test_cli_render_uses_the_script_settings(tmp_path):
    script = script_file(tmp_path, 'size=(64, 40), fade_out=3, fade_color="red"')
    out = tmp_path / "film/"
    assert main(["render", str(script), "-o", str(out), "--quiet"]) == 0
    frames = frames_of(out)
    assert frames[0].shape == (40, 64, 3)
    assert tuple(frames[-1][0, 0]) != (255, 255, 255)           # fading to red
    assert frames[-1][..., 0].min() >= 200 and frames[-1][..., 1].max() < 255
    assert tuple(frames[0][0, 0]) == (255, 255, 255)            # no fade-in


def test_cli_options_override_the_script_settings(tmp_path):
    script = script_file(tmp_path, 'size=(64, 40), fade_in=6, shading="flat"')
    out = tmp_path / "film/"
    assert main(["render", str(script), "-o", str(out), "--quiet", "--size", "32x24",
                 "--fade-in", "0"]) == 0
    frames = frames_of(out)
    assert frames[0].shape == (24, 32, 3) and frames[0].max() == 255


def test_cli_still_and_preview_honour_the_script_size(tmp_path):
    script = script_file(tmp_path, 'size=(80, 40), shading="flat", aa=1')
    png = tmp_path / "still.png"
    assert main(["still", str(script), "-o", str(png)]) == 0
    assert Image.open(png).size == (80, 40)
    assert main(["still", str(script), "-o", str(png), "--size", "20x10"]) == 0
    assert Image.open(png).size == (20, 10)
    gif = tmp_path / "preview.gif"
    assert main(["preview", str(script), "-o", str(gif), "--quiet"]) == 0
    assert Image.open(gif).size == (80, 40)  # already inside the preview's 320×240


def test_preview_scales_a_big_script_size_down_keeping_its_shape(tmp_path):
    script = script_file(tmp_path, "size=(1280, 720)")
    gif = tmp_path / "preview.gif"
    assert main(["preview", str(script), "-o", str(gif), "--quiet", "--frames", "0:2"]) == 0
    assert Image.open(gif).size == (320, 180)


def test_a_script_fade_longer_than_the_film_is_one_line(tmp_path, capsys):
    script = script_file(tmp_path, "fade_in=50")
    assert main(["render", str(script), "-o", str(tmp_path / "x/"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fade-in of 50 frames" in err[0]


def test_matte_lays_the_film_over_a_picture(tmp_path):
    picture = np.zeros((24, 32, 3), dtype=np.uint8)
    picture[..., 2] = 200
    Image.fromarray(picture).save(tmp_path / "under.png")
    a = scene_animation(size=(32, 24), matte=str(tmp_path / "under.png"))
    frames = frames_of(render_film(a, tmp_path / "m", frames=(0, 1), progress=False))
    assert tuple(frames[0][0, 0]) == (0, 0, 200)   # the corner: the picture shows through
    with pytest.raises(RenderError, match="no such file"):
        render_film(scene_animation(matte=str(tmp_path / "none.mp4")), tmp_path / "n",
                    progress=False)


# ------------------------------------------------------------- every edge
def flat_grid_frame():
    grid = kg.Node("grid", mesh=kg.grid(4.0, 4.0, 8, 8))
    camera = kg.PerspectiveCamera(fov=0.9, position=(0.0, 0.0, 8.0), target=(0.0, 0.0, 0.0),
                                  up=(0.0, 1.0, 0.0))
    a = kg.Animation(kg.Node("root", children=[grid]), duration=1.0, camera=camera,
                     background=(1.0, 1.0, 1.0))
    return a.evaluate(0.0)


def line_pixels(image):
    return int((image.min(axis=2) < 128).sum())


@pytest.mark.parametrize("shading", ["wireframe", "hidden-line"])
def test_edges_all_draws_the_grid_of_a_flat_subdivided_face(shading):
    frame = flat_grid_frame()
    feature = render(frame, size=(160, 160), shading=shading, backend="cpu")
    every = render(frame, size=(160, 160), shading=shading, backend="cpu", edges="all")
    # the default draws the outline only; "all" the 8×8 grid and its diagonals
    assert line_pixels(feature) > 0
    assert line_pixels(every) > 4 * line_pixels(feature)
    renderer = Renderer(size=(160, 160), shading=shading, backend="cpu", edges="all")
    try:
        assert np.array_equal(renderer.render(frame), every)
    finally:
        renderer.close()


def test_edges_must_be_feature_or_all():
    with pytest.raises(RenderError, match="feature, all"):
        Renderer(size=(8, 8), backend="cpu", edges="most")


def test_cli_preview_edges_all(tmp_path):
    script = tmp_path / "grid.py"
    script.write_text(
        "import kinegraph as kg\n"
        "grid = kg.Node('grid', mesh=kg.grid(4.0, 4.0, 8, 8))\n"
        "camera = kg.PerspectiveCamera(fov=0.9, position=(0.0, 0.0, 8.0), "
        "target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0))\n"
        "animation = kg.Animation(kg.Node('root', children=[grid]), duration=1.0, "
        "camera=camera, background=(1.0, 1.0, 1.0))\n")
    counts = {}
    for edges in ("feature", "all"):
        gif = tmp_path / f"{edges}.gif"
        assert main(["preview", str(script), "-o", str(gif), "--quiet", "--frames", "0:1",
                     "--size", "160x160", "--backend", "cpu", "--edges", edges]) == 0
        counts[edges] = line_pixels(np.asarray(Image.open(gif).convert("RGB")))
    assert counts["all"] > 4 * counts["feature"] > 0


@pytest.mark.parametrize("shading", ["wireframe", "hidden-line"])
def test_gl_draws_every_edge_too(shading, gl):
    frame = flat_grid_frame()
    feature = render(frame, size=(160, 160), shading=shading, backend="gl")
    every = render(frame, size=(160, 160), shading=shading, backend="gl", edges="all")
    assert line_pixels(every) > 4 * line_pixels(feature) > 0
    cpu = render(frame, size=(160, 160), shading=shading, backend="cpu", edges="all")
    assert abs(line_pixels(every) - line_pixels(cpu)) < 0.1 * line_pixels(cpu)


@pytest.mark.parametrize("option, words", [
    (["--edges", "most"], ["--edges 'most'", "feature, all"]),
    (["--line-color", "2,0,0"], ["--line-color", "[0, 1]"]),
    (["--fade-color", "mauve"], ["--fade-color", "colour name"]),
])
def test_bad_look_options_are_one_line_before_the_script_runs(tmp_path, capsys, option, words):
    script = tmp_path / "never.py"
    script.write_text("raise SystemExit('the script ran')\n")
    assert main(["render", str(script), "-o", str(tmp_path / "x.mp4"), "--quiet", *option]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    for w in words:
        assert w in err[0], err[0]


def test_still_lays_itself_over_the_script_matte(tmp_path):
    picture = np.zeros((20, 30, 3), dtype=np.uint8)
    picture[..., 1] = 150
    Image.fromarray(picture).save(tmp_path / "under.png")
    script = script_file(tmp_path, f"size=(30, 20), matte={str(tmp_path / 'under.png')!r}")
    png = tmp_path / "still.png"
    assert main(["still", str(script), "-o", str(png), "--time", "0.5"]) == 0
    still = np.asarray(Image.open(png).convert("RGB"))
    assert tuple(still[0, 0]) == (0, 150, 0)            # the picture, where the scene is empty
    assert tuple(still[10, 15]) != (0, 150, 0)          # the box in the middle
