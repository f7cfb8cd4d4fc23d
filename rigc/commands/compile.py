"""`rigc compile SPEC... [-o OUT]... [--out-dir DIR] [--format usda,obj] [-j N] [--depfile F]`."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "specs", nargs="+", metavar="SPEC", help="spec files; several are compiled in parallel"
    )
    parser.add_argument(
        "-o",
        "--output",
        action="append",
        metavar="OUT",
        help="output file of a single spec; the extension picks the format: .usda .usdc .usd .usdz .obj .glb (repeatable; default ./<name>.usda)",
    )
    parser.add_argument(
        "--out-dir", metavar="DIR", help="batch mode: write DIR/<spec file stem>.<format> for every spec"
    )
    parser.add_argument(
        "--out-format",
        metavar="LIST",
        help="batch mode: comma-separated output formats, e.g. usda,obj,glb (default usda); --format usda,obj does the same",
    )
    parser.add_argument("--pose", metavar="NAME", help="pose written by OBJ output (default rest)")
    parser.add_argument(
        "--root", metavar="DIR", help="asset root for mesh files (default: the spec's folder)"
    )
    parser.add_argument(
        "-j", "--jobs", type=int, metavar="N", help="parallel processes (default: the number of cores)"
    )
    parser.add_argument(
        "--depfile",
        metavar="FILE",
        help="write a Make/Ninja depfile: outputs depend on each spec and every mesh file it reads",
    )


def run(args: argparse.Namespace) -> int:
    from rigc.compiler import compile_command

    return compile_command(args)
