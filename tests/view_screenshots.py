"""The docs' screenshots of `rigc view`, taken in headless Chromium like the browser test:

    .venv/bin/python tests/view_screenshots.py [OUT_DIR]     # default docs/

view-biped-walk.png: the walk pose chosen in the page's dropdown, the hips' sliders open (root translate included).
view-biped-sit.png: the sit pose with the skeleton shown and the pose copied as YAML.
view-gizmo.png: the left forearm selected: its rings (x and y; z is locked) at the elbow, the IK
    handle at the wrist, the forearm turned by the gizmo.
view-ik-drag.png: the left hand dragged up by its IK handle, the arm chain (clavicle to hand)
    following within its limits, the anchor (chest) in the page.
view-edit-mode.png: edit mode on the hips: the head arrows moved the root up 5 cm (`at`), the
    "Edit joint" folder with roll and per-axis limits, the unsaved-edit note.
view-slide.png: the Franka Panda imported from its URDF (tests/robots/panda), its left finger
    selected: the slide arrow on its one sliding axis (tx, [0, 0.04] m) at the finger, the finger
    slid open to 0.03 by it, the arm in Franka's "ready" pose (`--slide`).
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from browser_support import Browser, choose_pose, expand_folder, wait_until

from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.pipeline import build
from rigc.view.poser import Poser
from rigc.view.server import page_url, start_server, stop_server

ROOT = Path(__file__).resolve().parents[1]


def main(out: Path) -> None:
    compiled = compile_rig(load_rig(ROOT / "examples" / "biped.yaml", display_path="examples/biped.yaml"))
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, compiled, echo=lambda _text: None)
    browser = Browser()
    try:
        browser.open(page_url("127.0.0.1", server.get_port()))
        page = browser.page
        choose_pose(page, "walk")
        wait_until(lambda: poser.pose_dropdown.value == "walk", 30)
        expand_folder(page, "hips")
        time.sleep(2.0)  # the folder's opening animation and the last frame
        page.screenshot(path=out / "view-biped-walk.png")
        expand_folder(page, "hips").locator("xpath=./div[1]").click()  # close it again
        choose_pose(page, "sit")
        wait_until(lambda: poser.pose_dropdown.value == "sit", 30)
        page.get_by_label("Show skeleton").check()
        page.get_by_role("button", name="Copy pose as YAML").click()
        wait_until(lambda: "poses:" in poser.yaml_text.content, 30)
        time.sleep(2.0)
        page.screenshot(path=out / "view-biped-sit.png")
    finally:
        _close(browser, poser, server)

    manipulation(out)


def _close(browser, poser, server, tmp: Path | None = None) -> None:
    """The page, the poser, the server and the scratch folder, in that order."""
    browser.close()
    poser.stop()
    stop_server(server)
    if tmp is not None:
        shutil.rmtree(tmp, ignore_errors=True)


def manipulation(out: Path) -> None:
    """The gizmo, the IK drag and edit mode, on a copy of the biped (edits stay in the copy)."""
    tmp = Path(tempfile.mkdtemp(prefix="rigc-shots-"))
    spec = tmp / "biped.yaml"
    shutil.copy(ROOT / "examples" / "biped.yaml", spec)
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, build(spec).require(), echo=lambda _text: None, spec=str(spec), editable=True)
    manip = poser.manip
    rig = poser.compiled.rig
    browser = Browser()
    try:
        browser.open(page_url("127.0.0.1", server.get_port()))
        page = browser.page
        forearm = rig.joint_index("forearm_l")
        page.get_by_label("Selected", exact=True).click()
        page.get_by_role("option", name="forearm_l", exact=True).click()
        wait_until(lambda: manip.selected == forearm, 30)
        poser.controls.sliders_of(forearm)["x"].value = 60.0
        poser.settle()
        manip.place()
        time.sleep(2.5)
        page.screenshot(path=out / "view-gizmo.png")
        hand = rig.joint_index("hand_l")
        manip.select(hand)
        world = poser.world()
        tail = world[hand, :3, 3] + world[hand, :3, 1] * poser.compiled.skeleton.lengths[hand]
        for k in range(1, 11):  # a drag, as the page sends it
            manip.reach(tail + np.array([-0.02, 0.035, 0.02]) * k)
        manip.place()
        time.sleep(2.5)
        page.screenshot(path=out / "view-ik-drag.png")
        manip.set_mode("edit")
        manip.select(0)
        manip.move_head([0.0, 1.05, 0.0])
        page.get_by_label("Show skeleton").check()
        time.sleep(2.5)
        page.screenshot(path=out / "view-edit-mode.png")
    finally:
        _close(browser, poser, server, tmp)


def slide(out: Path) -> None:
    """A real robot's sliding joint: the Panda's left finger, slid by its arrow."""
    from support import run_rigc

    tmp = Path(tempfile.mkdtemp(prefix="rigc-shots-"))
    robots = ROOT / "tests" / "robots" / "panda"
    spec = tmp / "panda.yaml"
    run_rigc(
        "import", "urdf", robots / "urdf" / "panda_arm_hand.urdf", "-o", spec, "--geometry", "collision",
        "--package", f"franka_description={robots}", check=True,
    )  # fmt: skip
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, build(spec, root=str(ROOT)).require(), echo=lambda _text: None)
    manip, rig = poser.manip, poser.compiled.rig
    browser = Browser()
    try:
        browser.open(page_url("127.0.0.1", server.get_port()))
        for name, degrees in (("panda_joint2", -45.0), ("panda_joint4", -135.0), ("panda_joint6", 90.0)):
            (slider,) = poser.controls.sliders_of(rig.joint_index(name)).values()  # one free axis each
            slider.value = degrees  # Franka's "ready" pose
        poser.settle()
        finger = rig.joint_index("panda_finger_joint1")
        manip.select(finger)
        world = poser.world()
        frame = world[finger, :3, :3]  # the finger does not turn: its frame is the one it slides in
        manip.slide_to(world[finger, :3, 3] + frame[:, 0] * 0.03)
        hand = poser.world()[finger, :3, 3]
        camera = next(iter(server.get_clients().values())).camera
        away = np.asarray(poser.framing.position) - np.asarray(poser.framing.look_at)
        camera.look_at = hand
        camera.position = hand + 0.45 * away
        time.sleep(2.5)
        page = browser.page
        page.screenshot(path=out / "view-slide.png")
    finally:
        _close(browser, poser, server, tmp)


if __name__ == "__main__":
    target = Path(sys.argv[1] if len(sys.argv) > 1 else ROOT / "docs")
    if "--slide" in sys.argv:
        slide(Path(sys.argv[1]) if not sys.argv[1].startswith("--") else ROOT / "docs")
    elif "--manipulation" in sys.argv:
        manipulation(Path(sys.argv[1]) if not sys.argv[1].startswith("--") else ROOT / "docs")
    else:
        main(target)
