"""The studio's workspace in a real browser: Debian Chromium (Playwright) against a
real ``kinegraph studio`` on a free loopback port (tests/browser/studio_fixture.py).

The project list; the hierarchy (group, reparent by drag, an instance in a second comp:
the document is a DAG and the exported glb has one mesh used by two nodes); a gizmo
drag writes the node's transform as one undo step; two users
(an edit in A reaches B — the time is printed —, concurrent moves of two nodes both
survive, each undoes only their own edits, B follows A's camera); offline editing
merging on reconnect; a bad field written by a Python client shows on its node; the
history panel's snapshot, preview and restore (skipped on a server without the history
routes). Every page must stay free of console errors and uncaught exceptions.
"""

from __future__ import annotations

import pytest
import studio_fixture
from pycrdt import Map
from studio_fixture import edit_document, glb_json, open_page, wait_for

studio = studio_fixture.studio                  # the module's server and browser (fixtures)
studio_browser = studio_fixture.studio_browser

# a lost connection makes the browser itself log failed WebSocket / fetch attempts
NETWORK_NOISE = (r"WebSocket connection to .* failed", r"net::ERR_CONNECTION_REFUSED",
                 r"Failed to load resource")


def menu(page, top: str, item: str) -> None:
    page.get_by_role("menubar").get_by_role("menuitem", name=top, exact=True).click()
    page.get_by_role("menu", name=top).get_by_role("menuitem", name=item, exact=True).click()


def tree_item(page, name: str):
    return page.get_by_role("tree", name="Outliner").get_by_role("treeitem", name=name, exact=True)


def nodes(page) -> dict:
    """The page's replica of the document's nodes, as JSON."""
    return page.evaluate("() => window.kinegraphStudio.doc.getMap('nodes').toJSON()")


def by_name(nodes_json: dict, name: str) -> str:
    ids = [k for k, v in nodes_json.items() if v.get("name") == name]
    assert len(ids) == 1, f"expected one node named {name!r}, got {ids}"
    return ids[0]



def drag_onto(page, source: str, target: str) -> None:
    """Drags the outliner row ``source`` onto the row ``target`` until the document
    says so (a drag that began while the tree re-rendered is tried again)."""
    for _ in range(3):
        tree_item(page, source).locator(".tree-row").first.drag_to(tree_item(page, target).locator(".tree-row").first)
        try:
            wait_for(lambda: (n := nodes(page))[by_name(n, source)].get("parent") == by_name(n, target),
                       timeout=5, what=f"{source} under {target}")
            return
        except AssertionError:
            continue
    raise AssertionError(f"dragging {source!r} onto {target!r} did not reparent it")


def test_project_list_creates_duplicates_and_deletes(studio, studio_browser):
    user = open_page(studio_browser, studio, "/")
    page = user.page
    try:
        page.get_by_role("textbox", name="New project name").fill("Workshop")
        page.get_by_role("combobox", name="Template").select_option("vase")
        page.get_by_role("button", name="Create project").click()
        page.wait_for_url("**/p/*")
        tree_item(page, "vase").wait_for()
        page.get_by_role("menubar").get_by_role("menuitem", name="File", exact=True).click()
        for name in ("New project…", "Duplicate project", "Download project (.kgproj)", "Export .glb"):
            assert page.get_by_role("menuitem", name=name, exact=True).is_visible()
        page.keyboard.press("Escape")
        # the view through the document's camera
        menu(page, "View", "Look through scene camera")
        camera = next(v for v in nodes(page).values() if v.get("kind") == "camera")
        fov = page.evaluate("() => window.kinegraphStudio.viewport.camera.fov")
        assert fov == pytest.approx((camera.get("camera") or {}).get("fov", 40))
        # a first visit asks for a name and colour once
        pid = page.url.rsplit("/", 1)[1]
        guest = open_page(studio_browser, studio, f"/p/{pid}", user=None, wait_connected=False)
        try:
            dialog = guest.page.get_by_role("dialog", name="Who is working here?")
            dialog.get_by_role("textbox", name="Your name").fill("Cleo")
            dialog.get_by_role("button", name="Start").click()
            guest.page.get_by_role("group", name="Who is here").filter(has_text="Cleo (you)").wait_for()
            page.get_by_role("button", name="Follow Cleo").wait_for()
            stored = guest.page.evaluate("() => JSON.parse(localStorage.getItem('kinegraph.user'))")
            assert stored["name"] == "Cleo"
            guest.assert_clean()
        finally:
            guest.close()
        page.goto(studio.url + "/")
        page.get_by_role("link", name="Workshop", exact=True).wait_for()
        page.get_by_role("button", name="Duplicate Workshop", exact=True).click()
        page.get_by_role("link", name="Workshop copy", exact=True).wait_for()
        page.once("dialog", lambda d: d.accept())
        page.get_by_role("button", name="Delete Workshop copy", exact=True).click()
        page.get_by_role("link", name="Workshop copy", exact=True).wait_for(state="detached")
        names = [p["name"] for p in studio.api("GET", "/api/projects")]
        assert "Workshop" in names and "Workshop copy" not in names
        user.assert_clean()
    finally:
        user.close()


def test_hierarchy_group_reparent_and_instance_make_a_dag(studio, studio_browser):
    pid = studio.create_project("hierarchy")
    user = open_page(studio_browser, studio, f"/p/{pid}")
    page = user.page
    try:
        menu(page, "Add", "Cuboid")
        menu(page, "Add", "Sphere")
        tree_item(page, "Sphere").wait_for()
        tree_item(page, "Cuboid").locator(".label").first.click()
        tree_item(page, "Sphere").locator(".label").first.click(modifiers=["Shift"])
        page.locator("body").press("Control+g")
        tree_item(page, "Group").wait_for()
        # a second comp, renamed in place
        menu(page, "Add", "Group (empty)")
        wait_for(lambda: tree_item(page, "Group").count() == 2, what="a second group")
        second = page.get_by_role("treeitem", name="Group", exact=True).nth(1)
        second.locator(".label").first.dblclick()
        page.get_by_role("textbox", name="Rename Group").fill("Comp B")
        page.get_by_role("textbox", name="Rename Group").press("Enter")
        tree_item(page, "Comp B").wait_for()
        # reparent by drag: the sphere into Comp B
        drag_onto(page, "Sphere", "Comp B")
        # an instance of the cuboid, dragged into Comp B: the cuboid is in two comps
        tree_item(page, "Cuboid").locator(".label").first.click()
        menu(page, "Edit", "Duplicate as instance")
        tree_item(page, "Cuboid instance").wait_for()
        drag_onto(page, "Cuboid instance", "Comp B")
        n = nodes(page)
        cuboid, group, comp_b = by_name(n, "Cuboid"), by_name(n, "Group"), by_name(n, "Comp B")
        assert tree_item(page, "Cuboid instance").get_attribute("aria-description") == "instance of Cuboid"

        # the server's document: a DAG (the cuboid reached from both comps)
        def server_nodes():
            return studio.api("GET", f"/api/projects/{pid}/project.kgproj")["nodes"]

        doc = wait_for(lambda: (d := server_nodes()) and len(d) == 5 and d, what="five nodes on the server")
        instance = by_name(doc, "Cuboid instance")
        assert doc[cuboid]["parent"] == group
        assert doc[instance] | {} and doc[instance]["kind"] == "instance"
        assert doc[instance]["instance_of"] == cuboid and doc[instance]["parent"] == comp_b

        # the exported scene instances the mesh: two glTF nodes named by the cuboid's id, one mesh
        def cuboid_nodes():
            status, data, _ = studio.request("GET", f"/api/projects/{pid}/scene.glb")
            if status != 200:
                return None
            gltf = glb_json(data)
            meshes = [node.get("mesh") for node in gltf["nodes"] if node.get("name") == cuboid]
            return meshes if len(meshes) == 2 else None

        meshes = wait_for(cuboid_nodes, what="the cuboid twice in scene.glb")
        assert meshes[0] is not None and meshes[0] == meshes[1]

        # the eye hides a node; X deletes the selection with its subtree
        eye = page.get_by_role("button", name="Visible: Sphere")
        assert eye.get_attribute("aria-pressed") == "true"
        eye.click()
        wait_for(lambda: nodes(page)[by_name(nodes(page), "Sphere")].get("visible") is False, what="hidden")
        tree_item(page, "Comp B").locator(".label").first.click()
        page.locator("body").press("x")
        tree_item(page, "Comp B").wait_for(state="detached")
        assert sorted(v["name"] for v in nodes(page).values()) == ["Cuboid", "Group"]
        user.assert_clean()
    finally:
        user.close()


def test_a_gizmo_drag_moves_the_node_in_one_undo_step(studio, studio_browser):
    pid = studio.create_project("gizmo")
    user = open_page(studio_browser, studio, f"/p/{pid}")
    page = user.page
    try:
        menu(page, "Add", "Cuboid")
        page.wait_for_function("""() => { const s = window.kinegraphStudio, id = s.selection.get()[0];
          return id && s.viewport.nodeObject(id) && s.sceneVersion.get(); }""")
        steps = page.evaluate("() => window.kinegraphStudio.undo.undoStack.length")
        # the gizmo's centre handle, where the node's origin projects
        x, y = page.evaluate("""() => { const s = window.kinegraphStudio, v = s.viewport;
          const p = v.nodeObject(s.selection.get()[0]).getWorldPosition(v.camera.position.clone()).project(v.camera);
          const r = v.renderer.domElement.getBoundingClientRect();
          return [r.left + (p.x + 1) / 2 * r.width, r.top + (1 - p.y) / 2 * r.height]; }""")
        page.mouse.move(x, y)
        page.mouse.down()
        for i in range(1, 16):
            page.mouse.move(x + 5 * i, y - 2 * i)
            page.wait_for_timeout(30)
        page.mouse.up()
        cuboid = by_name(nodes(page), "Cuboid")
        moved = wait_for(lambda: nodes(page)[cuboid].get("translation"), what="a translation written")
        assert max(abs(c) for c in moved) > 0.05
        assert page.evaluate("() => window.kinegraphStudio.undo.undoStack.length") == steps + 1
        menu(page, "Edit", "Undo")
        assert nodes(page)[cuboid].get("translation") in (None, [0, 0, 0])
        assert tree_item(page, "Cuboid").count() == 1  # the add was a step of its own
        user.assert_clean()
    finally:
        user.close()


def test_two_users_edit_undo_and_follow(studio, studio_browser):
    pid = studio.create_project("pair")
    a = open_page(studio_browser, studio, f"/p/{pid}", user=("Ada", "#e6194b"))
    b = open_page(studio_browser, studio, f"/p/{pid}", user=("Bob", "#4363d8"))
    try:
        # an edit in A appears in B: timed from A's click to B's outliner row (one clock)
        b.page.evaluate("""() => new MutationObserver((_, obs) => {
            if (document.querySelector('[role=tree] [aria-label="Cuboid"]')) {
              window.seenAt = Date.now(); obs.disconnect(); }
          }).observe(document.body, { childList: true, subtree: true })""")
        a.page.get_by_role("menubar").get_by_role("menuitem", name="Add", exact=True).click()
        started = a.page.evaluate("""() => { const t = Date.now();
          document.querySelector('[role=menu][aria-label=Add] [role=menuitem]').click(); return t; }""")
        tree_item(b.page, "Cuboid").wait_for()
        print(f"\nstudio: an edit in A reached B's outliner in {b.page.evaluate('window.seenAt') - started} ms")
        menu(b.page, "Add", "Torus")
        tree_item(a.page, "Torus").wait_for()

        # presence: B sees who is here and A's selection in A's colour
        b.page.get_by_role("button", name="Follow Ada").wait_for()
        tree_item(a.page, "Cuboid").locator(".label").first.click()
        tree_item(b.page, "Torus").locator(".label").first.click()
        wait_for(lambda: tree_item(b.page, "Cuboid").locator(".tree-row").first.get_attribute("data-peers")
                   == "#e6194b", what="A's selection outlined in B")

        # both move different nodes at once: both edits survive
        a.page.get_by_role("spinbutton", name="Translation X").fill("2")
        b.page.get_by_role("spinbutton", name="Translation X").fill("-3")
        a.page.get_by_role("spinbutton", name="Translation X").press("Enter")
        b.page.get_by_role("spinbutton", name="Translation X").press("Enter")
        ids = nodes(a.page)
        cuboid, torus = by_name(ids, "Cuboid"), by_name(ids, "Torus")

        def xs(page):
            n = nodes(page)
            return [(n[i].get("translation") or [0, 0, 0])[0] for i in (cuboid, torus)]

        for user in (a, b):
            wait_for(lambda p=user.page: xs(p) == [2, -3], what="both moves in both pages")

        # each undoes only their own edit
        a.page.locator("body").click(position={"x": 5, "y": 690})  # leave the field
        menu(a.page, "Edit", "Undo")
        for user in (a, b):
            wait_for(lambda p=user.page: xs(p) == [0, -3], what="A's move undone, B's kept")
        b.page.keyboard.press("Escape")
        b.page.locator("body").click(position={"x": 5, "y": 690})
        b.page.keyboard.press("Control+z")
        for user in (a, b):
            wait_for(lambda p=user.page: xs(p) == [0, 0], what="B's move undone")
        assert tree_item(a.page, "Cuboid").count() == 1 and tree_item(a.page, "Torus").count() == 1

        # B follows A's camera; B's own navigation stops following
        b.page.get_by_role("button", name="Follow Ada").click()
        assert b.page.get_by_role("button", name="Follow Ada").get_attribute("aria-pressed") == "true"
        canvas_a = a.page.get_by_role("img", name="3D viewport")
        canvas_a.hover()
        a.page.mouse.wheel(0, 400)

        def camera(page):
            return page.evaluate("() => window.kinegraphStudio.viewport.camera.position.toArray()")

        wait_for(lambda: max(abs(x - y) for x, y in zip(camera(a.page), camera(b.page))) < 1e-6,
                   what="B's camera following A's")
        b.page.get_by_role("img", name="3D viewport").hover()
        b.page.mouse.wheel(0, -300)
        wait_for(lambda: b.page.get_by_role("button", name="Follow Ada").get_attribute("aria-pressed") == "false",
                   what="following stopped by B's navigation")
        a.assert_clean()
        b.assert_clean()
    finally:
        a.close()
        b.close()


def test_offline_edits_merge_on_reconnect(studio, studio_browser):
    pid = studio.create_project("offline")
    a = open_page(studio_browser, studio, f"/p/{pid}", user=("Ada", "#e6194b"))
    b = open_page(studio_browser, studio, f"/p/{pid}", user=("Bob", "#4363d8"))
    try:
        studio.stop()
        a.page.get_by_role("alert").filter(has_text="Connection lost").wait_for()
        menu(a.page, "Add", "Cone")
        tree_item(a.page, "Cone").wait_for()  # editing goes on offline
        studio.start()
        a.page.get_by_label("Connection").filter(has_text="Connected").wait_for(timeout=30_000)
        tree_item(b.page, "Cone").wait_for(timeout=30_000)
        assert a.page.get_by_role("alert").filter(has_text="Connection lost").count() == 0
        a.assert_clean(allow=NETWORK_NOISE)
        b.assert_clean(allow=NETWORK_NOISE)
    finally:
        a.close()
        b.close()


def test_a_bad_field_from_a_python_client_shows_on_the_node(studio, studio_browser):
    pid = studio.create_project("errors")
    user = open_page(studio_browser, studio, f"/p/{pid}")
    page = user.page
    try:
        menu(page, "Add", "Sphere")
        tree_item(page, "Sphere").wait_for()
        sphere = by_name(nodes(page), "Sphere")

        def edit(doc):
            doc.get("nodes", type=Map)[sphere]["recipe"] = {"type": "sphere", "radius": -2}
            return lambda kg: (kg["nodes"][sphere].get("recipe") or {}).get("radius") == -2

        edit_document(studio, pid, edit)
        tree_item(page, "Sphere").locator(".badge.error").wait_for()
        tree_item(page, "Sphere").locator(".label").first.click()
        error = page.locator(".props").get_by_role("alert")
        error.wait_for()
        assert "radius" in error.inner_text()
        # the page keeps working: fix the field in the properties panel
        page.get_by_role("spinbutton", name="Radius").fill("0.5")
        page.get_by_role("spinbutton", name="Radius").press("Enter")
        error.wait_for(state="detached")
        assert tree_item(page, "Sphere").locator(".badge.error").count() == 0
        user.assert_clean()
    finally:
        user.close()


@pytest.fixture(autouse=True)
def _server_running(request):
    """A test that stopped the server (the offline test) leaves it running again."""
    yield
    if "studio" in request.fixturenames:
        server = request.getfixturevalue("studio")
        if server.proc is None:
            server.start()


def test_history_snapshot_preview_and_restore(studio, studio_browser):
    pid = studio.create_project("history")
    user = open_page(studio_browser, studio, f"/p/{pid}")
    page = user.page
    try:
        menu(page, "Add", "Cuboid")
        tree_item(page, "Cuboid").wait_for()
        page.get_by_role("region", name="History").get_by_role("button", name="History").click()
        panel = page.get_by_role("region", name="History")
        panel.get_by_role("button", name="Take snapshot").click()
        taken = panel.locator("[data-snapshot]").first
        taken.wait_for()
        sid = taken.get_attribute("data-snapshot")
        menu(page, "Add", "Sphere")
        tree_item(page, "Sphere").wait_for()
        sphere = by_name(nodes(page), "Sphere")
        page.wait_for_function(f"() => !!window.kinegraphStudio.viewport.nodeObject({sphere!r})")
        # the snapshot, taken before the sphere, previews without it
        panel.get_by_role("button", name=f"Preview snapshot {sid}", exact=True).click()
        page.wait_for_function(f"() => !window.kinegraphStudio.viewport.nodeObject({sphere!r})")
        panel.get_by_role("button", name="Back to live").click()
        page.wait_for_function(f"() => !!window.kinegraphStudio.viewport.nodeObject({sphere!r})")
        page.once("dialog", lambda d: d.accept())
        panel.get_by_role("button", name=f"Restore snapshot {sid}", exact=True).click()
        tree_item(page, "Sphere").wait_for(state="detached")
        assert tree_item(page, "Cuboid").count() == 1
        user.assert_clean()
    finally:
        user.close()


def test_a_deleted_project_says_so_and_stops_retrying(studio, studio_browser):
    pid = studio.create_project("doomed")
    user = open_page(studio_browser, studio, f"/p/{pid}")
    try:
        studio.api("DELETE", f"/api/projects/{pid}")
        # the page learns it when its reconnection is refused: allow for a loaded machine
        user.page.get_by_role("alert").filter(has_text="no longer exists").wait_for(timeout=60_000)
        assert user.page.get_by_label("Connection").inner_text() == "Closed"
        user.assert_clean(allow=NETWORK_NOISE + (r"status of 40[34]",))
    finally:
        user.close()


def test_without_a_build_the_pages_name_make_web(tmp_path, monkeypatch):
    """No browser needed: the server's answers when the app is not built."""
    from starlette.testclient import TestClient

    import kinegraph.studio.app as app_module

    monkeypatch.setattr(app_module, "STATIC", tmp_path / "no-build")
    with TestClient(app_module.create_app(tmp_path / "projects")) as client:
        for path in ("/", "/p/some-project"):
            response = client.get(path)
            assert response.status_code == 503 and "make web" in response.text
        response = client.get("/static/assets/index.js")
        assert response.status_code == 404 and "make web" in response.json()["error"]
        assert client.get("/api/projects").status_code == 200  # the API works without it
