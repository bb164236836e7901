"""Puppet Theater's textured object: a torus wrapped in an image, turning.

The image is made here (no file needed): a tiled pattern of coloured bands and
checks, 256 × 128 pixels, mapped once around the ring (u) and once around the tube
(v) by the torus's natural texture coordinates (``kg.torus(..., uvs=True)``). The
torus, tilted 64° towards the camera, turns a full circle about its own axis while
its stand makes a quarter turn about the vertical.

    kinegraph render examples/textured_torus.py -o out/textured_torus.mp4
    kinegraph export examples/textured_torus.py -o out/textured_torus.glb
"""

import numpy as np

import kinegraph as kg
from kinegraph.motion import Increments

FRAMES = 96


def pattern(width: int = 256, height: int = 128) -> np.ndarray:
    """An (height, width, 3) uint8 image, top row first: eight hue bands around the
    ring crossed by light and dark checks around the tube, with a thin dark grid."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    uu, vv = np.meshgrid(u, v)
    hue = np.floor(uu * 8) / 8                       # eight bands around the ring
    # a hue wheel, kept away from black: the RGB of each band
    rgb = 0.55 + 0.45 * np.cos(2 * np.pi * (hue[..., None] - np.array([0.0, 1 / 3, 2 / 3])))
    checks = (np.floor(uu * 16) + np.floor(vv * 8)) % 2
    rgb = rgb * np.where(checks[..., None] > 0, 1.0, 0.62)
    lines = (np.abs(uu * 16 - np.round(uu * 16)) < 0.06) | (np.abs(vv * 8 - np.round(vv * 8)) < 0.06)
    rgb = np.where(lines[..., None], 0.12, rgb)
    return np.clip(np.round(rgb * 255), 0, 255).astype(np.uint8)


texture = kg.Texture(pattern(), name="bands")
skin = kg.Material(color=(1.0, 1.0, 1.0), specular=0.35, shininess=40.0, texture=texture, name="skin")
ring = kg.Node("torus", mesh=kg.torus(1.2, 0.45, segments=64, tube_segments=32, uvs=True),
               material=skin)
# the tilt towards the camera is a node of its own: increments drive the ring's rotation
tilt = kg.Node("tilt", rotation=(np.cos(np.radians(32)), np.sin(np.radians(32)), 0.0, 0.0), children=[ring])
stand = kg.Node("stand", translation=(0.0, 0.0, 1.5), children=[tilt])
floor = kg.Node("floor", mesh=kg.grid(10.0, 10.0, 5, 5),
                material=kg.Material(color=(0.85, 0.83, 0.8), specular=0.05, name="floor"))
stage = kg.Node("stage", children=[floor, stand])

camera = kg.PerspectiveCamera(fov=np.radians(38), position=(0.0, -7.0, 3.6), target=(0.0, 0.0, 1.35))
# a key light from the camera's side, above and to the left, and some fill
lights = [kg.AmbientLight(intensity=0.45),
          kg.DirectionalLight(direction=(0.4, 0.6, -0.7), intensity=0.95, name="key")]
animation = kg.Animation(stage, duration=FRAMES / 24, fps=24, camera=camera, lights=lights,
                         background=((0.93, 0.94, 0.97), (0.78, 0.8, 0.85)))
# a full turn about the torus's own axis over the film, and a slow quarter turn of
# its stand about the vertical
animation.bind(ring, "increments", Increments(rotation=(0.0, 0.0, 2 * np.pi / FRAMES), frames=FRAMES))
animation.bind(stand, "increments", Increments(rotation=(0.0, 0.0, np.radians(90) / FRAMES), frames=FRAMES))
