"""Textures in the studio's browser app (Debian chromium through Playwright, a real
``kinegraph studio`` subprocess): a user uploads a checkerboard picture in the vase's
Texture section and the viewport draws the vase in the picture's two colours, where
the untextured vase was one shade of blue."""

from __future__ import annotations

import numpy as np
from PIL import Image
from studio_fixture import open_page, project_document, studio, studio_browser, wait_for  # noqa: F401
from test_studio_modeling import capture, glb, scene_ready

RED, YELLOW = (230, 30, 30), (240, 220, 30)


def checker_png(path) -> None:
    """A 64 × 64 PNG of 4 × 4 squares of RED and YELLOW."""
    i, j = np.indices((64, 64)) // 16
    Image.fromarray(np.where(((i + j) % 2 == 0)[..., None], RED, YELLOW).astype(np.uint8)).save(path)


def colour_counts(img: np.ndarray) -> tuple[int, int]:
    """Pixels of the checkerboard's red and of its yellow, by chromaticity (light
    scales a colour; it does not turn the blue vase red or yellow)."""
    rgb = img[..., :3].astype(float) + 1.0
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    red = (r > 2.5 * g) & (r > 2.5 * b)
    yellow = (r > 2.5 * b) & (g > 2.5 * b) & (g > 0.6 * r)
    return int(red.sum()), int(yellow.sum())


def test_a_user_textures_the_vase_with_an_uploaded_picture(studio, studio_browser, tmp_path):  # noqa: F811
    pid = studio.create_project("textured vase", "vase")
    picture = tmp_path / "checker.png"
    checker_png(picture)
    sp = open_page(studio_browser, studio, f"/p/{pid}")
    page = sp.page
    try:
        wait_for(lambda: page.evaluate("typeof window.kinegraphCapture === 'function'"), what="the modeling tools")
        scene_ready(page, studio, pid)
        before = capture(page, 1.0, 128, 96)
        page.get_by_role("tree").get_by_role("treeitem", name="vase", exact=True).click()
        section = page.get_by_role("group", name="Texture")
        section.get_by_label("Texture picture", exact=True).wait_for()
        section.get_by_label("Upload texture picture").set_input_files(str(picture))
        texture = wait_for(
            lambda: (project_document(studio, pid)["nodes"]["vase"].get("material") or {}).get("texture"),
            what="the texture in the document")
        assert set(texture) >= {"asset", "wrap", "filter", "scale"} and texture["wrap"] == "repeat"
        wait_for(lambda: glb(studio, pid)[0].get("images"), what="the glb's image")
        scene_ready(page, studio, pid)
        # the section now offers the picture (with its thumbnail) and the sampling fields
        section.get_by_label("Texture wrap").wait_for()
        assert section.get_by_label("Texture picture", exact=True).input_value() == texture["asset"]
        section.get_by_role("img", name="Texture thumbnail").wait_for()
        # the gizmo (red, green, blue handles) goes to the camera, out of the picture
        page.get_by_role("tree").get_by_role("treeitem", name="camera", exact=True).click()
        wait_for(lambda: colour_counts(capture(page, 1.0, 128, 96))[1] > 0, timeout=20,
                 what="the textured vase in the viewport")
        after = capture(page, 1.0, 128, 96)
        assert colour_counts(before) == (0, 0)
        red, yellow = colour_counts(after)
        assert red >= 30 and yellow >= 30, (red, yellow)
        # a field of the section edits the document: clamp
        page.get_by_role("tree").get_by_role("treeitem", name="vase", exact=True).click()
        section.get_by_label("Texture wrap").select_option("clamp")
        wait_for(lambda: project_document(studio, pid)["nodes"]["vase"]["material"]["texture"]["wrap"] == "clamp",
                 what="wrap = clamp in the document")
        sp.assert_clean()
    finally:
        sp.close()
