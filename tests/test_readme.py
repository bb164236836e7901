"""The README's code runs as written (documentation that does not rot)."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parent.parent / "README.md"


def _python_blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_tour_runs_and_renders_a_picture():
    namespace: dict = {}
    exec(compile(_python_blocks()[0], "README tour", "exec"), namespace)
    image = namespace["image"]
    assert image.shape == (480, 640, 3) and image.dtype == np.uint8
    assert image.std() > 5  # a shaded vase on a background, not a blank picture
    assert np.allclose(namespace["frame"].position("vase"), namespace["frame"].position("stage/vase"))


def test_the_plasm_example_builds_the_superimposition():
    namespace: dict = {}
    exec(compile(_python_blocks()[1], "README PLaSM", "exec"), namespace)
    assert len(namespace["superimposition"].children) == 19  # Sampling(18): 19 configurations
