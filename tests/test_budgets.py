"""Budgets: a request for more memory or time than its budget is a one-line error
naming the budget, the amount and the option that raises it — before anything is
allocated, so each of these tests runs in an instant on any machine."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import kinegraph as kg
from kinegraph import budgets
from kinegraph.cli.main import main
from kinegraph.conjugate.envelope import EnvelopeOptions
from kinegraph.errors import ConjugateError, FormatError, GeometryError, KinegraphError, RenderError
from kinegraph.geometry import extrude, parametric_surface, sweep
from kinegraph.geometry.surface_grid import grid_mesh
from kinegraph.motion import Channel
from kinegraph.scene import Node, PerspectiveCamera

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def sliding_box(duration=1.0, fps=4):
    box = Node("box", mesh=kg.cuboid(1.0))
    anim = kg.Animation(Node("root", children=[box]), duration=duration, fps=fps,
                        camera=PerspectiveCamera(position=(0, -12, 2)))
    anim.bind(box, "translation", Channel([0, duration], [[-3, 0, 0], [3, 0, 0]]))
    return anim


def cli_error(capsys, *argv) -> str:
    """Run the command in this process; its one-line error (exit code 2)."""
    assert main(list(map(str, argv))) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


# ------------------------------------------------------------------ the module
def test_every_budget_is_documented_with_unit_limit_and_option():
    assert set(budgets.BUDGETS) == {"pixels", "samples", "frames", "grid", "triangles"}
    for b in budgets.BUDGETS.values():
        assert b.limit >= 1 and b.unit and b.why
        assert b.name in budgets.__doc__ and f"{b.limit:,}" in budgets.__doc__
        if b.option:
            assert b.option in budgets.__doc__


def test_check_names_budget_amount_and_how_to_raise_it():
    with pytest.raises(GeometryError) as info:
        budgets.check("triangles", 2e10, "sphere: many rings", GeometryError)
    message = info.value.one_line()
    assert message.startswith("sphere: many rings: 20,000,000,000 triangles")
    assert "over the triangles budget of 10,000,000" in message
    assert "kinegraph.budgets.raised(triangles=N)" in message
    with pytest.raises(KinegraphError, match=r"--max-frames N"):
        budgets.check(budgets.FRAMES, 10**13, "film")
    with pytest.raises(KinegraphError, match=r"nan frames"):
        budgets.check(budgets.FRAMES, float("nan"), "film")
    assert budgets.check("frames", 100, "film") == 100


def test_raised_sets_budgets_for_a_block_and_restores_them():
    assert budgets.limit("triangles") == budgets.TRIANGLES.limit
    with budgets.raised(triangles=100):
        assert budgets.limit("triangles") == 100
        with budgets.raised(frames=7, triangles=None):   # None keeps the outer setting
            assert budgets.limit("triangles") == 100 and budgets.limit("frames") == 7
        assert budgets.limit("frames") == budgets.FRAMES.limit
        with pytest.raises(GeometryError, match="triangles budget of 100"):
            kg.sphere(1.0, 32, 16)
    assert budgets.limit("triangles") == budgets.TRIANGLES.limit
    with budgets.raised(triangles=np.int64(1024)):   # the quads before the poles collapse to fans
        assert kg.sphere(1.0, 32, 16).triangle_count == 960


@pytest.mark.parametrize("limits, message", [
    ({"pixels": 0}, r"budget pixels = 0: expected a whole number ≥ 1"),
    ({"pixels": 2.5}, r"budget pixels = 2.5"),
    ({"frames": math.inf}, r"budget frames = inf"),
    ({"frames": True}, r"budget frames = True"),
    ({"frames": np.bool_(True)}, r"budget frames = (np.)?True"),
    ({"grid": "1000"}, r"budget grid = '1000'"),
    ({"memory": 10}, r"budget 'memory' is not a budget; valid: pixels, samples, frames, grid"),
])
def test_raised_refuses_bad_limits(limits, message):
    with pytest.raises(KinegraphError, match=message), budgets.raised(**limits):
        pass


# ------------------------------------------------------------------ geometry
@pytest.mark.parametrize("build, words", [
    (lambda: kg.sphere(1, 1e5, 1e5), "sphere: 100000 segments × 100000 rings"),
    (lambda: kg.sphere(1, 32, 10**12), "sphere: 32 segments × 1000000000000 rings"),
    (lambda: kg.cylinder(1, 1, 10**9), "cylinder: 1000000000 segments"),
    (lambda: kg.cone(1, 1, segments=10**9), "cone: 1000000000 segments"),
    (lambda: kg.torus(1, 0.25, 10**5, 10**5), "torus: 100000 segments × 100000 tube_segments"),
    (lambda: kg.disc(1, 10**9), "disc: 1000000000 segments"),
    (lambda: kg.grid(1, 1, 10**5, 10**5), "grid: 100000 × 100000 cells"),
    (lambda: kg.revolve([(1, 0), (1, 1)], segments=10**9), "revolve: 2 profile points × 1000000000"),
    (lambda: parametric_surface(lambda u, v: (u, v, 0 * u), (0, 1, 10**12),
                                                       (0, 1, 3)), "parametric_surface: u count"),
    (lambda: parametric_surface(lambda u, v: (u, v, 0 * u), (0, 1, 10**4),
                                                       (0, 1, 10**4)), "10000 × 10000 parameter"),
    (lambda: sweep([(0, 0), (1, 0), (0, 1)], lambda u: np.stack([u, u, u], 1),
                                       samples=10**12), "sweep: 1000000000000 samples"),
])
def test_geometry_builders_refuse_meshes_over_the_triangle_budget(build, words):
    with pytest.raises(GeometryError) as info:
        build()
    message = info.value.one_line()
    assert words in message and "triangles budget" in message, message


def test_smaller_geometry_budgets_reach_every_builder():
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with budgets.raised(triangles=10):
        with pytest.raises(GeometryError, match="extrude: a polygon of 4 points: 16 triangles"):
            extrude(square, 1.0)
        with pytest.raises(GeometryError, match="sweep: 5 path points × 4 profile points"):
            sweep(square, np.column_stack([np.zeros(5), np.zeros(5),
                                                              np.arange(5.0)]))
        with pytest.raises(GeometryError, match=r"surface: a 4×4 grid"):
            grid_mesh(np.zeros((4, 4, 3)))
    assert extrude(square, 1.0).triangle_count == 12


# ------------------------------------------------------------------ rendering
def test_supersampling_counts_against_the_pixel_budget():
    from kinegraph.render.api import Renderer, check_pixels, render

    assert check_pixels((8000, 8000), 1) == (8000, 8000)  # 64 megapixels: at the budget
    frame = sliding_box().evaluate(0.0)
    for call in (lambda: render(frame, size=(8000, 8000), aa=16),
                 lambda: Renderer(size=(8000, 8000), aa=16, backend="cpu")):
        with pytest.raises(RenderError) as info:
            call()
        message = info.value.one_line()
        assert "size 8000×8000 with aa 16: 1,024,000,000 pixels × aa" in message
        assert "pixels budget of 64,000,000" in message and "--max-pixels" in message
    with budgets.raised(pixels=100), pytest.raises(RenderError, match="pixels budget of 100"):
        render(frame, size=(20, 20), aa=1)


def test_a_film_over_the_frame_budget_is_refused_before_it_opens(tmp_path):
    from kinegraph.render.film import render_film

    anim = sliding_box(duration=1e12, fps=24)
    out = tmp_path / "long.gif"
    with pytest.raises(RenderError) as info:
        render_film(anim, out, backend="cpu", progress=False)
    message = info.value.one_line()
    assert "24,000,000,000,000 frames is over the frames budget of 100,000" in message
    assert "--max-frames" in message
    assert list(tmp_path.iterdir()) == []     # nothing opened, no temporary left
    # a range of such a film is within budget: only the frames rendered count
    with budgets.raised(frames=3), pytest.raises(RenderError, match="frames budget of 3"):
        render_film(sliding_box(), out, size=(8, 8), backend="cpu", progress=False)


@pytest.mark.parametrize("fades, words", [
    ({"fade_in": 5}, "fade-in of 5 frames (--fade-in, or the script's fade_in) is longer than the "
                     "film, which has 4 frames"),
    ({"fade_out": 9}, "fade-out of 9 frames (--fade-out, or the script's fade_out) is longer than "
                      "the film, which has 4"),
])
def test_fades_longer_than_the_film_are_refused(tmp_path, fades, words):
    from kinegraph.render.film import render_film

    with pytest.raises(RenderError) as info:
        render_film(sliding_box(), tmp_path / "f.gif", size=(8, 8), backend="cpu",
                    progress=False, **fades)
    assert words in info.value.one_line()
    assert list(tmp_path.iterdir()) == []


def test_fades_as_long_as_the_film_are_accepted():
    from kinegraph.render.effects import check_fades

    assert check_fades(4, 4, 4) == (4, 4)
    with pytest.raises(RenderError, match="fade-out length = -1"):
        check_fades(0, -1, 4)


# ------------------------------------------------------------------ export sampling
def test_export_sampling_is_checked_on_the_count_before_any_array(tmp_path):
    from kinegraph.io import export
    from kinegraph.io.sampling import sample_times

    anim = sliding_box(duration=2.0)
    with pytest.raises(FormatError) as info:
        sample_times(anim, 1e9)       # would be 2 billion float64 times: 14.9 GiB
    message = info.value.one_line()
    assert "sampling 2,000,000,001 times (1e+09 per second over 2 s) × 2 nodes" in message
    assert "samples budget of 2,000,000" in message and "--max-samples" in message
    with pytest.raises(FormatError, match="samples budget"):
        export(anim, tmp_path / "x.glb", samples=1e9)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(FormatError, match="sampling 1,000 times × 2 nodes"), budgets.raised(samples=100):
        kg.io.sampling.sample(anim, times=np.linspace(0, 2, 1000))


def test_long_sampling_shows_progress_on_a_terminal(capsys, monkeypatch):
    from kinegraph.io.sampling import sample

    monkeypatch.setenv("KINEGRAPH_PROGRESS", "1")   # as if stderr were a terminal
    sample(sliding_box(), samples=8)
    err = capsys.readouterr().err
    assert "sampling" in err and "9/9" in err


# ------------------------------------------------------------------ conjugate
def test_conjugate_grid_budget():
    with pytest.raises(ConjugateError) as info:
        EnvelopeOptions(grid=(100000, 100000))
    message = info.value.one_line()
    assert "grid 100000 × 100000: 10,000,000,000 grid points is over the grid budget" in message
    assert "--max-grid" in message
    with budgets.raised(grid=10**10):
        assert EnvelopeOptions(grid=(100000, 100000)).grid == (100000, 100000)


# ------------------------------------------------------------------ the command line
def test_cli_export_huge_samples_is_one_line(capsys, tmp_path):
    line = cli_error(capsys, "export", EXAMPLES / "arm.py", "--samples", "1e9", "-o",
                     tmp_path / "out" / "x.glb")
    assert "samples budget" in line and "--max-samples N" in line
    assert not (tmp_path / "out").exists()    # refused before the folder is made


def test_cli_still_counts_aa(capsys, tmp_path):
    line = cli_error(capsys, "still", EXAMPLES / "arm.py", "--size", "8000x8000", "--aa", "16",
                     "-o", tmp_path / "x.png")
    assert "--size 8000×8000 with aa 16: 1,024,000,000 pixels × aa" in line
    assert "--max-pixels N" in line
    line = cli_error(capsys, "still", EXAMPLES / "arm.py", "--size", "64x64", "--max-pixels", "100",
                     "-o", tmp_path / "x.png")
    assert "pixels budget of 100" in line


def test_cli_conjugate_huge_grid(capsys):
    line = cli_error(capsys, "conjugate", EXAMPLES / "conjugate" / "disc_cam.toml", "--grid",
                     100000, 100000)
    assert "grid budget of 1,000,000" in line and "--max-grid N" in line


def test_cli_conjugate_grid_from_the_file_is_checked_before_outputs(capsys, tmp_path):
    text = (EXAMPLES / "conjugate" / "disc_cam.toml").read_text()
    problem = tmp_path / "fine.toml"
    problem.write_text(text.replace("v = 3\nt = 361", "v = 3000\nt = 3610"))
    line = cli_error(capsys, "conjugate", problem, "-o", tmp_path / "out" / "cam.stl")
    assert "grid 3000 × 3610: 10,830,000 grid points is over the grid budget" in line
    assert not (tmp_path / "out").exists()


def test_cli_render_frames_and_fades(capsys, tmp_path):
    out = tmp_path / "out" / "x.gif"
    line = cli_error(capsys, "render", EXAMPLES / "arm.py", "--max-frames", "10", "-o", out)
    assert "film frames 0:72: 72 frames is over the frames budget of 10" in line
    line = cli_error(capsys, "render", EXAMPLES / "arm.py", "--fade-out", "100", "-o", out)
    assert "fade-out of 100 frames (--fade-out, or the script's fade_out) is longer than the film, which has 72" in line
    line = cli_error(capsys, "render", EXAMPLES / "arm.py", "--max-frames", "many", "-o", out)
    assert line.endswith("--max-frames 'many': expected a whole number ≥ 1, e.g. 1000000")
    assert not (tmp_path / "out").exists()


def test_readme_documents_the_budget_options():
    readme = (EXAMPLES.parent / "README.md").read_text()
    for option in ("--max-pixels", "--max-samples", "--max-frames", "--max-grid",
                   "kinegraph.budgets.raised"):
        assert option in readme
