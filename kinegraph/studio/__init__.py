"""kinegraph studio: collaborative projects as Yjs documents, built into animations.

The document (``schema``, ``recipes``, ``migrate``), the builder (``builder.build``)
and the Python writer (``document.Document``) need only kinegraph's core; the server
(``app``, ``rooms``, ``store``) needs pycrdt, pycrdt-websocket, pycrdt-store,
Starlette and uvicorn and is imported only when used.
"""

from kinegraph.studio.builder import Builder, BuildResult, build
from kinegraph.studio.schema import SCHEMA_VERSION, DocumentError

__all__ = ["SCHEMA_VERSION", "BuildResult", "Builder", "DocumentError", "build"]
