"""The language's error: a message with the file, line and column of the token at
fault and, under the source line, a caret marking it."""

from __future__ import annotations

from kinegraph.errors import PlasmError as _VocabularyError


class PlasmError(_VocabularyError):
    """An error in a PLaSM program: a syntax error, an unknown name, a predicate that
    fails, a library function refusing its argument, a sandbox limit.

    ``file``, ``line`` and ``column`` (1-based; 0 when unknown) place it; ``message``
    is the bare text; ``str(error)`` adds the place and the caret line, and
    :meth:`one_line` gives ``file:line:column: message``.
    """

    def __init__(self, message: str, *, file: str = "<program>", line: int = 0, column: int = 0,
                 source: str | None = None, width: int = 1):
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.source_line = _line_of(source, line)
        self.width = max(1, width)
        super().__init__(self._render())

    def _render(self) -> str:
        head = f"{self.where()}: {self.message}"
        if not self.source_line or self.column < 1:
            return head
        text = self.source_line.expandtabs(1)
        width = min(self.width, max(1, len(text) - self.column + 1))
        return f"{head}\n    {text}\n    {' ' * (self.column - 1)}{'^' * width}"

    def where(self) -> str:
        if self.line < 1:
            return self.file
        return f"{self.file}:{self.line}:{self.column}"

    def one_line(self) -> str:
        return f"{self.where()}: {' '.join(self.message.split())}"


def _line_of(source: str | None, line: int) -> str:
    if not source or line < 1:
        return ""
    lines = source.splitlines()
    return lines[line - 1] if line <= len(lines) else ""


class LimitError(PlasmError):
    """A sandbox limit passed (steps, time, recursion, sizes)."""
