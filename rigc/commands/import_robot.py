"""`rigc import urdf ROBOT.urdf|ROBOT.urdf.xacro [-o SPEC.yaml] [--geometry visual|collision]
[--package NAME=DIR]... [--xacro-arg NAME=VALUE]...`:
write the spec of a robot description. The work is rigc.importers.urdf's; this only wires it."""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from rigc.atomic import writable_path, write_atomic
from rigc.commands import options
from rigc.diagnostics import EXIT_OK, UsageError, format_note, print_diagnostics
from rigc.importers.urdf import description_stem, identifier, import_urdf


def _package(value: str) -> tuple[str, str]:
    name, sep, folder = value.partition("=")
    if not sep or not name or not folder:
        raise argparse.ArgumentTypeError(f"'{value}' is not NAME=DIR (e.g. --package my_robot=./my_robot)")
    return name, folder


def _xacro_arg(value: str) -> tuple[str, str]:
    """NAME=VALUE, or xacro's own NAME:=VALUE."""
    name, sep, text = value.partition("=")
    name = name.removesuffix(":")
    if not sep or not _ARG_NAME.fullmatch(name):
        raise argparse.ArgumentTypeError(f"'{value}' is not NAME=VALUE (e.g. --xacro-arg hand=true)")
    return name, text


_ARG_NAME = re.compile(r"[A-Za-z_][\w.-]*")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.add_argument("kind", choices=["urdf"], help="the description's format")
    parser.add_argument("source", metavar="ROBOT.urdf", help="the robot description")
    parser.add_argument(
        "-o", "--output", metavar="SPEC.yaml", help="the spec to write (default: <robot>.yaml here)"
    )
    parser.add_argument(
        "--geometry",
        choices=["visual", "collision"],
        default="visual",
        help="which geometry of each link becomes its parts (default: visual)",
    )
    parser.add_argument(
        "--package",
        type=_package,
        action="append",
        default=[],
        metavar="NAME=DIR",
        help="where package://NAME/ mesh paths (and a .xacro's $(find NAME)) point (repeatable)",
    )
    parser.add_argument(
        "--xacro-arg",
        type=_xacro_arg,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a .xacro file's $(arg NAME), as xacro's NAME:=VALUE (either form; repeatable)",
    )


def run(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    source = Path(args.source)
    if not source.is_file():
        raise UsageError(f"{source}: no such file")
    target = Path(args.output) if args.output else Path(identifier(description_stem(source)) + ".yaml")
    if target.suffix.lower() not in (".yaml", ".yml"):
        raise UsageError(f"{target}: the spec must be a .yaml file")
    writable_path(target, "rigc import: output")  # before the work, as compile does
    notes: list = []
    text = import_urdf(
        source,
        target.absolute(),
        args.geometry,
        dict(args.package),
        shown=str(target),
        notes=notes,
        xacro_args=dict(args.xacro_arg),
    )
    write_atomic(target, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    print_diagnostics(notes, args.format)
    if not args.quiet:
        summary = f"rigc: {source} -> {target} ({time.perf_counter() - start:.2f} s)"
        print(format_note(summary, args.format, str(target)), file=sys.stderr)
    return EXIT_OK
