"""`rigc validate SPEC...`: every error of every spec, exit 0 if all are valid, else 2.

Mesh parts' files are read and checked exactly as `rigc compile` reads them, so a spec that
validates compiles; warnings (such as an inside-out mesh) are printed but do not fail.
"""

from __future__ import annotations

import argparse
import sys

from rigc.commands import options
from rigc.diagnostics import EXIT_INVALID, EXIT_OK, SpecError, format_note, print_diagnostics
from rigc.frontend import load_rig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.add_argument("specs", nargs="+", metavar="SPEC", help="spec files to check")
    options.add_root(parser)


def run(args: argparse.Namespace) -> int:
    status = EXIT_OK
    for spec in args.specs:
        try:
            rig = load_rig(spec, root=args.root)
        except SpecError as exc:
            print_diagnostics(exc.diagnostics, args.format)
            status = EXIT_INVALID
            continue
        print_diagnostics(rig.warnings, args.format)
        if not args.quiet:
            summary = f"{spec}: ok ({len(rig.joints)} joints, {len(rig.parts)} parts, {len(rig.poses)} poses)"
            print(format_note(summary, args.format, str(spec)), file=sys.stderr)
    return status
