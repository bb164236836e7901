"""Bad input to the renderer: one clear RenderError naming what would be valid."""

from __future__ import annotations

import numpy as np
import pytest
from render_scenes import golden_frame, make_frame, quad

from kinegraph.errors import KinegraphError, RenderError
from kinegraph.render import SHADING_MODES, Renderer, render
from kinegraph.scene import Material


@pytest.mark.parametrize("size", [(0, 10), (10, 0), (-4, 3), (3.5, 2), "640x480", (1, 2, 3)])
def test_bad_size(size):
    with pytest.raises(RenderError) as err:
        render(golden_frame(), size=size, backend="cpu")
    assert "size" in str(err.value) and "pixels" in str(err.value)


def test_unknown_shading_lists_the_valid_ones():
    with pytest.raises(RenderError) as err:
        render(golden_frame(), size=(8, 8), shading="toon", backend="cpu")
    message = err.value.one_line()
    assert "'toon'" in message
    assert all(mode in message for mode in SHADING_MODES)


def test_unknown_backend():
    with pytest.raises(RenderError) as err:
        Renderer((8, 8), backend="vulkan")
    assert "'vulkan'" in str(err.value) and "auto, cpu, gl" in str(err.value)


@pytest.mark.parametrize("aa", [0, 2, 8, 3.0, True, "4"])
def test_bad_antialiasing(aa):
    with pytest.raises(RenderError) as err:
        render(golden_frame(), size=(8, 8), aa=aa, backend="cpu")
    assert "1, 4 and 16" in str(err.value)


def test_bad_line_colour():
    with pytest.raises(RenderError, match="line_color"):
        render(golden_frame(), size=(8, 8), shading="wireframe", line_color=(2, 0, 0),
               backend="cpu")


def test_frame_without_camera():
    frame = golden_frame()
    frame.camera = None
    with pytest.raises(RenderError, match="camera"):
        render(frame, size=(8, 8), backend="cpu")


def test_bad_background_and_singular_matrix():
    frame = golden_frame()
    frame.background = (1, 2)
    with pytest.raises(RenderError, match="background"):
        render(frame, size=(8, 8), backend="cpu")
    flat = make_frame([(quad(), np.diag([1.0, 1.0, 0.0, 1.0]), Material())], golden_frame().camera, [])
    with pytest.raises(RenderError, match="singular"):
        render(flat, size=(8, 8), backend="cpu")


def test_errors_are_kinegraph_errors_on_one_line():
    with pytest.raises(KinegraphError) as err:
        render(golden_frame(), size=(0, 0))
    assert "\n" not in err.value.one_line()


def test_empty_frame_renders_background():
    frame = make_frame([], golden_frame().camera, [], background=(0.0, 0.5, 1.0))
    img = render(frame, size=(4, 3), backend="cpu")
    assert np.all(img == np.array([0, 128, 255], np.uint8))


@pytest.mark.parametrize("thing", [None, "frame", 3.0])
def test_not_a_frame(thing):
    """Something other than a Frame is named, not an AttributeError from inside."""
    for draw in (lambda: render(thing, size=(8, 8), backend="cpu"),
                 lambda: Renderer((8, 8), backend="cpu").render(thing)):
        with pytest.raises(RenderError, match=f"given a {type(thing).__name__}; expected a Frame"):
            draw()
