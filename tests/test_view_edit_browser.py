"""`rigc view`'s gizmos, IK and edit mode in a real browser: headless Chromium through Playwright
(`make test-browser`), the mouse dragging viser's gizmos on the page. Pixels find the gizmos: a
ring or an arrow is drawn in its axis colour near where the camera sees the joint."""

from __future__ import annotations

import math
import os
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from browser_support import Browser, drag, project, require_chromium, wait_until
from support import gripper_spec, start_rigc

from rigc.pipeline import build
from rigc.view.poser import Poser
from rigc.view.server import page_url, start_server, stop_server

pytestmark = pytest.mark.browser
ROOT = Path(__file__).resolve().parents[1]

require_chromium()


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """(poser, browser, spec): an editable biped (a copy) open in Chromium."""
    spec = tmp_path_factory.mktemp("edit") / "biped.yaml"
    shutil.copy(ROOT / "examples" / "biped.yaml", spec)
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, build(spec).require(), echo=lambda _t: None, spec=str(spec), editable=True)
    browser = Browser()
    try:
        browser.open(page_url("127.0.0.1", server.get_port()))
        yield poser, browser, spec
    finally:
        browser.close()
        poser.stop()
        stop_server(server)


def _camera(poser):
    return next(iter(poser.server.get_clients().values())).camera


def _pixels_of(poser, browser, gizmo, point):
    """(pixels (N, 2), projected point): what a gizmo draws, as the pixels that change when it is
    hidden (other gizmos share its axis colours)."""
    time.sleep(1.0)  # the last frame with the gizmo where the server put it
    shown = browser.view_full()
    gizmo.visible = False
    hidden = wait_until(
        lambda: (lambda img: img if np.abs(img - shown).max() > 60 else None)(browser.view_full()), 10
    )
    gizmo.visible = True
    if hidden is None:
        return np.zeros((0, 2)), project(_camera(poser), point)
    ys, xs = np.nonzero(np.abs(hidden - shown).max(axis=-1) > 60)
    return np.stack([xs, ys], axis=1), project(_camera(poser), point)


def _up_arrow(poser, browser, gizmo, point):
    """A pixel on the shaft of a translate gizmo's Y arrow (up on the page: Y is up)."""
    pixels, centre = _pixels_of(poser, browser, gizmo, point)
    shaft = pixels[(pixels[:, 1] < centre[1] - 8) & (np.abs(pixels[:, 0] - centre[0]) < 5)]
    assert len(shaft) > 5, "no gizmo arrow on the page"
    return shaft[np.argsort(shaft[:, 1])[len(shaft) // 2]]


def test_a_drag_of_a_ring_turns_the_joint_and_stops_at_its_limit(page):
    poser, browser, _ = page
    rig, manip = poser.compiled.rig, poser.manip
    shin = rig.joint_index("shin_l")  # dof {x: [0, 150]}: one ring, red
    poser.controls.sliders_of(shin)["x"].value = 75.0
    poser.settle()
    manip.select(shin)
    seen = set()
    for sign in (1.0, -1.0):  # half turns one way (viser's ring turns at most half a turn a drag)
        for _ in range(5):
            ring, centre = _pixels_of(poser, browser, manip.rings[0], poser.world()[shin, :3, 3])
            assert len(ring) > 15, "no ring on the page"
            angles = np.arctan2(ring[:, 1] - centre[1], ring[:, 0] - centre[0])
            grab = ring[np.argsort(angles)[len(angles) // 2]]  # mid-arc
            angle0 = math.atan2(grab[1] - centre[1], grab[0] - centre[0])
            out = 3.0 * float(np.linalg.norm(grab - centre))  # wide: a small centre error cannot flip it
            reach = np.linalg.norm(grab - centre)
            outward = [
                tuple(centre + (grab - centre) * (1.0 + k * (out / reach - 1.0) / 6)) for k in range(7)
            ]
            path = outward + [
                (centre[0] + out * math.cos(angle0 + sign * t), centre[1] + out * math.sin(angle0 + sign * t))
                for t in np.linspace(0.0, 0.9 * math.pi, 30)
            ]
            before = float(poser.state.rotations[shin, 0])
            if os.environ.get("RIGC_DEBUG_DRAG"):
                from PIL import Image, ImageDraw

                im = Image.fromarray(browser.view_full().astype(np.uint8))
                d = ImageDraw.Draw(im)
                for x, y in ring:
                    d.point((int(x), int(y)), fill=(0, 255, 0))
                d.line([tuple(map(float, p)) for p in path], fill=(0, 0, 0))
                im.save("/tmp/view_dbg.png")
            drag(browser.page, path)
            assert wait_until(lambda b=before: poser.state.rotations[shin, 0] != b, 10), (
                "the drag did not turn it"
            )
            assert wait_until(lambda: not manip.busy, 30)  # the drag's last event handled
            assert poser.state.rotations[shin, 1:].tolist() == [0.0, 0.0]  # locked axes stay at 0
            if poser.state.rotations[shin, 0] in (0.0, 150.0):
                break
        seen.add(float(poser.state.rotations[shin, 0]))
    assert seen == {0.0, 150.0}  # each way it stopped at the limit
    assert poser.controls.sliders_of(shin)["x"].value in (0.0, 150.0)  # the slider followed


def test_an_ik_drag_of_the_hand_moves_the_arm_chain(page):
    poser, browser, _ = page
    rig, manip = poser.compiled.rig, poser.manip
    poser.apply_pose("rest")
    hand = rig.joint_index("hand_l")
    manip.select(hand)
    world = poser.world()
    tail = world[hand, :3, 3] + world[hand, :3, 1] * poser.compiled.skeleton.lengths[hand]
    grab = _up_arrow(poser, browser, manip.handle, tail)
    before = poser.state.rotations.copy()
    drag(browser.page, [tuple(grab), *[(grab[0], grab[1] - 8 * k) for k in range(1, 13)]])
    moved = wait_until(lambda: np.abs(poser.state.rotations - before).max() > 5.0, 20)
    assert moved, poser.state.rotations
    # the drag's events reach Python while the test watches: measure once its last is handled
    # (a check right after the first 5 degrees once saw the hand only 5 mm up, mid-drag)
    assert wait_until(lambda: not manip.busy, 30)
    changed = {
        rig.joints[i].name for i in np.flatnonzero(np.abs(poser.state.rotations - before).max(axis=1) > 1e-9)
    }
    assert changed and changed <= {"clavicle_l", "upper_arm_l", "forearm_l", "hand_l"}, changed
    world = poser.world()
    new_tail = world[hand, :3, 3] + world[hand, :3, 1] * poser.compiled.skeleton.lengths[hand]
    assert new_tail[1] > tail[1] + 0.05  # the hand went up


def test_an_edit_of_the_roots_offset_saves_into_the_file_and_moves_the_mesh(page):
    poser, browser, spec = page
    manip = poser.manip
    original = spec.read_text()
    browser.page.get_by_label("Mode", exact=True).click()
    browser.page.get_by_role("option", name="edit", exact=True).click()
    assert wait_until(lambda: manip.mode == "edit", 15)
    manip.select(0)  # the hips
    points_before = poser.compiled.points.copy()
    head = poser.world()[0, :3, 3]
    grab = _up_arrow(poser, browser, manip.mover, head)
    drag(browser.page, [tuple(grab), *[(grab[0], grab[1] - 6 * k) for k in range(1, 11)]])
    assert wait_until(lambda: not manip.busy, 30)  # the drag's last event handled
    at = poser.compiled.rig.joints[0].at
    assert at[1] > 1.02 and at[0] == at[2] == 0.0, at  # the up arrow moved the hips up only
    browser.page.get_by_role("button", name="Save skeleton").click()
    assert wait_until(lambda: spec.read_text() != original, 20)
    saved = spec.read_text()
    line = next(x for x in saved.splitlines() if x.startswith("    at: [") and "hips" in saved)
    assert saved.replace(line, "    at: [0, 1.0, 0]", 1) == original  # only the root's `at` changed
    compiled = build(spec).require()
    assert compiled.rig.joints[0].at == at
    shift = np.array([0.0, at[1] - 1.0, 0.0])  # the whole mesh moved with its root (vertex order may not)
    assert np.allclose(compiled.points.min(0), points_before.min(0) + shift, atol=1e-6)
    assert np.allclose(compiled.points.max(0), points_before.max(0) + shift, atol=1e-6)
    assert np.allclose(np.sort(compiled.points[:, 1]), np.sort(points_before[:, 1]) + shift[1], atol=1e-6)
    assert np.allclose(poser.compiled.points, compiled.points)  # the page shows what the file compiles to


GRIPPER = gripper_spec("{ty: [0, 0.04]}")


def test_a_drag_of_a_slide_arrow_slides_the_joint_and_stops_at_its_limit(tmp_path, page):
    _, browser, _ = page  # the module's browser, on a page of its own
    spec = tmp_path / "gripper.yaml"
    spec.write_text(GRIPPER)
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, build(spec).require(), echo=lambda _t: None, spec=str(spec), editable=True)
    try:
        browser.open(page_url("127.0.0.1", server.get_port()))
        finger = poser.compiled.rig.joint_index("finger")
        poser.manip.select(finger)
        head = poser.world()[finger, :3, 3]
        grab = _up_arrow(poser, browser, poser.manip.slide_arrows, head)
        drag(browser.page, [tuple(grab), *[(grab[0], grab[1] - 4 * k) for k in range(1, 6)]])
        assert wait_until(lambda: 0.0 < poser.state.slides[finger, 1] < 0.04, 20), poser.state.slides[finger]
        assert wait_until(lambda: not poser.manip.busy, 20)
        grab = _up_arrow(poser, browser, poser.manip.slide_arrows, poser.world()[finger, :3, 3])
        drag(browser.page, [tuple(grab), *[(grab[0], grab[1] - 15 * k) for k in range(1, 11)]])
        assert wait_until(lambda: poser.state.slides[finger, 1] == 0.04, 20), poser.state.slides[finger]
        assert poser.state.slides[finger, [0, 2]].tolist() == [0.0, 0.0]  # only ty slides
        assert poser.controls.sliders_of(finger)["ty"].value == pytest.approx(0.04)  # the slider followed
        assert np.allclose(poser.world()[finger, :3, 3], head + [0.0, 0.04, 0.0], atol=1e-9)
    finally:
        poser.stop()
        stop_server(server)


def test_a_server_on_all_addresses_with_edit_refuses_an_edit_without_the_token(tmp_path, page):
    _, browser, _ = page  # one Playwright per thread: this test takes the module's browser (it runs last)
    spec = tmp_path / "biped.yaml"
    shutil.copy(ROOT / "examples" / "biped.yaml", spec)
    original = spec.read_bytes()
    proc = start_rigc("view", spec, "--host", "0.0.0.0", "--port", "0", "--edit")
    err: list[str] = []
    threading.Thread(target=lambda: err.extend(proc.stderr), daemon=True).start()
    try:
        line = proc.stdout.readline()
        assert "editing on" in line and "?websocket=ws://" in line, line
        url = line.split(" at ")[1].split()[0]
        port = int(url.split("/")[2].rsplit(":", 1)[1])
        token = url.rsplit("/", 1)[1]
        assert len(token) >= 16
        # without the token (connecting through 127.0.0.1 only): refused, the file untouched
        browser.open(f"http://127.0.0.1:{port}/")
        browser.page.get_by_role("button", name="Save pose").click()
        assert wait_until(
            lambda: browser.page.get_by_text("did not present the page's token").count() > 0, 20
        )
        assert spec.read_bytes() == original
        # with it: saved
        browser.open(f"http://127.0.0.1:{port}/?websocket=ws://127.0.0.1:{port}/{token}")
        browser.page.get_by_role("button", name="Save pose").click()
        assert wait_until(lambda: b"my_pose" in spec.read_bytes(), 20)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert all(r[2] for r in browser.requests), browser.requests
