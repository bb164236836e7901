"""The scene graph: nodes (a DAG of transforms), materials, lights, cameras and
parametric models with degrees of freedom."""

from kinegraph.scene.camera import VIEWS, OrthographicCamera, PerspectiveCamera, framing_camera
from kinegraph.scene.flatten import Instances, flatten
from kinegraph.scene.lights import AmbientLight, DirectionalLight, PointLight, SpotLight, default_lights
from kinegraph.scene.material import COLORS, DEFAULT_MATERIAL, Material
from kinegraph.scene.model import DOF, Model
from kinegraph.scene.node import Node
from kinegraph.scene.texture import Texture
from kinegraph.scene.transform import compose, decompose, look_at_matrix, trs_matrix

__all__ = [
    "Node", "Material", "Texture", "AmbientLight", "DirectionalLight", "PointLight", "SpotLight",
    "PerspectiveCamera", "OrthographicCamera", "Model", "DOF", "Instances", "flatten",
    "framing_camera", "VIEWS", "default_lights", "COLORS", "DEFAULT_MATERIAL", "compose", "decompose",
    "look_at_matrix", "trs_matrix",
]
