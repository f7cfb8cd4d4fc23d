"""`rigc compile SPEC... [-o OUT]... [--out-dir DIR] [--out-format usda,obj] [-j N] [--depfile F]`.

One spec with `-o` (the extension picks the format; default ./<name>.usda), or many specs in
batch mode: DIR/<spec file stem>.<format> for each, compiled in parallel processes. Bad input is
exit 2 with every diagnostic and no output left behind, stale ones included.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from rigc.atomic import writable_path, write_atomic
from rigc.backends import DEFAULT_FORMAT, EXTENSIONS, files_written, write_outputs
from rigc.ci.batch import JobResult
from rigc.ci.cluster import run_batch
from rigc.ci.depfile import Dependencies, depfile_text
from rigc.ci.sandbox import Bundle, spec_inputs
from rigc.commands import options
from rigc.compiler import CompiledRig
from rigc.diagnostics import EXIT_INVALID, EXIT_OK, UsageError, format_diagnostics, format_note
from rigc.frontend import spec_name
from rigc.model import Rig
from rigc.pipeline import build


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.add_argument(
        "specs", nargs="+", metavar="SPEC", help="spec files; several are compiled in parallel"
    )
    parser.add_argument(
        "-o",
        "--output",
        action="append",
        metavar="OUT",
        help=f"output file of a single spec; the extension picks the format: {' '.join(EXTENSIONS)} (repeatable; default ./<name>.{DEFAULT_FORMAT})",
    )
    parser.add_argument(
        "--out-dir", metavar="DIR", help="batch mode: write DIR/<spec file stem>.<format> for every spec"
    )
    parser.add_argument(
        "--out-format",
        metavar="LIST",
        help=f"batch mode: comma-separated output formats, e.g. usda,obj,glb (default {DEFAULT_FORMAT})",
    )
    parser.add_argument("--pose", metavar="NAME", help="pose written by OBJ output (default rest)")
    options.add_root(parser)
    options.add_jobs(parser)
    options.add_cluster(parser)
    parser.add_argument(
        "--depfile",
        metavar="FILE",
        help="write a Make/Ninja depfile: outputs depend on each spec and every mesh file it reads",
    )


@dataclass(frozen=True)
class CompileJob:
    """One spec's compile, as a batch runs it (picklable for worker processes)."""

    spec: str
    outputs: tuple[str, ...] | None  # None: the default ./<name>.usda
    pose: str | None
    root: str | None
    fmt: str  # diagnostics format
    quiet: bool


def run(args: argparse.Namespace) -> int:
    if args.depfile:
        writable_path(Path(args.depfile), "rigc compile: --depfile")
    jobs = [
        CompileJob(spec, outputs, args.pose, args.root, args.format, args.quiet)
        for spec, outputs in _outputs(args)
    ]
    _, results = run_batch(compile_job, jobs, args, "compile", _bundle)
    for r in results:
        sys.stderr.write(r.stderr)
    worst = max((r.code for r in results), default=EXIT_OK)
    if args.depfile:
        depfile = Path(args.depfile)
        if worst == EXIT_OK:
            text = depfile_text([r.payload for r in results if r.payload is not None])
            write_atomic(depfile, lambda tmp: Path(tmp).write_text(text))
        else:
            depfile.unlink(missing_ok=True)
    return worst


def _outputs(args: argparse.Namespace) -> list[tuple[str, tuple[str, ...] | None]]:
    """(spec, its output files or None for the default) per spec; usage errors first."""
    formats = [f.strip().lower().lstrip(".") for f in (args.out_format or "").split(",") if f.strip()]
    if len(args.specs) > 1 and args.output:
        raise UsageError(
            "rigc compile: -o names one output of one spec; with several specs use --out-dir DIR [--out-format usda,obj]"
        )
    bad = [f for f in formats if f".{f}" not in EXTENSIONS]
    if bad:
        raise UsageError(
            f"rigc compile: unknown output format '{bad[0]}'; use some of {','.join(e[1:] for e in EXTENSIONS)}"
        )
    if args.out_dir is not None and not Path(args.out_dir).is_dir():
        raise UsageError(f"rigc compile: --out-dir '{args.out_dir}' is not a folder; create it first")
    if args.output:
        return [(args.specs[0], tuple(args.output))]
    if args.out_dir is None and not formats:
        if len(args.specs) > 1:
            _refuse_shared_names(args.specs)
        return [(spec, None) for spec in args.specs]
    # Batch outputs are named after the spec file, which build systems know up front.
    out_dir = Path(args.out_dir or ".")
    named: dict[str, str] = {}
    for spec in args.specs:  # a/x.yaml and b/x.yaml would both write DIR/x.usda: the last one won
        first = named.setdefault(Path(spec).stem, spec)
        if first != spec:
            raise UsageError(
                f"rigc compile: specs '{first}' and '{spec}' would both write {out_dir / Path(spec).stem}.*; "
                "rename one, or compile them into different --out-dir folders"
            )
    return [
        (spec, tuple(str(out_dir / f"{Path(spec).stem}.{f}") for f in (formats or [DEFAULT_FORMAT])))
        for spec in args.specs
    ]


def _refuse_shared_names(specs: Sequence[str]) -> None:
    """Several specs to their default ./<name>.usda: two of one rig name would write the same
    file (the last one won), and a failing one would remove the other's good output."""
    named: dict[str, str] = {}
    for spec in specs:
        name = spec_name(spec)
        first = named.setdefault(name, spec) if name is not None else spec
        if first != spec and os.path.realpath(first) != os.path.realpath(spec):  # (one file twice is fine)
            raise UsageError(
                f"rigc compile: specs '{first}' and '{spec}' are both named '{name}' and would both write "
                f"{default_output(name)}; use --out-dir DIR (outputs named after the spec files) or rename one"
            )


def compile_job(job: CompileJob) -> JobResult[Dependencies]:
    """Compile one spec: validate, build, write. Bad input becomes exit 2 with diagnostics, and
    the outputs this compile would have written (the default ./<name>.usda too) are removed."""
    start = time.perf_counter()
    try:
        if job.outputs:
            output_paths(job.outputs)  # a bad -o is refused before any work
        built = build(job.spec, job.root, check=lambda rig: _check_pose(job, rig))
    except UsageError as exc:
        _remove_stale(_targets(job.outputs, spec_name(job.spec)))
        return JobResult(EXIT_INVALID, _usage(exc, job))
    if built.compiled is None:
        _remove_stale(_targets(job.outputs, built.name))
        return JobResult(EXIT_INVALID, format_diagnostics(built.diagnostics, job.fmt) + "\n")
    compiled, rig = built.compiled, built.compiled.rig
    try:
        paths = output_paths(_targets(job.outputs, rig.name))
        write_outputs(compiled, paths, pose=job.pose)
    except UsageError as exc:  # the default ./<name>.usda's folder, or the file system refused
        return JobResult(EXIT_INVALID, _usage(exc, job))
    lines = [format_diagnostics(compiled.warnings, job.fmt)] if compiled.warnings else []
    if not job.quiet:
        names = ", ".join(str(p) for p in paths)
        summary = f"rigc: {rig.name}: {len(rig.joints)} joints, {len(rig.parts)} parts, {len(compiled.faces)} triangles{smooth_summary(compiled)}{repair_summary(rig)} -> {names} ({time.perf_counter() - start:.2f} s)"
        lines.append(format_note(summary, job.fmt, str(job.spec)))
    deps = [str(Path(job.spec)), *map(str, sorted({p.file for p in rig.parts if p.file is not None}))]
    rule = Dependencies(tuple(str(t) for t in files_written(paths)), tuple(deps))
    return JobResult(EXIT_OK, "".join(line + "\n" for line in lines), payload=rule)


def _usage(exc: UsageError, job: CompileJob) -> str:
    return format_note(str(exc), job.fmt, str(job.spec), severity="error", code="usage") + "\n"


def _bundle(job: CompileJob) -> Bundle:
    """What a compile touches, for a worker without this filesystem: the spec and its mesh
    files in, the outputs (companions included) out, the asset root."""
    targets = [Path(t) for t in _targets(job.outputs, spec_name(job.spec))]
    outputs = files_written([t for t in targets if t.suffix.lower() in EXTENSIONS])
    return Bundle(tuple(spec_inputs(job.spec)), tuple(map(str, outputs)), (job.root,) if job.root else ())


def _check_pose(job: CompileJob, rig: Rig) -> None:
    if job.pose is not None and job.pose not in rig.pose_names():
        raise UsageError(
            f"rigc compile: no pose '{job.pose}' in {job.spec}; poses: {', '.join(rig.pose_names())}"
        )


def smooth_summary(compiled: CompiledRig) -> str:
    """', smooth: 20 joints (spine, chest, ...), 4416 of 5732 vertices blend' or '' when rigid."""
    smooth = [j.name for j, on in zip(compiled.rig.joints, compiled.rig.smooth_joints(), strict=True) if on]
    if not smooth:
        return ""
    shown = ", ".join(smooth[:4]) + (", ..." if len(smooth) > 4 else "")
    return f", smooth: {len(smooth)} joints ({shown}), {compiled.blended_vertices} of {len(compiled.points)} vertices blend"


def repair_summary(rig: Rig) -> str:
    """', repaired: hand (repair: holes filled 2 holes ...), base (...)' or '' when no part asked."""
    done = [f"{p.name} ({p.mesh.repaired})" for p in rig.parts if p.mesh is not None and p.mesh.repaired]
    return f", repaired: {', '.join(done)}" if done else ""


def default_output(name: str) -> str:
    """Where a compile without -o writes: ./<name>.<DEFAULT_FORMAT>."""
    return f"{name}.{DEFAULT_FORMAT}"


def _targets(outputs: tuple[str, ...] | None, name: str | None) -> list[str]:
    """The files a compile writes: -o's, else the default named after the rig (none if the
    name cannot be read)."""
    if outputs:
        return list(outputs)
    return [default_output(name)] if name is not None else []


def output_paths(outputs: Sequence[str]) -> list[Path]:
    """The output files, checked for a known extension and an existing folder (usage errors)."""
    paths = [Path(o) for o in outputs]
    for path in paths:
        if path.suffix.lower() not in EXTENSIONS:
            raise UsageError(
                f"rigc compile: output '{path}' has an unknown extension; use one of {' '.join(EXTENSIONS)}"
            )
        writable_path(path, "rigc compile: output")
    # two names of one file (a.usda, ./a.usda) or two outputs sharing a companion (a.obj and
    # a.OBJ both write a.mtl) would stage one file twice: the second rename found nothing
    seen: dict[str, Path] = {}
    for path in paths:
        for file in files_written([path]):
            key = os.path.abspath(file)
            if key in seen:
                if seen[key] == path or file == path:
                    raise UsageError(f"rigc compile: output '{file}' is given twice; name each output once")
                raise UsageError(
                    f"rigc compile: outputs '{seen[key]}' and '{path}' both write '{file}'; name each output once"
                )
            seen[key] = path
    return paths


def _remove_stale(outputs: Sequence[str]) -> None:
    """A failed compile leaves no stale output behind (like a C compiler), companions included."""
    paths = [Path(o) for o in outputs if Path(o).suffix.lower() in EXTENSIONS]
    for path in files_written(paths):
        if path.is_file():
            path.unlink()
