"""The compile pipeline: rig model -> part solids -> union with provenance -> rigid binding.

`compile_rig` is pure (a Rig in, a CompiledRig out); `compile_command` wires it to the CLI:
outputs by extension, atomic writes, warnings and the one-line summary.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rigc.batch import JobResult
from rigc.diagnostics import Diagnostic, SpecError, UsageError
from rigc.model import Pose, Rig
from rigc.skeleton import Skeleton, apply_skinning, compute_skeleton, pose_skinning

USD_EXTENSIONS = (".usda", ".usdc", ".usd", ".usdz")
EXTENSIONS = (*USD_EXTENSIONS, ".obj", ".glb", ".gltf")


@dataclass(frozen=True)
class CompiledRig:
    """One welded, closed mesh with its part per triangle and joint per vertex."""

    rig: Rig
    skeleton: Skeleton
    points: np.ndarray  # (V, 3) float32, model space at rest
    faces: np.ndarray  # (F, 3) int32
    face_part: np.ndarray  # (F,) int32 index into rig.parts
    joint_of_vertex: np.ndarray  # (V,) int32 index into rig.joints
    warnings: tuple[Diagnostic, ...] = field(default=())
    timings: dict = field(default_factory=dict, compare=False)

    def posed_points(self, pose: Pose | str) -> np.ndarray:
        """Vertices (float64) in a pose by rigc's own T_i = SC_i * OC_i^-1."""
        if isinstance(pose, str):
            pose = self.rig.pose(pose)
        return apply_skinning(pose_skinning(self.rig, self.skeleton, pose), self.joint_of_vertex, self.points)


def compile_rig(rig: Rig) -> CompiledRig:
    """Build, union and bind a validated rig. Raises SpecError for bad OBJ parts."""
    from rigc.binding import bind_rigid, bone_rank
    from rigc.parts import build_part_instances
    from rigc.union import union_with_provenance

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    skel = compute_skeleton(rig)
    warnings: list[Diagnostic] = []
    parts = build_part_instances(rig, skel, warnings)
    t1 = time.perf_counter()
    union = union_with_provenance(parts)
    t2 = time.perf_counter()
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    spec_index = np.array([j.spec_index for j in rig.joints], dtype=np.int64)
    rank = bone_rank(skel.depth, spec_index)
    binding = bind_rigid(union.faces, union.face_part, part_bone, rank, len(union.points))
    joint_of_vertex, present, touching = binding.joint_of_vertex, binding.present, binding.touching
    t3 = time.perf_counter()
    timings.update(parts=t1 - t0, union=t2 - t1, binding=t3 - t2)
    if len(union.faces) == 0:
        raise SpecError(
            [Diagnostic(rig.display_path, 1, 1, "error", "empty-mesh", "the union of all parts is empty")]
        )
    shown = rig.display_path or str(rig.spec_path)
    for k, part in enumerate(rig.parts):
        if not present[k]:
            code, what = "part-hidden", "lies wholly inside other parts and adds nothing to the mesh"
        elif len(rig.parts) > 1 and not touching[k]:
            code, what = "part-floating", "touches no other part; it stays a separate shell of the mesh"
        else:
            continue
        warnings.append(
            Diagnostic(shown, part.line, part.column, "warning", code, f"part '{part.name}' {what}")
        )
    for k in union.sliver_parts:
        part = rig.parts[k]
        warnings.append(
            Diagnostic(
                shown,
                part.line,
                part.column,
                "warning",
                "part-near-flush",
                f"part '{part.name}' meets another part almost exactly flush (surfaces within ~1e-10 of the "
                "model size), which leaves near-zero-area triangles in the mesh; make the parts overlap "
                "clearly or meet exactly",
            )
        )
    return CompiledRig(
        rig, skel, union.points, union.faces, union.face_part, joint_of_vertex, tuple(warnings), timings
    )


def output_paths(rig: Rig, outputs: list[str] | None) -> list[Path]:
    """The output files, checked for a known extension (a usage error otherwise)."""
    paths = [Path(o) for o in outputs] if outputs else [Path(f"{rig.name}.usda")]
    for path in paths:
        if path.suffix.lower() not in EXTENSIONS:
            raise UsageError(
                f"rigc compile: output '{path}' has an unknown extension; use one of {' '.join(EXTENSIONS)}"
            )
        if not path.parent.exists():
            raise UsageError(f"rigc compile: output folder '{path.parent}' does not exist; create it first")
    return paths


def write_outputs(compiled: CompiledRig, paths: list[Path], pose: str | None = None) -> dict[str, float]:
    """Write every output atomically (all staged, then all renamed). Returns seconds per format."""
    from rigc.atomic import staged_outputs

    times: dict[str, float] = {}
    with staged_outputs(paths) as temps:
        for target, tmp in zip(paths, temps, strict=True):
            t = time.perf_counter()
            ext = target.suffix.lower()
            if ext in USD_EXTENSIONS:
                from rigc.usd_writer import write_usd

                write_usd(compiled, tmp)
            elif ext == ".obj":
                from rigc.obj_writer import write_obj

                write_obj(compiled, tmp, target.with_suffix(".mtl"), pose=pose)
            else:
                from rigc.gltf_writer import write_gltf

                write_gltf(compiled, tmp)
            times[ext] = times.get(ext, 0.0) + time.perf_counter() - t
    return times


@dataclass(frozen=True)
class CompileJob:
    spec: str
    outputs: tuple[str, ...] | None  # None: the default ./<name>.usda
    pose: str | None
    root: str | None
    fmt: str
    quiet: bool


def compile_job(job: CompileJob) -> JobResult:
    """Compile one spec: validate, build, write. Bad input becomes exit 2 with diagnostics."""
    from rigc.diagnostics import format_diagnostics
    from rigc.frontend import load_rig

    start = time.perf_counter()
    lines: list[str] = []
    try:
        rig = load_rig(job.spec, root=job.root)
        paths = output_paths(rig, list(job.outputs) if job.outputs else None)
        if job.pose is not None and job.pose != "rest" and job.pose not in {p.name for p in rig.poses}:
            names = ", ".join(["rest", *(p.name for p in rig.poses)])
            raise UsageError(f"rigc compile: no pose '{job.pose}' in {job.spec}; poses: {names}")
        compiled = compile_rig(rig)
    except SpecError as exc:
        _remove_stale(job.outputs)
        return JobResult(2, format_diagnostics(exc.diagnostics, job.fmt) + "\n")
    except UsageError as exc:
        _remove_stale(job.outputs)
        return JobResult(2, f"error: {exc}\n")
    if compiled.warnings:
        lines.append(format_diagnostics(compiled.warnings, job.fmt))
    write_outputs(compiled, paths, pose=job.pose)
    if not job.quiet:
        elapsed = time.perf_counter() - start
        names = ", ".join(str(p) for p in paths)
        lines.append(
            f"rigc: {rig.name}: {len(rig.joints)} joints, {len(rig.parts)} parts, {len(compiled.faces)} triangles -> {names} ({elapsed:.2f} s)"
        )
    targets = [*paths, *(p.with_suffix(".mtl") for p in paths if p.suffix.lower() == ".obj")]
    deps = [Path(job.spec), *sorted({p.file for p in rig.parts if p.file is not None})]
    text = "\n".join(lines) + ("\n" if lines else "")
    return JobResult(0, text, {"targets": [str(t) for t in targets], "deps": [str(d) for d in deps]})


def depfile_text(rules: list[dict]) -> str:
    """Make/Ninja depfile: `targets: deps` per spec, plus an empty rule per dependency so a
    deleted mesh file makes make rebuild instead of failing (like gcc -MP)."""

    def esc(path: str) -> str:
        shown = _display_path(path)
        return shown.replace("\\", "\\\\").replace(" ", "\\ ").replace("#", "\\#").replace("$", "$$")

    out = []
    deps_seen: list[str] = []
    for rule in rules:
        out.append(
            " ".join(esc(t) for t in rule["targets"]) + ": " + " ".join(esc(d) for d in rule["deps"]) + "\n"
        )
        deps_seen.extend(d for d in rule["deps"][1:] if d not in deps_seen)  # the spec itself needs none
    out.extend(f"{esc(d)}:\n" for d in deps_seen)
    return "".join(out)


def _display_path(path: str) -> str:
    """Relative to the working folder when inside it (as build files name them), else absolute."""
    p = Path(path).absolute()
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def compile_command(args: argparse.Namespace) -> int:
    from rigc.atomic import write_atomic
    from rigc.batch import default_jobs, run_jobs

    specs: list[str] = args.specs
    requested = (args.out_format.split(",") if args.out_format else []) + list(
        getattr(args, "output_formats", [])
    )
    formats = [f.strip().lower().lstrip(".") for f in requested if f.strip()] or None
    if len(specs) > 1 and args.output:
        raise UsageError(
            "rigc compile: -o names one output of one spec; with several specs use --out-dir DIR [--out-format usda,obj]"
        )
    if formats:
        bad = [f for f in formats if f".{f}" not in EXTENSIONS]
        if bad:
            raise UsageError(
                f"rigc compile: unknown output format '{bad[0]}'; use some of {','.join(e[1:] for e in EXTENSIONS)}"
            )
    if args.out_dir is not None and not Path(args.out_dir).is_dir():
        raise UsageError(f"rigc compile: --out-dir '{args.out_dir}' is not a folder; create it first")
    jobs = []
    for spec in specs:
        outputs: tuple[str, ...] | None = tuple(args.output) if args.output else None
        if outputs is None and (args.out_dir is not None or formats):
            # Batch outputs are named after the spec file, which build systems know up front.
            out_dir = Path(args.out_dir or ".")
            outputs = tuple(str(out_dir / f"{Path(spec).stem}.{f}") for f in (formats or ["usda"]))
        jobs.append(CompileJob(spec, outputs, args.pose, args.root, args.format, args.quiet))
    workers = args.jobs if args.jobs is not None else default_jobs()
    results = run_jobs(compile_job, jobs, [Path(s).name for s in specs], workers, args.quiet)
    for r in results:
        if r.stderr:
            sys.stderr.write(r.stderr)
    worst = max(r.code for r in results)
    if args.depfile:
        depfile = Path(args.depfile)
        if worst == 0:
            write_atomic(depfile, lambda tmp: Path(tmp).write_text(depfile_text([r.data for r in results])))
        else:
            depfile.unlink(missing_ok=True)
    return worst


def _remove_stale(outputs: tuple[str, ...] | list[str] | None) -> None:
    """A failed compile leaves no stale output behind (like a C compiler)."""
    for out in outputs or []:
        path = Path(out)
        if path.suffix.lower() in EXTENSIONS and path.is_file():
            path.unlink()
