"""Command-line entry point: parses arguments and dispatches to one command module.

Each command lives in `rigc.commands.<name>` with `add_arguments(parser)` and `run(args) -> int`.
Those modules import their heavy dependencies inside `run`, so `rigc --help` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from rigc import __version__
from rigc.diagnostics import SpecError, UsageError, format_diagnostics

COMMANDS = {
    "validate": "check specs for errors (exit 0 valid, 2 invalid)",
    "compile": "compile a spec into USD / OBJ / glTF",
    "render": "render poses to PNG, headless",
    "check": "render every pose and compare with golden images (exit 1 on mismatch)",
    "info": "print the joint tree, parts and poses of a spec",
}
EXIT_OK, EXIT_MISMATCH, EXIT_INVALID = 0, 1, 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rigc",
        description="rigc: a declarative rig compiler (YAML skeleton + parts -> UsdSkel, OBJ, glTF).",
        epilog="Exit codes: 0 success, 1 golden mismatch, 2 invalid spec, bad usage or unreadable input.",
    )
    parser.add_argument("--version", action="version", version=f"rigc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, help_text in COMMANDS.items():
        module = importlib.import_module(f"rigc.commands.{name}")
        cmd = sub.add_parser(name, help=help_text, description=help_text)
        cmd.add_argument(
            "--format",
            default="text",
            metavar="FMT",
            help="diagnostics on stderr: text or json (one object per line)"
            + (
                "; also output formats of a batch compile, e.g. --format usda,obj,json"
                if name == "compile"
                else ""
            ),
        )
        cmd.add_argument("-q", "--quiet", action="store_true", help="no summary or progress lines")
        module.add_arguments(cmd)
        cmd.set_defaults(module=module)
    return parser


def report(diagnostics: list, fmt: str) -> None:
    """Print diagnostics to stderr in the requested format."""
    if diagnostics:
        print(format_diagnostics(diagnostics, fmt), file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    tokens = [t.strip().lower() for t in args.format.split(",") if t.strip()]
    args.format = "json" if "json" in tokens else "text"
    args.output_formats = [t for t in tokens if t not in ("text", "json")]
    if args.output_formats and args.command != "compile":
        parser.error(f"--format: '{args.output_formats[0]}' is not a diagnostics format; use text or json")
    try:
        return int(args.module.run(args))
    except SpecError as exc:
        report(exc.diagnostics, args.format)
        return EXIT_INVALID
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `rigc info SPEC | head`: the reader left; not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
