"""`rigc compile SPEC [-o OUT]... [--pose NAME] [--root DIR]`."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC")
    parser.add_argument("-o", "--output", action="append", metavar="OUT", help="output file; the extension picks the format: .usda .usdc .usd .usdz .obj .glb (repeatable; default ./<name>.usda)")
    parser.add_argument("--pose", metavar="NAME", help="pose written by OBJ output (default rest)")
    parser.add_argument("--root", metavar="DIR", help="asset root for mesh files (default: the spec's folder)")


def run(args: argparse.Namespace) -> int:
    from rigc.compiler import compile_command

    return compile_command(args)
