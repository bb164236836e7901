"""What a binding may target and drive: targets looked up by object or name, the
properties each kind of target has, and the sources each property takes. Checked
when :meth:`Animation.bind <kinegraph.animation.Animation.bind>` is called, so a
mistake is reported where it is made, not when the first frame is drawn."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from kinegraph.animation.binding import Motion, label
from kinegraph.animation.look_at import LookAt
from kinegraph.errors import AnimationError, SceneError
from kinegraph.motion.curves import Curve
from kinegraph.motion.increments import Increments
from kinegraph.motion.path import FollowPath
from kinegraph.scene.camera import OrthographicCamera, PerspectiveCamera
from kinegraph.scene.lights import LIGHT_TYPES
from kinegraph.scene.material import Material
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node, flatten

NODE_PROPERTIES = ("translation", "rotation", "scale", "matrix", "increments", "path",
                   "visible", "mesh", "material", "look_at")

CAMERA_TYPES = (PerspectiveCamera, OrthographicCamera)
LIGHT_CLASSES = tuple(LIGHT_TYPES.values())


def resolve(animation, target) -> tuple:
    """(target, instance paths): a name or path is looked up in the scene — Models
    by name, those inside other Models' builds too, then nodes. A named node is
    remembered by its paths, since a node inside a Model is rebuilt at every
    evaluation."""
    if isinstance(target, CAMERA_TYPES):
        if target is animation._camera or target == animation._camera or target is animation._auto_camera:
            return "camera", ()
        raise AnimationError(f"{type(target).__name__} {target.name!r} is not the camera of "
                             f"animation {animation.name!r}; set animation.camera to it first, "
                             "or bind 'camera' (whatever camera the animation has)")
    if isinstance(target, LIGHT_CLASSES):
        if not any(target is light for light in animation.lights):
            raise AnimationError(f"{type(target).__name__} {target.name!r} is not one of the "
                                 f"lights of animation {animation.name!r} ({light_names(animation)}); "
                                 "add it to animation.lights first")
        return target, ()
    if not isinstance(target, str):
        return target, ()
    if target == "camera":
        return "camera", ()
    inst = flatten(animation.scene)
    models = {model.name: model for _, model, _ in inst.models}
    if target in models:
        return models[target], ()
    try:
        node = inst.find(target)
    except SceneError as error:
        # not a node: a light, or the camera, by its name
        named = [light for light in animation.lights if light.name == target]
        if len(named) == 1:
            return named[0], ()
        if len(named) > 1:
            raise AnimationError(f"{len(named)} lights of animation {animation.name!r} are named "
                                 f"{target!r}; bind the light object instead") from None
        if animation._camera is not None and animation._camera.name == target:
            return "camera", ()
        # the error the scene gave (as before), telling the lights' names too
        raise SceneError(f"{error}; nor is {target!r} a light ({light_names(animation)}) or "
                         "the camera") from None
    full = target if target.split("/")[0] == animation.scene.name else f"{animation.scene.name}/{target}"
    paths = tuple(p for p, n in zip(inst.paths, inst.nodes)
                  if n.name == node.name and (p == full or "/" not in target))
    return node, paths

def light_names(animation) -> str:
    """The names of the animation's lights, for messages."""
    return ", ".join(repr(light.name) for light in animation.lights) or "no lights"

def checked_source(target, prop, source):
    """The source, or an error naming what ``prop`` takes: a transform sequence
    or a path is refused when it is bound, not when the first frame is drawn."""
    if not isinstance(target, Node) or isinstance(source, Motion):
        return source
    if prop == "path":
        if isinstance(source, FollowPath):
            return source
        if isinstance(source, Curve):  # a bare curve: follow it, as Blender does
            return FollowPath(source)
        raise AnimationError(f"node {target.name!r} path: the source is a "
                             f"{type(source).__name__}; expected a FollowPath (or a curve, "
                             "followed with FollowPath(curve))")
    if prop == "increments" and not isinstance(source, Increments):
        raise AnimationError(f"node {target.name!r} increments: the source is a "
                             f"{type(source).__name__}; expected an Increments sequence "
                             "(kinegraph.motion.Increments); to move along a curve bind "
                             "'path', to set positions bind 'translation'")
    if prop == "visible" and isinstance(source, (str, int, float)) \
            and not isinstance(source, (bool, np.bool_)):
        raise AnimationError(f"node {target.name!r} visible = {source!r} is a "
                             f"{type(source).__name__}; expected True or False (or a function "
                             "of time giving them)")
    return source

def look_at_source(animation, target, source) -> LookAt:
    """The node a ``look_at`` binding of ``target`` (a Node or ``"camera"``) faces:
    ``source`` is a Node or a node's name or path. A node looking at itself or at one
    of its own descendants is refused (it would turn what it aims at)."""
    who = "the camera" if target == "camera" else f"node {target.name!r}"
    if not isinstance(source, (Node, str)):
        raise AnimationError(f"{who} look_at: the source is a {type(source).__name__}; "
                             "expected the Node to face, or its name or path")
    node, paths = resolve(animation, source) if isinstance(source, str) else (source, ())
    if not isinstance(node, Node):
        raise AnimationError(f"{who} look_at: {source!r} is not a node of the scene; "
                             "expected the Node to face, or its name or path")
    if node is target:
        raise AnimationError(f"node {target.name!r} cannot look at itself; bind look_at to "
                             "another node")
    if isinstance(target, Node) and _holds(target, node):
        raise AnimationError(f"node {target.name!r} cannot look at {node.name!r}, which it "
                             f"carries (a descendant turns with it); look at a node outside "
                             f"{target.name!r}'s subtree")
    return LookAt(node, paths)


def _holds(parent: Node, node: Node) -> bool:
    """Whether ``node`` stands somewhere below ``parent`` (outside Models' builds)."""
    seen, stack = set(), list(parent.children)
    while stack:
        child = stack.pop()
        if child is node:
            return True
        if id(child) not in seen and isinstance(child, Node):
            seen.add(id(child))
            stack.extend(child.children)
    return False


def check_property(animation, target, prop):
    """An AnimationError unless ``prop`` is an animatable property of ``target``."""
    def check_fields(obj_type, key, what):
        known = {f.name for f in fields(obj_type)} - {"name"}
        if not isinstance(key, str) or key not in known:
            raise AnimationError(f"{what} has no animatable property {key!r}; "
                                 f"valid: {', '.join(sorted(known))}")

    if isinstance(target, Node):
        if isinstance(prop, str) and prop in NODE_PROPERTIES:
            return
        if isinstance(prop, str) and prop.startswith("material."):
            check_fields(Material, prop[9:], f"node {target.name!r} material")
            return
        raise AnimationError(f"node {target.name!r} has no animatable property {prop!r}; "
                             f"valid: {', '.join(NODE_PROPERTIES)}, material.<field>")
    if isinstance(target, Model):
        for name in (prop if isinstance(prop, tuple) else (prop,)):
            target.dof(name)  # raises naming the valid DOFs
        return
    if isinstance(target, str) and target == "camera":
        if prop == "look_at":
            return
        check_fields(type(animation._camera) if animation._camera is not None else PerspectiveCamera,
                     prop, "the camera")
        return
    if hasattr(target, "with_") and hasattr(target, "__dataclass_fields__"):
        check_fields(type(target), prop, f"{type(target).__name__} {label(target)}")
        return
    raise AnimationError(f"cannot animate a {type(target).__name__}; expected a Node, a Model, "
                         "a Material, a light or the camera")
