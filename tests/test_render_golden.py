"""Golden images: the CPU backend must reproduce them exactly, the GL backend
within the agreement tolerance (mean difference < 2/255 levels, SSIM > 0.98)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_images_agree
from make_golden import golden_path
from PIL import Image
from render_scenes import GOLDEN, GOLDEN_SIZE

from kinegraph.render import Renderer, gl_backend, render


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


@pytest.mark.parametrize("name", list(GOLDEN))
def test_gl_matches_golden_within_tolerance(name, gl):
    build, kwargs = GOLDEN[name]
    image = render(build(), size=GOLDEN_SIZE, backend="gl", **kwargs)
    assert_images_agree(image, _golden(name))


@pytest.mark.parametrize("name", list(GOLDEN)[:2])
def test_auto_without_gl_reproduces_golden_on_the_cpu(name, monkeypatch, capfd):
    monkeypatch.setattr(gl_backend, "gl_unavailable_reason", lambda: "no GL in this test")
    build, kwargs = GOLDEN[name]
    renderer = Renderer(GOLDEN_SIZE, backend="auto", **kwargs)
    assert renderer.backend == "cpu" and "no GL in this test" in capfd.readouterr().err
    assert np.array_equal(renderer.render(build()), _golden(name))
