"""`rigc check`: not implemented yet (issue 4)."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC")


def run(args: argparse.Namespace) -> int:
    raise NotImplementedError("rigc check is not implemented yet")
