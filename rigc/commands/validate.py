"""`rigc validate SPEC...`: every error of every spec, exit 0 if all are valid, else 2."""

from __future__ import annotations

import argparse
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("specs", nargs="+", metavar="SPEC", help="spec files to check")
    parser.add_argument(
        "--root", metavar="DIR", help="asset root for mesh files (default: each spec's folder)"
    )


def run(args: argparse.Namespace) -> int:
    from rigc.cli import EXIT_INVALID, EXIT_OK, report
    from rigc.diagnostics import SpecError
    from rigc.frontend import load_rig

    status = EXIT_OK
    for spec in args.specs:
        try:
            rig = load_rig(spec, root=args.root)
        except SpecError as exc:
            report(exc.diagnostics, args.format)
            status = EXIT_INVALID
            continue
        if not args.quiet:
            print(
                f"{spec}: ok ({len(rig.joints)} joints, {len(rig.parts)} parts, {len(rig.poses)} poses)",
                file=sys.stderr,
            )
    return status
