"""Golden images: the CPU backend must reproduce them exactly, the GL backend
within the agreement tolerance (mean difference < 2/255 levels, SSIM > 0.98)."""

from __future__ import annotations

import functools
import os

import numpy as np
import pytest
from make_golden import golden_path
from PIL import Image
from render_scenes import GOLDEN, GOLDEN_SIZE

from kinegraph.render import Renderer, render
from kinegraph.render.compare import mean_difference, ssim


def _golden(name):
    return np.asarray(Image.open(golden_path(name)))


@pytest.mark.parametrize("name", list(GOLDEN))
def test_cpu_matches_golden_exactly(name):
    build, kwargs = GOLDEN[name]
    image = render(build(), size=GOLDEN_SIZE, backend="cpu", **kwargs)
    golden = _golden(name)
    assert image.shape == golden.shape == (GOLDEN_SIZE[1], GOLDEN_SIZE[0], 3)
    differing = int(np.count_nonzero(np.any(image != golden, axis=-1)))
    assert differing == 0, f"{differing} pixels differ from tests/golden/render-{name}.png"


def test_golden_images_are_not_blank():
    for name in GOLDEN:
        g = _golden(name)
        assert len(np.unique(g.reshape(-1, 3), axis=0)) > 20, name


@functools.lru_cache(maxsize=1)
def gl_renderer_or_none():
    """A GL renderer, or None where GL cannot start. Under CI (CI=true) GL must
    start: the Makefile installs EGL/Mesa, so failing to is a failure."""
    from kinegraph.errors import RenderError

    try:
        return Renderer(GOLDEN_SIZE, backend="gl")
    except RenderError:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            raise
        return None


@pytest.mark.parametrize("name", list(GOLDEN))
def test_gl_matches_golden_within_tolerance(name, capfd):
    if gl_renderer_or_none() is None:
        # no GL here (and not CI): "auto" must then fall back to the CPU, saying so
        build, kwargs = GOLDEN[name]
        image = render(build(), size=GOLDEN_SIZE, backend="auto", **kwargs)
        assert np.array_equal(image, _golden(name))
        return
    build, kwargs = GOLDEN[name]
    image = render(build(), size=GOLDEN_SIZE, backend="gl", **kwargs)
    golden = _golden(name)
    assert image.shape == golden.shape
    assert mean_difference(image, golden) < 2.0
    assert ssim(image, golden) > 0.98
