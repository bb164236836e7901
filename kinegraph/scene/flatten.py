"""The instance table: a node DAG unrolled into the paths from its root.

The table lives with the nodes it is made of (:mod:`kinegraph.scene.node`); this
module keeps its names importable from here.
"""

from kinegraph.scene.node import Instances, expand, flatten

__all__ = ["Instances", "expand", "flatten"]
