"""Evaluating PLaSM syntax trees (no Python ``eval``: a walk over the nodes).

Definitions without parameters are evaluated when first used and kept, so a program
may refer to a name defined further down (the paper's storyboard times do:
``DEF tt0 = tt1 - Time_0_1`` comes before ``tt1``); a definition that needs itself
is an error. A definition with parameters is a :class:`Closure`, a
:class:`~kinegraph.plasm.fl.Fun` that library combinators (AA, MAP, TREE …) call
like any other function. Typed formals are checked at each application.

Every error is a :class:`~kinegraph.plasm.lang.errors.PlasmError` at the node being
evaluated; an error raised inside a library function is reported at the
application that called it.
"""

from __future__ import annotations

import difflib
import math
import operator
import sys
from functools import reduce

from kinegraph.errors import KinegraphError
from kinegraph.plasm.fl import Fun
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.lang import stdlib
from kinegraph.plasm.lang import syntax as ast
from kinegraph.plasm.lang.adapters import make_adapters
from kinegraph.plasm.lang.errors import LimitError, PlasmError
from kinegraph.plasm.lang.limits import Budget, Limits
from kinegraph.plasm.lang.operators import binary as _binary
from kinegraph.plasm.lang.scope import _PLAIN_FUNCTIONS, Closure, Env, Guarded, Thunk, Unit
from kinegraph.plasm.lang.sizes import COUNT_FUNCTIONS, DIMENSION_FUNCTIONS, big, deep_count, flat_numbers
from kinegraph.plasm.lang.values import describe


class Interpreter:
    """One evaluation context: its standard library, global definitions and budget."""

    def __init__(self, limits: Limits | None = None):
        self.limits = limits or Limits()
        self.budget = Budget(self.limits)
        self.library = stdlib.standard_library(self._adapters())
        self.globals = Env({}, None)
        self._guarded: dict = {}

    # ------------------------------------------------------------------ errors
    def error(self, message, node, unit, cls=PlasmError):
        if node is None or unit is None or not getattr(node, "line", 0):
            return cls(message, file=unit.file if unit else "<program>")
        return cls(message, file=unit.file, line=node.line, column=node.column,
                   source=unit.source, width=node.width)

    def _tick(self, node, unit):
        problem = self.budget.step()
        if problem:
            raise self.error(problem, node, unit, LimitError)

    # ------------------------------------------------------------------ programs
    def run(self, program: ast.Program):
        """Define the program's DEFs and evaluate its expressions; the value of the
        last expression (or None)."""
        unit = Unit(program.file, program.source)
        value, have = None, False
        old = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old, 12_000))
        try:
            for item in program.items:
                if isinstance(item, ast.Definition):
                    self.define(item, self.globals, unit)
            for item in program.items:  # as PLaSM does, every definition is evaluated
                if isinstance(item, ast.Definition) and not item.groups:
                    self._resolve(item.name, self.globals, unit)
            for item in program.items:
                if not isinstance(item, ast.Definition):
                    value, have = self.eval(item, self.globals, unit), True
            self.last_definition = next((i for i in reversed(program.items)
                                         if isinstance(i, ast.Definition)), None)
            return value if have else None
        except RecursionError:
            raise self.error(f"the program nests function applications more deeply than Python "
                             f"can follow (max_depth {self.limits.max_depth})", None, unit,
                             LimitError) from None
        except MemoryError:
            raise self.error("the program ran out of memory; lower the sizes it builds", None,
                             unit, LimitError) from None
        finally:
            sys.setrecursionlimit(old)

    def define(self, d: ast.Definition, env: Env, unit: Unit):
        if d.groups:
            env.names[d.name.key] = Closure(self, d, 0, env, unit)
        else:
            env.names[d.name.key] = Thunk(d, env, unit)

    def value_of(self, key: str):
        """A global definition's value (forcing it), or the library's."""
        return self._resolve(ast.Name(key).at(0, 0), self.globals, None)

    # ------------------------------------------------------------------ names
    def _resolve(self, node: ast.Name, env: Env, unit):
        try:
            value = env.find(node.key)
        except KeyError:
            if node.key in self.library:
                return self.library_value(node.key)
            raise self.error(self._unknown(node, env), node, unit) from None
        if isinstance(value, Thunk):
            if value.state == 1:
                # `DEF Animation = ANIMATION:…`: names are case-insensitive, so a definition
                # naming itself means the name it hides (the paper relies on this)
                outer = self._outer(node, value.env)
                if outer is not None:
                    return outer
            return self._force(value, node, unit)
        return value

    def _outer(self, node, env):
        """The value a definition hides: from an enclosing scope or the library."""
        while env is not None:
            hit = env.names.get(node.key)
            if hit is not None and not (isinstance(hit, Thunk) and hit.state == 1):
                return self._force(hit, node, None) if isinstance(hit, Thunk) else hit
            env = env.parent
        return self.library_value(node.key) if node.key in self.library else None

    def _force(self, thunk: Thunk, node, unit):
        if thunk.state == 2:
            return thunk.value
        if thunk.state == 1:
            raise self.error(f"`{thunk.definition.name.text}` is defined in terms of itself; a "
                             "definition without parameters cannot use its own value", node, unit)
        thunk.state = 1
        try:
            body = thunk.definition.body
            if thunk.definition.where:
                local = Env({}, thunk.env)
                for w in thunk.definition.where:
                    self.define(w, local, thunk.unit)
                value = self.eval(body, local, thunk.unit)
            else:
                value = self.eval(body, thunk.env, thunk.unit)
        except BaseException:
            thunk.state = 0
            raise
        thunk.value, thunk.state = value, 2
        return value

    def _unknown(self, node: ast.Name, env: Env) -> str:
        known = sorted(env.keys() | set(self.library))
        close = difflib.get_close_matches(node.key, known, n=1, cutoff=0.75)
        hint = f" (did you mean `{close[0]}`?)" if close else ""
        return f"unknown name `{node.text}`{hint}"

    # ------------------------------------------------------------------ evaluation
    def eval(self, node, env: Env, unit: Unit):
        self._tick(node, unit)
        kind = type(node)
        if kind is ast.Apply:
            fn = self.eval(node.function, env, unit)
            arg = self.eval(node.argument, env, unit)
            return self.apply(fn, arg, node, unit)
        if kind is ast.Name:
            return self._resolve(node, env, unit)
        if kind is ast.Number:
            return node.value
        if kind is ast.Sequence:
            return [self.eval(item, env, unit) for item in node.items]
        if kind is ast.Binary:
            return self.binary(node.op, self.eval(node.left, env, unit),
                               self.eval(node.right, env, unit), node, unit)
        if kind is ast.Compose:
            return self._compose([self.eval(f, env, unit) for f in node.functions], node, unit)
        if kind is ast.Construction:
            return self._construct([self.eval(f, env, unit) for f in node.items], node, unit)
        if kind is ast.Infix:
            fn = self._resolve(node.name, env, unit)
            pair = [self.eval(node.left, env, unit), self.eval(node.right, env, unit)]
            return self.apply(fn, pair, node, unit)
        if kind is ast.Range:
            return self._range(self.eval(node.low, env, unit), self.eval(node.high, env, unit),
                               node, unit)
        if kind is ast.Negate:
            return self.binary("-", 0, self.eval(node.operand, env, unit), node, unit)
        if kind is ast.String:
            return node.value
        if kind is ast.OpFun:
            return self._opfun(node.op, node, unit)
        if kind is ast.Logical:
            return self._logical(node, env, unit)
        raise self.error(f"cannot evaluate a {kind.__name__}", node, unit)

    # ------------------------------------------------------------------ application
    def apply(self, fn, arg, node, unit):
        if isinstance(fn, Closure):
            return self.invoke(fn, arg, node, unit)
        if not stdlib.is_fun(fn):
            what = describe(fn)
            raise self.error(f"{what} is not a function, so it cannot be applied to "
                             f"{describe(arg)}", node, unit)
        return self.call(fn, (arg,), node, unit)

    def call(self, fn, args: tuple, node, unit):
        """Call a library (or built-in) function with the sandbox's checks: counts and
        sizes before, the result's size after; any exception becomes a PlasmError at
        ``node`` (or, without one, at the application that reaches this call)."""
        root = fn.root if isinstance(fn, Guarded) else None
        target = fn.inner if isinstance(fn, Guarded) else fn
        arg = args[0] if len(args) == 1 else list(args)
        if root:
            self._check_counts(root, arg, node, unit)
        if isinstance(arg, (list, tuple)):
            self._check_argument(arg, node, unit, root)
        self.budget.depth += 1
        try:
            if self.budget.depth > self.limits.max_depth:
                raise self.error(f"recursion deeper than {self.limits.max_depth} nested "
                                 "applications (max_depth)", node, unit, LimitError)
            result = target(*args)
        except PlasmError as exc:
            if exc.line or node is None:
                raise
            raise self.error(exc.message, node, unit, type(exc)) from None
        except RecursionError:
            raise self.error(f"recursion deeper than Python can follow (max_depth "
                             f"{self.limits.max_depth})", node, unit, LimitError) from None
        except MemoryError:
            raise self.error(f"{self._fname(fn, root)} ran out of memory; lower the sizes",
                             node, unit, LimitError) from None
        except KinegraphError as exc:
            raise self.error(_prefixed(self._fname(fn, root), exc.one_line()), node, unit) from None
        except Exception as exc:  # a library function refusing its argument in Python's words
            text = " ".join(str(exc).split())[:200] or type(exc).__name__
            raise self.error(f"{self._fname(fn, root)} cannot take {describe(arg)}: {text}",
                             node, unit) from None
        finally:
            self.budget.depth -= 1
        self._check_size(result, node, unit, self._fname(fn, root))
        problem = self.budget.step() or self.budget.over_time()
        if problem:
            raise self.error(problem, node, unit, LimitError)
        if root and type(result) in _PLAIN_FUNCTIONS:
            # a curried library function (CIRCLE:r is a function of n): checked in turn
            result = Guarded(self, result, root)
        return result

    def library_value(self, key: str):
        """The library's value of ``key``, its functions guarded by the sandbox."""
        value = self.library[key]
        if type(value) not in _PLAIN_FUNCTIONS:
            return value
        guarded = self._guarded.get(key)
        if guarded is None:
            guarded = self._guarded[key] = Guarded(self, value, key)
        return guarded

    @staticmethod
    def _fname(fn, root) -> str:
        if root:
            return f"`{root}`"
        if fn is None:
            return "the function"
        return f"`{getattr(fn, 'name', getattr(fn, '__name__', 'function'))}`"

    def invoke(self, closure: Closure, arg, node, unit):
        """Apply a PLaSM-defined function: check and bind one parameter group."""
        d = closure.definition
        params = d.groups[closure.group]
        # called by a library function (AA:f): the error has no place of its own and is
        # reported at the application of that library function
        call_node, call_unit = node, unit
        if len(params) == 1:
            values = [arg]
        else:
            if not stdlib.is_seq(arg) or len(arg) != len(params):
                names = ", ".join(p.name.text for p in params)
                raise self.error(f"`{d.name.text}` expects {len(params)} arguments <{names}>, got "
                                 f"{describe(arg)}", call_node, call_unit)
            values = list(arg)
        local = Env({}, closure.env)
        for p, v in zip(params, values):
            if p.predicate is not None:
                self._check_param(closure, p, v, call_node, call_unit)
            local.names[p.name.key] = v
        if closure.group + 1 < len(d.groups):
            return Closure(self, d, closure.group + 1, local, closure.unit)
        self.budget.depth += 1
        try:
            if self.budget.depth > self.limits.max_depth:
                raise self.error(f"recursion deeper than {self.limits.max_depth} nested "
                                 f"applications (max_depth), in `{d.name.text}`", call_node,
                                 call_unit, LimitError)
            if d.where:
                for w in d.where:
                    self.define(w, local, closure.unit)
            return self.eval(d.body, local, closure.unit)
        finally:
            self.budget.depth -= 1

    def _check_param(self, closure, p, value, node, unit):
        pred = self.eval(p.predicate, closure.env, closure.unit)
        ok = self.apply(pred, value, p.predicate, closure.unit)
        try:
            ok = bool(ok)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise self.error(f"`{closure.definition.name.text}` expects {p.predicate_text} for "
                             f"`{p.name.text}`, got {describe(value)}", node, unit)

    # ------------------------------------------------------------------ sizes
    def _check_counts(self, root, arg, node, unit):
        lim = self.limits
        if root in COUNT_FUNCTIONS:
            counts = [x for x in flat_numbers(arg) if x > 1]
            total = math.prod(counts) if counts else 0
            if any(x > lim.max_items for x in counts) or total > lim.max_cells:
                raise self.error(f"`{root}` was asked for {big(max(counts + [total]))} elements, more "
                                 f"than the limit of {lim.max_items:,} items / {lim.max_cells:,} "
                                 "cells (max_items, max_cells)", node, unit, LimitError)
        elif root in DIMENSION_FUNCTIONS:
            dim = len(arg) if stdlib.is_seq(arg) else (arg if stdlib.is_number(arg) else 0)
            if dim > lim.max_dim:
                raise self.error(f"`{root}` would make a complex of dimension {big(dim)}, more "
                                 f"than the limit of {lim.max_dim} (max_dim)", node, unit, LimitError)
        elif root == "PROD" and stdlib.is_seq(arg):
            self._check_product(list(arg), node, unit)

    def _check_argument(self, arg, node, unit, root):
        """Refuse an argument holding more values than a library function should be
        given (sequences can share parts: ``#:1000:(#:1000:…)`` is small to build and
        huge to convert), and a CAT whose result would pass max_items."""
        cap = 4 * self.limits.max_cells
        if deep_count(arg, cap) > cap:
            raise self.error(f"{self._fname(None, root)} was given a value holding more than {cap:,} "
                             "numbers and sequences (4 × max_cells)", node, unit, LimitError)
        if root in ("CAT", "XCAT"):
            total = sum(len(x) if stdlib.is_seq(x) else 1 for x in arg)
            if total > self.limits.max_items:
                raise self.error(f"`{root}` would make a sequence of {total:,} items, more than the "
                                 f"limit of {self.limits.max_items:,} (max_items)", node, unit,
                                 LimitError)

    def _check_product(self, parts, node, unit):
        hpcs = [p for p in parts if isinstance(p, Hpc)]
        if len(hpcs) != len(parts):
            return
        dim = sum(h.dim for h in hpcs)
        vertices = math.prod(h.vertex_count for h in hpcs)
        if dim > self.limits.max_dim or vertices > self.limits.max_cells:
            raise self.error(f"the product would have dimension {dim} and {big(vertices)} vertices, "
                             f"more than the limits ({self.limits.max_dim} dimensions, "
                             f"{self.limits.max_cells:,} cells)", node, unit, LimitError)

    def _check_size(self, value, node, unit, what):
        lim = self.limits
        if isinstance(value, (list, tuple)):
            if len(value) > lim.max_items:
                raise self.error(f"{what} gave a sequence of {len(value):,} items, more than the "
                                 f"limit of {lim.max_items:,} (max_items)", node, unit, LimitError)
            return
        count = getattr(value, "vertex_count", None)
        if isinstance(count, int) and count > lim.max_cells:
            raise self.error(f"{what} gave {count:,} vertices, more than the limit of "
                             f"{lim.max_cells:,} (max_cells)", node, unit, LimitError)

    # ------------------------------------------------------------------ forms
    def _range(self, low, high, node, unit):
        for x in (low, high):
            if not stdlib.is_int(x):
                raise self.error(f"`..` needs whole numbers, got {describe(x)}", node, unit)
        low, high = int(low), int(high)
        if high - low + 1 > self.limits.max_items:
            raise self.error(f"the range {low}..{high} has {big(high - low + 1)} items, more than "
                             f"the limit of {self.limits.max_items:,} (max_items)", node, unit,
                             LimitError)
        return list(range(low, high + 1))

    def _compose(self, fns, node, unit):
        for k, f in enumerate(fns):
            if not stdlib.is_fun(f):
                raise self.error(f"`~` composes functions, but item {k + 1} is {describe(f)}",
                                 node, unit)
        if all(isinstance(f, Fun) and not isinstance(f, Closure) for f in fns):
            # the vocabulary's own composition: T ~ R of two transforms is one transform,
            # which STRUCT places
            try:
                return reduce(operator.matmul, fns)
            except Exception:  # noqa: BLE001 - a composition the vocabulary refuses: ours below
                pass
        interp = self

        def composed(*x):
            value = x[0] if len(x) == 1 else list(x)
            for f in reversed(fns):
                value = interp.apply(f, value, node, unit)
            return value

        return Fun(composed, " ~ ".join(getattr(f, "name", "f") for f in fns))

    def _construct(self, fns, node, unit):
        for k, f in enumerate(fns):
            if not stdlib.is_fun(f):
                raise self.error(f"a construction [f, g, …] holds functions, but item {k + 1} is "
                                 f"{describe(f)}", node, unit)
        interp = self

        def construct(*x):
            value = x[0] if len(x) == 1 else list(x)
            return [interp.apply(f, value, node, unit) for f in fns]

        return Fun(construct, "[" + ", ".join(getattr(f, "name", "f") for f in fns) + "]")

    def _logical(self, node, env, unit):
        for operand in node.operands:
            value = _truth(self.eval(operand, env, unit), node, unit, self)
            if node.op == "AND" and not value:
                return False
            if node.op == "OR" and value:
                return True
        return node.op == "AND"

    def _opfun(self, op, node, unit):
        interp = self

        def fold(seq):
            if not stdlib.is_seq(seq):
                raise interp.error(f"`{op}` as a function takes a sequence, got {describe(seq)}",
                                   node, unit)
            items = list(seq)
            if not items:
                raise interp.error(f"`{op}` of an empty sequence", node, unit)
            if op == "-" and len(items) == 1:
                return interp.binary("-", 0, items[0], node, unit)
            value = items[0]
            for x in items[1:]:
                value = interp.binary(op, value, x, node, unit)
            return value

        return Fun(fold, op)

    # ------------------------------------------------------------------ arithmetic
    def binary(self, op, a, b, node, unit):
        return _binary(self, op, a, b, node, unit)

    # ------------------------------------------------------------------ PLaSM++ adapters
    def _adapters(self) -> dict:
        return make_adapters(self)


def _prefixed(name: str, text: str) -> str:
    """``name: text`` unless the library's message already starts with the name."""
    bare = name.strip("`")
    return text if text.upper().startswith(bare.upper()) else f"{name}: {text}"


def _truth(value, node, unit, interp) -> bool:
    try:
        return bool(value)
    except (TypeError, ValueError):
        raise interp.error(f"{describe(value)} is not a truth value", node, unit) from None
