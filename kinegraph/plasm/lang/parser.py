"""Parsing PLaSM source into :mod:`~kinegraph.plasm.lang.syntax` nodes.

Syntax errors become a :class:`~kinegraph.plasm.lang.errors.PlasmError` at the
offending token: an unexpected token (with what would be valid there), an
unbalanced bracket (``unbalanced `<```, at the bracket left open), an unterminated
comment or string.
"""

from __future__ import annotations

import sys
from functools import lru_cache

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from kinegraph.plasm.lang import syntax as ast
from kinegraph.plasm.lang.errors import PlasmError
from kinegraph.plasm.lang.grammar import GRAMMAR

# what a terminal is called in messages
_TERMINALS = {
    "SEMICOLON": "`;`", "RPAR": "`)`", "LPAR": "`(`", "RSQB": "`]`", "LSQB": "`[`",
    "LANGLE": "`<`", "RANGLE": "`>`", "COMMA": "`,`", "COLON": "`:`", "EQUAL": "`=`",
    "NAME": "a name", "NUMBER": "a number", "STRING": "a string", "OPFUN": "an operator",
    "_DEF": "`DEF`", "_WHERE": "`WHERE`", "_END": "`END`", "_AND": "`AND`", "_OR": "`OR`",
    "TILDE": "`~`", "$END": "the end of the program", "__ANON_0": "`::`",
    "PLUS": "`+`", "MINUS": "`-`", "STAR": "`*`", "SLASH": "`/`", "AMP": "`&`", "CARET": "`^`",
    "EQ": "`==`", "NE": "`!=`", "LE": "`<=`", "GE": "`>=`", "DOTDOT": "`..`",
}
_OPENERS = {"(": ")", "[": "]", "<": ">"}
_CLOSERS = {v: k for k, v in _OPENERS.items()}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(GRAMMAR, parser="lalr", propagate_positions=True, maybe_placeholders=False)


def parse(source: str, file: str = "<program>", *, max_source: int = 1_000_000) -> ast.Program:
    """The :class:`~kinegraph.plasm.lang.syntax.Program` of ``source``."""
    if not isinstance(source, str):
        raise PlasmError(f"the program is a {type(source).__name__}; expected text", file=file)
    if len(source) > max_source:
        raise PlasmError(f"the program has {len(source):,} characters, more than the limit "
                         f"of {max_source:,} (max_source)", file=file)
    if "\0" in source:
        line = source[:source.index("\0")].count("\n") + 1
        raise PlasmError("the program holds a NUL character; expected text", file=file, line=line)
    try:
        tree = _parser().parse(source)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, source, file) from None
    builder = _Builder(source, file)
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 20_000))
    try:
        items = [builder.item(child) for child in tree.children]
    except RecursionError:
        raise PlasmError("the program nests brackets or operators too deeply to read",
                         file=file) from None
    finally:
        sys.setrecursionlimit(old)
    return ast.Program(items, source, file)


# ------------------------------------------------------------------ errors
def _syntax_error(exc: UnexpectedInput, source: str, file: str) -> PlasmError:
    unbalanced = _unbalanced(source)
    line = getattr(exc, "line", 0) or 0
    column = getattr(exc, "column", 0) or 0
    if isinstance(exc, UnexpectedCharacters):
        char = source[exc.pos_in_stream] if 0 <= exc.pos_in_stream < len(source) else "?"
        if char == "%":
            return PlasmError("unterminated comment: `%` opens a comment that no `%` closes",
                              file=file, line=line, column=column, source=source)
        if char in "'\"":
            return PlasmError(f"unterminated string: `{char}` opens a string that no `{char}` "
                              "closes on the same line", file=file, line=line, column=column,
                              source=source)
        if unbalanced and char in ")]>":
            return _unbalanced_error(unbalanced, source, file)
        return PlasmError(f"unexpected character `{char}`", file=file, line=line, column=column,
                          source=source)
    if isinstance(exc, (UnexpectedToken, UnexpectedEOF)):
        token = getattr(exc, "token", None)
        at_end = token is None or token.type == "$END"
        if unbalanced and (at_end or str(token) in ")]>;"):
            return _unbalanced_error(unbalanced, source, file)
        expected = sorted({_TERMINALS.get(t, f"`{t.lower()}`") for t in (exc.expected or ())
                           if not t.startswith("__")})
        hint = f"; expected {', '.join(expected[:8])}" if expected else ""
        if at_end:
            end_line = source.count("\n") + 1
            end_col = len(source.rsplit("\n", 1)[-1]) + 1
            return PlasmError(f"the program ends in the middle of an expression{hint}", file=file,
                              line=end_line, column=end_col, source=source)
        return PlasmError(f"unexpected `{token}`{hint}", file=file, line=token.line,
                          column=token.column, source=source, width=len(str(token)))
    return PlasmError(f"syntax error: {exc}", file=file, line=line, column=column, source=source)


def _unbalanced(source: str):
    """The first bracket left unbalanced, as (char, line, column), or None.

    ``<``/``>`` count as brackets except in ``<=``, ``>=``; comments and strings are
    skipped."""
    stack: list[tuple[str, int, int]] = []
    line, col, k, n = 1, 0, 0, len(source)
    while k < n:
        c = source[k]
        col += 1
        if c == "\n":
            line, col = line + 1, 0
        elif c == "%" or c in "'\"":
            end = source.find(c, k + 1)
            if end < 0:
                return None
            skipped = source[k:end]
            line += skipped.count("\n")
            if "\n" in skipped:
                col = len(skipped.rsplit("\n", 1)[-1])
            else:
                col += end - k
            k = end
        elif c in _OPENERS and not (c == "<" and source[k + 1:k + 2] == "="):
            stack.append((c, line, col))
        elif c in _CLOSERS and not (c == ">" and source[k + 1:k + 2] == "="):
            if stack and stack[-1][0] == _CLOSERS[c]:
                stack.pop()
            elif c != ">":  # a lone `>` may be a comparison
                return (c, line, col)
        k += 1
    return stack[-1] if stack else None


def _unbalanced_error(where, source: str, file: str) -> PlasmError:
    char, line, column = where
    if char in _OPENERS:
        text = f"unbalanced `{char}`: no `{_OPENERS[char]}` closes it"
    else:
        text = f"unbalanced `{char}`: no `{_CLOSERS[char]}` opens it"
    return PlasmError(text, file=file, line=line, column=column, source=source)


# ------------------------------------------------------------------ tree → syntax
def _pos(node, item):
    if isinstance(item, Token):
        return node.at(item.line, item.column, len(item))
    meta = item.meta
    if getattr(meta, "empty", True):
        return node.at(0, 0)
    width = meta.end_column - meta.column if meta.end_line == meta.line else 1
    return node.at(meta.line, meta.column, width)


class _Builder:
    def __init__(self, source: str, file: str):
        self.source, self.file = source, file

    def item(self, tree):
        if isinstance(tree, Tree) and tree.data == "definition":
            return self.definition(tree)
        return self.expr(tree)

    def text(self, tree) -> str:
        meta = tree.meta
        lines = self.source.splitlines()
        if meta.line == meta.end_line:
            return lines[meta.line - 1][meta.column - 1:meta.end_column - 1]
        return " ".join(lines[meta.line - 1:meta.end_line])

    def definition(self, tree):
        name_token, *rest = tree.children
        groups, body, where = [], None, []
        for child in rest:
            if isinstance(child, Tree) and child.data == "formals":
                groups.append(self.formals(child))
            elif isinstance(child, Tree) and child.data == "where":
                where = [self.local(c) for c in child.children]
            else:
                body = self.expr(child)
        name = _pos(ast.Name(str(name_token)), name_token)
        return _pos(ast.Definition(name, groups, body, where), name_token)

    def local(self, tree):
        return self.definition(tree)

    def formals(self, tree):
        params = []
        for section in tree.children:
            names = [c for c in section.children if isinstance(c, Token)]
            predicate = next((c for c in section.children if isinstance(c, Tree)), None)
            pred = self.expr(predicate.children[0]) if predicate is not None else None
            text = self.text(predicate) if predicate is not None else ""
            for token in names:
                params.append(ast.Param(_pos(ast.Name(str(token)), token), pred, text))
        return params

    def expr(self, tree):
        if isinstance(tree, Token):
            raise PlasmError(f"unexpected `{tree}`", file=self.file, line=tree.line,
                             column=tree.column, source=self.source)
        kind = tree.data
        kids = tree.children
        method = getattr(self, "x_" + kind, None)
        if method is None:  # a rule with a single child that lark kept
            return self.expr(kids[0])
        return method(tree, kids)

    # single-token atoms
    def x_number(self, tree, kids):
        text = str(kids[0])
        value = float(text) if any(c in text for c in ".eE") else int(text)
        return _pos(ast.Number(value), kids[0])

    def x_string(self, tree, kids):
        return _pos(ast.String(str(kids[0])[1:-1]), kids[0])

    def x_name(self, tree, kids):
        return _pos(ast.Name(str(kids[0])), kids[0])

    def x_opfun(self, tree, kids):
        return _pos(ast.OpFun(str(kids[0])), kids[0])

    def x_and_fun(self, tree, kids):
        return _pos(ast.Name("AND"), tree)

    def x_or_fun(self, tree, kids):
        return _pos(ast.Name("OR"), tree)

    def x_sequence(self, tree, kids):
        items = [self.expr(k) for k in kids if isinstance(k, Tree)]
        return _pos(ast.Sequence(items), tree)

    def x_construction(self, tree, kids):
        return _pos(ast.Construction([self.expr(k) for k in kids]), tree)

    # operators
    def x_or_(self, tree, kids):
        if len(kids) == 1:
            return self.expr(kids[0])
        return _pos(ast.Logical("OR", [self.expr(k) for k in kids]), tree)

    def x_and_(self, tree, kids):
        if len(kids) == 1:
            return self.expr(kids[0])
        return _pos(ast.Logical("AND", [self.expr(k) for k in kids]), tree)

    def x_compare(self, tree, kids):
        if len(kids) == 1:
            return self.expr(kids[0])
        left, op, right = kids
        return _pos(ast.Binary(str(op), self.expr(left), self.expr(right)), op)

    def x_infix(self, tree, kids):
        value = self.expr(kids[0])
        for k in range(1, len(kids), 2):
            name = _pos(ast.Name(str(kids[k])), kids[k])
            value = _pos(ast.Infix(name, value, self.expr(kids[k + 1])), kids[k])
        return value

    def x_range_(self, tree, kids):
        return _pos(ast.Range(self.expr(kids[0]), self.expr(kids[1])), tree)

    def x_binary(self, tree, kids):
        value = self.expr(kids[0])
        for k in range(1, len(kids), 2):
            value = _pos(ast.Binary(str(kids[k]), value, self.expr(kids[k + 1])), kids[k])
        return value

    def x_neg(self, tree, kids):
        operand = self.expr(kids[-1])
        if isinstance(operand, ast.Number):  # a negative literal, e.g. T:2:-18
            return _pos(ast.Number(-operand.value), tree)
        return _pos(ast.Negate(operand), tree)

    def x_power(self, tree, kids):
        return _pos(ast.Binary("**", self.expr(kids[0]), self.expr(kids[1])), tree)

    def x_compose(self, tree, kids):
        if len(kids) == 1:
            return self.expr(kids[0])
        return _pos(ast.Compose([self.expr(k) for k in kids]), tree)

    def x_apply(self, tree, kids):
        value = self.expr(kids[0])
        for k in kids[1:]:
            arg = self.expr(k)
            node = ast.Apply(value, arg)
            # the application is reported where its function starts, spanning to its argument
            width = (arg.column + arg.width - value.column) if arg.line == value.line else value.width
            node.at(value.line, value.column, width)
            value = node
        return value
