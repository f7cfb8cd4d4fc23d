"""`rigc check SPEC... --golden DIR [--view V ...] [--update] [--report DIR]`: golden-image test.

Renders every pose (rest included) in each view (front by default) at --size (default 256) and
compares it with DIR/<pose>-<view>.png using OpenImageIO's ImageBufAlgo.compare. Defaults follow
Blender's render tests: a pixel fails if a channel differs by more than 0.016 (0..1 scale) and
an image fails if more than 1% of its pixels fail (Pixar's USD imaging tests: a FAIL threshold
with FAIL_PERCENT 1). Exit 0 if every image matches, 1 on any mismatch or missing golden, 2 for
an invalid spec or bad usage. On a mismatch the report folder (--report; default
./check-report/<name>/) gets, per failed image, the actual render, a copy of the golden and the
difference |actual - golden| x 10, with an index.html showing them side by side.
`--update` writes the goldens that are missing or fail (creating DIR) and leaves matching ones.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from rigc.batch import JobResult

EXIT_OK, EXIT_MISMATCH, EXIT_INVALID = 0, 1, 2

VIEWS = ("front", "side", "top", "three-quarter")

EPILOG = """tolerance (defaults as in Blender's render tests; Pixar's USD imaging tests use the same
FAIL / FAIL_PERCENT rule): a pixel fails when any channel differs by more than --fail-threshold
(0.016 on a 0..1 scale, about 4 of 255); an image fails when more than --fail-percent (1%) of its
pixels fail. Pixels over --warn-threshold are counted as "differ" but never fail.
Goldens are DIR/<pose>-<view>.png; create or refresh them with: rigc check SPEC --golden DIR --update"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = EPILOG
    parser.add_argument(
        "specs",
        nargs="+",
        metavar="SPEC",
        help="specs to check; with several, goldens are DIR/<spec file stem>/",
    )
    parser.add_argument(
        "--golden", required=True, metavar="DIR", help="folder of golden images <pose>-<view>.png"
    )
    parser.add_argument(
        "--view",
        action="extend",
        nargs="+",
        choices=VIEWS,
        metavar="V",
        help=f"views to check (repeatable; default front): {', '.join(VIEWS)}",
    )
    parser.add_argument(
        "--update",
        action="store_true",
        help="write the goldens that are missing or fail (creates DIR); exit 0",
    )
    parser.add_argument(
        "--report", metavar="DIR", help="where a mismatch report goes (default ./check-report/<name>/)"
    )
    parser.add_argument(
        "--size",
        type=int,
        default=256,
        metavar="N",
        help="render size in pixels (default 256; must match the goldens)",
    )
    parser.add_argument(
        "--color-by", choices=("part", "bone"), default="part", help="colouring of the renders (default part)"
    )
    parser.add_argument(
        "--fail-threshold",
        type=float,
        default=0.016,
        metavar="F",
        help="per-channel difference (0..1) over which a pixel fails (default 0.016, Blender's)",
    )
    parser.add_argument(
        "--fail-percent",
        type=float,
        default=1.0,
        metavar="P",
        help="percent of failing pixels over which an image fails (default 1, Blender's / Pixar's FAIL_PERCENT)",
    )
    parser.add_argument(
        "--warn-threshold",
        type=float,
        default=0.002,
        metavar="W",
        help="per-channel difference counted as 'differ' (default 0.002: any 8-bit change); never fails",
    )
    parser.add_argument(
        "--root", metavar="DIR", help="asset root for mesh files (default: the spec's folder)"
    )
    parser.add_argument(
        "-j",
        "--jobs",
        type=int,
        metavar="N",
        help="parallel processes over specs (default: the number of cores)",
    )
    parser.add_argument(
        "--junit", metavar="FILE", help="write a JUnit XML report: one test case per spec, pose and view"
    )


@dataclass(frozen=True)
class CheckJob:
    spec: str
    golden: str  # this spec's golden folder
    views: tuple[str, ...]
    size: int
    color_by: str
    tolerance: tuple[float, float, float]  # fail threshold, fail percent, warn threshold
    update: bool
    report: str | None
    root: str | None
    fmt: str
    quiet: bool


def check_job(job: CheckJob) -> JobResult:
    """Check (or update) one spec's goldens; prints nothing, returns text and JUnit cases."""
    import json
    import time
    from pathlib import Path

    from rigc.compiler import compile_rig
    from rigc.diagnostics import SpecError, format_diagnostics
    from rigc.frontend import load_rig
    from rigc.golden import Tolerance, check_compiled, update_goldens, write_report

    start = time.perf_counter()
    out: list[str] = []
    err: list[str] = []
    golden_dir = Path(job.golden)
    try:
        rig = load_rig(job.spec, root=job.root)
        compiled = compile_rig(rig)
    except SpecError as exc:
        text = format_diagnostics(exc.diagnostics, job.fmt)
        case = {
            "spec": job.spec,
            "name": "compile",
            "ok": False,
            "message": text.splitlines()[0] if text else "invalid spec",
            "detail": text,
        }
        return JobResult(EXIT_INVALID, text + "\n", {"name": Path(job.spec).stem, "cases": [case]})
    if compiled.warnings:
        err.append(format_diagnostics(compiled.warnings, job.fmt))
    results = check_compiled(
        compiled, golden_dir, list(job.views), job.size, job.color_by, Tolerance(*job.tolerance)
    )

    def emit(line: str, result) -> None:
        out.append(
            json.dumps(result.as_json() | {"spec": job.spec, "message": line}, sort_keys=True)
            if job.fmt == "json"
            else line
        )

    cases = []
    if job.update:
        written = set(update_goldens(results, rig.name, job.color_by))
        for r in results:
            if job.quiet:
                continue
            if r.golden_path in written:
                emit(
                    f"wrote {r.golden_path} ({'new' if r.problem == 'missing' else 'was: ' + r.line(job.spec, job.golden)})",
                    r,
                )
            else:
                emit(f"kept  {r.golden_path} ({r.line()})", r)
        if not job.quiet:
            err.append(
                f"rigc check: {rig.name}: {len(written)} of {len(results)} goldens written to {golden_dir} ({time.perf_counter() - start:.2f} s)"
            )
        return JobResult(EXIT_OK, _text(err), {"name": rig.name, "cases": [], "stdout": _text(out)})

    failed = [r for r in results if not r.ok]
    for r in results:
        if not r.ok or not job.quiet:
            emit(r.line(job.spec, job.golden), r)
    poses = {"rest", *(p.name for p in rig.poses)}
    if golden_dir.is_dir() and not job.quiet:
        for path in sorted(golden_dir.glob("*.png")):
            view = next((v for v in VIEWS if path.stem.endswith(f"-{v}")), None)
            if view in job.views and path.stem[: -len(view) - 1] not in poses:
                err.append(f"note: {path} matches no pose of {job.spec}; delete it if the pose is gone")
    report_dir = Path(job.report) if job.report else Path("check-report") / rig.name
    if failed:
        index = write_report(
            report_dir, results, f"rigc check: {rig.name} against {golden_dir}", rig.name, job.color_by
        )
        err.append(f"rigc check: {rig.name}: {len(failed)} of {len(results)} images FAILED; report: {index}")
        if any(r.problem == "missing" for r in failed):
            err.append(
                f"rigc check: create missing goldens with: rigc check {job.spec} --golden {job.golden} --update"
            )
    elif not job.quiet:
        err.append(
            f"rigc check: {rig.name}: all {len(results)} images match {golden_dir} ({time.perf_counter() - start:.2f} s)"
        )
    for r in results:
        case = {
            "spec": job.spec,
            "name": r.name,
            "ok": r.ok,
            "message": r.line(job.spec, job.golden),
            "golden": str(r.golden_path),
        }
        if not r.ok:
            case["report"] = [
                str(report_dir / "index.html"),
                *(str(report_dir / f"{r.name}.{kind}.png") for kind in ("actual", "diff", "golden")),
            ]
        cases.append(case)
    return JobResult(
        EXIT_MISMATCH if failed else EXIT_OK,
        _text(err),
        {"name": rig.name, "cases": cases, "stdout": _text(out)},
    )


def _text(lines: list[str]) -> str:
    return "".join(line + "\n" for line in lines)


def run(args: argparse.Namespace) -> int:
    import sys
    from pathlib import Path

    from rigc.batch import default_jobs, run_jobs
    from rigc.diagnostics import UsageError

    if not 16 <= args.size <= 4096:
        raise UsageError(f"rigc check: --size must be between 16 and 4096, got {args.size}")
    if not 0.0 <= args.fail_threshold <= 1.0 or not 0.0 <= args.warn_threshold <= 1.0:
        raise UsageError("rigc check: --fail-threshold and --warn-threshold must be in 0..1")
    if not 0.0 <= args.fail_percent <= 100.0:
        raise UsageError("rigc check: --fail-percent must be in 0..100")
    golden_dir = Path(args.golden)
    if golden_dir.exists() and not golden_dir.is_dir():
        raise UsageError(f"rigc check: --golden '{golden_dir}' is not a folder")
    stems = [Path(s).stem for s in args.specs]
    if len(set(stems)) != len(stems):
        raise UsageError(
            "rigc check: two specs share a file name; their goldens would collide in DIR/<spec file stem>/"
        )
    several = len(args.specs) > 1
    views = tuple(dict.fromkeys(args.view or ["front"]))
    jobs = [
        CheckJob(
            spec=spec,
            golden=str(golden_dir / Path(spec).stem) if several else str(golden_dir),
            views=views,
            size=args.size,
            color_by=args.color_by,
            tolerance=(args.fail_threshold, args.fail_percent, args.warn_threshold),
            update=args.update,
            report=(str(Path(args.report) / Path(spec).stem) if several else args.report)
            if args.report
            else None,
            root=args.root,
            fmt=args.format,
            quiet=args.quiet,
        )
        for spec in args.specs
    ]
    workers = args.jobs if args.jobs is not None else default_jobs()
    results = run_jobs(check_job, jobs, [Path(s).name for s in args.specs], workers, args.quiet)
    for r in results:
        if r.data and r.data.get("stdout"):
            sys.stdout.write(r.data["stdout"])
        if r.stderr:
            sys.stderr.write(r.stderr)
    if args.junit:
        from rigc.junit import write_junit

        write_junit(
            Path(args.junit),
            [
                r.data or {"name": Path(spec).stem, "cases": []}
                for r, spec in zip(results, args.specs, strict=True)
            ],
            [r.code for r in results],
        )
    return max(r.code for r in results)
