"""The studio's modeling tools in a real browser (Debian chromium through Playwright,
a real ``kinegraph studio`` subprocess): a new user builds a vase on the lathe, types
a polyhedron, imports an OBJ, and the viewport draws Luxo as ``kinegraph still`` does.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import struct
import subprocess
import sys

import numpy as np
from studio_fixture import ROOT, open_page, project_document, studio, studio_browser, wait_for  # noqa: F401

PROFILE_CANVAS = 320   # px: the lathe canvas (square)
PROFILE_MARGIN = 24    # px around its drawing area; 4 scene units across by default




def glb(server, pid) -> tuple[dict, bytes]:
    """The project's scene.glb as (glTF JSON, binary chunk)."""
    status, data, _ = server.request("GET", f"/api/projects/{pid}/scene.glb")
    assert status == 200, data[:200]
    magic, _, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and length == len(data)
    json_len, _ = struct.unpack_from("<I4s", data, 12)
    gltf = json.loads(data[20:20 + json_len])
    rest = 20 + json_len
    binary = b""
    if rest < len(data):
        bin_len, _ = struct.unpack_from("<I4s", data, rest)
        binary = data[rest + 8:rest + 8 + bin_len]
    return gltf, binary


def accessor(gltf, binary, index) -> np.ndarray:
    acc = gltf["accessors"][index]
    view = gltf["bufferViews"][acc["bufferView"]]
    dtype = {5126: np.float32, 5125: np.uint32, 5123: np.uint16, 5121: np.uint8}[acc["componentType"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    stride = view.get("byteStride", 0) or np.dtype(dtype).itemsize * width
    raw = np.frombuffer(binary, dtype=np.uint8, count=stride * (acc["count"] - 1) + np.dtype(dtype).itemsize * width,
                        offset=start)
    rows = [np.frombuffer(raw[i * stride:i * stride + np.dtype(dtype).itemsize * width].tobytes(), dtype=dtype)
            for i in range(acc["count"])]
    return np.array(rows)


def mesh_of_node(gltf, node_id):
    """The primitive of the glTF node named ``node_id`` (kinegraph names nodes by id)."""
    for node in gltf["nodes"]:
        if node.get("name") == node_id and "mesh" in node:
            return gltf["meshes"][node["mesh"]]["primitives"][0]
    return None


def capture(page, t, width, height, factor=1) -> np.ndarray:
    """The viewport drawn as `kinegraph still` draws it, averaged to width × height."""
    url = page.evaluate("([t, w, h, f]) => window.kinegraphCapture(t, w, h, f)", [t, width, height, factor])
    from PIL import Image

    image = np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB"), dtype=np.float64)
    assert image.shape == (height * factor, width * factor, 3)
    return image.reshape(height, factor, width, factor, 3).mean(axis=(1, 3))


def scene_ready(page, server, pid, node_id=None):
    """Waits until the page shows the server's current scene (and, given, the node's mesh)."""
    def ready():
        version = document_status(server, pid)
        if node_id is not None:
            gltf, _ = glb(server, pid)
            if mesh_of_node(gltf, node_id) is None:
                return False
        return version and page.get_by_text(f"scene {version}").count() > 0
    wait_for(ready, what="the page to load the new scene")


def document_status(server, pid):
    status, _, headers = server.request("GET", f"/api/projects/{pid}/scene.glb")
    return headers.get("X-Scene-Version") or headers.get("x-scene-version") if status == 200 else None


def profile_position(canvas, r, z):
    """Where profile point (r, z) is on the lathe canvas (4 units across by default),
    in CSS pixels of its box (the panel may draw the canvas smaller than 320 px)."""
    px = canvas.bounding_box()["width"] / PROFILE_CANVAS
    unit = (PROFILE_CANVAS - 2 * PROFILE_MARGIN) / 4
    return {"x": (PROFILE_MARGIN + r * unit) * px, "y": (PROFILE_CANVAS - PROFILE_MARGIN - z * unit) * px}


def menu(page, top, item):
    page.get_by_role("menubar").get_by_role("menuitem", name=top, exact=True).click()
    page.get_by_role("menu", name=top).get_by_role("menuitem", name=item).click()


def node_id_named(server, pid, name, recipe_type):
    doc = project_document(server, pid)
    for nid, node in doc["nodes"].items():
        if (node.get("recipe") or {}).get("type") == recipe_type and node.get("name") == name:
            return nid, node
    return None


def test_a_new_user_builds_a_vase(studio, studio_browser):  # noqa: F811
    pid = studio.create_project("vase class", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    page = sp.page
    try:
        wait_for(lambda: page.evaluate("typeof window.kinegraphCapture === 'function'"), what="the modeling tools")
        scene_ready(page, studio, pid)
        empty = capture(page, 0.0, 160, 120)
        menu(page, "Add", "Lathe…")
        canvas = page.get_by_role("application", name="Lathe profile")
        canvas.wait_for()
        # six points of a vase profile (r, z) in scene units; 4 units span the canvas
        profile = [(0.0, 0.0), (1.0, 0.0), (1.5, 1.0), (0.8, 2.0), (0.7, 2.6), (1.2, 3.2)]
        for r, z in profile:
            canvas.click(position=profile_position(canvas, r, z))
        steps = page.get_by_label("Rotation steps")
        steps.fill("32")
        steps.dispatch_event("input")
        assert page.get_by_label("Points").input_value() == "6"
        page.get_by_role("button", name="Create").click()
        page.get_by_role("tree").get_by_role("treeitem", name="Lathe").wait_for()

        found = wait_for(lambda: node_id_named(studio, pid, "Lathe", "revolve"), what="the revolve node")
        nid, node = found
        recipe = node["recipe"]
        assert recipe["segments"] == 32 and recipe["angle"] == 360
        points = np.array(recipe["profile"])
        assert points.shape == (6, 2)
        assert np.allclose(points, profile, atol=0.02)

        def built():
            gltf, binary = glb(studio, pid)
            prim = mesh_of_node(gltf, nid)
            return (gltf, binary, prim) if prim else None
        gltf, binary, prim = wait_for(built, what="the server to build the vase")
        acc = gltf["accessors"][prim["attributes"]["POSITION"]]
        lo, hi = np.array(acc["min"]), np.array(acc["max"])
        rmax = points[:, 0].max()
        assert np.allclose(lo, [-rmax, -rmax, points[:, 1].min()], atol=0.05), lo
        assert np.allclose(hi, [rmax, rmax, points[:, 1].max()], atol=0.05), hi

        scene_ready(page, studio, pid, nid)
        page.wait_for_timeout(300)   # the glb is in; its materials are made on the next frame
        vase = capture(page, 0.0, 160, 120)
        # the same panel edits the solid later
        page.get_by_role("tree").get_by_role("treeitem", name="Lathe").click()
        page.get_by_role("button", name="Edit profile").click()
        lathe = page.get_by_role("region", name="Lathe")
        lathe.get_by_text("Editing Lathe").wait_for()
        assert lathe.get_by_label("Points").input_value() == "6"
        assert lathe.get_by_role("button", name="Update").is_enabled()
        # drag a point, insert one on a segment, delete it again, and update the solid
        box = canvas.bounding_box()

        def mouse_to(r, z):
            p = profile_position(canvas, r, z)
            page.mouse.move(box["x"] + p["x"], box["y"] + p["y"])
        mouse_to(0.8, 2.0)
        page.mouse.down()
        mouse_to(0.65, 2.0)
        mouse_to(0.5, 2.0)
        page.mouse.up()
        canvas.click(position=profile_position(canvas, 0.5, 0.0))
        assert lathe.get_by_label("Points").input_value() == "7"
        canvas.dblclick(position=profile_position(canvas, 0.5, 0.0))
        assert lathe.get_by_label("Points").input_value() == "6"
        lathe.get_by_role("button", name="Update").click()
        wait_for(lambda: abs(project_document(studio, pid)["nodes"][nid]["recipe"]["profile"][3][0] - 0.5) < 0.02,
                 what="the dragged point in the document")
        assert len(project_document(studio, pid)["nodes"][nid]["recipe"]["profile"]) == 6
        # a colleague's pointer over their lathe canvas shows in ours, with their name
        other = open_page(studio_browser, studio, f"/p/{pid}", user=("Bo", "#3cb44b"))
        try:
            menu(other.page, "Add", "Lathe…")
            theirs = other.page.get_by_role("application", name="Lathe profile")
            theirs.hover(position=profile_position(theirs, 1.0, 2.0))
            theirs.hover(position=profile_position(theirs, 1.0, 2.5))
            named = re.compile(r"Bo at r 1\.\d\d, z 2\.\d\d")
            lathe.get_by_label("Others in the lathe").filter(has_text=named).wait_for()
            other.assert_clean()
        finally:
            other.close()
        changed = np.abs(vase - empty).max(axis=2) > 24
        # kinegraph frames the vase: the middle of the picture is where it must show
        assert changed[40:80, 60:100].mean() > 0.5, changed.mean()
        sp.assert_clean()
    finally:
        sp.close()


def test_typed_polygons_name_the_bad_row(studio, studio_browser):  # noqa: F811
    pid = studio.create_project("polygons", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    page = sp.page
    try:
        menu(page, "Add", "Polygons…")
        panel = page.get_by_role("region", name="Polygons")
        vertices = panel.get_by_role("group", name="Vertex table")
        # paste a tetrahedron from a spreadsheet (tab-separated rows)
        text = "x\ty\tz\n0\t0\t0\n2\t0\t0\n0\t2\t0\n0\t0\t2"
        vertices.evaluate("""(el, text) => { const dt = new DataTransfer(); dt.setData('text/plain', text);
            el.dispatchEvent(new ClipboardEvent('paste', { clipboardData: dt, bubbles: true, cancelable: true })); }""",
                          text)
        assert panel.get_by_label("vertex 3 z").input_value() == "2"
        bad = panel.get_by_label("face 2 vertices")
        bad.fill("1 2 7")
        bad.dispatch_event("change")
        alert = panel.get_by_role("alert", name="Polygon errors")
        assert "face 2: vertex index 7 is out of range" in alert.inner_text()
        rows = panel.get_by_role("table", name="Faces").locator("tbody tr")
        assert rows.nth(2).get_attribute("aria-invalid") == "true"
        assert rows.nth(1).get_attribute("aria-invalid") is None
        create = panel.get_by_role("button", name="Create")
        assert create.is_disabled()
        bad.fill("1 2 3")
        bad.dispatch_event("change")
        assert alert.inner_text().strip() == ""
        assert rows.nth(2).get_attribute("aria-invalid") is None
        create.click()

        nid, node = wait_for(lambda: node_id_named(studio, pid, "Polygons", "polyhedron"), what="the polyhedron")
        assert len(node["recipe"]["faces"]) == 4

        def built():
            gltf, binary = glb(studio, pid)
            prim = mesh_of_node(gltf, nid)
            return (gltf, binary, prim) if prim and "COLOR_0" in prim["attributes"] else None
        gltf, binary, prim = wait_for(built, what="the server to build the polyhedron")
        colours = accessor(gltf, binary, prim["attributes"]["COLOR_0"])[:, :3]
        assert len(np.unique(np.round(colours, 3), axis=0)) == 4
        # the same panel edits it later
        page.get_by_role("tree").get_by_role("treeitem", name="Polygons").click()
        page.get_by_role("button", name="Edit polygons").click()
        assert panel.get_by_label("face 2 vertices").input_value() == "1 2 3"
        assert panel.get_by_label("vertex 1 x").input_value() == "2"
        assert panel.get_by_role("button", name="Update").is_enabled()
        sp.assert_clean()
    finally:
        sp.close()


OBJ = b"""# a unit square pyramid
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1
f 1 4 3 2
f 1 2 5
f 2 3 5
f 3 4 5
f 4 1 5
"""


def test_import_an_obj(studio, studio_browser, tmp_path):  # noqa: F811
    pid = studio.create_project("import", "empty")
    path = tmp_path / "pyramid.obj"
    path.write_bytes(OBJ)
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    page = sp.page
    try:
        with page.expect_file_chooser() as chooser:
            menu(page, "File", "Import mesh…")
        chooser.value.set_files(str(path))
        page.get_by_role("tree").get_by_role("treeitem", name="pyramid").wait_for()
        nid, node = wait_for(lambda: node_id_named(studio, pid, "pyramid", "mesh_asset"), what="the imported node")
        assert re.fullmatch(r"[0-9a-f]{64}", node["recipe"]["asset"])

        def built():
            gltf, _ = glb(studio, pid)
            return mesh_of_node(gltf, nid)
        prim = wait_for(built, what="the server to build the imported mesh")
        gltf, _ = glb(studio, pid)
        acc = gltf["accessors"][prim["attributes"]["POSITION"]]
        assert np.allclose(acc["min"], [0, 0, 0]) and np.allclose(acc["max"], [1, 1, 1])

        # the same file dropped on the viewport: a second node on the same stored asset
        page.evaluate("""(text) => {
            const dt = new DataTransfer();
            dt.items.add(new File([text], 'dropped.obj', { type: 'text/plain' }));
            const target = document.querySelector('.viewport canvas').parentElement;
            for (const type of ['dragover', 'drop'])
                target.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
        }""", OBJ.decode())
        page.get_by_role("tree").get_by_role("treeitem", name="dropped").wait_for()
        dropped = wait_for(lambda: node_id_named(studio, pid, "dropped", "mesh_asset"), what="the dropped node")
        assert dropped[1]["recipe"]["asset"] == node["recipe"]["asset"]
        assert len(studio.api("GET", f"/api/projects/{pid}/assets")) == 1
        sp.assert_clean()
    finally:
        sp.close()


def test_viewport_draws_luxo_as_kinegraph_still(studio, studio_browser, tmp_path):  # noqa: F811
    pid = studio.create_project("luxo look", "luxo")
    width, height, t = 320, 180, 1.0
    kgproj = tmp_path / "luxo.kgproj"
    kgproj.write_text(json.dumps(project_document(studio, pid)))
    still = tmp_path / "still.png"
    run = subprocess.run([sys.executable, "-m", "kinegraph", "still", str(kgproj), "--time", str(t),
                          "--size", f"{width}x{height}", "-o", str(still)],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert run.returncode == 0, run.stderr
    from PIL import Image

    expected = np.asarray(Image.open(still).convert("RGB"), dtype=np.float64)
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    page = sp.page
    try:
        wait_for(lambda: page.evaluate("typeof window.kinegraphCapture === 'function'"), what="the modeling tools")
        scene_ready(page, studio, pid)
        page.wait_for_timeout(300)
        # `kinegraph still` supersamples 2 × 2 (aa 4): so does the capture
        got = capture(page, t, width, height, factor=2)
        diff = np.abs(got - expected).mean()
        assert diff <= 4.0, f"mean difference {diff:.2f}/255 between the viewport and kinegraph still"
        sp.assert_clean()
    finally:
        sp.close()

