"""The runtime values of the evaluator: scopes, pending definitions and functions.

:class:`Closure` (a function defined in PLaSM) and :class:`Guarded` (a library
function seen through the sandbox) are :class:`~kinegraph.plasm.fl.Fun` values, so
the vocabulary's combinators call them like any other function; both call back into
their interpreter (``interp.invoke``, ``interp.call``).
"""

from __future__ import annotations

import types

from kinegraph.plasm.fl import Fun


class Thunk:
    """A definition without parameters, evaluated on first use."""

    __slots__ = ("definition", "env", "unit", "state", "value")

    def __init__(self, definition, env, unit):
        self.definition, self.env, self.unit = definition, env, unit
        self.state = 0  # 0 pending, 1 being evaluated, 2 done
        self.value = None


class Env:
    __slots__ = ("names", "parent")

    def __init__(self, names=None, parent=None):
        self.names = names if names is not None else {}
        self.parent = parent

    def find(self, key):
        env = self
        while env is not None:
            if key in env.names:
                return env.names[key]
            env = env.parent
        raise KeyError(key)

    def keys(self):
        env, out = self, set()
        while env is not None:
            out.update(env.names)
            env = env.parent
        return out


class Unit:
    """Where code came from: the file name and its source text (for messages)."""

    __slots__ = ("file", "source")

    def __init__(self, file: str, source: str):
        self.file, self.source = file, source


class Closure(Fun):
    """A function defined in PLaSM: one parameter group of a ``DEF``; applying it binds
    the group and gives the next group's closure, or the body's value."""

    def __init__(self, interp, definition, group: int, env, unit):
        self.interp, self.definition, self.group, self.env, self.unit = (
            interp, definition, group, env, unit)
        super().__init__(self._call_from_python, definition.name.text)
        self._model = None

    def _call_from_python(self, *args):
        arg = args[0] if len(args) == 1 else list(args)
        return self.interp.invoke(self, arg, None, self.unit)


class Guarded(Fun):
    """A library function as a program sees it: every call, also from inside another
    library function (a COMP, an AA), goes through :meth:`Interpreter.call` and its
    size checks. ``root`` is the library name the function came from."""

    def __init__(self, interp, inner, root: str):
        self.interp, self.inner, self.root = interp, inner, root
        super().__init__(self._call, getattr(inner, "name", root))
        self.__doc__ = getattr(inner, "__doc__", None)

    def _call(self, *args):
        return self.interp.call(self, args, None, None)


_PLAIN_FUNCTIONS = (Fun, types.FunctionType, types.BuiltinFunctionType, types.MethodType)
