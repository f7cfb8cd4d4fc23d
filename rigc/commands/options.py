"""Options that several commands share, declared once."""

from __future__ import annotations

import argparse
import os
import sys

from rigc.diagnostics import UsageError

SIZE_RANGE = (16, 4096)  # render and check image sizes, pixels


def terminal_columns() -> int:
    """The terminal's width as shutil.get_terminal_size() finds it ($COLUMNS, then stdout's
    terminal, else 80), without importing shutil (with bz2 and lzma: ~3 ms of every start)."""
    try:
        columns = int(os.environ.get("COLUMNS", "0"))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns or 80


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter, sized by `terminal_columns`: argparse makes one for every
    add_argument, and its own asks shutil for the width."""

    def __init__(
        self, prog: str, indent_increment: int = 2, max_help_position: int = 24, width: int | None = None
    ):
        super().__init__(
            prog, indent_increment, max_help_position, terminal_columns() - 2 if width is None else width
        )


class RawDescriptionHelpFormatter(HelpFormatter, argparse.RawDescriptionHelpFormatter):
    """argparse.RawDescriptionHelpFormatter (descriptions and epilogs as written), sized the same way."""


def _diagnostics_format(value: str) -> str:
    if value in ("text", "json"):
        return value
    raise argparse.ArgumentTypeError(
        f"'{value}' is not a diagnostics format; use text or json (output formats of a batch compile go in --out-format, e.g. --out-format usda,obj)"
    )


def add_common(parser: argparse.ArgumentParser) -> None:
    """--format and --quiet, which every command takes."""
    parser.add_argument(
        "--format",
        type=_diagnostics_format,
        default="text",
        metavar="FMT",
        help="diagnostics on stderr: text, or json (one object per line)",
    )
    parser.add_argument("-q", "--quiet", action="store_true", help="no summary or progress lines")


def add_root(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--root", metavar="DIR", help="asset root for mesh files (default: the spec's folder)"
    )


def positive_int(text: str) -> int:
    """An argument that counts something: a whole number of at least 1 (`-j 0` ran nothing)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_jobs(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-j",
        "--jobs",
        type=positive_int,
        metavar="N",
        help="parallel processes over specs (default: the number of cores)",
    )


def add_color_by(parser: argparse.ArgumentParser, choices: tuple[str, ...]) -> None:
    """--color-by, with the renderer's colourings (passed in: this module must stay light)."""
    parser.add_argument(
        "--color-by",
        choices=choices,
        default="part",
        help="part: the parts' colours (default); bone: a distinct colour per joint, from each vertex's binding",
    )


def add_size(parser: argparse.ArgumentParser, default: int, note: str) -> None:
    lo, hi = SIZE_RANGE
    parser.add_argument(
        "--size",
        type=int,
        default=default,
        metavar="N",
        help=f"image width and height in pixels, {lo}..{hi} (default {default}; {note})",
    )


def check_size(command: str, size: int) -> None:
    lo, hi = SIZE_RANGE
    if not lo <= size <= hi:
        raise UsageError(f"rigc {command}: --size must be between {lo} and {hi}, got {size}")


def add_cluster(parser: argparse.ArgumentParser) -> None:
    """--scheduler and --shard, for the batch commands (compile, check)."""
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the jobs on a Dask distributed cluster, tcp://HOST:PORT (extra rigc[cluster]); same outputs as a local run",
    )
    parser.add_argument(
        "--shard",
        metavar="K/N",
        help="only the specs of shard K (1-based) of N, by a stable hash of each spec's path as given (CI matrices)",
    )
