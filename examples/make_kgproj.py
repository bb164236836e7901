"""Write the studio projects of the examples (``examples/*.kgproj``) from their parts.

    python examples/make_kgproj.py            # writes examples/vase.kgproj

The vase of ``examples/vase.py`` as a studio document: the drawn profile (smoothed by
the same Catmull–Rom spline, then stored as plain points), the two increment
sequences, the B-spline path, the floor and the camera. Open it in ``kinegraph
studio`` (upload) or build it with ``kinegraph.studio.build``.
"""

from pathlib import Path

from kinegraph.studio.templates import vase

HERE = Path(__file__).parent


def main() -> None:
    path = vase().save(HERE / "vase.kgproj")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
