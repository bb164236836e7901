"""Nested storyboards and render mattes in a real browser (Playwright + Debian Chromium +
a real ``kinegraph studio``; one server and one browser for the module).

Nested: a board built inside a segment of the Luxo storyboard opens in place, an arc is
added there, and the times shown equal ``kinegraph storyboard --json`` of the equivalent
TOML (written here from the document). Matte: a PNG uploaded in the render panel is the
background of a 4-frame render (decoded with PyAV).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib

import pytest
from studio_fixture import ROOT, edit_document, open_page, project_document, studio, studio_browser, wait_for  # noqa: F401

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
LUXO = ROOT / "examples" / "luxo_storyboard.toml"




def luxo_segments() -> dict:
    """The Luxo storyboard's segments as document segments (ids: names with '_')."""
    board = tomllib.loads(LUXO.read_text())
    return {s["name"].replace(" ", "_"): {"from": s["from"], "to": s["to"], "duration": s["duration"],
                                          "actor": s.get("actor"), "subtiming": s.get("subtiming")}
            for s in board["segment"]}


def _event(v):
    return int(v) if isinstance(v, float) and v.is_integer() else v


def _value(v) -> str:
    return json.dumps(_event(v))


def board_toml(board: dict, prefix: str = "segment") -> str:
    """A document board (mode, segments; nested boards inline) as storyboard TOML."""
    lines = [f'mode = "{board.get("mode") or "average"}"'] if prefix == "segment" else []
    for sid, seg in sorted(board["segments"].items()):
        lines += [f"[[{prefix}]]", f"name = {json.dumps(sid)}",
                  f"from = {_value(seg['from'])}", f"to = {_value(seg['to'])}"]
        inner = seg.get("storyboard")
        if not inner:
            lines.append(f"duration = {float(seg.get('duration') or 0)!r}")
        if seg.get("actor"):
            lines.append(f"actor = {json.dumps(seg['actor'])}")
        if seg.get("subtiming"):
            lines.append(f"subtiming = {json.dumps(seg['subtiming'])}")
        if inner:
            lines += [f"[{prefix}.storyboard]", f'mode = "{inner.get("mode") or "average"}"']
            lines.append(board_toml(inner, f"{prefix}.storyboard.segment"))
    return "\n".join(lines) + "\n"


def cli_timing(path) -> dict:
    out = subprocess.run([sys.executable, "-m", "kinegraph", "storyboard", str(path), "--json"],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_a_nested_board_opens_in_place_and_times_as_the_cli(studio, studio_browser, tmp_path):  # noqa: F811
    from pycrdt import Map

    pid = studio.create_project("nested", "empty")
    segments = luxo_segments()

    def edit(doc):
        sb = doc.get("storyboard", type=Map)
        sb["mode"] = "average"
        sb["segments"] = Map({sid: Map(seg) for sid, seg in segments.items()})
        return lambda kg: len(kg["storyboard"]["segments"]) == len(segments)

    edit_document(studio, pid, edit)
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    try:
        page = sp.page
        panel = page.get_by_role("region", name="Storyboard")
        graph = panel.locator("svg[aria-label^='Storyboard graph']")
        crumbs = panel.get_by_role("navigation", name="Storyboard path")
        wait_for(lambda: graph.locator("[data-segment]").count() == len(segments), "the Luxo arcs")
        # make "luxo jumps in" nested: it opens in place with a two-event board
        jump = "luxo_jumps_in"
        graph.locator(f"[data-segment='{jump}']").click()
        panel.get_by_role("button", name=f"Make {jump} nested").click()
        crumbs.get_by_text(jump).wait_for()
        assert crumbs.inner_text().replace("\n", " ").split() == ["Storyboard", "›", jump]
        wait_for(lambda: graph.locator("[data-segment]").count() == 1, "the nested board's one arc")
        # Escape goes back; the arc is drawn as nested; double-click opens it again
        page.keyboard.press("Escape")
        wait_for(lambda: graph.locator("[data-segment]").count() == len(segments), "the top board again")
        arc = graph.locator(f"[data-segment='{jump}']")
        assert arc.get_attribute("data-nested") == "true"
        arc.dblclick()
        crumbs.get_by_text(jump).wait_for()
        # add an arc 1 → 2 (2 s) inside: edits go to the nested map
        form = panel.get_by_role("group", name="New segment")
        form.get_by_role("textbox", name="Segment name").fill("land")
        form.get_by_role("textbox", name="From event").fill("1")
        form.get_by_role("textbox", name="To event").fill("2")
        form.get_by_role("spinbutton", name="Duration").fill("2")
        form.get_by_role("textbox", name="Actor").fill("")
        form.get_by_role("button", name="Add segment").click()
        doc = wait_for(lambda: (d := project_document(studio, pid)) and "land" in (
            d["storyboard"]["segments"][jump].get("storyboard") or {}).get("segments", {}) and d,
            "the nested arc in the server's document")
        assert "land" not in doc["storyboard"]["segments"]
        # the equivalent TOML, timed by the command line
        (tmp_path / "luxo.toml").write_text(board_toml(doc["storyboard"]))
        inner_board = doc["storyboard"]["segments"][jump]["storyboard"]
        (tmp_path / "inner.toml").write_text(board_toml(inner_board))
        outer, inner = cli_timing(tmp_path / "luxo.toml"), cli_timing(tmp_path / "inner.toml")
        placed = next(s for s in outer["segments"] if s["name"] == jump)
        start, span = placed["start"], placed["end"] - placed["start"]

        def global_(x):
            return start + x / inner["total"] * span

        summary = panel.get_by_role("status", name="Storyboard timing")
        path = " → ".join(str(e) for e in inner["critical_path"])
        wait_for(lambda: path in summary.inner_text() and graph.locator("[data-segment='land'][data-start]").count(),
                 lambda: f"the nested timing shown ({summary.inner_text()!r})")
        for eid, times in inner["events"].items():
            event = graph.locator(f"[data-event='{eid}']")
            assert float(event.get_attribute("data-earliest")) == pytest.approx(global_(times["t"]))
            assert float(event.get_attribute("data-latest")) == pytest.approx(global_(times["T"]))
        for seg in inner["segments"]:
            drawn = graph.locator(f"[data-segment='{seg['name']}']")
            assert float(drawn.get_attribute("data-start")) == pytest.approx(global_(seg["start"]))
            assert float(drawn.get_attribute("data-end")) == pytest.approx(global_(seg["end"]))
            assert (drawn.get_attribute("data-critical") == "true") == seg["critical"]
        # close it with the breadcrumb: the top board's times are the CLI's, nested total included
        crumbs.get_by_role("button", name="Storyboard").click()
        wait_for(lambda: graph.locator("[data-segment]").count() == len(segments), "the top board again")
        assert crumbs.inner_text().strip() == "Storyboard"
        wait_for(lambda: f"total {outer['total']:g}" in summary.inner_text().replace(".0 ", " "),
                 lambda: f"the top total {outer['total']} ({summary.inner_text()!r})")
        for eid, times in outer["events"].items():
            event = graph.locator(f"[data-event='{eid}']")
            assert float(event.get_attribute("data-earliest")) == pytest.approx(times["t"])
            assert float(event.get_attribute("data-latest")) == pytest.approx(times["T"])
        # Enter on the focused arc opens it too; Escape closes it
        graph.locator(f"[data-segment='{jump}']").focus()
        page.keyboard.press("Enter")
        crumbs.get_by_text(jump).wait_for()
        page.keyboard.press("Escape")
        wait_for(lambda: crumbs.inner_text().strip() == "Storyboard", "the breadcrumb back at the top")
        sp.assert_clean()
    finally:
        sp.close()


def test_a_png_matte_uploaded_in_the_render_panel_is_the_films_background(studio, studio_browser, tmp_path):  # noqa: F811
    import io

    import av
    import numpy as np
    from PIL import Image

    w, h = 64, 48
    picture = np.zeros((h, w, 3), np.uint8)   # four flat quadrants: they survive the codec
    picture[: h // 2, : w // 2], picture[: h // 2, w // 2:] = (200, 40, 40), (40, 180, 60)
    picture[h // 2:, : w // 2], picture[h // 2:, w // 2:] = (30, 60, 200), (230, 200, 40)
    png = tmp_path / "sky.png"
    Image.fromarray(picture).save(png)
    pid = studio.create_project("matte", "empty")
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    try:
        page = sp.page
        panel = page.get_by_role("group", name="Render settings")
        chooser = panel.get_by_role("group", name="Background (matte)")
        chooser.scroll_into_view_if_needed()
        chooser.get_by_label("Upload matte picture or video").set_input_files(str(png))
        thumb = chooser.get_by_role("img", name="Matte thumbnail")
        thumb.wait_for()
        (asset,) = [a["asset"] for a in studio.api("GET", f"/api/projects/{pid}/assets")]
        assert thumb.get_attribute("data-asset") == asset
        assert chooser.get_by_role("combobox", name="Matte").input_value() == asset
        for name, value in (("Width", str(w)), ("Height", str(h)), ("First frame", "0"), ("Last frame", "3")):
            panel.get_by_role("spinbutton", name=name).fill(value)
        panel.get_by_role("combobox", name="Format").select_option("mp4")
        panel.get_by_role("button", name="Render", exact=True).click()
        status = panel.get_by_role("status", name="Render status")
        wait_for(lambda: re.search(r"done|failed|cancelled", status.inner_text()),
                 lambda: f"the render (status: {status.inner_text()!r})", timeout=120, every=0.5)
        assert "4/4 frames (100 %)" in status.inner_text(), status.inner_text()
        (job,) = studio.api("GET", f"/api/projects/{pid}/renders")
        assert job["settings"]["matte"] == asset
        code, film, _ = studio.request("GET", f"/api/renders/{job['job']}/result")
        assert code == 200
        with av.open(io.BytesIO(film)) as container:
            frames = [f.to_ndarray(format="rgb24").astype(int) for f in container.decode(video=0)]
        assert len(frames) == 4
        # nothing is drawn in an empty scene: every pixel is the picture's, within codec
        # error (away from the quadrant edges, which chroma subsampling blurs)
        inside = np.ones((h, w), bool)
        inside[h // 2 - 3: h // 2 + 3, :] = inside[:, w // 2 - 3: w // 2 + 3] = False
        for frame in frames:
            assert np.abs(frame - picture)[inside].max() <= 12
        sp.assert_clean()
    finally:
        sp.close()
