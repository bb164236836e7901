"""Write the studio projects of the examples (``examples/*.kgproj``) from their parts.

    python examples/make_kgproj.py     # writes examples/vase.kgproj and examples/luxo.kgproj

``vase.kgproj``: the vase of ``examples/vase.py`` as a studio document — the drawn
profile (smoothed by the same Catmull–Rom spline, then stored as plain points), the
two increment sequences, the B-spline path, the floor and the camera.

``luxo.kgproj``: the lamp and the ball of ``examples/luxo.py`` — the same dimensions,
storyboard (``luxo_storyboard.toml``) and configuration-space Bézier paths, sampled
into keyframe tracks (11 keys per segment) that the storyboard's segments drive; the
second jointed rod is an instance of the first. The hinge plates are plain boxes.

Open them in ``kinegraph studio`` (upload) or build them with
``kinegraph.studio.build``; the documents themselves come from
``kinegraph.studio.templates``.
"""

from pathlib import Path

from kinegraph.studio.templates import luxo, vase

HERE = Path(__file__).parent


def main() -> None:
    for name, make in (("vase", vase), ("luxo", luxo)):
        print(f"wrote {make().save(HERE / f'{name}.kgproj')}")


if __name__ == "__main__":
    main()
