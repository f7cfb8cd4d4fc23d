"""What `rigc check` catches at its defaults: every pose x joint x free axis turned 5 degrees.

For the examples and the rigs of tests/specs/rigs (written for this measurement): goldens are
made once per rig (in a temp folder), then each one-joint change is checked exactly as
`rigc check` does (rigc.golden.poses.check_compiled, default views, size and tolerances) and
counted as caught by the fingerprint, by the images alone, and by Blender's render-test
tolerance in the front view (the old default). Then every vertex of every rig is moved by 1e-7
of the model size, which must pass.

    .venv/bin/python bench/sensitivity.py
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rigc.compiler import compile_rig  # noqa: E402
from rigc.frontend import load_rig  # noqa: E402
from rigc.golden import poses  # noqa: E402
from rigc.golden.fingerprint import model_size  # noqa: E402
from rigc.golden.images import DEFAULT_CHECK_SIZE, DEFAULT_VIEWS, Tolerance, compare_with_golden  # noqa: E402

BLENDER = Tolerance(0.016, 1.0, 0.002)


def rigs() -> list[Path]:
    return sorted((ROOT / "examples").glob("*.yaml")) + sorted(
        (ROOT / "tests" / "specs" / "rigs").glob("*.yaml")
    )


def _changed(c, pose: str, joint: int, axis: int, limit: tuple[float, float]):
    rig = c.rig
    posed = rig.pose(pose)
    rotations = [list(r) for r in posed.rotations]
    angle = rotations[joint][axis]
    rotations[joint][axis] = angle + 5.0 if angle + 5.0 <= limit[1] else angle - 5.0
    changed = dataclasses.replace(posed, rotations=tuple(tuple(r) for r in rotations))
    named = tuple(changed if p.name == pose else p for p in rig.poses)
    return dataclasses.replace(c, rig=dataclasses.replace(rig, poses=named))


def measure_rig(spec: Path) -> dict:
    c = compile_rig(load_rig(spec))
    out = {
        "rig": spec.stem,
        "changes": 0,
        "fingerprint": 0,
        "images": 0,
        "blender_front": 0,
        "both_missed": [],
    }
    with tempfile.TemporaryDirectory() as tmp:
        golden = Path(tmp)
        poses.update_goldens(poses.check_compiled(c, golden, DEFAULT_VIEWS, DEFAULT_CHECK_SIZE), c.rig.name)
        for pose in (p.name for p in c.rig.poses):
            for j, joint in enumerate(c.rig.joints):
                for axis, limit in enumerate(joint.limits):
                    if limit is None:
                        continue
                    broken = _changed(c, pose, j, axis, limit)
                    (r,) = poses.check_compiled(
                        broken, golden, DEFAULT_VIEWS, DEFAULT_CHECK_SIZE, only=[pose]
                    )
                    front = next(i for i in r.images if i.view == "front")
                    old = compare_with_golden(front.actual, front.golden_path, pose, "front", BLENDER)
                    out["changes"] += 1
                    out["fingerprint"] += not r.fingerprint_ok
                    out["images"] += not all(i.ok for i in r.images)
                    out["blender_front"] += not old.ok
                    if r.ok:
                        out["both_missed"].append(f"{pose} {joint.name} {'xyz'[axis]}")
        noise = np.random.default_rng(11).normal(size=c.points.shape)
        noise *= 1e-7 * model_size(c) / np.linalg.norm(noise, axis=1, keepdims=True)
        shaken = dataclasses.replace(c, points=(c.points.astype(np.float64) + noise).astype(np.float32))
        results = poses.check_compiled(shaken, golden, DEFAULT_VIEWS, DEFAULT_CHECK_SIZE)
        out["noise_poses"] = len(results)
        out["noise_failed"] = sum(not r.ok for r in results)
        out["noise_worst_px"] = max(i.nfail for r in results for i in r.images)
    return out


def measure() -> dict:
    start = time.perf_counter()
    rows = [measure_rig(spec) for spec in rigs()]
    return {"rows": rows, "seconds": time.perf_counter() - start}


def report(result: dict) -> str:
    rows = result["rows"]
    lines = [
        f"Every named pose x joint x free axis of {len(rows)} rigs (the examples, tests/specs/rigs) turned 5 degrees,"
        f" checked as `rigc check` does at its defaults (views {', '.join(DEFAULT_VIEWS)}, {DEFAULT_CHECK_SIZE} px,"
        f" {Tolerance().fail_threshold:g} / {Tolerance().fail_percent:g}%); {result['seconds']:.0f} s.",
        "",
        "| rig | changes | caught by the fingerprint | by the images alone | by Blender's tolerance, front only (old default) | missed by both | 1e-7 noise: poses failed (worst image) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    total = {k: 0 for k in ("changes", "fingerprint", "images", "blender_front")}
    for r in rows:
        for k in total:
            total[k] += r[k]
        lines.append(
            f"| {r['rig']} | {r['changes']} | {r['fingerprint']} | {r['images']} | {r['blender_front']} | {len(r['both_missed'])} |"
            f" {r['noise_failed']} of {r['noise_poses']} ({r['noise_worst_px']} px) |"
        )
    missed = sum(len(r["both_missed"]) for r in rows)
    lines.append(
        f"| **all** | {total['changes']} | {total['fingerprint']} | {total['images']} | {total['blender_front']} | {missed} |"
        f" {sum(r['noise_failed'] for r in rows)} of {sum(r['noise_poses'] for r in rows)} |"
    )
    return "\n".join(lines)


if __name__ == "__main__":
    print(report(measure()))
