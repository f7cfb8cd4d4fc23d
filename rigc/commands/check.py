"""`rigc check SPEC... --golden DIR [--view V ...] [--update] [--report DIR] [--junit FILE]`.

Per pose (rest included): its fingerprint against DIR/<pose>.json, then its render in each view
against DIR/<pose>-<view>.png (rigc.golden). Exit 0 if every pose matches, 1 on any mismatch or
missing golden, 2 for an invalid spec or bad usage. A mismatch says what moved (the joint whose
own rotation or offset changed first); the report folder (--report; default
./check-report/<name>/) shows it above the golden, actual and difference images of every
failing pose. `--update` writes the goldens that are missing or fail (creating DIR) and leaves
matching ones alone.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from rigc.atomic import writable_path
from rigc.ci.batch import JobResult
from rigc.ci.cluster import run_batch
from rigc.ci.junit import Case, Suite, distinct_suites, write_junit
from rigc.ci.sandbox import Bundle, folder_files, spec_inputs
from rigc.commands import options
from rigc.diagnostics import EXIT_INVALID, EXIT_MISMATCH, EXIT_OK, UsageError, format_diagnostics, format_note
from rigc.golden import images, poses
from rigc.golden.fingerprint import DEFAULT_GEOMETRY_TOLERANCE
from rigc.golden.images import Tolerance
from rigc.golden.poses import PoseResult
from rigc.golden.report import image_files, write_report
from rigc.model import Rig
from rigc.pipeline import build
from rigc.render.camera import VIEWS
from rigc.render.scene import COLOR_BY

_DEFAULTS = Tolerance()
# flag, default, metavar, what it sets
_TOLERANCES = (
    (
        "--fail-threshold",
        _DEFAULTS.fail_threshold,
        "F",
        "per-channel difference (0..1) over which a pixel fails",
    ),
    ("--fail-percent", _DEFAULTS.fail_percent, "P", "percent of failing pixels over which an image fails"),
    (
        "--warn-threshold",
        _DEFAULTS.warn_threshold,
        "W",
        "per-channel difference counted as 'differ', never failing",
    ),
    (
        "--geometry-tolerance",
        DEFAULT_GEOMETRY_TOLERANCE,
        "T",
        "fingerprint tolerance, a fraction of the model size",
    ),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.formatter_class = options.RawDescriptionHelpFormatter
    parser.epilog = images.TOLERANCE_HELP
    parser.add_argument(
        "specs", nargs="+", metavar="SPEC", help="specs to check; with several, goldens are DIR/<spec stem>/"
    )
    parser.add_argument(
        "--golden", required=True, metavar="DIR", help="folder of goldens <pose>.json, <pose>-<view>.png"
    )
    views = " ".join(images.DEFAULT_VIEWS)
    parser.add_argument(
        "--view",
        action="extend",
        nargs="+",
        choices=VIEWS,
        metavar="V",
        help=f"views (default {views}): {', '.join(VIEWS)}",
    )
    parser.add_argument(
        "--update", action="store_true", help="write the goldens that are missing or fail; exit 0"
    )
    parser.add_argument(
        "--report", metavar="DIR", help="where a mismatch report goes (default ./check-report/<name>/)"
    )
    options.add_size(parser, images.DEFAULT_CHECK_SIZE, "must match the goldens")
    options.add_color_by(parser, COLOR_BY)
    for flag, value, metavar, what in _TOLERANCES:
        parser.add_argument(
            flag, type=float, default=value, metavar=metavar, help=f"{what} (default {value:g})"
        )
    options.add_root(parser)
    options.add_jobs(parser)
    options.add_cluster(parser)
    parser.add_argument(
        "--junit", metavar="FILE", help="write a JUnit XML report: one test case per spec and pose"
    )


@dataclass(frozen=True)
class CheckJob:
    spec: str
    golden: str  # this spec's golden folder
    views: tuple[str, ...]
    size: int
    color_by: str
    tolerance: Tolerance
    geometry_tolerance: float
    update: bool
    report: str | None
    root: str | None
    fmt: str  # diagnostics format
    quiet: bool


def run(args: argparse.Namespace) -> int:
    if args.junit:
        writable_path(Path(args.junit), "rigc check: --junit")
    jobs, results = run_batch(check_job, _jobs(args), args, "check", _bundle)
    for r in results:
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
    if args.junit:
        suites = [r.payload or Suite(Path(job.spec).stem, ()) for r, job in zip(results, jobs, strict=True)]
        suites = distinct_suites(suites, [job.spec for job in jobs])
        write_junit(Path(args.junit), suites, [r.code for r in results])
    return max((r.code for r in results), default=EXIT_OK)


def _bundle(job: CheckJob) -> Bundle:
    """What a check touches, for a worker without this filesystem: the spec, its mesh files
    and its golden folder in (the report and updated goldens come back as written files)."""
    inputs = (*spec_inputs(job.spec), *folder_files(job.golden))
    return Bundle(inputs, (), tuple(f for f in (job.golden, job.root) if f))


def _jobs(args: argparse.Namespace) -> list[CheckJob]:
    """One job per spec, after the usage checks."""
    options.check_size("check", args.size)
    if not 0.0 <= args.fail_threshold <= 1.0 or not 0.0 <= args.warn_threshold <= 1.0:
        raise UsageError("rigc check: --fail-threshold and --warn-threshold must be in 0..1")
    if not 0.0 <= args.fail_percent <= 100.0:
        raise UsageError("rigc check: --fail-percent must be in 0..100")
    if not 0.0 <= args.geometry_tolerance < 1.0:
        raise UsageError("rigc check: --geometry-tolerance must be in 0..1 (a fraction of the model size)")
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
    views = tuple(dict.fromkeys(args.view or images.DEFAULT_VIEWS))
    return [
        CheckJob(
            spec=spec,
            golden=str(_golden_folder(golden_dir, Path(spec).stem, several)),
            views=views,
            size=args.size,
            color_by=args.color_by,
            tolerance=tolerance,
            geometry_tolerance=args.geometry_tolerance,
            update=args.update,
            # several specs may share a rig name: their default reports go per spec file, too
            report=str(Path(args.report or "check-report") / Path(spec).stem) if several else args.report,
            root=args.root,
            fmt=args.format,
            quiet=args.quiet,
        )
        for spec in args.specs
    ]


def check_job(job: CheckJob) -> JobResult[Suite]:
    """Check (or update) one spec's goldens; prints nothing, returns its text and JUnit cases.
    A report or golden the file system will not take is exit 2 with its one line."""
    try:
        return _check_job(job)
    except UsageError as exc:
        case = Case(job.spec, "check", False, str(exc), detail=str(exc), invalid_spec=True)
        line = format_note(str(exc), job.fmt, job.spec, severity="error", code="usage")
        return JobResult(EXIT_INVALID, line + "\n", payload=Suite(Path(job.spec).stem, (case,)))


def _golden_folder(golden_dir: Path, stem: str, several: bool) -> Path:
    """A spec's golden folder: DIR/<stem>/ with several specs. With one: DIR when it holds a
    spec's goldens (every rig has the pose `rest`, so DIR/rest.json or DIR/rest-<view>.png), else
    DIR/<stem>/ when DIR is a folder of several specs' goldens (DIR/<stem>/ there, or another
    DIR/<name>/rest.json): CI checking only the specs that changed, a new one among them."""
    if several:
        return golden_dir / stem

    def holds_goldens(folder: Path) -> bool:
        return (folder / "rest.json").is_file() or any(folder.glob("rest-*.png"))

    if not golden_dir.is_dir() or holds_goldens(golden_dir):
        return golden_dir
    nested = golden_dir / stem
    if nested.is_dir() or any(holds_goldens(sub) for sub in golden_dir.iterdir() if sub.is_dir()):
        return nested
    return golden_dir


def _check_job(job: CheckJob) -> JobResult[Suite]:
    start = time.perf_counter()
    built = build(job.spec, job.root)
    if built.compiled is None:
        text = format_diagnostics(built.diagnostics, job.fmt)
        first = text.splitlines()[0] if text else "invalid spec"
        case = Case(job.spec, "compile", False, first, detail=text, invalid_spec=True)
        return JobResult(EXIT_INVALID, text + "\n", payload=Suite(Path(job.spec).stem, (case,)))
    compiled, rig = built.compiled, built.compiled.rig
    err = [format_diagnostics(compiled.warnings, job.fmt)] if compiled.warnings else []
    golden_dir = Path(job.golden)
    results = poses.check_compiled(
        compiled, golden_dir, job.views, job.size, job.color_by, job.tolerance, job.geometry_tolerance
    )
    if job.update:
        return _update(job, rig, results, err, start)
    out = [_emit(job, r) for r in results if not r.ok or not job.quiet]
    if not job.quiet:
        err.extend(_stale_golden_notes(job, rig, golden_dir))
    failed = [r for r in results if not r.ok]
    report_dir = Path(job.report) if job.report else Path("check-report") / rig.name
    if failed:
        title = f"rigc check: {rig.name} against {golden_dir}"
        index = write_report(report_dir, results, title, rig.name, job.color_by)
        failed_line = f"rigc check: {rig.name}: {len(failed)} of {len(results)} poses FAILED; report: {index}"
        # a failure (exit 1): "error" in JSON, for scripts that filter on it; the text line as it was
        severity = "error" if job.fmt == "json" else "info"
        err.append(format_note(failed_line, job.fmt, job.spec, severity=severity, code="golden-mismatch"))
        if any(i.problem == "missing" for r in failed for i in r.images):
            hint = f"rigc check: create missing goldens with: rigc check {job.spec} --golden {job.golden} --update"
            err.append(format_note(hint, job.fmt, job.spec, code="hint"))
    elif not job.quiet:
        matched = f"rigc check: {rig.name}: all {len(results)} poses match {golden_dir} ({time.perf_counter() - start:.2f} s)"
        err.append(format_note(matched, job.fmt, job.spec))
    cases = tuple(_case(job, r, report_dir) for r in results)
    code = EXIT_MISMATCH if failed else EXIT_OK
    return JobResult(code, _text(err), _text(out), Suite(rig.name, cases))


def _update(
    job: CheckJob, rig: Rig, results: list[PoseResult], err: list[str], start: float
) -> JobResult[Suite]:
    written = set(poses.update_goldens(results, rig.name, job.color_by))
    out = []
    for r in results if not job.quiet else []:
        files = [r.fingerprint_path, *(i.golden_path for i in r.images)]
        new = [f.name for f in files if f in written]
        if job.fmt == "json":
            was = None if r.ok or not new else r.summary()
            line = {"spec": job.spec, "pose": r.pose, "wrote": new, "kept": not new, "was": was}
            out.append(json.dumps(line, sort_keys=True))
        elif not new:
            out.append(f"kept  {r.pose}: {r.summary()}")
        elif r.ok or all(i.problem == "missing" for i in r.images):
            out.append(f"wrote {', '.join(new)}")
        else:
            out.append(f"wrote {', '.join(new)} (was: {r.summary()})")
    if not job.quiet:
        summary = f"rigc check: {rig.name}: {len(written)} golden files written to {job.golden} ({time.perf_counter() - start:.2f} s)"
        err.append(format_note(summary, job.fmt, job.spec))
    return JobResult(EXIT_OK, _text(err), _text(out), Suite(rig.name, ()))


def _emit(job: CheckJob, result: PoseResult) -> str:
    """A pose's lines on stdout: the summary, then (when it failed) every difference indented;
    or one JSON object with --format json."""
    if job.fmt == "json":
        return json.dumps(result.as_json() | {"spec": job.spec}, sort_keys=True)
    if result.ok:
        return f"ok    {result.pose}: {result.summary()}"
    return "\n".join(
        [f"FAIL  {result.pose}: {result.summary()}", *(f"        {d}" for d in result.details())]
    )


def _stale_golden_notes(job: CheckJob, rig: Rig, golden_dir: Path) -> list[str]:
    """Golden files that match no pose (a renamed or removed pose)."""
    if not golden_dir.is_dir():
        return []
    stale = poses.stale_goldens(golden_dir, rig.pose_names(), job.views)
    return [
        format_note(
            f"note: {path} matches no pose of {job.spec}; delete it if the pose is gone",
            job.fmt,
            job.spec,
            code="stale-golden",
        )
        for path in stale
    ]


def _case(job: CheckJob, r: PoseResult, report_dir: Path) -> Case:
    """The pose's JUnit case: its message is the one-line summary of what moved."""
    report: tuple[str, ...] = ()
    if not r.ok:
        # only what the report wrote: a pose without a golden has no golden or diff image
        files = (str(f) for image in r.images for f in image_files(report_dir, image).values() if f.is_file())
        report = (str(report_dir / "index.html"), *files)
    return Case(
        job.spec, r.pose, r.ok, r.summary(), detail="\n".join([r.summary(), *r.details()]), report=report
    )


def _text(lines: list[str]) -> str:
    return "".join(line + "\n" for line in lines)
