"""Golden-image checks: render every pose, compare with stored PNGs, report what differs.

Tolerances (the defaults follow Blender's render tests): a pixel FAILS when any channel differs
by more than 0.016 (in 0..1, about 4 of 255 code values), and an image fails when more than 1%
of its pixels fail. Pixar's USD imaging tests use the same shape of rule (a per-pixel FAIL
threshold with a FAIL_PERCENT of 1). The tolerance absorbs last-bit differences between
machines (transcendental functions, the union's floating point) that move a few edge samples
or flip an 8-bit rounding, while a real change (a pose angle off by 5 degrees, a joint whose
vertices follow the wrong bone) changes the shading or silhouette of whole limbs.
Pixels above the warn threshold (default 0.002: any change of an 8-bit value) are counted and
reported but never fail. The per-pixel test is OpenImageIO's `ImageBufAlgo.compare`.

Files: DIR/<pose>-<view>.png for every pose (rest first) and view. `update` rewrites only the
goldens that are missing or fail, so unchanged images keep their bytes.
"""

from __future__ import annotations

import html
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rigc.atomic import write_atomic
from rigc.compiler import CompiledRig
from rigc.render.images import image_metadata, read_png, write_png
from rigc.render.raster import DEFAULT_BACKGROUND
from rigc.render.scene import RigScene

DEFAULT_FAIL_THRESHOLD = 0.016  # Blender's render tests: per-channel difference that fails a pixel
DEFAULT_FAIL_PERCENT = 1.0  # Blender / Pixar (FAIL_PERCENT): share of failing pixels that fails
DEFAULT_WARN_THRESHOLD = 0.002  # any change of an 8-bit value is counted (never fails)
DEFAULT_CHECK_SIZE = 256
DEFAULT_VIEWS = ("front",)
DIFF_GAIN = 10.0  # the report's difference image: |actual - golden| x 10, clamped
UPDATE_HINT = "rigc check SPEC --golden DIR --update"
TOLERANCE_HELP = f"""tolerance (defaults as in Blender's render tests; Pixar's USD imaging tests use the same
FAIL / FAIL_PERCENT rule): a pixel fails when any channel differs by more than --fail-threshold
({DEFAULT_FAIL_THRESHOLD:g} on a 0..1 scale, about 4 of 255); an image fails when more than --fail-percent ({DEFAULT_FAIL_PERCENT:g}%) of its
pixels fail. Pixels over --warn-threshold are counted as "differ" but never fail.
Goldens are DIR/<pose>-<view>.png; create or refresh them with: {UPDATE_HINT}"""


@dataclass(frozen=True)
class Tolerance:
    fail_threshold: float = DEFAULT_FAIL_THRESHOLD
    fail_percent: float = DEFAULT_FAIL_PERCENT
    warn_threshold: float = DEFAULT_WARN_THRESHOLD


@dataclass
class ImageResult:
    """The comparison of one rendered image with its golden."""

    pose: str
    view: str
    golden_path: Path
    actual: np.ndarray  # (H, W, 3) uint8, as it would be written
    golden: np.ndarray | None = None
    problem: str = ""  # "", "missing", "unreadable", "size", "mismatch"
    detail: str = ""
    npixels: int = 0
    nfail: int = 0
    nwarn: int = 0
    max_error: float = 0.0
    max_at: tuple[int, int] = (0, 0)
    tolerance: Tolerance = field(default_factory=Tolerance)

    @property
    def name(self) -> str:
        return f"{self.pose}-{self.view}"

    @property
    def ok(self) -> bool:
        return self.problem == ""

    @property
    def fail_percent(self) -> float:
        return 100.0 * self.nfail / max(self.npixels, 1)

    def line(self, spec_hint: str = "SPEC", golden_hint: str = "DIR") -> str:
        """One line for the terminal: 'ok' or 'FAIL', the image and the numbers."""
        tol = self.tolerance
        if self.problem == "missing":
            return f"FAIL  {self.name}: no golden {self.golden_path}; create it with: rigc check {spec_hint} --golden {golden_hint} --update"
        if self.problem in ("unreadable", "size"):
            return f"FAIL  {self.name}: {self.detail}; re-create it with: rigc check {spec_hint} --golden {golden_hint} --update"
        numbers = f"{self.fail_percent:.2f}% of pixels over {tol.fail_threshold:g} ({self.nfail} px, limit {tol.fail_percent:g}%), {self.nwarn} px differ, max diff {self.max_error:.3f}"
        if self.ok:
            return f"ok    {self.name}: {numbers}"
        x, y = self.max_at
        return f"FAIL  {self.name}: {numbers} at ({x}, {y}){self.detail}"

    def as_json(self) -> dict:
        return {
            "image": self.name,
            "pose": self.pose,
            "view": self.view,
            "status": "ok" if self.ok else "FAIL",
            "problem": self.problem or None,
            "golden": str(self.golden_path),
            "pixels": self.npixels,
            "failed_pixels": self.nfail,
            "failed_percent": round(self.fail_percent, 4),
            "differing_pixels": self.nwarn,
            "max_error": round(self.max_error, 6),
            "fail_threshold": self.tolerance.fail_threshold,
            "fail_percent": self.tolerance.fail_percent,
        }


def golden_file(golden_dir: Path, pose: str, view: str) -> Path:
    return Path(golden_dir) / f"{pose}-{view}.png"


def compare_images(
    actual: np.ndarray, golden: np.ndarray, tol: Tolerance
) -> tuple[int, int, float, tuple[int, int]]:
    """(failing pixels, warned pixels, max channel error, its (x, y)) via OpenImageIO's compare."""
    import OpenImageIO as oiio

    a = oiio.ImageBuf(np.ascontiguousarray(actual))
    b = oiio.ImageBuf(np.ascontiguousarray(golden))
    r = oiio.ImageBufAlgo.compare(a, b, tol.fail_threshold, tol.warn_threshold)  # r.error: nfail > 0
    return int(r.nfail), int(r.nwarn), float(r.maxerror), (int(r.maxx), int(r.maxy))


def compare_with_golden(
    actual: np.ndarray,
    golden_path: Path,
    pose: str,
    view: str,
    tol: Tolerance | None = None,
    color_by: str | None = None,
) -> ImageResult:
    """Compare a rendered image (uint8) with the golden PNG at `golden_path`.

    `color_by` (of the render) only improves the message when the golden was coloured otherwise.
    """
    tol = tol or Tolerance()
    result = ImageResult(pose, view, Path(golden_path), actual, tolerance=tol)
    h, w = actual.shape[:2]
    result.npixels = h * w
    if not result.golden_path.is_file():
        result.problem = "missing"
        return result
    try:
        golden, meta = read_png(result.golden_path)
    except OSError as exc:
        result.problem, result.detail = "unreadable", f"cannot read golden {golden_path} ({exc})"
        return result
    if golden.shape[2] > 3:
        golden = golden[:, :, :3]
    result.golden = golden
    if golden.shape != actual.shape:
        gh, gw = golden.shape[:2]
        result.problem = "size"
        result.detail = (
            f"golden {golden_path} is {gw}x{gh}, rendered {w}x{h} (pass --size {gw} to check at its size)"
        )
        return result
    result.nfail, result.nwarn, result.max_error, result.max_at = compare_images(actual, golden, tol)
    if result.fail_percent > tol.fail_percent:
        result.problem = "mismatch"
        colored = meta.get("rigc:color_by")
        if colored and color_by and colored != color_by:
            result.detail = f" (the golden is coloured by {colored}, this render by {color_by})"
    return result


def render_all(
    compiled: CompiledRig,
    views: Iterable[str] = ("front",),
    size: int = DEFAULT_CHECK_SIZE,
    color_by: str = "part",
    background: tuple[float, float, float] = DEFAULT_BACKGROUND,
) -> list[tuple[str, str, np.ndarray]]:
    """(pose, view, pixels) for every pose (rest first) in every view; one camera per view."""
    scene = RigScene.from_compiled(compiled)
    out = []
    for view in views:
        camera = scene.camera(view)
        for pose in scene.pose_names:
            out.append((pose, view, scene.render(pose, view, size, color_by, background, camera=camera)))
    return out


def check_compiled(
    compiled: CompiledRig,
    golden_dir: Path,
    views: Iterable[str] = ("front",),
    size: int = DEFAULT_CHECK_SIZE,
    color_by: str = "part",
    tol: Tolerance | None = None,
    background: tuple[float, float, float] = DEFAULT_BACKGROUND,
) -> list[ImageResult]:
    """Render every pose of a compiled rig in `views` and compare each with its golden.

    This is exactly what `rigc check` does after compiling; tests call it with doctored
    CompiledRigs (for example a wrong joint_of_vertex) to show that the check catches them.
    """
    results = []
    for pose, view, pixels in render_all(compiled, views, size, color_by, background):
        results.append(
            compare_with_golden(pixels, golden_file(golden_dir, pose, view), pose, view, tol, color_by)
        )
    return results


def update_goldens(results: list[ImageResult], rig_name: str, color_by: str = "part") -> list[Path]:
    """Write the goldens that are missing or fail (creating the folder); returns those written."""
    written = []
    for r in results:
        if r.ok:
            continue
        r.golden_path.parent.mkdir(parents=True, exist_ok=True)
        meta = image_metadata(rig_name, r.pose, r.view, color_by)
        write_atomic(r.golden_path, lambda tmp, r=r, meta=meta: write_png(tmp, r.actual, meta))
        written.append(r.golden_path)
    return written


def diff_image(actual: np.ndarray, golden: np.ndarray, gain: float = DIFF_GAIN) -> np.ndarray:
    """|actual - golden| x gain, clamped to 0..255 (uint8)."""
    diff = np.abs(actual.astype(np.int32) - golden.astype(np.int32)).astype(np.float64) * gain
    return np.clip(diff, 0, 255).astype(np.uint8)


def write_report(
    report_dir: Path, results: list[ImageResult], title: str, rig_name: str, color_by: str = "part"
) -> Path:
    """For every failed image: actual, golden copy, amplified diff; plus index.html. Returns it."""
    report_dir = Path(report_dir)
    report_dir.mkdir(parents=True, exist_ok=True)
    failed = [r for r in results if not r.ok]
    rows = []
    for r in failed:
        meta = image_metadata(rig_name, r.pose, r.view, color_by)
        files = {"actual": r.actual}
        if r.golden is not None:
            files["golden"] = r.golden
            if r.golden.shape == r.actual.shape:
                files["diff"] = diff_image(r.actual, r.golden)
        cells = []
        for kind in ("golden", "actual", "diff"):
            if kind in files:
                path = report_dir / f"{r.name}.{kind}.png"
                write_atomic(path, lambda tmp, px=files[kind], meta=meta: write_png(tmp, px, meta))
                cells.append(f'<td><img src="{html.escape(path.name)}" alt="{kind}"></td>')
            else:
                cells.append(f"<td class=none>no {kind} image</td>")
        rows.append(f"<tr><th colspan=3>{html.escape(r.line())}</th></tr>\n<tr>{''.join(cells)}</tr>")
    n_ok = len(results) - len(failed)
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>
body {{ font-family: sans-serif; background: #f4f4f4; }}
table {{ border-collapse: collapse; }}
th {{ text-align: left; font-family: monospace; font-weight: normal; padding: 1em 0 0.3em; }}
td {{ padding: 4px; vertical-align: top; }}
td img {{ image-rendering: pixelated; width: 320px; border: 1px solid #999; }}
.none {{ width: 320px; color: #888; }}
</style></head><body>
<h1>{html.escape(title)}</h1>
<p>{len(failed)} of {len(results)} images failed, {n_ok} passed. Columns: golden, actual,
|actual - golden| x {DIFF_GAIN:g}. Generated {time.strftime("%Y-%m-%d %H:%M:%S")}.</p>
<table>
<tr><td><b>golden</b></td><td><b>actual</b></td><td><b>diff x {DIFF_GAIN:g}</b></td></tr>
{chr(10).join(rows)}
</table></body></html>
"""
    index = report_dir / "index.html"
    write_atomic(index, lambda tmp: tmp.write_text(page, encoding="utf-8"))
    return index
