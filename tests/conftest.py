"""Helpers shared by the test files: where the examples are, whether GL can start,
and how two renderings are compared.

GL tests call :func:`require_gl` (or take the ``gl`` fixture): where GL cannot start
they are skipped with the reason, never passed silently; under CI (``CI=true``, where
the Makefile installs EGL and Mesa) a GL that cannot start fails them instead.
"""

from __future__ import annotations

import functools
import os
import runpy
from pathlib import Path

import pytest

from kinegraph.errors import RenderError
from kinegraph.render import Renderer
from kinegraph.render.compare import mean_difference, ssim

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")

# GL and CPU renderings of one frame agree within these (levels of 255; SSIM 0–1).
MAX_MEAN_DIFFERENCE = 2.0
MIN_SSIM = 0.98


@functools.lru_cache(maxsize=1)
def gl_unavailable() -> str | None:
    """Why the GL renderer cannot start on this machine, or None when it can."""
    try:
        Renderer((8, 8), backend="gl").close()
    except RenderError as exc:
        return exc.one_line()
    return None


def unavailable(what: str, reason: str) -> None:
    """A test that cannot run here for ``reason``: skipped off CI, failed under CI
    (``CI=true``), where the Makefile installs what every test needs, so that a missing
    part is a failure and not a pass that proves nothing. ``what`` says what must run."""
    if IN_CI:
        pytest.fail(f"{what} must run under CI: {reason}")
    pytest.skip(reason)


def require_gl() -> None:
    """Skip the calling test, saying why, when GL cannot start here; under CI fail it."""
    reason = gl_unavailable()
    if reason is not None:
        unavailable("GL (the Makefile installs EGL and Mesa)", reason)


@pytest.fixture
def gl() -> None:
    """Use in a test's arguments to make it a GL test (see :func:`require_gl`)."""
    require_gl()


def load_example(name: str) -> dict:
    """Run ``examples/<name>.py`` and return its global names (``animation``, ...)."""
    return runpy.run_path(str(EXAMPLES / f"{name}.py"))


def assert_images_agree(a, b) -> None:
    """Two renderings of one frame agree: same shape, mean difference under
    MAX_MEAN_DIFFERENCE levels, SSIM over MIN_SSIM (how GL is held to the CPU)."""
    assert a.shape == b.shape
    assert mean_difference(a, b) < MAX_MEAN_DIFFERENCE
    assert ssim(a, b) > MIN_SSIM
