"""Edit to view: from saving a changed biped spec to the new mesh in `rigc view`.

A copy of examples/biped.yaml is served by a Poser on 127.0.0.1 with its live reload polling as
`rigc view` does (every POLL_SECONDS, in a thread). Each run saves the spec with the ribcage's
colour toggled (a new mesh for viser: one more or one fewer colour mesh) and times:
- server side: save -> the reload has re-added every mesh in the viser scene (split into the
  wait for the next poll, load + compile, and the scene and GUI replacement);
- in headless Chromium, when it is installed: save -> the page's pixels changed. Screenshots
  are polled (each takes 0.05-0.25 s), so this is an upper bound.
Median of RUNS runs; target under TARGET_SECONDS. With the browser, also the first frame and
the round trips of a pose chosen in the page's dropdown.

    .venv/bin/python bench/view_latency.py
"""

from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from rigc.compiler import compile_rig  # noqa: E402
from rigc.frontend import load_rig  # noqa: E402
from rigc.view import reload as live  # noqa: E402
from rigc.view.poser import Poser  # noqa: E402
from rigc.view.server import page_url, start_server, stop_server  # noqa: E402

RUNS = 10
TARGET_SECONDS = 0.5
ORIGINAL = 'name: ribcage\n    box: {size: [0.36, 0.26, 0.22]}\n    at: [0, 0.1, 0]\n    color: "#c8643c"'
EDITED = ORIGINAL.replace("#c8643c", "#3cc864")


class _Timed:
    """Wraps the live reload's two halves to note when each ends."""

    def __init__(self, reload: live.LiveReload):
        self.marks: dict[str, float] = {}
        build, load = live.build, reload.poser.load

        def timed_compile(*args, **kwargs):
            self.marks["poll"] = time.perf_counter()
            result = build(*args, **kwargs)
            self.marks["compiled"] = time.perf_counter()
            return result

        def timed_load(*args):
            load(*args)
            self.marks["shown"] = time.perf_counter()

        live.build = timed_compile
        reload.poser.load = timed_load


def _browser():
    """A Browser, or None (with the reason) when Chromium or Playwright is missing."""
    try:
        from browser_support import CHROMIUM, Browser
    except ImportError as exc:
        return None, f"no browser: {exc}"
    if not os.path.exists(CHROMIUM):
        return None, f"no browser: {CHROMIUM} is not installed"
    return Browser(), ""


def measure() -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="rigc-view-bench-"))
    spec = tmp / "biped.yaml"
    shutil.copy(ROOT / "examples" / "biped.yaml", spec)
    text = spec.read_text()
    assert ORIGINAL in text, "examples/biped.yaml changed: update bench/view_latency.py's edit"
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, compile_rig(load_rig(spec)), echo=lambda _t: None)
    reload = live.LiveReload(poser, str(spec), None, lambda _t: None)
    timed = _Timed(reload)
    stop = threading.Event()
    watcher = threading.Thread(target=_watch, args=(reload, stop), daemon=True)
    watcher.start()
    browser, note = _browser()
    out: dict = {"runs": [], "browser_note": note, "poll": live.POLL_SECONDS}
    try:
        if browser is not None:
            out.update(_page_numbers(browser, poser, server.get_port()))
        for i in range(RUNS):
            out["runs"].append(_one_edit(spec, text, EDITED if i % 2 == 0 else ORIGINAL, timed, browser))
    finally:
        stop.set()
        watcher.join()
        if browser is not None:
            browser.close()
        poser.stop()
        stop_server(server)
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def _watch(reload: live.LiveReload, stop: threading.Event) -> None:
    while not stop.wait(live.POLL_SECONDS):
        reload.step()


def _page_numbers(browser, poser: Poser, port: int) -> dict:
    from browser_support import choose_pose, wait_until

    first = browser.open(page_url("127.0.0.1", port))
    before = browser.view()
    start = time.perf_counter()
    choose_pose(browser.page, "sit")
    wait_until(lambda: poser.state.matches(poser.compiled.rig.pose("sit")), 30, interval=0.005)
    to_python = time.perf_counter() - start
    browser.wait_view_change(before)
    to_pixels = time.perf_counter() - start
    choose_pose(browser.page, "rest")
    wait_until(lambda: not poser.state.rotations.any(), 30)
    time.sleep(1.0)
    return {"first_frame": first, "dropdown_to_python": to_python, "dropdown_to_pixels": to_pixels}


def _one_edit(spec: Path, text: str, part_text: str, timed: _Timed, browser) -> dict:
    before = browser.view() if browser is not None else None
    timed.marks.clear()
    saved = time.perf_counter()
    spec.write_text(text.replace(ORIGINAL, part_text))
    deadline = saved + 30.0
    while "shown" not in timed.marks and time.perf_counter() < deadline:
        time.sleep(0.001)
    marks = dict(timed.marks)
    row = {
        "server": marks["shown"] - saved,
        "wait": marks["poll"] - saved,
        "compile": marks["compiled"] - marks["poll"],
        "replace": marks["shown"] - marks["compiled"],
    }
    if browser is not None:
        changed = browser.wait_view_change(before)
        row["pixels"] = (time.perf_counter() - saved) if changed is not None else float("nan")
    time.sleep(0.3)
    return row


def report(result: dict) -> str:
    runs = result["runs"]
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    worst = {k: max(r[k] for r in runs) for k in runs[0]}
    verdict = {k: "met" if v < TARGET_SECONDS else "NOT met" for k, v in med.items()}
    lines = [
        f"Saving a changed examples/biped.yaml (the ribcage's colour toggled) while `rigc view` serves it; live reload"
        f" polls every {result['poll']:.2f} s. Median (worst) of {len(runs)} runs; target under {TARGET_SECONDS} s"
        f" to the new mesh in the scene: **{verdict['server']}**"
        + (f"; to the pixels: **{verdict['pixels']}**." if "pixels" in med else "."),
        "",
        "| from saving the spec to | median | worst |",
        "|---|---:|---:|",
        f"| the next poll sees it | {med['wait']:.3f} s | {worst['wait']:.3f} s |",
        f"| + load and compile | {med['compile']:.3f} s | {worst['compile']:.3f} s |",
        f"| + scene and GUI replaced in viser | {med['replace']:.3f} s | {worst['replace']:.3f} s |",
        f"| **the new mesh in the viser scene (server side)** | **{med['server']:.3f} s** | {worst['server']:.3f} s |",
    ]
    if "pixels" in med:
        lines.append(
            f"| **the page's pixels changed** (headless Chromium, SwiftShader; screenshot polling, an upper bound) |"
            f" **{med['pixels']:.3f} s** | {worst['pixels']:.3f} s |"
        )
        lines += [
            "",
            f"The same page: first frame with the mesh {result['first_frame']:.2f} s after `goto`; a pose chosen in"
            f" the page's dropdown reaches Python in {result['dropdown_to_python']:.3f} s and the pixels in"
            f" {result['dropdown_to_pixels']:.3f} s.",
        ]
    else:
        lines += ["", f"Browser part skipped ({result['browser_note']})."]
    return "\n".join(lines)


if __name__ == "__main__":
    print(report(measure()))
