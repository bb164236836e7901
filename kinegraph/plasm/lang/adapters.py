"""PLaSM++ functions made to take values defined in PLaSM.

* ``MOVE:model:behaviour`` — ``model`` may be a function defined in PLaSM with one
  group of parameters, ``DEF Arm (a1, a2, a3::IsReal) = …``: its parameters become
  the model's degrees of freedom (unbounded, default 0), in order;
* ``ANIMATION:<MOVE:…, …>`` — the items may also hold a STORYBOARD (its segments
  time the MOVEs, matched by name), ``STATIC:<…>`` background geometry,
  ``CAMERA:<position, target, fov>``, ``BACKGROUND:<colour, colour>`` and a string,
  the animation's name;
* ``behaviour:Constraints:CSpath:nSamples`` — the paper's behaviour (curried);
* ``#:n:x`` (n copies of x) and ``##:n:seq`` (seq repeated n times, concatenated),
  with n checked against max_items before anything is built.
"""

from __future__ import annotations

import inspect

import kinegraph.plasm as vocabulary
from kinegraph.plasm.animation import Move
from kinegraph.plasm.fl import Fun
from kinegraph.plasm.lang import stdlib
from kinegraph.plasm.lang.errors import LimitError
from kinegraph.plasm.lang.scope import Closure
from kinegraph.plasm.models import PlasmModel
from kinegraph.scene.camera import _Camera as Camera
from kinegraph.scene.model import DOF
from kinegraph.storyboard import Storyboard


def make_adapters(interp) -> dict:

    def count(n, what):
        if not stdlib.is_int(n) or n < 0:
            raise TypeError(f"{what} needs a whole number ≥ 0 of copies, got {n!r:.40}")
        if n > interp.limits.max_items:
            raise LimitError(f"{what}:{int(n):,} asks for more than the limit of "
                             f"{interp.limits.max_items:,} items (max_items)")
        return int(n)

    def repeat(n):
        n = count(n, "#")
        return Fun(lambda x: [x] * n, f"#:{n}")

    def repeat_cat(n):
        n = count(n, "##")

        def cat(seq):
            if not stdlib.is_seq(seq):
                raise TypeError(f"##:{n} repeats a sequence, got {seq!r:.40}")
            if n * len(seq) > interp.limits.max_items:
                count(n * len(seq), "##")
            return list(seq) * n
        return Fun(cat, f"##:{n}")

    def model_of(value):
        if isinstance(value, Closure):
            if value._model is None:
                value._model = _closure_model(value)
            return value._model
        return value

    def move(model):
        model = model_of(model)
        return Fun(lambda b: vocabulary.MOVE(model, b, None), "MOVE")

    def named_move(spec):
        # MOVE with a segment name: NAMEDMOVE:<'luxo jumps in', model, behaviour>
        if not stdlib.is_seq(spec) or len(spec) != 3 or not isinstance(spec[0], str):
            raise TypeError("NAMEDMOVE: give <'segment name', model, behaviour>")
        return vocabulary.MOVE(model_of(spec[1]), spec[2], spec[0])

    def animation(items):
        items = list(items) if stdlib.is_seq(items) else [items]
        moves, timeline, static, camera, background, name = [], None, [], None, None, "animation"
        for k, item in enumerate(items, 1):
            if isinstance(item, str):
                name = item
            elif isinstance(item, Move):
                moves.append(item)
            elif isinstance(item, Storyboard):
                timeline = item.schedule()
            elif isinstance(item, stdlib.Static):
                static.extend(item.items)
            elif isinstance(item, Camera):
                camera = item
            elif isinstance(item, stdlib.Background):
                background = item.colors
            else:
                raise TypeError(f"item {k} is not a MOVE, STORYBOARD, STATIC, CAMERA, BACKGROUND "
                                "or a name")
        anim = vocabulary.ANIMATION(moves, timeline, static=static, camera=camera, name=name)
        if background is not None:
            anim.background = _colors(background)
        return anim

    def behaviour(constraints):
        def with_path(cspath):
            def with_samples(n):
                if stdlib.is_int(n):
                    count(n, "behaviour")
                return vocabulary.behaviour(constraints, cspath, n)
            return Fun(with_samples, "behaviour")
        return Fun(with_path, "behaviour")

    return {"#": Fun(repeat, "#"), "##": Fun(repeat_cat, "##"), "MOVE": Fun(move, "MOVE"),
            "NAMEDMOVE": Fun(named_move, "NAMEDMOVE"), "ANIMATION": Fun(animation, "ANIMATION"),
            "BEHAVIOUR": Fun(behaviour, "behaviour")}


def _colors(spec):
    if stdlib.is_seq(spec) and spec and all(stdlib.is_seq(c) for c in spec):
        return tuple(tuple(float(x) for x in c) for c in spec)
    return tuple(float(x) for x in spec)


def _closure_model(closure):
    """A PlasmModel whose DOFs are the closure's parameters."""
    d = closure.definition
    if len(d.groups) != 1 or closure.group != 0:
        raise TypeError(f"MOVE: `{d.name.text}` must take one group of parameters, its degrees of "
                        "freedom, e.g. DEF arm (a1, a2, a3::IsReal) = …")
    names = [p.name.text for p in d.groups[0]]
    if len(set(n.lower() for n in names)) != len(names):
        raise TypeError(f"MOVE: `{d.name.text}` has two parameters with the same name")

    def build(**config):
        values = [config[n] for n in names]
        return closure(values[0] if len(values) == 1 else values)

    build.__signature__ = inspect.Signature(
        [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD, default=0.0) for n in names])
    build.__name__ = d.name.text
    return PlasmModel(d.name.text, build, [DOF(n, default=0.0) for n in names])
