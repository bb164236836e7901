"""How the studio builder collects errors: one line per item, never an exception.

:class:`Errors` is the builder's dict item id → one-line message (a second problem of
the same item is appended after ``"; "``); :func:`message` turns an exception into
such a line (a :class:`kinegraph.errors.KinegraphError`'s own one line; anything else
its type and text, whitespace folded, at most 500 characters).
"""

from __future__ import annotations

from kinegraph.errors import KinegraphError


def message(exc: BaseException) -> str:
    if isinstance(exc, KinegraphError):
        return exc.one_line()
    return " ".join(f"{type(exc).__name__}: {exc}".split())[:500]


class Errors(dict):
    def add(self, key: str, message: str) -> None:
        self[key] = f"{self[key]}; {message}" if key in self else message
