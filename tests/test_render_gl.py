"""The GL backend agrees with the CPU backend (mean difference < 2 levels of 255,
SSIM > 0.98). Under CI (CI=true) GL must start — the Makefile installs EGL and
Mesa — so a missing GL is a failure there, not a skip."""

from __future__ import annotations

import conftest
import numpy as np
import pytest
from conftest import IN_CI, assert_images_agree, gl_unavailable
from render_scenes import GOLDEN, golden_frame

from kinegraph.errors import RenderError
from kinegraph.render import Renderer, render
from kinegraph.render.gl_backend import gl_unavailable_reason


def test_gl_starts_under_ci_or_auto_falls_back(capfd):
    if IN_CI:
        assert gl_unavailable() is None, f"GL (EGL) must start under CI: {gl_unavailable()}"
    r = Renderer((8, 8), backend="auto")
    if gl_unavailable() is None:
        assert r.backend == "gl"
    else:
        assert r.backend == "cpu"
        assert "using the CPU renderer" in capfd.readouterr().err


def test_forcing_gl_without_it_says_why(monkeypatch):
    import kinegraph.render.gl_backend as gl_backend

    if gl_unavailable() is None:   # GL starts here: take EGL away, as a machine without it
        assert gl_unavailable_reason() is None
        monkeypatch.setattr(gl_backend, "gl_unavailable_reason", lambda: "libEGL is not installed")
    with pytest.raises(RenderError, match="GL renderer cannot start"):
        Renderer((8, 8), backend="gl")


@pytest.mark.parametrize("name", list(GOLDEN))
def test_backends_agree_at_320x240(name, gl):
    build, kwargs = GOLDEN[name]
    frame = build()
    cpu = render(frame, size=(320, 240), backend="cpu", **kwargs)
    assert_images_agree(cpu, render(frame, size=(320, 240), backend="gl", **kwargs))


@pytest.mark.parametrize("kwargs", [dict(alpha=True), dict(cull=True), dict(aa=16, shading="gouraud")])
def test_backends_agree_on_options(kwargs, gl):
    frame = golden_frame()
    cpu = render(frame, size=(120, 90), backend="cpu", **kwargs)
    assert_images_agree(cpu, render(frame, size=(120, 90), backend="gl", **kwargs))


def test_gl_renderer_keeps_uploaded_meshes(gl):
    r = Renderer((64, 48), backend="gl")
    frame = golden_frame()
    a = r.render(frame)
    uploaded = dict(r._backend._gpu)
    b = r.render(frame)
    assert np.array_equal(a, b)
    assert uploaded.keys() == r._backend._gpu.keys()
    assert all(uploaded[k] is r._backend._gpu[k] for k in uploaded)
    r.close()


def test_without_gl_auto_notes_the_fallback_and_gl_says_why(monkeypatch, capfd):
    from kinegraph.render import gl_backend

    monkeypatch.setattr(gl_backend, "gl_unavailable_reason", lambda: "libEGL is not installed")
    r = Renderer((16, 12), backend="auto")
    assert r.backend == "cpu"
    err = capfd.readouterr().err
    assert err.count("\n") == 1 and "libEGL is not installed" in err and "CPU" in err
    assert r.render(golden_frame()).shape == (12, 16, 3)
    with pytest.raises(RenderError) as exc:
        Renderer((16, 12), backend="gl")
    assert "libEGL is not installed" in str(exc.value) and "backend='cpu'" in str(exc.value)


def test_auto_draws_a_frame_with_more_lights_than_gl_takes_on_the_cpu():
    """GL's shaders take 16 lights; "auto" then draws that frame on the CPU instead of
    failing, and forcing GL says why it cannot."""
    from render_scenes import make_frame

    from kinegraph.render.gl_backend import MAX_LIGHTS
    from kinegraph.scene import PointLight

    base = golden_frame()
    lights = tuple(base.lights) + tuple(PointLight(position=(k - 8.0, -6.0, 5.0), intensity=0.05)
                                        for k in range(MAX_LIGHTS + 1 - len(base.lights)))
    frame = make_frame(list(zip(base.meshes, base.matrices, base.materials)), base.camera,
                       lights, base.background)
    cpu = render(frame, size=(40, 30), backend="cpu")
    assert np.array_equal(render(frame, size=(40, 30), backend="auto"), cpu)
    assert np.array_equal(Renderer((40, 30), backend="auto").render(frame), cpu)
    if gl_unavailable() is None:  # the fallback above is tested either way
        with pytest.raises(RenderError, match=f"at most {MAX_LIGHTS}"):
            render(frame, size=(40, 30), backend="gl")


@pytest.mark.parametrize("ci", [False, True])
def test_a_missing_gl_skips_with_its_reason_and_fails_under_ci(monkeypatch, ci):
    monkeypatch.setattr(conftest, "gl_unavailable", lambda: "libEGL is not installed")
    monkeypatch.setattr(conftest, "IN_CI", ci)
    outcome = pytest.fail.Exception if ci else pytest.skip.Exception
    with pytest.raises(outcome, match="libEGL is not installed"):
        conftest.require_gl()
