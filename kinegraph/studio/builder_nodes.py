"""The studio builder's nodes: fields read, parents and instances linked, meshes built.

:class:`NodesMixin` (mixed into :class:`kinegraph.studio.builder.Builder`) reads a
document's ``nodes`` into kinegraph Nodes (translations in scene units, rotations as
unit quaternions w, x, y, z, scales as factors), places them under their parents
(at most :data:`MAX_DEPTH` levels, no cycles), links ``instance`` nodes to the nodes
they show (no cycles; at most :data:`MAX_EXPANDED` node instances once expanded),
picks the camera and the lights, and builds each mesh node's recipe through the
builder's mesh cache (at most ``schema.MAX_TRIANGLES`` triangles per document),
with its texture where its material has one. Every problem becomes an error naming
the node; the rest still builds.
"""

from __future__ import annotations

import kinegraph as kg
from kinegraph.errors import KinegraphError
from kinegraph.studio import readers
from kinegraph.studio import schema as S
from kinegraph.studio.builder_errors import Errors, message
from kinegraph.studio.recipes import build_recipe, recipe_key
from kinegraph.studio.textures import node_texture, scaled_uvs, textured_material

MAX_DEPTH = 256              # nesting of parents (and instances) below the root
MAX_EXPANDED = 200_000       # node instances after expanding the instance DAG


class NodesMixin:
    """The nodes and meshes of :class:`~kinegraph.studio.builder.Builder`: it uses the
    builder's ``meshes``, ``_cached_triangles``, ``last_good``, ``mesh_builds``,
    ``max_cached``, ``assets`` and ``textures`` (see there) and, during one build,
    ``_triangles`` (the document's triangles so far) and ``_counted`` (the recipe keys
    counted in them).
    """

    # ------------------------------------------------------------------ nodes
    def _nodes(self, items: dict, errors: Errors):
        fields: dict[str, dict] = {}
        for nid, item in items.items():
            try:
                S.check_id(nid, "node id")
                fields[nid] = self._node_fields(nid, S.mapping(item, f"node {nid!r}"), errors)
            except KinegraphError as exc:
                errors.add(str(nid)[:64], message(exc))
        parents = self._parents(fields, errors)
        self._inheritors(fields, parents, errors)
        instance_of = self._instance_links(fields, parents, errors)
        nodes = {nid: kg.Node(nid, mesh=f["mesh"], material=f["material"],
                              translation=f["translation"], rotation=f["rotation"],
                              scale=f["scale"], visible=f["visible"])
                 for nid, f in fields.items() if nid in parents}
        children: dict[str, list] = {}
        for nid, parent in parents.items():
            children.setdefault(parent, []).append(nid)
        def order(nid):
            return fields[nid]["order"], nid

        for parent, kids in children.items():
            if parent is not None:
                nodes[parent].add(*(nodes[k] for k in sorted(kids, key=order)))
        for nid, target in instance_of.items():
            nodes[nid].add(nodes[target])
        roots = sorted(children.get(None, []), key=order)
        camera = None
        lights = []
        for nid in sorted(parents, key=order):
            f = fields[nid]
            try:
                if f["kind"] == "camera" and camera is None and f["visible"]:
                    camera = readers.camera(nid, f)
                elif f["kind"] == "light" and f["visible"]:
                    lights.append(readers.light(nid, f))
            except KinegraphError as exc:
                errors.add(nid, message(exc))
        return nodes, roots, camera, lights

    def _node_fields(self, nid: str, item: dict, errors: Errors) -> dict:
        where = f"node {nid!r}"
        out = {"name": nid, "parent": None, "order": 0.0, "kind": "group", "recipe": None,
               "translation": (0.0, 0.0, 0.0), "rotation": (1.0, 0.0, 0.0, 0.0),
               "scale": (1.0, 1.0, 1.0), "material": None, "visible": True, "mesh": None,
               "instance_of": None, "camera": {}, "light": {}}
        fields_read = {
            "name": lambda v: S.text(v, f"{where} name"),
            "parent": lambda v: S.check_id(v, f"{where} parent"),
            "order": lambda v: S.number(v, f"{where} order", -1e12, 1e12),
            "kind": lambda v: S.choice(v, S.NODE_KINDS, f"{where} kind"),
            "translation": lambda v: S.vector(v, 3, f"{where} translation"),
            "rotation": lambda v: S.quaternion(v, f"{where} rotation"),
            "scale": lambda v: S.vector(v, 3, f"{where} scale"),
            "visible": lambda v: S.boolean(v, f"{where} visible"),
            "material": lambda v: readers.material(v, f"{where} material"),
            "instance_of": lambda v: S.check_id(v, f"{where} instance_of"),
            "camera": lambda v: S.mapping(v, f"{where} camera"),
            "light": lambda v: S.mapping(v, f"{where} light"),
        }
        for key, read in fields_read.items():
            if item.get(key) is not None:
                try:
                    out[key] = read(item[key])
                except KinegraphError as exc:
                    errors.add(nid, message(exc))
        out["recipe"] = item.get("recipe")
        out["texture"] = spec = self._texture_spec(nid, item, out["kind"], errors)
        if out["kind"] == "mesh":
            out["mesh"] = self._mesh(nid, out["recipe"], errors, spec)
            if spec is not None:
                out["material"] = self._textured(nid, out, spec, errors)
        elif out["kind"] == "instance" and out["instance_of"] is None:
            errors.add(nid, f"{where} instance_of: missing; an instance node names the node "
                       "it shows")
        return out

    # ------------------------------------------------------------------ textures
    def _texture_spec(self, nid: str, item: dict, kind: str, errors: Errors):
        """The checked ``material.texture`` of a node, or None (none, or in error)."""
        try:
            return node_texture(nid, item, kind)
        except KinegraphError as exc:
            errors.add(nid, message(exc))
            return None

    def _textured(self, nid: str, f: dict, spec, errors: Errors):
        """The node's material with its texture (untextured, with an error naming the
        node, when the picture or the mesh's coordinates fail)."""
        try:
            return textured_material(nid, f["recipe"], f["mesh"], f["material"], spec,
                                     self.textures, self.assets)
        except KinegraphError as exc:
            errors.add(nid, message(exc))
            return f["material"]

    def _inheritors(self, fields: dict, parents: dict, errors: Errors) -> None:
        """Mesh nodes without a material of their own below a textured node: rebuilt
        with that texture's coordinates where their recipe makes them; otherwise given
        the material without its texture and an error (kinegraph refuses to draw a
        texture on a mesh without coordinates; the rest of the scene builds)."""
        for nid, f in fields.items():
            if nid not in parents or f["material"] is not None or f["mesh"] is None \
                    or f["mesh"].uvs is not None:
                continue
            cur = parents[nid]
            while cur is not None and fields[cur]["material"] is None:
                cur = parents[cur]
            inherited = fields[cur]["material"] if cur is not None else None
            if inherited is None or inherited.texture is None:
                continue
            mesh = self._mesh(nid, f["recipe"], errors, fields[cur]["texture"])
            if mesh is not None and mesh.uvs is not None:
                f["mesh"] = mesh
                continue
            f["material"] = inherited.with_(texture=None)
            errors.add(nid, f"node {nid!r} material: inherits the texture of {cur!r} but its "
                       "mesh has no texture coordinates; it is drawn untextured")

    def _mesh(self, nid: str, recipe, errors: Errors, texture=None):
        """The mesh of a node's recipe (cached); with ``texture`` (a TextureSpec) built
        with natural texture coordinates, multiplied by the texture's scale."""
        if recipe is None:
            errors.add(nid, f"node {nid!r} recipe: missing; a mesh node needs a recipe such as "
                       '{"type": "cuboid"}')
            return self.last_good.get(nid)
        uvs = texture is not None
        key = recipe_key(recipe) + (f":uvs{texture.scale!r}" if uvs else "")
        mesh = self.meshes.get(key)
        if mesh is None and self._triangles >= S.MAX_TRIANGLES:
            # the document's budget is spent: nothing more is built (each build costs time
            # and memory), so a document of thousands of big recipes cannot stall a room
            errors.add(nid, f"node {nid!r} recipe: the document's meshes already reach "
                       f"{S.MAX_TRIANGLES} triangles; use fewer segments or nodes")
            return None
        if mesh is None:
            try:
                self.mesh_builds += 1
                mesh = build_recipe(recipe, f"node {nid!r} recipe", assets=self.assets, uvs=uvs)
                if uvs and mesh.uvs is not None:
                    mesh = scaled_uvs(mesh, texture.scale)
            except Exception as exc:
                errors.add(nid, message(exc))
                return self.last_good.get(nid)
            self.meshes[key] = mesh
            self._cached_triangles += len(mesh.triangles)
            # bounded by count and by size: the oldest meshes go first
            while len(self.meshes) > self.max_cached or (
                    self._cached_triangles > 2 * S.MAX_TRIANGLES and len(self.meshes) > 1):
                self._cached_triangles -= len(self.meshes.pop(next(iter(self.meshes))).triangles)
        if key not in self._counted:  # a mesh shared by several nodes counts once
            if self._triangles + len(mesh.triangles) > S.MAX_TRIANGLES:
                errors.add(nid, f"node {nid!r} recipe: the document's meshes would exceed "
                           f"{S.MAX_TRIANGLES} triangles; use fewer segments or nodes")
                self._triangles = S.MAX_TRIANGLES   # spent: no further recipe is built
                return None
            self._counted.add(key)
            self._triangles += len(mesh.triangles)
        self.last_good[nid] = mesh
        return mesh

    def _parents(self, fields: dict, errors: Errors) -> dict:
        """id → parent id (None at the root) for every node that has a place; nodes in
        a cycle of parents, or below one, or nested too deep, get an error."""
        parents: dict = {}
        depth: dict = {None: 0}
        for nid in sorted(fields):
            chain, seen, cur, problem = [], set(), nid, None
            while cur is not None and cur not in parents:
                if cur in seen:
                    loop = chain[chain.index(cur):] + [cur]
                    problem = (f"node {nid!r} parent: the parents form a cycle "
                               f"{' → '.join(loop)}; a node cannot be its own ancestor")
                    break
                seen.add(cur)
                chain.append(cur)
                parent = fields[cur]["parent"]
                if parent is not None and parent not in fields:
                    errors.add(cur, f"node {cur!r} parent {parent!r}: not a node of the "
                               "document; the node is placed at the root")
                    fields[cur]["parent"] = parent = None
                cur = parent
            if problem is None and depth[cur] + len(chain) > MAX_DEPTH:
                problem = f"node {nid!r} parent: nested more than {MAX_DEPTH} levels deep"
            if problem is not None:
                errors.add(nid, problem)
                continue
            for k, c in enumerate(reversed(chain)):
                parents[c] = fields[c]["parent"]
                depth[c] = depth[cur] + k + 1
        return parents

    def _instance_links(self, fields: dict, parents: dict, errors: Errors) -> dict:
        """instance node id → shown node id, for links that exist, make no cycle and
        keep the expanded scene under MAX_EXPANDED node instances."""
        children: dict = {}
        for nid, parent in parents.items():
            children.setdefault(parent, []).append(nid)
        links: dict = {}

        def reaches(start, goal) -> bool:
            stack, seen = [start], set()
            while stack:
                n = stack.pop()
                if n == goal:
                    return True
                if n in seen:
                    continue
                seen.add(n)
                stack.extend(children.get(n, ()))
                if n in links:
                    stack.append(links[n])
            return False

        def expanded() -> int:
            memo: dict = {}
            order = list(parents)
            # iterative post-order over the DAG (no recursion: depth is bounded but large)
            for start in order:
                stack = [(start, False)]
                while stack:
                    n, done = stack.pop()
                    if n in memo:
                        continue
                    below = list(children.get(n, ())) + ([links[n]] if n in links else [])
                    if done:
                        memo[n] = min(MAX_EXPANDED + 1, 1 + sum(memo[c] for c in below))
                    else:
                        stack.append((n, True))
                        stack.extend((c, False) for c in below if c not in memo)
            return sum(memo[r] for r in children.get(None, ()))

        for nid in sorted(parents):
            target = fields[nid]["instance_of"]
            if fields[nid]["kind"] != "instance" or target is None:
                continue
            if target not in parents:
                errors.add(nid, f"node {nid!r} instance_of {target!r}: not a node that builds "
                           "(missing, or in error)")
                continue
            if reaches(target, nid):
                errors.add(nid, f"node {nid!r} instance_of {target!r}: the instance would contain "
                           "itself (a cycle); show a node that is not its ancestor")
                continue
            links[nid] = target
            if expanded() > MAX_EXPANDED:
                del links[nid]
                errors.add(nid, f"node {nid!r} instance_of {target!r}: the scene would expand to "
                           f"more than {MAX_EXPANDED} node instances")
        return links
