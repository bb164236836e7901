"""The studio's animation tools in a real browser (Playwright + Debian Chromium + a real
``kinegraph studio``): keys on the timeline, playback, the curve editor against
kinegraph's own evaluation, increments, paths, the storyboard graph, two users, and
rendering. One server and one browser for the module; one project per scenario.
"""

from __future__ import annotations

import http.client
import json
import math
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np
import pytest
from studio_fixture import ROOT, open_page, project_document, studio, studio_browser, wait_for  # noqa: F401

from kinegraph.io.gltf.read_buffers import read_gltf
from kinegraph.studio import build

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
LUXO = ROOT / "examples" / "luxo_storyboard.toml"




def assert_clean(sp, server) -> None:
    """No console errors and no unhandled rejections on the page."""
    sp.assert_clean()


def add_cuboid(page) -> None:
    page.get_by_role("menuitem", name="Add").click()
    page.get_by_role("menu", name="Add").get_by_role("menuitem", name="Cuboid").click()
    page.get_by_role("tree", name="Outliner").get_by_role("treeitem", name="Cuboid").wait_for()


def only_node(doc: dict) -> str:
    (nid,) = [k for k, v in doc["nodes"].items() if v.get("kind") == "mesh"]
    return nid


def set_playhead(page, frame: int) -> None:
    slider = page.get_by_role("slider", name="Playhead")
    slider.focus()
    slider.press("Home")
    for _ in range(frame):
        slider.press("ArrowRight")
    assert slider.get_attribute("aria-valuenow") == str(frame)


def canvas_shot(page) -> bytes:
    return page.locator("canvas").first.screenshot()


@pytest.fixture(scope="module")
def keyed(studio, studio_browser):  # noqa: F811
    """A new user's project: a cuboid keyed at frame 0 and, moved, at frame 24."""
    pid = studio.create_project("animate", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    page = sp.page
    add_cuboid(page)
    timeline = page.get_by_role("region", name="Timeline")
    # I at frame 0: the keyboard shortcut, with the focus off any field
    timeline.get_by_role("status", name="Playback status").click()
    page.keyboard.press("i")
    timeline.get_by_role("button", name=re.compile(r"key Cuboid translation frame 0")).wait_for()
    set_playhead(page, 24)
    x = page.get_by_role("spinbutton", name="Translation X")
    x.fill("3")
    x.press("Tab")
    timeline.get_by_role("button", name="Insert key").click()
    timeline.get_by_role("button", name=re.compile(r"key Cuboid translation frame 24")).wait_for()
    nid = only_node(project_document(studio, pid))
    yield {"pid": pid, "sp": sp, "page": page, "node": nid}
    sp.close()


def test_keys_at_0_and_24_reach_the_document(studio, keyed):  # noqa: F811
    doc = wait_for(lambda: (d := project_document(studio, keyed["pid"])) and any(
        len(t["keys"]) == 2 for t in d["tracks"].values()) and d, "two keys in the document")
    tracks = {t["property"]: t for t in doc["tracks"].values() if t["target"] == keyed["node"]}
    assert set(tracks) == {"translation", "rotation", "scale"}
    keys = tracks["translation"]["keys"]
    assert [k["time"] for k in keys] == [0, 1.0]
    assert keys[0]["value"] == [0, 0, 0] and keys[1]["value"] == [3, 0, 0]
    # a change of the keyed property at the keyed time updates that key
    y = keyed["page"].get_by_role("spinbutton", name="Translation Y")
    y.fill("1")
    y.press("Tab")
    wait_for(lambda: [t for t in project_document(studio, keyed["pid"])["tracks"].values()
                      if t["property"] == "translation"][0]["keys"][1]["value"] == [3, 1, 0],
             "the key at frame 24 updated")
    assert_clean(keyed["sp"], studio)


def test_play_and_screens_differ(studio, keyed):  # noqa: F811
    page = keyed["page"]
    # wait for the server's glb with the keys, then compare frames 0 and 24
    def differ():
        set_playhead(page, 0)
        page.wait_for_timeout(150)
        first = canvas_shot(page)
        set_playhead(page, 24)
        page.wait_for_timeout(150)
        return canvas_shot(page) != first
    wait_for(differ, "frames 0 and 24 to differ on screen", timeout=40, every=0.5)
    slider = page.get_by_role("slider", name="Playhead")
    set_playhead(page, 0)
    page.locator("body").press("Space")
    page.get_by_role("region", name="Timeline").get_by_role("button", name="Pause").wait_for()
    wait_for(lambda: slider.get_attribute("aria-valuenow") != "0", "the playhead to move")
    page.locator("body").press("Space")
    page.get_by_role("region", name="Timeline").get_by_role("button", name="Play").wait_for()
    status = page.get_by_role("status", name="Status", exact=True).inner_text()
    assert re.search(r"frame \d+", status) and ("fps" in status or "dropped" in status), status
    # arrow keys step frames
    frame = int(slider.get_attribute("aria-valuenow"))
    page.locator("body").press("ArrowLeft" if frame > 0 else "ArrowRight")
    assert abs(int(slider.get_attribute("aria-valuenow")) - frame) == 1
    # onion skin: translucent poses at the keys before and after the playhead
    set_playhead(page, 12)
    page.wait_for_timeout(150)
    plain = canvas_shot(page)
    page.get_by_role("region", name="Onion skin").get_by_role("checkbox", name="Onion skin").check()
    wait_for(lambda: canvas_shot(page) != plain, "the onion skin drawn")
    page.get_by_role("region", name="Onion skin").get_by_role("checkbox", name="Onion skin").uncheck()
    assert_clean(keyed["sp"], studio)


def test_curve_editor_draws_kinegraphs_values(studio, keyed):  # noqa: F811
    page = keyed["page"]
    timeline = page.get_by_role("region", name="Timeline")
    # box-select both translation keys, make them Bézier, and compare the curve drawn
    lane_keys = timeline.get_by_role("button", name=re.compile(r"key Cuboid translation frame"))
    lane_keys.first.click()
    lane_keys.last.click(modifiers=["Shift"])
    timeline.get_by_role("combobox", name="Key interpolation").select_option("bezier")
    wait_for(lambda: all(k.get("interpolation") == "bezier"
                         for t in project_document(studio, keyed["pid"])["tracks"].values()
                         if t["property"] == "translation" for k in t["keys"]), "Bézier keys")
    curves = page.get_by_role("region", name="Curves")
    curves.get_by_role("button", name="Frame all").click()
    doc = project_document(studio, keyed["pid"])
    result = build(doc)
    node = result.nodes[keyed["node"]]
    plot = curves.get_by_role("img", name="Curves")
    (tid,) = [k for k, t in doc["tracks"].items() if t["property"] == "translation"]
    line = plot.locator(f"polyline[data-track='{tid}'][data-component='0']")
    line.wait_for(state="attached")
    t0, t1, v0, v1, width, height = map(float, plot.get_attribute("data-view").split())
    times = np.array([float(t) for t in line.get_attribute("data-times").split()])
    points = np.array([[float(c) for c in p.split(",")] for p in line.get_attribute("points").split()])
    picks = np.linspace(0, len(times) - 1, 50).round().astype(int)
    expected = result.animation.sample(node, "translation", np.clip(times[picks], 0, 1.0))[:, 0]
    pad = 12.0
    y_expected = height - pad - (expected - v0) / (v1 - v0) * (height - 2 * pad)
    # within one pixel at any zoom of the plot: its points are written to 0.001 of a
    # viewBox unit (600 units across), and the browser's Channel equals kinegraph's
    scale = plot.bounding_box()["width"] / width   # pixels per viewBox unit
    assert np.max(np.abs(points[picks, 1] - y_expected)) * max(scale, 1.0) < 1.0
    assert np.max(np.abs(points[picks, 1] - y_expected)) < 0.01
    assert_clean(keyed["sp"], studio)


def test_two_users_follow_time_and_see_keys(studio, studio_browser, keyed):  # noqa: F811
    b = open_page(studio_browser, studio, f"/p/{keyed['pid']}", user=("Bob", "#3cb44b"))
    try:
        b.page.get_by_role("button", name="Follow Ada").click()
        set_playhead(keyed["page"], 7)
        b_slider = b.page.get_by_role("slider", name="Playhead")
        wait_for(lambda: b_slider.get_attribute("aria-valuenow") == "7", "B to follow A's time")
        b_timeline = b.page.get_by_role("region", name="Timeline")
        b_timeline.get_by_role("button", name=re.compile(r"key Cuboid translation frame 24")).wait_for()
        # a key A inserts at frame 12 appears on B's timeline
        set_playhead(keyed["page"], 12)
        keyed["page"].get_by_role("region", name="Timeline").get_by_role("button", name="Insert key").click()
        b_timeline.get_by_role("button", name=re.compile(r"key Cuboid translation frame 12")).wait_for()
        assert_clean(b, studio)
    finally:
        b.close()
    assert_clean(keyed["sp"], studio)


def test_increments_sequences_accumulate(studio, studio_browser):  # noqa: F811
    pid = studio.create_project("increments", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    try:
        page = sp.page
        add_cuboid(page)
        panel = page.get_by_role("region", name="Increments")
        r1, r2 = 5.0, 2.0
        for r in (r1, r2):
            z = panel.get_by_role("spinbutton", name="Rotation per frame (degrees) z")
            z.fill(str(r))
            z.press("Tab")
            panel.get_by_role("button", name="Add sequence").click()
        panel.get_by_role("list", name="Sequences").get_by_role("listitem").nth(1).wait_for()
        page.get_by_role("region", name="Timeline").get_by_role("img", name=re.compile("sequence 2")).wait_for()
        nid = only_node(project_document(studio, pid))
        angle = math.radians(24 * r1 + 12 * r2)
        expected = np.array([math.cos(angle / 2), 0, 0, math.sin(angle / 2)])

        def glb_matches():
            q = glb_rotation(studio, pid, nid, 36 / 24)
            return q is not None and min(np.abs(q - expected).max(), np.abs(q + expected).max()) < 1e-6
        wait_for(glb_matches, f"the glb's rotation at frame 36 to be {24 * r1 + 12 * r2}° about z")
        assert_clean(sp, studio)
    finally:
        sp.close()


def glb_rotation(server, pid: str, node_id: str, t: float):
    """The rotation (w, x, y, z) of node ``node_id`` at ``t`` s in the project's scene.glb,
    from its glTF animation (linear samples), or None when the glb does not animate it."""
    try:
        status, data, _ = server.request("GET", f"/api/projects/{pid}/scene.glb")
    except http.client.HTTPException:   # the glb replaced while it was read: ask again
        return None
    if status != 200:
        return None
    path = Path(tempfile.mkdtemp()) / "scene.glb"
    path.write_bytes(data)
    gltf, blobs = read_gltf(path)

    def accessor(i):
        acc = gltf["accessors"][i]
        view = gltf["bufferViews"][acc["bufferView"]]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc["type"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        raw = blobs[view["buffer"]][start:start + 4 * width * acc["count"]]
        return np.frombuffer(raw, dtype="<f4").astype(float).reshape(acc["count"], width)

    names = [n.get("name") for n in gltf["nodes"]]
    if node_id not in names:
        return None
    index = names.index(node_id)
    for anim in gltf.get("animations", []):
        for ch in anim["channels"]:
            if ch["target"].get("node") == index and ch["target"]["path"] == "rotation":
                sampler = anim["samplers"][ch["sampler"]]
                times, values = accessor(sampler["input"])[:, 0], accessor(sampler["output"])
                j = int(np.clip(np.searchsorted(times, t) - 1, 0, len(times) - 2))
                s = (t - times[j]) / (times[j + 1] - times[j])
                q = values[j] * (1 - s) + values[j + 1] * s  # xyzw; at a sample time exact
                q /= np.linalg.norm(q)
                return np.array([q[3], q[0], q[1], q[2]])
    return None


def test_path_points_shape_the_motion(studio, studio_browser):  # noqa: F811
    pid = studio.create_project("path", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    try:
        page = sp.page
        add_cuboid(page)
        panel = page.get_by_role("region", name="Path")
        panel.get_by_role("button", name="Add path").click()
        ticks = panel.get_by_role("status", name="Path ticks")
        ticks.wait_for()
        nid = only_node(project_document(studio, pid))

        def mid_position():
            doc = project_document(studio, pid)
            result = build(doc)
            return result.animation.sample(result.nodes[nid], "path", [0.5])[0]["translation"]

        before = wait_for(lambda: project_document(studio, pid)["paths"] and [mid_position()], "the path")[0]
        spread = float(ticks.get_attribute("data-max")) / float(ticks.get_attribute("data-min"))
        # move control point 2 next to the last one (3, 1, 0): the node slows down to a
        # crawl there, so the ticks crowd at the end
        def stored(i: int, k: int) -> float:
            paths = project_document(studio, pid)["paths"]
            return paths[next(iter(paths))]["control_points"][i][k]

        for i, (x, y) in ((1, (1.0, 0.5)), (2, (2.95, 0.98))):
            for k, (axis, v) in enumerate((("x", x), ("y", y))):
                # The panel redraws its fields when the document changes, so a value
                # typed while it redraws can land in a field that is being replaced:
                # type it again until the document holds it.
                def typed(i=i, k=k, axis=axis, v=v):
                    if abs(stored(i, k) - v) < 1e-9:
                        return True
                    field = panel.get_by_role("spinbutton", name=f"Control point {i} {axis}")
                    field.fill(str(v))
                    field.press("Tab")
                    return False
                wait_for(typed, f"control point {i} {axis} = {v} in the document", every=1.0)
        after = mid_position()
        assert np.linalg.norm(np.asarray(after) - np.asarray(before)) > 0.1
        def crowded():   # the panel reports the new ticks once it has redrawn the path
            return float(ticks.get_attribute("data-max")) / float(ticks.get_attribute("data-min")) > 3 * spread
        wait_for(crowded, "the ticks to crowd at the clustered control points")
        # constant speed evens them out
        panel.get_by_role("checkbox", name="Constant speed").check()
        def even():
            return float(ticks.get_attribute("data-max") or 0) / float(ticks.get_attribute("data-min") or 1) < 1.05
        wait_for(even, "even ticks at constant speed")
        assert_clean(sp, studio)
    finally:
        sp.close()


def test_storyboard_built_in_the_editor(studio, studio_browser):  # noqa: F811
    pid = studio.create_project("story", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    try:
        page = sp.page
        panel = page.get_by_role("region", name="Storyboard")
        board = tomllib.loads(LUXO.read_text())
        form = panel.get_by_role("group", name="New segment")
        for seg in board["segment"]:
            form.get_by_role("textbox", name="Segment name").fill(seg["name"])
            form.get_by_role("textbox", name="From event").fill(str(seg["from"]))
            form.get_by_role("textbox", name="To event").fill(str(seg["to"]))
            form.get_by_role("spinbutton", name="Duration").fill(str(seg["duration"]))
            form.get_by_role("textbox", name="Actor").fill(seg.get("actor", ""))
            form.get_by_role("button", name="Add segment").click()
        panel.get_by_role("combobox", name="Timing mode").select_option(board.get("mode", "average"))
        graph = panel.get_by_role("group", name="Storyboard graph")
        wait_for(lambda: graph.locator("[data-segment]").count() == len(board["segment"]), "all segments drawn")
        doc = project_document(studio, pid)
        assert len(doc["storyboard"]["segments"]) == len(board["segment"])
        cli = json.loads(subprocess.run([sys.executable, "-m", "kinegraph", "storyboard", str(LUXO), "--json"],
                                        capture_output=True, text=True, check=True, cwd=ROOT).stdout)
        summary = panel.get_by_role("status", name="Storyboard timing")
        path = " → ".join(str(e) for e in cli["critical_path"])
        wait_for(lambda: path in summary.inner_text(), "the critical path shown")
        for eid, times in cli["events"].items():
            event = graph.locator(f"[data-event='{eid}']")
            assert float(event.get_attribute("data-earliest")) == pytest.approx(times["t"])
            assert float(event.get_attribute("data-latest")) == pytest.approx(times["T"])
        bold = {(a.get_attribute("data-segment")) for a in graph.locator("[data-critical='true']").all()}
        critical = {s["name"].replace(" ", "_") for s, c in zip(board["segment"], cli["segments"]) if c["critical"]}
        assert bold == critical
        # a cycle: the server's message shows on the offending arc
        form.get_by_role("textbox", name="Segment name").fill("back")
        form.get_by_role("textbox", name="From event").fill("4")
        form.get_by_role("textbox", name="To event").fill("0")
        form.get_by_role("button", name="Add segment").click()
        alert = panel.get_by_role("alert", name="Storyboard error")
        wait_for(lambda: alert.is_visible() and "cycle" in alert.inner_text(),
                 lambda: f"the cycle refused ({alert.inner_text()!r})")
        wait_for(lambda: graph.locator("[data-segment='back'][data-error='true']").count() == 1, "the arc marked")
        assert_clean(sp, studio)
    finally:
        sp.close()


def test_render_24_frames_to_mp4(studio, keyed, tmp_path):  # noqa: F811
    import av
    page = keyed["page"]
    panel = page.get_by_role("group", name="Render settings")
    for name, value in (("Width", "320"), ("Height", "240"), ("First frame", "0"), ("Last frame", "23")):
        panel.get_by_role("spinbutton", name=name).fill(value)
    panel.get_by_role("combobox", name="Format").select_option("mp4")
    panel.get_by_role("button", name="Render", exact=True).click()
    status = panel.get_by_role("status", name="Render status")
    wait_for(lambda: re.search(r"done|failed|cancelled", status.inner_text()),
             lambda: f"the render (status: {status.inner_text()!r})", timeout=240, every=1)
    assert "24/24 frames (100 %)" in status.inner_text(), status.inner_text()
    with page.expect_download() as info:
        panel.get_by_role("link", name="Download MP4").click()
    target = tmp_path / "film.mp4"
    info.value.save_as(target)
    with av.open(str(target)) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(frames) == 24
    assert frames[0].shape == (240, 320, 3)
    assert np.abs(frames[0].astype(int) - frames[23].astype(int)).max() > 30
    assert_clean(keyed["sp"], studio)

