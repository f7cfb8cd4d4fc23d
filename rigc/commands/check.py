"""`rigc check SPEC --golden DIR [--view V ...] [--update] [--report DIR]`: golden-image test.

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

VIEWS = ("front", "side", "top", "three-quarter")

EPILOG = """tolerance (defaults as in Blender's render tests; Pixar's USD imaging tests use the same
FAIL / FAIL_PERCENT rule): a pixel fails when any channel differs by more than --fail-threshold
(0.016 on a 0..1 scale, about 4 of 255); an image fails when more than --fail-percent (1%) of its
pixels fail. Pixels over --warn-threshold are counted as "differ" but never fail.
Goldens are DIR/<pose>-<view>.png; create or refresh them with: rigc check SPEC --golden DIR --update"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = EPILOG
    parser.add_argument("spec", metavar="SPEC")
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


def run(args: argparse.Namespace) -> int:
    import json
    import sys
    import time
    from pathlib import Path

    from rigc.cli import EXIT_MISMATCH, EXIT_OK, report
    from rigc.compiler import compile_rig
    from rigc.diagnostics import UsageError
    from rigc.frontend import load_rig
    from rigc.golden import Tolerance, check_compiled, update_goldens, write_report

    start = time.perf_counter()
    if not 16 <= args.size <= 4096:
        raise UsageError(f"rigc check: --size must be between 16 and 4096, got {args.size}")
    if not 0.0 <= args.fail_threshold <= 1.0 or not 0.0 <= args.warn_threshold <= 1.0:
        raise UsageError("rigc check: --fail-threshold and --warn-threshold must be in 0..1")
    if not 0.0 <= args.fail_percent <= 100.0:
        raise UsageError("rigc check: --fail-percent must be in 0..100")
    golden_dir = Path(args.golden)
    if golden_dir.exists() and not golden_dir.is_dir():
        raise UsageError(f"rigc check: --golden '{golden_dir}' is not a folder")
    views = list(dict.fromkeys(args.view or ["front"]))
    tol = Tolerance(args.fail_threshold, args.fail_percent, args.warn_threshold)

    rig = load_rig(args.spec, root=args.root)
    compiled = compile_rig(rig)
    report(list(compiled.warnings), args.format)
    results = check_compiled(compiled, golden_dir, views, args.size, args.color_by, tol)

    def emit(line: str, result) -> None:
        if args.format == "json":
            print(json.dumps(result.as_json() | {"message": line}, sort_keys=True))
        else:
            print(line)

    if args.update:
        written = set(update_goldens(results, rig.name, args.color_by))
        for r in results:
            if r.golden_path in written and not args.quiet:
                emit(
                    f"wrote {r.golden_path} ({'new' if r.problem == 'missing' else 'was: ' + r.line(args.spec, args.golden)})",
                    r,
                )
            elif not args.quiet:
                emit(f"kept  {r.golden_path} ({r.line()})", r)
        if not args.quiet:
            print(
                f"rigc check: {rig.name}: {len(written)} of {len(results)} goldens written to {golden_dir} ({time.perf_counter() - start:.2f} s)",
                file=sys.stderr,
            )
        return EXIT_OK

    failed = [r for r in results if not r.ok]
    for r in results:
        if not r.ok or not args.quiet:
            emit(r.line(args.spec, args.golden), r)
    poses = {"rest", *(p.name for p in rig.poses)}
    if golden_dir.is_dir() and not args.quiet:
        for path in sorted(golden_dir.glob("*.png")):
            stem = path.stem
            view = next((v for v in VIEWS if stem.endswith(f"-{v}")), None)
            if view in views and stem[: -len(view) - 1] not in poses:
                print(
                    f"note: {path} matches no pose of {args.spec}; delete it if the pose is gone",
                    file=sys.stderr,
                )
    if failed:
        report_dir = Path(args.report) if args.report else Path("check-report") / rig.name
        index = write_report(
            report_dir, results, f"rigc check: {rig.name} against {golden_dir}", rig.name, args.color_by
        )
        print(
            f"rigc check: {rig.name}: {len(failed)} of {len(results)} images FAILED; report: {index}",
            file=sys.stderr,
        )
        if any(r.problem == "missing" for r in failed):
            print(
                f"rigc check: create missing goldens with: rigc check {args.spec} --golden {args.golden} --update",
                file=sys.stderr,
            )
        return EXIT_MISMATCH
    if not args.quiet:
        print(
            f"rigc check: {rig.name}: all {len(results)} images match {golden_dir} ({time.perf_counter() - start:.2f} s)",
            file=sys.stderr,
        )
    return EXIT_OK
