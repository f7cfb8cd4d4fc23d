"""Headless Chromium (Debian's package) driven by Playwright, for the `rigc view` browser test,
the docs screenshots and the edit-to-view bench.

Chromium serves WebGL through SwiftShader (software) with no GL flags. It also resolves Google
hosts of its own (update, accounts, autofill) even with the background-networking flags, which
Playwright never sees: `--host-resolver-rules` makes every name but 127.0.0.1 unresolvable, and
the test records every HTTP request (routes) and websocket (which routes do not see).
"""

from __future__ import annotations

import io
import os
import re
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlparse

import numpy as np

CHROMIUM = os.environ.get(
    "RIGC_CHROMIUM", "/usr/lib/chromium/chromium"
)  # not /usr/bin/chromium: its wrapper errs
ARGS = [
    "--disable-gpu",  # no GPU process; WebGL still runs on SwiftShader
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
]
VIEWPORT = {"width": 1280, "height": 800}
# The 3D canvas fills the page under the control panel (from x = 945), the axes gizmo and toasts.
VIEW_BOX = {"x": 100, "y": 40, "width": 800, "height": 720}
HIDE_TOASTS = ".mantine-Notifications-root { display: none !important; }"


def require_chromium() -> None:
    """At the top of a browser test module: skip it without Chromium, except under CI=true, where a
    missing browser is a failure (.ci/run installs it)."""
    import pytest

    if not os.path.exists(CHROMIUM):
        if os.environ.get("CI") == "true":
            raise RuntimeError(f"{CHROMIUM} is missing: .ci/run installs Debian's chromium package")
        pytest.skip(f"no Chromium at {CHROMIUM}", allow_module_level=True)


class Browser:
    """One Chromium with one page; `requests` lists (kind, url, allowed) of everything it asked for."""

    def __init__(self) -> None:
        from playwright.sync_api import sync_playwright

        self.requests: list[tuple[str, str, bool]] = []
        self.errors: list[str] = []
        self._pw = sync_playwright().start()
        self.browser = self._pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        self.context = self.browser.new_context(
            viewport=VIEWPORT, device_scale_factor=1, service_workers="block"
        )
        self.context.route("**/*", self._route)
        self.page = self.context.new_page()
        self.page.on("websocket", lambda ws: self.requests.append(("websocket", ws.url, _local(ws.url))))
        self.page.on("pageerror", lambda exc: self.errors.append(str(exc)))
        self.page.set_default_timeout(30_000)

    def _route(self, route: Any) -> None:
        url = route.request.url
        allowed = url.startswith(("data:", "blob:")) or _local(url)
        self.requests.append(("http", url, allowed))
        route.continue_() if allowed else route.abort()

    def open(self, url: str, timeout: float = 90.0) -> float:
        """Load the page and wait for the mesh; returns the seconds to its first frame."""
        start = time.perf_counter()
        self.page.goto(url, wait_until="domcontentloaded")
        self.page.add_style_tag(content=HIDE_TOASTS)
        frame = wait_until(lambda: mesh_pixels(self.view()) > 2000, timeout)
        if frame is None:
            raise TimeoutError(f"no mesh on the page within {timeout} s")
        return time.perf_counter() - start

    def view(self) -> np.ndarray:
        """The model area as (H, W, 3) int16 RGB."""
        from PIL import Image

        png = self.page.screenshot(clip=VIEW_BOX, animations="disabled")
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)

    def view_full(self) -> np.ndarray:
        """The whole page as (H, W, 3) int16 RGB (page pixel coordinates)."""
        from PIL import Image

        png = self.page.screenshot(animations="disabled")
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)

    def wait_view_change(self, before: np.ndarray, timeout: float = 30.0) -> np.ndarray | None:
        """The view once more than 500 pixels differ from `before` by more than 40 levels."""
        return wait_until(lambda: _changed(self.view(), before), timeout, interval=0.0)

    def close(self) -> None:
        self.browser.close()
        self._pw.stop()


def _local(url: str) -> bool:
    return urlparse(url).hostname == "127.0.0.1"


def _changed(img: np.ndarray, before: np.ndarray) -> np.ndarray | None:
    return img if int((np.abs(img - before).max(axis=-1) > 40).sum()) > 500 else None


def mesh_pixels(img: np.ndarray) -> int:
    """Clearly coloured pixels (the page's background is white)."""
    return int(((img.max(axis=-1) - img.min(axis=-1)) > 25).sum())


def wait_until(probe: Callable[[], Any], timeout: float, interval: float = 0.05) -> Any:
    """The first truthy value of probe() within timeout seconds, else None."""
    end = time.perf_counter() + timeout
    while True:
        value = probe()
        if value is not None and value is not False:
            return value
        if time.perf_counter() > end:
            return None
        time.sleep(interval)


# ---- viser's page, as its DOM is (viser 1.1.1: Mantine components) --------------------------


def choose_pose(page: Any, name: str, label: str = "Pose") -> None:
    """Pick an option of a viser dropdown: its <label for> points at the combobox input."""
    page.get_by_label(label, exact=True).click()
    page.get_by_role("option", name=name, exact=True).click()


def expand_folder(page: Any, name: str) -> Any:
    """Open a (collapsed) viser folder by its title; returns the folder element."""
    title = page.locator(".mantine-Paper-root[data-with-border] > .mantine-Paper-root").filter(
        has_text=re.compile(rf"^{re.escape(name)}$")
    )
    folder = title.locator("xpath=..")
    content = folder.locator("xpath=./div[.//label]")  # the folder's body; a sibling div is not
    if content.get_attribute("aria-hidden") == "true":
        title.click()
    folder.locator('xpath=./div[.//label][@aria-hidden="false"]').wait_for(timeout=10_000)
    return folder


def slider_parts(page: Any, folder: Any, label: str) -> tuple[Any, Any]:
    """(thumb [role=slider], number box) of the slider labelled `label` inside a folder. The
    label points at the slider's root div (not labelable, so get_by_label does not find it)."""
    lab = folder.locator("label").filter(has_text=re.compile(rf"^{re.escape(label)}$")).first
    root = page.locator(f'[id="{lab.get_attribute("for")}"]')  # ids start with digits: not #id
    return root.locator('[role="slider"]'), root.locator("xpath=..").locator(
        "input.mantine-NumberInput-input"
    )


# ---- the 3D view: where a model point is on the page, and dragging gizmos ----------------------


def project(camera: Any, point: Any) -> tuple[float, float]:
    """Page pixel of a model-space point seen by a viser client's camera (the canvas fills the
    viewport; three.js's fov is vertical)."""
    pos, look, up = (
        np.asarray(v, dtype=np.float64) for v in (camera.position, camera.look_at, camera.up_direction)
    )
    forward = (look - pos) / np.linalg.norm(look - pos)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    upward = np.cross(right, forward)
    d = np.asarray(point, dtype=np.float64) - pos
    depth = d @ forward
    half = np.tan(camera.fov / 2.0) * depth
    w, h = VIEWPORT["width"], VIEWPORT["height"]
    return (w / 2 + (d @ right) / half * h / 2, h / 2 - (d @ upward) / half * h / 2)


def drag(page: Any, points: list[tuple[float, float]], pause: float = 0.03) -> None:
    """Press at the first point, move through the others, release at the last."""
    page.mouse.move(float(points[0][0]) - 2.0, float(points[0][1]))
    time.sleep(pause)
    page.mouse.move(float(points[0][0]), float(points[0][1]))  # hovered first, as a hand would
    time.sleep(0.2)
    page.mouse.down()
    time.sleep(0.1)
    for x, y in points[1:]:
        page.mouse.move(float(x), float(y))
        time.sleep(pause)
    page.mouse.up()
