"""`rigc view` in a real browser: headless Chromium (Debian's `chromium` package) through
Playwright, against a Poser served in this process. Run by `make test-browser` (marker
`browser`, left out of `make test`). Without Chromium the module skips, except under CI=true,
where a missing browser is a failure: .ci/run installs it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from browser_support import (
    Browser,
    choose_pose,
    expand_folder,
    mesh_pixels,
    require_chromium,
    slider_parts,
    wait_until,
)

from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.view.poser import Poser
from rigc.view.server import page_url, start_server, stop_server

pytestmark = pytest.mark.browser
ROOT = Path(__file__).resolve().parents[1]

require_chromium()


@pytest.fixture(scope="module")
def page():
    """(poser, browser, seconds to the first frame): the biped's poser open in Chromium."""
    compiled = compile_rig(load_rig(ROOT / "examples" / "biped.yaml"))
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, compiled, echo=lambda _text: None)
    browser = Browser()
    try:
        first_frame = browser.open(page_url("127.0.0.1", server.get_port()))
        print(f"first frame {first_frame:.2f} s")
        yield poser, browser, first_frame
    finally:
        browser.close()
        poser.stop()
        stop_server(server)


def _hue_pixels(img: np.ndarray, rgb: tuple[float, float, float]) -> int:
    """Pixels whose colour points the way a part colour does (any brightness: lit or shaded)."""
    target = np.asarray(rgb) / np.linalg.norm(rgb)
    norm = np.linalg.norm(img, axis=-1)
    lit = (norm > 40) & ((img.max(-1) - img.min(-1)) > 25)
    cos = (img @ target) / np.maximum(norm, 1e-9)
    return int((lit & (cos > 0.99)).sum())


def test_the_page_asks_nothing_of_any_address_but_127_0_0_1(page):
    _, browser, _ = page
    kinds = {kind for kind, _, _ in browser.requests}
    assert kinds == {"http", "websocket"}, browser.requests
    assert all(allowed for _, _, allowed in browser.requests), browser.requests
    assert browser.errors == []


def test_the_view_shows_the_mesh_in_its_part_colours(page):
    poser, browser, _ = page
    img = browser.view()
    assert mesh_pixels(img) > 10_000
    for part in ("ribcage", "pelvis"):  # the orange shirt and the navy trousers
        color = next(p.color for p in poser.compiled.rig.parts if p.name == part)
        assert _hue_pixels(img, color) > 1000, part


def test_choosing_a_pose_in_the_page_reaches_python_and_changes_the_view(page):
    poser, browser, _ = page
    before = browser.view()
    choose_pose(browser.page, "walk")
    assert wait_until(lambda: poser.pose_dropdown.value == "walk", 15)
    assert wait_until(lambda: poser.state.matches(poser.compiled.rig.pose("walk")), 15)
    assert browser.wait_view_change(before) is not None


def test_a_slider_moved_to_its_end_in_the_page_stops_at_the_limit(page):
    poser, browser, _ = page
    spine = poser.compiled.rig.joint_index("spine")
    thumb, _ = slider_parts(browser.page, expand_folder(browser.page, "spine"), "x")
    before = browser.view()
    thumb.focus()
    thumb.press("End")
    assert wait_until(lambda: poser.state.rotations[spine, 0] == 60.0, 15)
    assert thumb.get_attribute("aria-valuenow") == "60" and thumb.get_attribute("aria-valuemax") == "60"
    assert browser.wait_view_change(before) is not None
    box = thumb.bounding_box()  # drag far past the other end with the mouse
    browser.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    browser.page.mouse.down()
    browser.page.mouse.move(box["x"] - 2000, box["y"], steps=8)
    browser.page.mouse.up()
    assert wait_until(lambda: poser.state.rotations[spine, 0] == -30.0, 15)


def test_a_typed_value_past_the_limit_is_clamped(page):
    poser, browser, _ = page
    head = poser.compiled.rig.joint_index("head")
    thumb, number = slider_parts(browser.page, expand_folder(browser.page, "head"), "x")
    number.fill("999")
    number.press("Enter")
    assert wait_until(lambda: poser.state.rotations[head, 0] == 40.0, 15)
    assert wait_until(lambda: thumb.get_attribute("aria-valuenow") == "40", 15)
    assert poser.controls.sliders_of(head)["x"].value == 40.0
