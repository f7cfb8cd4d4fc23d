"""Checking every pose of a compiled rig against its goldens: the fingerprint first, then the
images of each view. A pose fails if either does; its one-line summary says what moved.

Files in a golden folder: <pose>.json (the fingerprint) and <pose>-<view>.png per view. Goldens
written by an older rigc have images only: they still check (the images alone decide), and
`--update` adds the fingerprints.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rigc.atomic import make_folder, rewrite_atomic
from rigc.compiler import CompiledRig
from rigc.golden import fingerprint as fp
from rigc.golden.images import ImageResult, Tolerance, compare_with_golden, golden_file, update_image
from rigc.render.images import pose_of_image
from rigc.render.raster import DEFAULT_BACKGROUND
from rigc.render.scene import RigScene

FINGERPRINT_SUFFIX = ".json"  # DIR/<pose>.json


def fingerprint_file(golden_dir: Path, pose: str) -> Path:
    return Path(golden_dir) / f"{pose}{FINGERPRINT_SUFFIX}"


def stale_goldens(golden_dir: Path, poses: Sequence[str], views: Sequence[str]) -> list[Path]:
    """Golden files in `golden_dir` that match none of `poses` (a renamed or removed pose): its
    fingerprints, and its images in `views`."""
    names = set(poses)
    stale = [p for p in sorted(golden_dir.glob(f"*{FINGERPRINT_SUFFIX}")) if p.stem not in names]
    for path in sorted(golden_dir.glob("*.png")):
        named = pose_of_image(path.name, views)
        if named is not None and named[0] not in names:
            stale.append(path)
    return stale


@dataclass
class PoseResult:
    """One pose's check: its fingerprint against the golden one, and each view's image."""

    pose: str
    fingerprint: dict[str, Any]  # the current one
    fingerprint_path: Path
    changes: fp.Changes | None = None  # None: no readable golden fingerprint
    fingerprint_problem: str = ""  # "", "missing" (images-only goldens), "unreadable"
    fingerprint_detail: str = ""
    images: list[ImageResult] = field(default_factory=list)

    @property
    def fingerprint_ok(self) -> bool:
        if self.fingerprint_problem == "missing":
            return True  # goldens of an older rigc: the images decide
        return self.changes is not None and self.changes.ok

    @property
    def ok(self) -> bool:
        return self.fingerprint_ok and all(r.ok for r in self.images)

    def summary(self) -> str:
        """One line: what changed (the cause first), else how the images compare."""
        failed = [r for r in self.images if not r.ok]
        parts = []
        if self.fingerprint_problem == "unreadable":
            parts.append(self.fingerprint_detail)
        elif self.changes is not None and not self.changes.ok:
            parts.append(self.changes.summary())
        if failed:
            parts.append("images differ: " + ", ".join(f"{r.view} ({r.short()})" for r in failed))
        if parts:
            return "; ".join(parts)
        note = "no fingerprint golden (images only; --update adds it); " if self.fingerprint_problem else ""
        return f"{note}fingerprint and {len(self.images)} image{'s' if len(self.images) != 1 else ''} match"

    def details(self) -> list[str]:
        """Every fingerprint difference, then every image's numbers."""
        lines = self.changes.lines() if self.changes is not None else []
        return [*lines, *(r.describe() for r in self.images)]

    def as_json(self) -> dict:
        return {
            "pose": self.pose,
            "status": "ok" if self.ok else "FAIL",
            "summary": self.summary(),
            "fingerprint": {
                "golden": str(self.fingerprint_path),
                "problem": self.fingerprint_problem or None,
                "ok": self.fingerprint_ok,
                "changes": self.changes.lines() if self.changes is not None else [],
            },
            "images": [r.as_json() for r in self.images],
        }


def check_compiled(
    compiled: CompiledRig,
    golden_dir: Path,
    views: Iterable[str],
    size: int,
    color_by: str = "part",
    image_tolerance: Tolerance | None = None,
    geometry_tolerance: float = fp.DEFAULT_GEOMETRY_TOLERANCE,
    background: tuple[float, float, float] = DEFAULT_BACKGROUND,
    only: Iterable[str] | None = None,
) -> list[PoseResult]:
    """Every pose (rest first; or the poses named in `only`): its fingerprint, then its image
    in each view, against the goldens. Exactly what `rigc check` does after compiling; tests
    call it with doctored compiled rigs (a wrong binding, a perturbed mesh) to show what the
    check catches. Cameras frame all poses, as always, whichever are checked."""
    scene = RigScene.from_compiled(compiled)
    cameras = {view: scene.camera(view) for view in views}
    wanted = set(only) if only is not None else None
    results = []
    for pose in compiled.rig.all_poses():
        if wanted is not None and pose.name not in wanted:
            continue
        posed = scene.posed[scene.pose_names.index(pose.name)]
        result = _fingerprint_result(compiled, golden_dir, pose.name, posed, geometry_tolerance)
        for view, camera in cameras.items():
            pixels = scene.render(pose.name, view, size, color_by, background, camera=camera)
            path = golden_file(golden_dir, pose.name, view)
            result.images.append(
                compare_with_golden(pixels, path, pose.name, view, image_tolerance, color_by)
            )
        results.append(result)
    return results


def _fingerprint_result(
    compiled: CompiledRig, golden_dir: Path, pose: str, posed, tolerance: float
) -> PoseResult:
    current = fp.fingerprint(compiled, pose, posed)
    result = PoseResult(pose, current, fingerprint_file(golden_dir, pose))
    if not result.fingerprint_path.is_file():
        result.fingerprint_problem = "missing"
        return result
    try:
        golden = fp.load(result.fingerprint_path)
    except ValueError as exc:
        result.fingerprint_problem, result.fingerprint_detail = "unreadable", f"fingerprint golden: {exc}"
        return result
    result.changes = fp.compare(golden, current, tolerance)
    return result


def update_goldens(results: list[PoseResult], rig_name: str, color_by: str = "part") -> list[Path]:
    """Write the fingerprints and images that are missing or fail; matching ones keep their
    bytes. Returns the files written."""
    written = []
    for result in results:
        if result.fingerprint_problem or not result.fingerprint_ok:
            make_folder(result.fingerprint_path.parent)
            text = fp.dumps(result.fingerprint)
            rewrite_atomic(
                result.fingerprint_path, lambda tmp, text=text: tmp.write_text(text, encoding="utf-8")
            )
            written.append(result.fingerprint_path)
        written += [r.golden_path for r in result.images if update_image(r, rig_name, color_by)]
    return written
