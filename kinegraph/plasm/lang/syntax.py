"""The abstract syntax of PLaSM programs: the nodes the parser builds and the
evaluator walks. Every node keeps the line, column and width (characters) of the
source it came from, for error messages."""

from __future__ import annotations


class Node:
    __slots__ = ("line", "column", "width")

    def at(self, line: int, column: int, width: int = 1):
        self.line, self.column, self.width = line, column, max(1, width)
        return self


class Number(Node):
    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value


class String(Node):
    __slots__ = ("value",)

    def __init__(self, value: str):
        self.value = value


class Name(Node):
    """A name as written (``text``) and its key (``key``, upper case: names are
    case-insensitive)."""

    __slots__ = ("text", "key")

    def __init__(self, text: str):
        self.text = text
        self.key = text.upper()


class OpFun(Node):
    """An operator used as a function value: ``AA:/``, ``*:<2, 3>``."""

    __slots__ = ("op",)

    def __init__(self, op: str):
        self.op = op


class Sequence(Node):
    __slots__ = ("items",)

    def __init__(self, items):
        self.items = items


class Construction(Node):
    """``[f, g]``: the function x ↦ <f:x, g:x>."""

    __slots__ = ("items",)

    def __init__(self, items):
        self.items = items


class Range(Node):
    __slots__ = ("low", "high")

    def __init__(self, low, high):
        self.low, self.high = low, high


class Apply(Node):
    __slots__ = ("function", "argument")

    def __init__(self, function, argument):
        self.function, self.argument = function, argument


class Compose(Node):
    __slots__ = ("functions",)

    def __init__(self, functions):
        self.functions = functions


class Binary(Node):
    """Infix arithmetic or geometry: ``+ - * / & ^ **`` and comparisons."""

    __slots__ = ("op", "left", "right")

    def __init__(self, op: str, left, right):
        self.op, self.left, self.right = op, left, right


class Negate(Node):
    __slots__ = ("operand",)

    def __init__(self, operand):
        self.operand = operand


class Logical(Node):
    """``a AND b AND …`` / ``a OR b OR …``, evaluated left to right, stopping early."""

    __slots__ = ("op", "operands")

    def __init__(self, op: str, operands):
        self.op, self.operands = op, operands


class Infix(Node):
    """A function name written between its two arguments: ``a TOP b`` is ``TOP:<a, b>``."""

    __slots__ = ("name", "left", "right")

    def __init__(self, name: Name, left, right):
        self.name, self.left, self.right = name, left, right


class Param:
    """A formal parameter: its name and, when typed, the predicate and its text."""

    __slots__ = ("name", "predicate", "predicate_text")

    def __init__(self, name: Name, predicate=None, predicate_text: str = ""):
        self.name, self.predicate, self.predicate_text = name, predicate, predicate_text


class Definition(Node):
    """``DEF name (group) (group) … = body WHERE locals END``; ``groups`` is a list of
    parameter lists (one per parenthesised group, curried), ``where`` local
    definitions."""

    __slots__ = ("name", "groups", "body", "where")

    def __init__(self, name: Name, groups, body, where):
        self.name, self.groups, self.body, self.where = name, groups, body, where


class Program:
    __slots__ = ("items", "source", "file")

    def __init__(self, items, source: str, file: str):
        self.items, self.source, self.file = items, source, file
