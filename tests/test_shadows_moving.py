"""Shadows in moving scenes: a superimposed still casts them when asked (--shadows
reaches the onion skin, as the other look options do)."""

from __future__ import annotations

import numpy as np
from PIL import Image

from kinegraph.cli.main import main

SIZE = (160, 120)
# a box 1.5 above the ground, moving along x; the sun comes from −x and above, so
# each opaque pose's shadow falls 1.5·0.8 = 1.2 to the +x side of the box on the ground
SCRIPT = """
import kinegraph as kg
box = kg.Node("box", mesh=kg.cuboid((0.6, 0.6, 0.6), center=True), translation=(0, 0, 1.5))
ground = kg.Node("ground", mesh=kg.grid(10.0, 10.0, 1, 1))
animation = kg.Animation(kg.Node("stage", children=[ground, box]), fps=12, duration=1.0,
                         camera=kg.PerspectiveCamera(position=(0, -9, 7), target=(0.5, 0, 0)),
                         lights=(kg.AmbientLight(intensity=0.3),
                                 kg.DirectionalLight(direction=(0.8, 0.0, -1.0), intensity=0.8)))
animation.bind(box, "translation", lambda t: (-1.5 + 2.0 * t, 0.0, 1.5))
keyframes = [0.0, 0.5, 1.0]
"""


def _still(tmp_path, name, *flags):
    script = tmp_path / "moving.py"
    script.write_text(SCRIPT)
    out = tmp_path / f"{name}.png"
    code = main(["still", str(script), "--superimpose", "--size", f"{SIZE[0]}x{SIZE[1]}",
                 "--aa", "1", "--backend", "cpu", "-o", str(out), *flags])
    assert code == 0
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def _pixel(point):
    """Where a world point lands in the picture (the script's camera)."""
    import kinegraph as kg

    cam = kg.PerspectiveCamera(position=(0, -9, 7), target=(0.5, 0, 0))
    clip = cam.projection_matrix(SIZE[0] / SIZE[1]) @ cam.view_matrix @ np.append(point, 1.0)
    ndc = clip[:2] / clip[3]
    return int((0.5 - ndc[1] * 0.5) * SIZE[1]), int((ndc[0] * 0.5 + 0.5) * SIZE[0])


def test_a_superimposed_still_casts_shadows_with_the_shadows_flag(tmp_path):
    plain = _still(tmp_path, "plain")
    shadowed = _still(tmp_path, "shadowed", "--shadows")
    darker = (shadowed.sum(axis=2) < plain.sum(axis=2) - 30)
    assert darker.any()
    # the newest pose (box at x = 0.5) is opaque: its shadow lies on the ground at x ≈ 1.7
    row, col = _pixel((0.5 + 1.2, 0.0, 0.0))
    assert darker[row, col]
    # and where no box can shade the ground (far −x, before the first pose) nothing changes
    row, col = _pixel((-4.0, 2.0, 0.0))
    assert np.array_equal(shadowed[row, col], plain[row, col])
    # only the ground darkens: the sky and the lit boxes stay as they were
    assert darker.sum() < 0.1 * darker.size


def test_a_superimposed_still_goes_over_its_matte(tmp_path):
    matte = tmp_path / "matte.png"
    Image.fromarray(np.full((SIZE[1], SIZE[0], 3), (200, 40, 90), np.uint8)).save(matte)
    image = _still(tmp_path, "matted", "--matte", str(matte))
    assert image[0, 0].tolist() == [200, 40, 90]         # the sky is the matte's
    row, col = _pixel((0.5, 0.0, 1.5))
    assert image[row, col].tolist() != [200, 40, 90]     # the newest box is drawn over it


# ------------------------------------------------------------ the CPU's kept maps
def _reference_maps(prep, lights):
    """Every caster drawn into each map by the picture's general clipper: the maps as
    they were made before the still layer and the depth set-up kernel."""
    from types import SimpleNamespace

    import numba

    from kinegraph.render import raster_cpu as k
    from kinegraph.render.clip import screen_triangles
    from kinegraph.render.prepare import to_clip
    from kinegraph.render.shadow import MAP_SIZE, caster_triangles, plan_shadows

    frusta = plan_shadows(prep, lights, True)
    tris = caster_triangles(prep.triangles, prep.triangle_offsets, prep.casts, prep.n_opaque)
    maps = np.ones((len(frusta), MAP_SIZE, MAP_SIZE), dtype=np.float32)
    ids = np.empty((MAP_SIZE, MAP_SIZE), dtype=np.int32)
    for s in range(len(frusta)):
        view = SimpleNamespace(clip=to_clip(prep.positions, frusta[s, :16].reshape(4, 4)),
                               positions=prep.positions, triangles=tris, eye=np.zeros(3),
                               view_dir=np.array([0.0, 0.0, -1.0]), orthographic=True,
                               front=np.empty(len(tris), dtype=np.bool_), width=MAP_SIZE,
                               height=MAP_SIZE)
        st = screen_triangles(view, 0, len(tris))
        offsets, items = k.bin_bands(st.x, st.y, MAP_SIZE, MAP_SIZE, k.BAND_ROWS)
        k.rasterize(st.coef, st.box, offsets, items, MAP_SIZE, k.BAND_ROWS,
                    numba.get_num_threads(), maps[s], ids)
    return maps, frusta


def _moving_frames(n=4, light_moves=False):
    """The golden shadow scene with its sphere moving, its post rebuilt as a new mesh
    of another width every other frame (at the same place), and a second spot light
    low inside the scene, so that the ground crosses its near plane (cut triangles)."""
    from render_scenes import box, shadow_frame

    from kinegraph.animation import Frame
    from kinegraph.scene import SpotLight

    base = shadow_frame()
    for step in range(n):
        low = SpotLight(position=(0.1 * step if light_moves else 0.0, -1.2, 0.4),
                        direction=(0.0, 1.0, -0.25), angle=0.7, intensity=0.5, cast_shadows=True)
        m = base.matrices.copy()
        # the sphere moves, the cube and ground stay, all within the ground's bounds
        # (so that the lights' frusta, fitted to the bounds, stay too)
        m[0, 0, 3] = 0.05 * step
        meshes = list(base.meshes)
        if step % 2:
            meshes[2] = box((0.6 - 0.05 * step, 0.6, 1.4), name="post")
        yield Frame(0.0, 0, base.paths, m, meshes, base.materials, base.nodes, base.camera,
                    (*base.lights, low), base.background)


def test_kept_still_layers_give_the_same_maps_as_drawing_everything():
    import numba

    from kinegraph.render import shadow_cpu
    from kinegraph.render.prepare import MeshCache, prepare

    maps, cache = shadow_cpu.ShadowMaps(), MeshCache()
    # lights holding still (their still layers kept), then the low spot on the move
    layers = []
    for frame in [*_moving_frames(6), *_moving_frames(3, light_moves=True)]:
        prep = prepare(frame, 96, 72, cache, facing=False)
        got, frusta = maps.draw(prep, frame.lights, True, numba.get_num_threads())
        prep_ref = prepare(frame, 96, 72, MeshCache(), facing=False)
        want, want_frusta = _reference_maps(prep_ref, frame.lights)
        assert np.array_equal(frusta, want_frusta)
        assert np.array_equal(got, want)              # texel for texel
        assert (got < 1.0).sum() > 1000               # and not empty
        layers.append(maps._still.get(0, (None,) * 3)[2])
    # the sun's still layer (ground, cube, and the post when it is the old one) was
    # kept and used again on some frames
    assert any(a is not None and a is b for a, b in zip(layers, layers[1:]))
    assert set(maps._still) == {0, 1}                  # none for the spot on the move
    # the low spot light's map needed the general clipper for the ground
    clip = shadow_cpu.to_clip(prep.positions, frusta[-1, :16].reshape(4, 4))
    rows = shadow_cpu._Rows()
    coef, box, state = rows.get(len(prep.triangles))
    shadow_cpu._depth_setup(clip, prep.positions, prep.triangles, shadow_cpu._VIEW_DIR, 1024, 1024,
                            3, coef, box, state)
    assert (state == shadow_cpu.CUT).any() and (state == shadow_cpu.DRAW).any()


# ------------------------------------------------------------ GL: culled maps
def test_closed_outward_meshes():
    from render_scenes import box, quad, uv_sphere

    from kinegraph.render.shadow import closed_outward

    sphere = uv_sphere()
    assert closed_outward(sphere.vertices, sphere.triangles)
    assert closed_outward(box().vertices, box().triangles)      # corners welded by position
    assert not closed_outward(quad().vertices, quad().triangles)   # open
    inverted = np.asarray(sphere.triangles)[:, ::-1]
    assert not closed_outward(sphere.vertices, inverted)          # inside out
    assert not closed_outward(sphere.vertices, np.asarray(sphere.triangles)[1:])   # a hole
    doubled = np.concatenate([box().triangles, box().triangles])
    assert not closed_outward(box().vertices, doubled)            # every edge used twice


def test_gl_maps_without_the_faces_turned_from_the_light_draw_the_same_pictures(gl, monkeypatch):
    from render_scenes import shadow_frame

    from kinegraph.render import Renderer, gl_backend

    frames = list(_moving_frames(2)) + [shadow_frame(orthographic=True)]

    def pictures():
        renderer = Renderer((192, 144), backend="gl", shadows=True)
        try:
            return [renderer.render(f) for f in frames], renderer._backend
        finally:
            renderer.close()

    culled, backend = pictures()
    assert any(closed for _, closed in backend._closed.values())      # the sphere, the boxes
    monkeypatch.setattr(gl_backend.GlBackend, "_closed_mesh", lambda self, data: False)
    whole, _ = pictures()
    for a, b in zip(culled, whole):
        assert np.array_equal(a, b)
