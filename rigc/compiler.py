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
    from rigc.binding import bind_vertices, bone_rank, part_contacts
    from rigc.parts import build_part_solids
    from rigc.union import union_with_provenance

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    skel = compute_skeleton(rig)
    warnings: list[Diagnostic] = []
    solids = build_part_solids(rig, skel, warnings)
    t1 = time.perf_counter()
    union = union_with_provenance(solids)
    t2 = time.perf_counter()
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    spec_index = np.array([j.spec_index for j in rig.joints], dtype=np.int64)
    rank = bone_rank(skel.depth, spec_index)
    n_vertices = len(union.points)
    joint_of_vertex = bind_vertices(union.faces, part_bone[union.face_part], rank, n_vertices)
    present, touching = part_contacts(union.faces, union.face_part, len(rig.parts), n_vertices)
    t3 = time.perf_counter()
    timings.update(parts=t1 - t0, union=t2 - t1, binding=t3 - t2)
    if len(union.faces) == 0:
        raise SpecError([Diagnostic(rig.display_path, 1, 1, "error", "empty-mesh", "the union of all parts is empty")])
    shown = rig.display_path or str(rig.spec_path)
    for k, part in enumerate(rig.parts):
        if not present[k]:
            warnings.append(Diagnostic(shown, part.line, part.column, "warning", "part-hidden", f"part '{part.name}' lies wholly inside other parts and adds nothing to the mesh"))
        elif len(rig.parts) > 1 and not touching[k]:
            warnings.append(Diagnostic(shown, part.line, part.column, "warning", "part-floating", f"part '{part.name}' touches no other part; it stays a separate shell of the mesh"))
    return CompiledRig(rig, skel, union.points, union.faces, union.face_part, joint_of_vertex, tuple(warnings), timings)


def output_paths(rig: Rig, outputs: list[str] | None) -> list[Path]:
    """The output files, checked for a known extension (a usage error otherwise)."""
    paths = [Path(o) for o in outputs] if outputs else [Path(f"{rig.name}.usda")]
    for path in paths:
        if path.suffix.lower() not in EXTENSIONS:
            raise UsageError(f"rigc compile: output '{path}' has an unknown extension; use one of {' '.join(EXTENSIONS)}")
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


def compile_command(args: argparse.Namespace) -> int:
    from rigc.cli import report
    from rigc.frontend import load_rig

    start = time.perf_counter()
    outputs = args.output
    try:
        rig = load_rig(args.spec, root=args.root)
        paths = output_paths(rig, outputs)
        if args.pose is not None and args.pose != "rest" and args.pose not in {p.name for p in rig.poses}:
            names = ", ".join(["rest", *(p.name for p in rig.poses)])
            raise UsageError(f"rigc compile: no pose '{args.pose}' in {args.spec}; poses: {names}")
        compiled = compile_rig(rig)
    except (SpecError, UsageError):
        _remove_stale(outputs)
        raise
    report(list(compiled.warnings), args.format)
    write_outputs(compiled, paths, pose=args.pose)
    if not args.quiet:
        elapsed = time.perf_counter() - start
        names = ", ".join(str(p) for p in paths)
        print(f"rigc: {rig.name}: {len(rig.joints)} joints, {len(rig.parts)} parts, {len(compiled.faces)} triangles -> {names} ({elapsed:.2f} s)", file=sys.stderr)
    return 0


def _remove_stale(outputs: list[str] | None) -> None:
    """A failed compile leaves no stale output behind (like a C compiler)."""
    for out in outputs or []:
        path = Path(out)
        if path.suffix.lower() in EXTENSIONS and path.is_file():
            path.unlink()
