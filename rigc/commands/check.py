"""`rigc check SPEC... --golden DIR [--view V ...] [--update] [--report DIR] [--junit FILE]`.

Renders every pose (rest included) in each view and compares it with DIR/<pose>-<view>.png
(rigc.render.golden). Exit 0 if every image matches, 1 on any mismatch or missing golden, 2 for
an invalid spec or bad usage. On a mismatch the report folder (--report; default
./check-report/<name>/) gets, per failed image, the actual render, a copy of the golden and an
amplified difference, with an index.html showing them side by side. `--update` writes the
goldens that are missing or fail (creating DIR) and leaves matching ones.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from rigc.ci.batch import JobResult, default_jobs, run_jobs
from rigc.ci.junit import Case, Suite, write_junit
from rigc.commands import options
from rigc.compiler import compile_rig
from rigc.diagnostics import EXIT_INVALID, EXIT_MISMATCH, EXIT_OK, SpecError, UsageError, format_diagnostics
from rigc.frontend import load_rig
from rigc.model import Rig
from rigc.render import golden
from rigc.render.camera import VIEWS
from rigc.render.golden import ImageResult, Tolerance
from rigc.render.scene import COLOR_BY


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = golden.TOLERANCE_HELP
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
        help=f"views to check (repeatable; default {' '.join(golden.DEFAULT_VIEWS)}): {', '.join(VIEWS)}",
    )
    parser.add_argument(
        "--update",
        action="store_true",
        help="write the goldens that are missing or fail (creates DIR); exit 0",
    )
    parser.add_argument(
        "--report", metavar="DIR", help="where a mismatch report goes (default ./check-report/<name>/)"
    )
    options.add_size(parser, golden.DEFAULT_CHECK_SIZE, "must match the goldens")
    options.add_color_by(parser, COLOR_BY)
    defaults = Tolerance()
    for flag, value, metavar, what in (
        (
            "--fail-threshold",
            defaults.fail_threshold,
            "F",
            "per-channel difference (0..1) over which a pixel fails",
        ),
        ("--fail-percent", defaults.fail_percent, "P", "percent of failing pixels over which an image fails"),
        (
            "--warn-threshold",
            defaults.warn_threshold,
            "W",
            "per-channel difference counted as 'differ'; never fails",
        ),
    ):
        parser.add_argument(
            flag, type=float, default=value, metavar=metavar, help=f"{what} (default {value:g})"
        )
    options.add_root(parser)
    options.add_jobs(parser)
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
    tolerance: Tolerance
    update: bool
    report: str | None
    root: str | None
    fmt: str  # diagnostics format
    quiet: bool


def run(args: argparse.Namespace) -> int:
    jobs = _jobs(args)
    workers = args.jobs if args.jobs is not None else default_jobs()
    results = run_jobs(check_job, jobs, [Path(s).name for s in args.specs], workers, args.quiet)
    for r in results:
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
    if args.junit:
        suites = [r.payload or Suite(Path(job.spec).stem, ()) for r, job in zip(results, jobs, strict=True)]
        write_junit(Path(args.junit), suites, [r.code for r in results])
    return max(r.code for r in results)


def _jobs(args: argparse.Namespace) -> list[CheckJob]:
    """One job per spec, after the usage checks."""
    options.check_size("check", args.size)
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
    tolerance = Tolerance(args.fail_threshold, args.fail_percent, args.warn_threshold)
    views = tuple(dict.fromkeys(args.view or golden.DEFAULT_VIEWS))
    return [
        CheckJob(
            spec=spec,
            golden=str(golden_dir / Path(spec).stem) if several else str(golden_dir),
            views=views,
            size=args.size,
            color_by=args.color_by,
            tolerance=tolerance,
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


def check_job(job: CheckJob) -> JobResult[Suite]:
    """Check (or update) one spec's goldens; prints nothing, returns its text and JUnit cases."""
    start = time.perf_counter()
    try:
        rig = load_rig(job.spec, root=job.root)
        compiled = compile_rig(rig)
    except SpecError as exc:
        text = format_diagnostics(exc.diagnostics, job.fmt)
        first = text.splitlines()[0] if text else "invalid spec"
        case = Case(job.spec, "compile", False, first, detail=text, invalid_spec=True)
        return JobResult(EXIT_INVALID, text + "\n", payload=Suite(Path(job.spec).stem, (case,)))
    err = [format_diagnostics(compiled.warnings, job.fmt)] if compiled.warnings else []
    golden_dir = Path(job.golden)
    results = golden.check_compiled(
        compiled, golden_dir, list(job.views), job.size, job.color_by, job.tolerance
    )
    if job.update:
        return _update(job, rig, results, err, start)
    out = [_emit(job, r, r.line(job.spec, job.golden)) for r in results if not r.ok or not job.quiet]
    if not job.quiet:
        err.extend(_stale_golden_notes(job, rig, golden_dir))
    failed = [r for r in results if not r.ok]
    report_dir = Path(job.report) if job.report else Path("check-report") / rig.name
    if failed:
        title = f"rigc check: {rig.name} against {golden_dir}"
        index = golden.write_report(report_dir, results, title, rig.name, job.color_by)
        err.append(f"rigc check: {rig.name}: {len(failed)} of {len(results)} images FAILED; report: {index}")
        if any(r.problem == "missing" for r in failed):
            err.append(
                f"rigc check: create missing goldens with: rigc check {job.spec} --golden {job.golden} --update"
            )
    elif not job.quiet:
        err.append(
            f"rigc check: {rig.name}: all {len(results)} images match {golden_dir} ({time.perf_counter() - start:.2f} s)"
        )
    cases = tuple(_case(job, r, report_dir) for r in results)
    code = EXIT_MISMATCH if failed else EXIT_OK
    return JobResult(code, _text(err), _text(out), Suite(rig.name, cases))


def _update(
    job: CheckJob, rig: Rig, results: list[ImageResult], err: list[str], start: float
) -> JobResult[Suite]:
    written = set(golden.update_goldens(results, rig.name, job.color_by))
    out = []
    for r in results if not job.quiet else []:
        if r.golden_path in written:
            was = "new" if r.problem == "missing" else "was: " + r.line(job.spec, job.golden)
            out.append(_emit(job, r, f"wrote {r.golden_path} ({was})"))
        else:
            out.append(_emit(job, r, f"kept  {r.golden_path} ({r.line()})"))
    if not job.quiet:
        err.append(
            f"rigc check: {rig.name}: {len(written)} of {len(results)} goldens written to {job.golden} ({time.perf_counter() - start:.2f} s)"
        )
    return JobResult(EXIT_OK, _text(err), _text(out), Suite(rig.name, ()))


def _emit(job: CheckJob, result: ImageResult, line: str) -> str:
    """A result line on stdout: as written, or as a JSON object with --format json."""
    if job.fmt != "json":
        return line
    return json.dumps(result.as_json() | {"spec": job.spec, "message": line}, sort_keys=True)


def _stale_golden_notes(job: CheckJob, rig: Rig, golden_dir: Path) -> list[str]:
    """Goldens of a checked view that match no pose (a renamed or removed pose)."""
    if not golden_dir.is_dir():
        return []
    notes = []
    poses = set(rig.pose_names())
    for path in sorted(golden_dir.glob("*.png")):
        view = next((v for v in VIEWS if path.stem.endswith(f"-{v}")), None)
        if view in job.views and path.stem[: -len(view) - 1] not in poses:
            notes.append(f"note: {path} matches no pose of {job.spec}; delete it if the pose is gone")
    return notes


def _case(job: CheckJob, r: ImageResult, report_dir: Path) -> Case:
    report: tuple[str, ...] = ()
    if not r.ok:
        images = (str(report_dir / f"{r.name}.{kind}.png") for kind in ("actual", "diff", "golden"))
        report = (str(report_dir / "index.html"), *images)
    return Case(job.spec, r.name, r.ok, r.line(job.spec, job.golden), report=report)


def _text(lines: list[str]) -> str:
    return "".join(line + "\n" for line in lines)
