"""What smooth skinning does to a rig, and what it costs (issue 14).

1. Quality, per example (biped, quadruped, snake) and pose: the examples as shipped (rigid) and
   with `skinning: smooth` on the rig, measured by rigc.geometry.quality.defect_summary:
   triangles stretched past 2x or inverted, intersecting triangle pairs, share of the posed
   area in either.
2. Cost, on the bench centipedes at 100k and 1M input triangles (bench/gen.py, and their
   `skinning: smooth` variants): the rest of the compile (all of compile_rig but the smooth
   steps) of the rigid rig and of the smooth one (its smooth capsules carry extra rows into the
   union), and the smooth steps (rows; band widths, distance fields, refinement, weights after
   the union); medians (see `timings`).
3. `sheet(path)`: the before/after contact sheet of the worst pose (docs/smooth_skinning.png).

    .venv/bin/python bench/skinning.py [--sheet docs/smooth_skinning.png] [--reps 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

import gen  # noqa: E402

from rigc.compiler import compile_rig  # noqa: E402
from rigc.frontend import load_rig  # noqa: E402
from rigc.geometry.quality import defect_summary  # noqa: E402
from rigc.geometry.skeleton import pose_skinning  # noqa: E402
from rigc.geometry.skinning import vertex_linear  # noqa: E402

EXAMPLES = ("biped", "quadruped", "snake")
MEASURES = ("stretched_or_inverted", "intersecting_pairs", "bad_area_share")
STEPS = ("t_rows", "t_bands", "t_fields", "t_refine", "t_weights")


def compiled_pair(name: str):
    rig = load_rig(ROOT / "examples" / f"{name}.yaml")
    return compile_rig(rig), compile_rig(dataclasses.replace(rig, skinning="smooth"))


def pose_quality(c, pose) -> dict:
    t = pose_skinning(c.skeleton, pose)
    return defect_summary(c.points, c.posed_points(pose), c.faces, vertex_linear(t, c.influences))


def quality() -> dict:
    out = {}
    for name in EXAMPLES:
        rigid, smooth = compiled_pair(name)
        rows = []
        for pose in rigid.rig.all_poses():
            r, s = pose_quality(rigid, pose), pose_quality(smooth, pose)
            rows.append(
                {
                    "pose": pose.name,
                    "rigid": {k: r[k] for k in MEASURES},
                    "smooth": {k: s[k] for k in MEASURES},
                }
            )
        out[name] = {
            "triangles": [len(rigid.faces), len(smooth.faces)],
            "blended": smooth.blended_vertices,
            "vertices": len(smooth.points),
            "rows": rows,
        }
    return out


def timings(reps: int, out: Path) -> dict:
    """Per size, medians over `reps` alternating runs of compile_rig (wall time): the smooth
    steps (the `t_*` laps: rows before the union, bands, fields, refinement, weights after it)
    and the rest of the compile, which is everything else compile_rig does for the smooth rig
    (parts, union, binding, the union's warnings), as it does for the rigid rig.

    The rest is the whole call minus the steps. It was parts + union + binding, and the steps
    were the `smooth` stage, which starts at the binding's end, so the union's warnings (the
    same work for a rigid rig, 44 ms at 100k) counted as smooth work and the rigid rig's rest
    left them out."""
    result = {}
    for size in ("100k", "1m"):
        path, _ = gen.write_size(size, out)
        smooth_path = path.with_name(f"centipede_{size}_smooth.yaml")
        runs: dict[str, list[float]] = {"rigid_rest": [], "smooth_rest": [], "smooth_steps": [], "ratio": []}
        runs.update({k: [] for k in STEPS})
        facts = {}
        rigid_rig, smooth_rig = load_rig(path), load_rig(smooth_path)
        for _ in range(reps):  # rigid and smooth alternate, so load changes hit both
            t0 = time.perf_counter()
            r = compile_rig(rigid_rig)
            t1 = time.perf_counter()
            s = compile_rig(smooth_rig)
            t2 = time.perf_counter()
            steps = sum(s.timings[k] for k in STEPS)
            runs["rigid_rest"].append(t1 - t0)
            runs["smooth_rest"].append(t2 - t1 - steps)
            runs["smooth_steps"].append(steps)
            runs["ratio"].append(steps / (t2 - t1 - steps))
            for k in STEPS:
                runs[k].append(s.timings[k])
            facts = {
                "rigid_triangles": len(r.faces),
                "smooth_triangles": len(s.faces),
                "blended": s.blended_vertices,
            }
        result[size] = {**facts, **{k: statistics.median(v) for k, v in runs.items()}, "reps": reps}
    return result


def measure(reps: int = 3) -> dict:
    return {"quality": quality(), "timings": timings(reps, ROOT / "build" / "bench")}


def _quality_table(q: dict) -> list[str]:
    lines = [
        "| example | pose | rigid S/I | smooth S/I | rigid pairs | smooth pairs | rigid bad area | smooth bad area |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, ex in q.items():
        sums = {side: dict.fromkeys(MEASURES, 0) for side in ("rigid", "smooth")}
        for k, row in enumerate(ex["rows"]):
            label = f"{name} ({ex['triangles'][0]:,} -> {ex['triangles'][1]:,} tri)" if k == 0 else ""
            r, s = row["rigid"], row["smooth"]
            for side in sums:
                for m in MEASURES:
                    sums[side][m] += row[side][m]
            lines.append(
                f"| {label} | {row['pose']} | {r['stretched_or_inverted']} | {s['stretched_or_inverted']} | "
                f"{r['intersecting_pairs']} | {s['intersecting_pairs']} | {r['bad_area_share']:.4f} | {s['bad_area_share']:.4f} |"
            )
        r, s = sums["rigid"], sums["smooth"]
        lines.append(
            f"| | **sum** | {r['stretched_or_inverted']} | {s['stretched_or_inverted']} | {r['intersecting_pairs']} | "
            f"{s['intersecting_pairs']} | {r['bad_area_share']:.4f} | {s['bad_area_share']:.4f} |"
        )
    return lines


def _timing_table(t: dict) -> list[str]:
    lines = [
        "| rig | triangles rigid -> smooth | blended vertices | rest of compile, rigid | rest of compile, smooth rig | "
        "smooth steps (rows / bands / fields / refine / weights) | smooth steps / rest (target <= 0.5) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for size, row in t.items():
        steps = " / ".join(f"{row[k]:.2f}" for k in STEPS)
        lines.append(
            f"| centipede_{size} | {row['rigid_triangles']:,} -> {row['smooth_triangles']:,} | {row['blended']:,} | "
            f"{row['rigid_rest']:.2f} s | {row['smooth_rest']:.2f} s | {row['smooth_steps']:.2f} s ({steps}) | "
            f"{row['smooth_steps'] / row['smooth_rest']:.2f}, median of the runs' ratios {row['ratio']:.2f} "
            f"(vs the rigid rig's: {row['smooth_steps'] / row['rigid_rest']:.2f}) |"
        )
    a, b = t["100k"], t["1m"]
    lines += [
        "",
        f"Growth 100k -> 1m: smooth steps {b['smooth_steps'] / a['smooth_steps']:.1f}x; rest of compile "
        f"{b['smooth_rest'] / a['smooth_rest']:.1f}x (smooth rig), {b['rigid_rest'] / a['rigid_rest']:.1f}x (rigid rig). "
        f"Medians of {a['reps']} runs each, rigid and smooth alternating; wall time on the shared 2-core machine.",
    ]
    return lines


def report(result: dict) -> str:
    lines = [
        "Each example as shipped (rigid) and with `skinning: smooth` on the rig. S/I: triangles stretched past 2x or",
        "inverted; pairs: intersecting triangle pairs; bad area: share of the posed area in either",
        "(rigc.geometry.quality.defect_summary).",
        "",
        *_quality_table(result["quality"]),
        "",
        "Cost on the bench centipedes: the rest of the compile is all of compile_rig but the smooth steps (parts, union,",
        "binding, the union's warnings); the smooth rig's union carries the rows added to smooth capsules. The smooth",
        "steps: planning and building those rows (before the union), then band widths, distance fields, refinement and",
        "weights (after it).",
        "",
        *_timing_table(result["timings"]),
    ]
    return "\n".join(lines)


def sheet(path: Path, size: int = 384) -> str:
    """Rigid (left) and smooth (right) of the pose with the most rigid bad area, same camera per
    row; defect triangles red; rows: front, side, then both views closer on the worst joint."""
    from rigc.render.camera import Camera, frame_camera
    from rigc.render.images import contact_sheet, write_png
    from rigc.render.raster import render_mesh

    worst = None
    for name in EXAMPLES:
        rigid, smooth = compiled_pair(name)
        for pose in rigid.rig.poses:
            q = pose_quality(rigid, pose)
            if worst is None or q["bad_area_share"] > worst[0]:
                worst = (q["bad_area_share"], rigid, smooth, pose)
    assert worst is not None
    _, rigid, smooth, pose = worst
    rig = rigid.rig
    red = len(rig.parts)
    palette = np.array([p.color for p in rig.parts] + [(0.9, 0.05, 0.05)])
    meshes = []
    for label, c in (("rigid", rigid), ("smooth", smooth)):
        q = pose_quality(c, pose)
        meshes.append((label, c, c.posed_points(pose), q))
    bad_area = np.bincount(rigid.face_part[meshes[0][3]["bad_mask"]], minlength=len(rig.parts))
    joint = rig.parts[int(np.argmax(bad_area))].bone
    t = pose_skinning(rigid.skeleton, pose)
    head = t[joint, :3, :3] @ rigid.skeleton.heads[joint] + t[joint, :3, 3]
    cams = []
    for view in ("front", "side"):
        cams.append((frame_camera([m[2] for m in meshes], view, rig.up_axis), view))
    for cam, view in list(cams):
        cxy = cam.rotation[:2] @ head
        cams.append(
            (
                Camera(view, cam.rotation, (float(cxy[0]), float(cxy[1])), 0.35 * cam.extent),
                f"{view}, {rig.joints[joint].name}",
            )
        )
    images, labels = [], []
    for cam, tag in cams:
        for label, c, pts, q in meshes:
            colour = np.where(q["bad_mask"], red, c.face_part)
            images.append(render_mesh(pts, c.faces, cam, size, palette, face_color=colour))
            labels.append(
                f"{label} {tag}: {q['stretched_or_inverted']} S/I, {q['intersecting_pairs']} x, {100 * q['bad_area_share']:.2f}%"
            )
    rows = [contact_sheet(images[k : k + 2], labels[k : k + 2]) for k in range(0, len(images), 2)]
    write_png(path, np.concatenate(rows, axis=0))
    return f"{rig.name} {pose.name}"


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sheet", type=Path, help="write the contact sheet of the worst pose here")
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args()
    if args.sheet:
        print("sheet:", sheet(args.sheet))
    else:
        print(report(measure(args.reps)))
