"""`make bench`: rigc's compile pipeline on synthetic rigs of ~10k, ~100k and ~1M input triangles.

For every size, and for a rig of large mesh parts (bench/gen.py `mesh_rig`: ten 50k-triangle
PLY ellipsoids), in a fresh worker process (so its peak RSS is that size's own):
- rigc's total: `rigc compile SPEC -q -o OUT.usdc` through the CLI's own entry
  (`rigc.cli.main`, in this warm process), so it times exactly what the command does;
- the floor, on the same part solids: manifold3d's `Manifold.batch_boolean(parts, OpType.Add)`
  + `to_mesh()` alone (solids fully evaluated first, so the floor is the union only; for the
  mesh rig the floor also builds each solid from its arrays, `Manifold(Mesh(...))`, which any
  union of mesh files must do); total and floor alternate and the verdict is the median of
  their ratios, pair by pair (the machine is shared and noisy);
- rigc's stages, in separate runs: load+validate, part meshes, union, binding (rigc's own
  stage timings from `compile_rig`), USD (.usdc) write, OBJ write, glTF (.glb) write, render 512x512;
- the naive way: `trimesh.boolean.union([acc, part])` part by part, time-boxed.
Then start-up latency (bench/startup.py), the renderer's scaling in triangles and pixels
(bench/render_bench.py), the batch -j comparison (bench/batch.py), what `rigc check` catches
(bench/sensitivity.py), `rigc view`'s edit-to-view latency (bench/view_latency.py), its IK and
save-to-view numbers (bench/view_edit.py), real robots' import + compile (bench/robots.py),
batches on a local Dask cluster against local processes (bench/cluster.py), and everything
into bench/RESULTS.md (also printed).

    .venv/bin/python bench/run.py [--sizes 10k,100k,1m] [--reps 3] [--naive-timeout 120]
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import gen  # noqa: E402  (bench/ is not a package)

STAGES = ("load", "parts", "union", "binding", "usd", "obj", "glb", "render")
STAGE_LABELS = {
    "load": "load + validate",
    "parts": "part meshes (+ skeleton)",
    "union": "union (with provenance)",
    "binding": "binding (+ contacts)",
    "usd": "USD write (.usdc)",
    "obj": "OBJ write (+ .mtl)",
    "glb": "glTF write (.glb)",
    "render": "render 512x512",
}
BREAKDOWN = {
    "boolean": "batch_boolean (of chunk unions along the skeleton on a large rig) + to_mesh",
    "provenance": "runs -> parts (original id + run transform, `runs_to_parts`) + numpy arrays",
    "canonical": "canonical order (`canonical_order`)",
    "sliver_check": "float32 sliver check (`has_slivers`, in a second thread during the canonical sort)",
    "rebuild": "float32 rebuild, if the check fires",
}
TOTAL = "`rigc compile SPEC -q -o OUT.usdc` through `rigc.cli.main` (in-process, warm)"
TOTAL_STAGES = "load+validate + compile_rig + USD write, from the stage runs"
# Further sections, each a module of bench/ with measure() and report(result) -> markdown;
# `--no-<name>` skips one.
SECTIONS = (
    ("sensitivity", "What `rigc check` catches (bench/sensitivity.py)"),
    ("view_latency", "Edit to view in `rigc view` (bench/view_latency.py)"),
    ("view_edit", "Direct manipulation in `rigc view`: IK and save to view (bench/view_edit.py)"),
    ("skinning", "Smooth skinning: quality and cost (bench/skinning.py)"),
    ("robots", "Real robots: import urdf + compile (bench/robots.py)"),
    ("cluster", "Batches on a Dask cluster (bench/cluster.py)"),
    ("meshes", "Real meshes in: hygiene, repair, the largest (bench/meshes.py)"),
)
# rigc total / floor (median of pair ratios), by rig; the mesh rig (500k input triangles) is
# held to the 100k..1m bound
TARGET_RATIO = {"10k": 1.5, "100k": 1.2, "1m": 1.1, "mesh": 1.2}
TARGET_GROWTH = 12.0
TARGET_RSS_GB = 1.1  # at 1m
TARGET_SMOOTH = 0.5  # smooth steps / the rest of the compile, at 100k and 1m (bench/skinning.py)
MESH_RIG = "mesh"  # the worker name of the mesh-part rig


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def _loadavg() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "n/a"


# ---- worker: one size, one process ----------------------------------------------------------


def _render_fn():
    """A function compiled -> image for the rest pose at 512x512, and what it does."""
    from rigc.render.scene import RigScene

    def run(compiled):
        return RigScene.from_compiled(compiled).render("rest", view="front", size=512)

    return (
        run,
        "RigScene.from_compiled(c).render('rest', view='front', size=512): posing every pose + one image",
    )


def _rigc_once(spec: Path, out: Path, render) -> dict:
    from rigc.backends import write_outputs
    from rigc.compiler import compile_rig
    from rigc.frontend import load_rig
    from rigc.geometry import parts

    parts._SHAPES.clear()  # as in _command_once: the stages of a fresh process
    t = time.perf_counter()
    rig = load_rig(spec)
    t_load = time.perf_counter() - t
    t = time.perf_counter()
    compiled = compile_rig(rig)
    t_compile = time.perf_counter() - t
    t = time.perf_counter()
    write_outputs(compiled, [out / f"{rig.name}.usdc"])
    t_usd = time.perf_counter() - t
    t = time.perf_counter()
    write_outputs(compiled, [out / f"{rig.name}.obj"])
    t_obj = time.perf_counter() - t
    t = time.perf_counter()
    write_outputs(compiled, [out / f"{rig.name}.glb"])
    t_glb = time.perf_counter() - t
    t_render = None
    if render is not None:
        t = time.perf_counter()
        image = render(compiled)
        t_render = time.perf_counter() - t
        assert image.shape[:2] == (512, 512), image.shape
    timings = compiled.timings
    return {
        "load": t_load,
        "parts": timings["parts"],
        "union": timings["union"],
        "binding": timings["binding"],
        "compile": t_compile,
        "usd": t_usd,
        "obj": t_obj,
        "glb": t_glb,
        "render": t_render,
        "stages_total": t_load + t_compile + t_usd,
        "out_triangles": len(compiled.faces),
        "out_vertices": len(compiled.points),
        "warnings": len(compiled.warnings),
    }


def _command_once(spec: Path, out: Path) -> tuple[float, float]:
    """Seconds of `rigc compile SPEC -q -o OUT.usdc` through `rigc.cli.main`: the command's own
    functions in its own order (parse, load + validate, compile, write), in this warm process
    (interpreter start-up and imports are the start-up section's)."""
    from rigc.cli import main
    from rigc.geometry import parts

    parts._SHAPES.clear()  # a fresh `rigc compile` builds every shape: the warm process must too
    t, cpu = time.perf_counter(), time.process_time()
    code = main(["compile", str(spec), "-q", "-o", str(out / f"{spec.stem}.usdc")])
    elapsed, cpu = time.perf_counter() - t, time.process_time() - cpu
    if code != 0:
        raise RuntimeError(f"rigc compile {spec} exited {code}")
    return elapsed, cpu


def _solids(spec: Path) -> tuple[list, int]:
    """rigc's own part solids for `spec`, fully evaluated; and their total triangle count."""
    from rigc.frontend import load_rig
    from rigc.geometry.parts import build_part_solids
    from rigc.geometry.skeleton import compute_skeleton

    rig = load_rig(spec)
    solids = build_part_solids(rig, compute_skeleton(rig))
    return solids, sum(s.num_tri() for s in solids)  # num_tri forces manifold3d's lazy transforms


def _parts_once(spec: Path) -> float:
    """rigc's part stage (skeleton + part solids, as compile_rig times it) on one spec."""
    from rigc.frontend import load_rig
    from rigc.geometry import parts
    from rigc.geometry.parts import build_part_solids
    from rigc.geometry.skeleton import compute_skeleton

    rig = load_rig(spec)
    parts._SHAPES.clear()
    t = time.perf_counter()
    build_part_solids(rig, compute_skeleton(rig))
    return time.perf_counter() - t


def _union_breakdown(spec: Path) -> dict:
    """rigc's union stage step by step: the seconds `union_with_provenance` itself records."""
    import numpy as np

    from rigc.frontend import load_rig
    from rigc.geometry.parts import build_part_instances
    from rigc.geometry.skeleton import compute_skeleton
    from rigc.geometry.union import union_with_provenance

    rig = load_rig(spec)
    steps: dict[str, float] = {}
    skel = compute_skeleton(rig)
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    union_with_provenance(build_part_instances(rig, skel), steps, skeleton=(part_bone, skel.parents))
    return {**{key: steps.get(key, 0.0) for key in BREAKDOWN}, "rebuilt": steps.get("rebuild", 0.0) > 0}


def _floor_once(spec: Path) -> tuple[float, int, int, float]:
    """(wall seconds, input triangles, output triangles, CPU seconds) of the raw union."""
    from manifold3d import Manifold, OpType

    solids, n_in = _solids(spec)
    t, cpu = time.perf_counter(), time.process_time()
    mesh = Manifold.batch_boolean(solids, OpType.Add).to_mesh()
    elapsed, cpu = time.perf_counter() - t, time.process_time() - cpu
    return elapsed, n_in, len(mesh.tri_verts), cpu


def _mesh_floor_once(spec: Path) -> tuple[float, int, int, float]:
    """The mesh rig's floor: each solid built from its part's arrays (already read, as rigc's
    front end leaves them) and placed, then the same batch union."""
    import numpy as np
    from manifold3d import Manifold, Mesh, OpType

    from rigc.frontend import load_rig
    from rigc.geometry.parts import part_matrices
    from rigc.geometry.skeleton import compute_skeleton

    rig = load_rig(spec)
    placements = part_matrices(rig.parts, compute_skeleton(rig))
    arrays = [
        (
            np.ascontiguousarray(p.mesh.vertices, dtype=np.float32),
            np.ascontiguousarray(p.mesh.faces, dtype=np.uint32),
        )
        for p in rig.parts
    ]
    t, cpu = time.perf_counter(), time.process_time()
    solids = [
        Manifold(Mesh(vert_properties=v, tri_verts=f)).transform(np.ascontiguousarray(m[:3, :4]))
        for (v, f), m in zip(arrays, placements, strict=True)
    ]
    mesh = Manifold.batch_boolean(solids, OpType.Add).to_mesh()
    elapsed, cpu = time.perf_counter() - t, time.process_time() - cpu
    return elapsed, sum(len(f) for _, f in arrays), len(mesh.tri_verts), cpu


def _naive(spec: Path, timeout: float) -> dict:
    """Pairwise `trimesh.boolean.union([acc, part])`; stops once `timeout` seconds have passed."""
    import numpy as np
    import trimesh

    solids, _ = _solids(spec)
    meshes = []
    for s in solids:  # conversion to trimesh is not timed: it is the same for any pairwise loop
        m = s.to_mesh()
        meshes.append(
            trimesh.Trimesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts), process=False)
        )
    del solids
    t = time.perf_counter()
    acc = meshes[0]
    done = 1
    for part in meshes[1:]:
        acc = trimesh.boolean.union([acc, part])
        done += 1
        if time.perf_counter() - t > timeout:
            break
    elapsed = time.perf_counter() - t
    return {
        "seconds": elapsed,
        "done": done,
        "parts": len(meshes),
        "complete": done == len(meshes),
        "triangles": len(acc.faces),
    }


def worker(size: str, reps: int, floor_reps: int, naive_reps: int, naive_timeout: float, out: Path) -> dict:
    mesh_rig = size == MESH_RIG
    spec = out / ("tentacle_mesh.yaml" if mesh_rig else f"centipede_{size}.yaml")
    floor_once = _mesh_floor_once if mesh_rig else _floor_once
    out.mkdir(parents=True, exist_ok=True)
    render, render_note = _render_fn()
    result: dict = {"size": size, "load_before": _loadavg(), "render_note": render_note}
    # Warm-up on the small rig: imports (pxr, the schema validator, ...) and first-call caches
    # are then not counted in the first measured run.
    warm = out / "centipede_10k.yaml"
    _rigc_once(warm, out, render)
    _command_once(warm, out)
    result["rss_after_warmup_mb"] = _rss_mb()
    # The floor and rigc's command alternate, so both see the same background load (the
    # machine is shared); the stage breakdown runs after each pair.
    runs, floors, commands = [], [], []
    for k in range(max(reps, floor_reps)):
        if k < floor_reps:
            floors.append(floor_once(spec))
        if k < reps:
            commands.append(_command_once(spec, out))
            runs.append(_rigc_once(spec, out, render))
    result["rss_peak_mb"] = _rss_mb()  # rigc's runs and the floor's (a subset of rigc's work)
    result["runs"] = [
        {**run, "total": c[0], "total_cpu": c[1]} for run, c in zip(runs, commands, strict=True)
    ]
    result["floor"] = [f[0] for f in floors]
    result["in_triangles"] = floors[0][1]
    result["floor_out_triangles"] = floors[0][2]
    result["pair_ratios"] = [c[0] / f[0] for c, f in zip(commands, floors, strict=False)]
    # CPU seconds (every thread) of the same pairs: less sensitive to other work on the machine
    result["cpu_pair_ratios"] = [c[1] / f[3] for c, f in zip(commands, floors, strict=False)]
    distinct = out / f"centipede_{size}_distinct.yaml"
    result["parts_distinct"] = [] if mesh_rig else [_parts_once(distinct) for _ in range(reps)]
    result["union_breakdown"] = [_union_breakdown(spec) for _ in range(reps)]
    result["naive"] = [] if mesh_rig else [_naive(spec, naive_timeout) for _ in range(naive_reps)]
    result["load_after"] = _loadavg()
    result["rss_peak_all_mb"] = _rss_mb()
    return result


# ---- parent: sizes in subprocesses, startup, report -------------------------------------------


def _median(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def _fmt_s(v: float | None) -> str:
    if v is None:
        return "n/a"
    return f"{v * 1000:.0f} ms" if v < 1.0 else f"{v:.2f} s"


def _naive_summary(naive: list[dict]) -> tuple[str, float | None, bool]:
    """(text, seconds, complete): a median if every run finished, else a lower bound."""
    if not naive:
        return "not run", None, False
    if all(n["complete"] for n in naive):
        sec = statistics.median(n["seconds"] for n in naive)
        runs = f"{len(naive)} run{'s' if len(naive) > 1 else ''}"
        return f"{_fmt_s(sec)} ({runs}; {naive[0]['triangles']:,} triangles)", sec, True
    n = max(naive, key=lambda n: n["seconds"])
    return f"> {n['seconds']:.0f} s (stopped after {n['done']} of {n['parts']} parts)", n["seconds"], False


def machine() -> dict:
    from importlib.metadata import version

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = "unknown"
    try:
        kib = int(
            next(
                ln for ln in Path("/proc/meminfo").read_text().splitlines() if ln.startswith("MemTotal")
            ).split()[1]
        )
        mem = f"{kib / 1024 / 1024:.1f} GiB"
    except (OSError, StopIteration, ValueError):
        pass
    versions = {"python": platform.python_version()}
    for pkg in ("numpy", "manifold3d", "usd-core", "trimesh"):
        try:
            versions[pkg] = version(pkg)
        except Exception:
            versions[pkg] = "n/a"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory": mem,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "platform": platform.platform(),
        "versions": versions,
    }


def summarize(results: list[dict]) -> dict:
    rows = {}
    for r in results:
        runs = r["runs"]
        med = {s: _median([run[s] for run in runs]) for s in (*STAGES, "compile", "total", "stages_total")}
        med["parts_distinct"] = _median(r["parts_distinct"])
        floor = _median(r["floor"])
        med["floor"] = floor
        for key in BREAKDOWN:
            med[f"u_{key}"] = _median([b[key] for b in r["union_breakdown"]])
        rebuilt = sum(b["rebuilt"] for b in r["union_breakdown"])
        naive_text, naive_sec, naive_done = _naive_summary(r["naive"])
        rows[r["size"]] = {
            "med": med,
            "floor": floor,
            "ratio": med["total"] / floor if floor else None,
            "pair_ratios": r["pair_ratios"],
            "pair_ratio_median": _median(r["pair_ratios"]),
            "cpu_pair_ratio_median": _median(r.get("cpu_pair_ratios", [])),
            "floor_min": min(r["floor"]),
            "total_min": min(run["total"] for run in runs),
            "rebuilt": f"{rebuilt}/{len(r['union_breakdown'])}",
            "naive_text": naive_text,
            "naive_sec": naive_sec,
            "naive_complete": naive_done,
            "speedup": naive_sec / med["union"] if naive_sec else None,
            "reps": len(runs),
            "floor_reps": len(r["floor"]),
            **{
                k: r[k]
                for k in (
                    "in_triangles",
                    "floor_out_triangles",
                    "rss_peak_mb",
                    "rss_peak_all_mb",
                    "rss_after_warmup_mb",
                    "load_before",
                    "load_after",
                    "render_note",
                )
            },
            "out_triangles": runs[0]["out_triangles"],
            "out_vertices": runs[0]["out_vertices"],
            "warnings": runs[0]["warnings"],
        }
    return rows


def previous_sections(path: Path) -> dict[str, str]:
    """'## title' -> its text in an existing RESULTS.md, so a run that skips a section keeps the
    last measured one (marked as such) instead of dropping it."""
    if not path.is_file():
        return {}
    out: dict[str, str] = {}
    title = None
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            title = line[3:].strip()
            out[title] = ""
        elif title is not None:
            out[title] += line + "\n"
    return {t: body.strip("\n").removeprefix(CARRIED).strip("\n") for t, body in out.items()}


CARRIED = "_Not re-run in this run: the text below is from an earlier run._\n"


def carried(previous: dict[str, str], title: str) -> str:
    body = previous.get(title)
    return f"{CARRIED}\n{body}" if body else "not run"


def render_report(
    info: dict,
    facts: dict,
    rows: dict,
    startup: dict | None,
    render: dict | None,
    wall: float,
    previous: dict[str, str] | None = None,
) -> str:
    previous = previous or {}
    sizes = list(rows)
    v = info["versions"]
    lines = [
        "# rigc benchmark (`make bench`)",
        "",
        "Written by `bench/run.py`; do not edit by hand.",
        "",
        f"- machine: {info['cpu']}, {info['cores']} cores, {info['memory']} RAM ({info['platform']})",
        f"- date: {info['date']}; whole run {wall:.0f} s",
        f"- versions: python {v['python']}, numpy {v['numpy']}, manifold3d {v['manifold3d']}, usd-core {v['usd-core']}, trimesh {v['trimesh']}",
        "- load average (1/5/15 min) before / after each size: "
        + "; ".join(f"{s}: {rows[s]['load_before']} / {rows[s]['load_after']}" for s in sizes)
        + " (the machine is shared: other work running at the same time inflates wall times)",
        "- rigs: bench/gen.py centipedes (spine chain + two 2-bone legs per segment, one capsule per bone, every part overlapping its parent; one connected shell);"
        f" `{MESH_RIG}`: bench/gen.py `mesh_rig`, a tentacle of 10 bones with one mesh part each (a binary PLY UV ellipsoid of ~50k triangles overlapping its neighbours)",
        "",
        "## Inputs",
        "",
        "| size | joints = parts | segments (spine/legs) | input triangles | output triangles (vertices) | warnings |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for s in sizes:
        f, r = facts[s], rows[s]
        segments = f"{f['segments_spine']}/{f['segments_leg']}" if "segments_spine" in f else "mesh parts"
        lines.append(
            f"| {s} | {f['parts']} | {segments} | {r['in_triangles']:,} | {r['out_triangles']:,} ({r['out_vertices']:,}) | {r['warnings']} |"
        )
    grow = "100k" in rows and "1m" in rows
    lines += [
        "",
        "## rigc stages (median of runs, wall time)",
        "",
        "| stage | "
        + " | ".join(f"{s} ({rows[s]['reps']} runs)" for s in sizes)
        + (" | growth 100k -> 1m (target <= 12x) |" if grow else " |"),
        "|---|" + "---:|" * len(sizes) + ("---:|" if grow else ""),
    ]
    table = [(STAGE_LABELS[st], st) for st in STAGES]
    table += [
        (f"**total** = {TOTAL}", "total"),
        (f"sum of the stages: {TOTAL_STAGES}", "stages_total"),
        (
            f"**floor**: manifold3d batch_boolean + to_mesh alone (same solids; `{MESH_RIG}`: + building them from arrays)",
            "floor",
        ),
        ("part meshes, every capsule different (`*_distinct.yaml`; not in the total)", "parts_distinct"),
    ]
    table += [(f"union step: {label}", f"u_{key}") for key, label in BREAKDOWN.items()]
    for label, key in table:
        line = f"| {label} | " + " | ".join(_fmt_s(rows[s]["med"][key]) for s in sizes) + " |"
        if grow:
            a, b = rows["100k"]["med"][key], rows["1m"]["med"][key]
            if a and b:
                g = b / a
                verdict = "" if key not in STAGES or g <= TARGET_GROWTH else " MISSED"
                line += f" {g:.1f}x{verdict} |"
            else:
                line += " n/a |"
        lines.append(line)
    lines.append(
        "| peak RSS (worker process: interpreter + imports + this size's runs) | "
        + " | ".join(f"{rows[s]['rss_peak_mb']:.0f} MB" for s in sizes)
        + (" | |" if grow else " |")
    )
    lines += [
        "",
        f"Render: {rows[sizes[0]]['render_note']}.",
        "Growth is from the 100k to the 1m rig (10x the triangles, 3x the parts); the target applies to rigc's stages (first 8 rows).",
        "Union steps: the step times that `union_with_provenance` itself records (its `steps` argument), in separate runs in the same"
        " worker (medians); the sliver check overlaps the canonical sort in a second thread; the float32 sliver rebuild"
        " (`Manifold(mesh).to_mesh()`) runs only when the check finds a near-zero-area triangle: rebuilt in "
        + ", ".join(f"{s} {rows[s]['rebuilt']}" for s in sizes)
        + " runs.",
        "",
        "## Against the floor and the naive way (same part solids)",
        "",
        "| size | floor: manifold3d batch_boolean + to_mesh | rigc total / floor, pair by pair: median (spread) | target | naive: trimesh.boolean.union part by part | rigc speedup: naive / rigc union stage |",
        "|---|---:|---:|---|---:|---:|",
    ]
    for s in sizes:
        r = rows[s]
        ratio = "n/a"
        if r["pair_ratios"]:
            pr = sorted(r["pair_ratios"])
            ratio = f"**{r['pair_ratio_median']:.2f}** ({pr[0]:.2f} .. {pr[-1]:.2f}; median/median {r['ratio']:.2f}, min/min {r['total_min'] / r['floor_min']:.2f}; CPU seconds, pair by pair: {r['cpu_pair_ratio_median']:.2f})"
        if r["speedup"] is None:
            speed = "n/a"
        else:
            speed = f"{r['speedup']:.0f}x" if r["naive_complete"] else f"> {r['speedup']:.0f}x"
        bound = TARGET_RATIO.get(s)
        target = "" if bound is None else f"<= {bound}: {_verdict(r['pair_ratio_median'] <= bound)}"
        lines.append(
            f"| {s} | {_fmt_s(r['floor'])} (min {_fmt_s(r['floor_min'])}, {r['floor_reps']} runs) | {ratio} | {target} | {r['naive_text']} | {speed} |"
        )
    lines += [
        "",
        f"- rigc total / floor: the total is {TOTAL}, the floor runs just before it; the verdict is the median of the ratios of these pairs, in brackets their range,"
        " median total over median floor, best total over best floor, and the median ratio of the pairs' CPU seconds (all threads; less sensitive to other work on a shared machine,"
        " but rigc's own steps are single-threaded while the union runs on both cores, so it understates the wall-time ratio)."
        " The total includes parsing, load+validate, the part stage and the .usdc write, which the floor does not.",
        "- floor: the part solids are built by rigc.geometry.parts and fully evaluated (`num_tri()`) before the clock starts, so it is the union alone"
        f" (`{MESH_RIG}`: the clock also covers `Manifold(Mesh(points, faces))` of each part from the arrays rigc's front end read);"
        " rigc's union stage additionally maps triangle runs to parts (original id + run transform), puts the mesh in canonical order, checks slivers and converts to numpy.",
        "- naive: parts converted to `trimesh.Trimesh` first (not timed); then `acc = trimesh.boolean.union([acc, part])` (manifold engine, default volume checks)."
        " Time-boxed: a run stopped early gives a lower bound.",
        "",
        "## Start-up (bench/startup.py)",
        "",
    ]
    if startup is not None:
        import startup as startup_mod

        lines.append(startup_mod.report(startup))
    else:
        lines.append(carried(previous, "Start-up (bench/startup.py)"))
    lines += ["", "## Renderer (bench/render_bench.py)", ""]
    if render is not None:
        import render_bench

        lines.append(render_bench.report(render))
    else:
        lines.append(carried(previous, "Renderer (bench/render_bench.py)"))
    return "\n".join(lines) + "\n"


def _verdict(ok: bool) -> str:
    return "met" if ok else "NOT MET"


def targets(
    rows: dict, startup: dict | None, render: dict | None = None, skinning: dict | None = None
) -> list[tuple[str, str, bool]]:
    """(target, measured value, met?) for every target the measured sections cover."""
    out = []
    for size, bound in TARGET_RATIO.items():
        r = rows.get(size)
        if r and r["pair_ratios"]:
            pr = sorted(r["pair_ratios"])
            out.append(
                (
                    f"{size}: rigc total <= {bound} x raw union (median of {len(pr)} alternating pairs)",
                    f"{r['pair_ratio_median']:.2f} x ({pr[0]:.2f} .. {pr[-1]:.2f})",
                    r["pair_ratio_median"] <= bound,
                )
            )
    big = rows.get("1m")
    if big and "100k" in rows:
        worst = None
        for stage in STAGES:
            a, b = rows["100k"]["med"][stage], big["med"][stage]
            if a and b and (worst is None or b / a > worst[1]):
                worst = (stage, b / a)
        if worst:
            out.append(
                (
                    f"every stage grows <= {TARGET_GROWTH:.0f}x from 100k to 1m",
                    f"worst {worst[0]}: {worst[1]:.1f}x",
                    worst[1] <= TARGET_GROWTH,
                )
            )
    if big:
        gb = big["rss_peak_mb"] / 1024
        out.append((f"1m: peak RSS <= {TARGET_RSS_GB} GB", f"{gb:.2f} GB", gb <= TARGET_RSS_GB))
    if startup is not None:
        import startup as startup_mod

        out += startup_mod.targets(startup)
    if render is not None:
        import render_bench

        seconds = render_bench.render_200k(render)
        out.append(("render 512x512 of 200k triangles < 0.5 s", f"{seconds:.3f} s", seconds < 0.5))
    if skinning is not None:
        for size, row in skinning["timings"].items():
            ratio = row["smooth_steps"] / row["smooth_rest"]
            out.append(
                (
                    f"{size}: smooth skinning's steps <= {TARGET_SMOOTH} x the rest of the compile",
                    f"{ratio:.2f} x ({row['smooth_steps']:.2f} s / {row['smooth_rest']:.2f} s)",
                    ratio <= TARGET_SMOOTH,
                )
            )
    return out


def targets_table(items: list[tuple[str, str, bool]]) -> str:
    lines = ["| target | value | verdict |", "|---|---:|---|"]
    lines += [f"| {target} | {value} | {_verdict(ok)} |" for target, value, ok in items]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--sizes",
        default=",".join([*gen.SIZES, MESH_RIG]),
        help="comma-separated, of " + ", ".join([*gen.SIZES, MESH_RIG]) + f" ({MESH_RIG}: the mesh-part rig)",
    )
    ap.add_argument("--reps", type=int, default=0, help="rigc and floor runs per size (default: 5)")
    ap.add_argument(
        "--naive-timeout", type=float, default=120.0, help="seconds before a naive run is stopped"
    )
    ap.add_argument("--out", default=str(ROOT / "build" / "bench"), help="folder for specs and outputs")
    ap.add_argument("--results", default=str(HERE / "RESULTS.md"))
    ap.add_argument("--no-startup", action="store_true")
    ap.add_argument("--no-batch", action="store_true", help="skip the -j 1 / -j 2 batch comparison")
    ap.add_argument("--no-render", action="store_true", help="skip the renderer scaling runs")
    for name, title in SECTIONS:
        ap.add_argument(f"--no-{name}", action="store_true", help=f"skip: {title}")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--json", help=argparse.SUPPRESS)
    ap.add_argument("--naive-reps", type=int, default=-1, help=argparse.SUPPRESS)
    args = ap.parse_args()
    out = Path(args.out)

    if args.worker:
        reps = args.reps or 5
        naive_reps = args.naive_reps if args.naive_reps >= 0 else (3 if args.worker == "10k" else 1)
        res = worker(args.worker, reps, reps, naive_reps, args.naive_timeout, out)
        Path(args.json).write_text(json.dumps(res))
        return

    start = time.perf_counter()
    sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    facts = {}
    for size in dict.fromkeys(["10k", *sizes]):  # 10k is every worker's warm-up
        if size == MESH_RIG:
            _, facts[size] = gen.write_mesh_rig(out)
        else:
            _, facts[size] = gen.write_size(size, out)
    results = []
    for size in sizes:
        print(f"bench: {size} ...", file=sys.stderr, flush=True)
        js = out / f"result_{size}.json"
        cmd = [
            sys.executable,
            str(Path(__file__).resolve()),
            "--worker",
            size,
            "--json",
            str(js),
            "--out",
            str(out),
            "--naive-timeout",
            str(args.naive_timeout),
        ]
        if args.reps:
            cmd += ["--reps", str(args.reps)]
        if args.naive_reps >= 0:
            cmd += ["--naive-reps", str(args.naive_reps)]
        subprocess.run(cmd, check=True, cwd=ROOT)
        results.append(json.loads(js.read_text()))
    startup_numbers = None
    if not args.no_startup:
        import startup

        print("bench: start-up ...", file=sys.stderr, flush=True)
        startup_numbers = startup.measure(gen.write_validation_spec(out))
    render_numbers = None
    if not args.no_render:
        import render_bench

        print("bench: renderer scaling ...", file=sys.stderr, flush=True)
        render_numbers = render_bench.measure()
    batch_table = None
    if not args.no_batch:
        import batch

        print("bench: batch compile -j 1 / -j 2 ...", file=sys.stderr, flush=True)
        batch_table = batch.main()
    rows = summarize(results)
    previous = previous_sections(Path(args.results))
    text = render_report(
        machine(), facts, rows, startup_numbers, render_numbers, time.perf_counter() - start, previous
    )
    batch_title = "Batch compile (bench/batch.py)"
    if batch_table is not None:
        text += (
            f"\n## {batch_title}\n\n20 generated 12-joint specs, usdc + obj, one `rigc compile` command each way, interleaved runs.\n\n"
            + batch_table
        )
    elif batch_title in previous:
        text += f"\n## {batch_title}\n\n{carried(previous, batch_title)}\n"
    measured = {}
    for name, title in SECTIONS:
        if not getattr(args, f"no_{name}"):
            print(f"bench: {name} ...", file=sys.stderr, flush=True)
            module = importlib.import_module(name)
            measured[name] = module.measure()
            text += f"\n## {title}\n\n" + module.report(measured[name]) + "\n"
        elif title in previous:
            text += f"\n## {title}\n\n{carried(previous, title)}\n"
    verdicts = targets(rows, startup_numbers, render_numbers, measured.get("skinning"))
    text += (
        "\n## Targets\n\nEvery target this run measured (issue 19's among them); a section not re-run has no verdict here.\n\n"
        + targets_table(verdicts)
        + "\n"
    )
    Path(args.results).write_text(text, encoding="utf-8")
    (out / "results.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "startup": startup_numbers,
                "render": render_numbers,
                "raw": results,
                "targets": verdicts,
            },
            indent=1,
            default=str,
        )
    )
    print(text)
    print("bench: targets:", file=sys.stderr)
    for target, value, ok in verdicts:
        print(f"  {_verdict(ok):>7}  {target}: {value}", file=sys.stderr)


if __name__ == "__main__":
    main()
