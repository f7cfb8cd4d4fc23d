"""Golden images: a rendered pose against its stored PNG, with a tolerance made for rigc's
deterministic rasterizer (not for noisy path-traced renders).

Defaults, measured on 1,101 one-joint 5-degree changes of 10 rigs (the examples and four rigs
written for the measurement, tests/specs/rigs): a pixel fails when a channel differs by 2 or
more of 255 (`fail_threshold` 0.006), and an image fails when more than 0.025% of its pixels
fail (16 of 65,536 at 256 px). Front and three-quarter views at 256 px then catch 1,095 of the
1,101 changes, every one that moves a silhouette by more than a pixel, while renders of the same
rig with every vertex moved by 1e-7 of its size (other machines, other numpy or OpenImageIO
versions) change at most 3 such pixels. Blender's render-test tolerance (0.016 on 1% of the
pixels) caught 421. A count of pixels is needed: one flipped supersample at an edge can change
a pixel by up to 67 of 255. The pose fingerprint (rigc.golden.fingerprint) catches what no view
sees. Pixels above `warn_threshold` (any change of an 8-bit value) are counted, never failed.
The per-pixel test is OpenImageIO's `ImageBufAlgo.compare`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rigc.atomic import make_folder, rewrite_atomic
from rigc.render.images import image_metadata, pose_image_name, read_png, write_png

DEFAULT_FAIL_THRESHOLD = 0.006  # per channel, 0..1: 2 of 255 fail, 1 of 255 passes
DEFAULT_FAIL_PERCENT = 0.025  # of the pixels: 16 of 65,536 may fail at 256 px
DEFAULT_WARN_THRESHOLD = 0.002  # any change of an 8-bit value is counted (never fails)
DEFAULT_CHECK_SIZE = 256
DEFAULT_VIEWS = ("front", "three-quarter")
DIFF_GAIN = 10.0  # the report's difference image: |actual - golden| x 10, clamped
TOLERANCE_HELP = f"""defaults, measured on 1,101 one-joint 5-degree changes of 10 rigs: views {" and ".join(DEFAULT_VIEWS)} at
{DEFAULT_CHECK_SIZE} px; a pixel fails when a channel differs by more than --fail-threshold {DEFAULT_FAIL_THRESHOLD:g} ({math.floor(DEFAULT_FAIL_THRESHOLD * 255) + 1} of 255), an
image fails when more than --fail-percent {DEFAULT_FAIL_PERCENT:g}% of its pixels fail ({int(DEFAULT_FAIL_PERCENT / 100 * DEFAULT_CHECK_SIZE**2)} at {DEFAULT_CHECK_SIZE} px). They catch every change
that moves a silhouette by more than a pixel, and pass renders whose vertices moved by 1e-7 of the
model size. Blender's render tests use 0.016 and 1% (made for noisy path-traced renders). Before
the images, each pose's fingerprint (<pose>.json: joint matrices, part bounds, vertex counts) must
match within --geometry-tolerance (relative to the model size); it names the joint that changed.
Goldens: DIR/<pose>.json and DIR/{pose_image_name("<pose>", "<view>")}; create or refresh them with --update."""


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

    def describe(self) -> str:
        """The image and its numbers: 'walk-front: 0 px over 0.006 (limit 16 px, 0.025%), ...'."""
        tol = self.tolerance
        if self.problem == "missing":
            return f"{self.name}: no golden {self.golden_path}"
        if self.problem in ("unreadable", "size"):
            return f"{self.name}: {self.detail}"
        limit = int(tol.fail_percent / 100.0 * self.npixels)
        numbers = f"{self.nfail} px over {tol.fail_threshold:g} (limit {limit} px, {tol.fail_percent:g}%), {self.nwarn} px differ, max diff {self.max_error:.3f}"
        if self.ok:
            return f"{self.name}: {numbers}"
        x, y = self.max_at
        return f"{self.name}: {numbers} at ({x}, {y}){self.detail}"

    def line(self) -> str:
        """One line for the terminal: 'ok' or 'FAIL', then `describe()`."""
        return f"{'ok  ' if self.ok else 'FAIL'}  {self.describe()}"

    def short(self) -> str:
        """Why it failed, in a few words: 'missing', '812 px over 0.006'."""
        if self.problem in ("missing", "unreadable", "size"):
            return {"missing": "no golden", "unreadable": "golden unreadable", "size": "size differs"}[
                self.problem
            ]
        return f"{self.nfail} px over {self.tolerance.fail_threshold:g}"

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
    return Path(golden_dir) / pose_image_name(pose, view)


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
    if golden.shape[2] < 3:  # (it read as "is 256x256, rendered 256x256")
        result.problem = "unreadable"
        result.detail = f"golden {golden_path} is grey ({golden.shape[2]} channel(s)); rigc's goldens are RGB: rewrite it with --update"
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


def update_image(result: ImageResult, rig_name: str, color_by: str) -> bool:
    """Write the golden of a missing or failing image (creating its folder); True if written."""
    if result.ok:
        return False
    make_folder(result.golden_path.parent)
    meta = image_metadata(rig_name, result.pose, result.view, color_by)
    rewrite_atomic(result.golden_path, lambda tmp: write_png(tmp, result.actual, meta))
    return True


def diff_image(actual: np.ndarray, golden: np.ndarray, gain: float = DIFF_GAIN) -> np.ndarray:
    """|actual - golden| x gain, clamped to 0..255 (uint8)."""
    diff = np.abs(actual.astype(np.int32) - golden.astype(np.int32)).astype(np.float64) * gain
    return np.clip(diff, 0, 255).astype(np.uint8)
