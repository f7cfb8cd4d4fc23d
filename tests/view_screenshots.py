"""The docs' screenshots of `rigc view`, taken in headless Chromium like the browser test:

    .venv/bin/python tests/view_screenshots.py [OUT_DIR]     # default docs/

view-biped-walk.png: the walk pose chosen in the page's dropdown, the hips' sliders open (root translate included).
view-biped-sit.png: the sit pose with the skeleton shown and the pose copied as YAML.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from browser_support import Browser, choose_pose, expand_folder, wait_until

from rigc.compiler import compile_rig
from rigc.frontend import load_rig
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
        browser.close()
        poser.stop()
        stop_server(server)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else ROOT / "docs"))
