"""Command-line entry point: parses arguments, runs one command, maps errors to exit codes.

Each command lives in `rigc.commands.<name>` with `add_arguments(parser)` and `run(args) -> int`.
Only the command being run is imported (by name, from COMMANDS), so `rigc --help` and
`rigc validate` never pay for numpy, pxr or manifold3d.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import gc
import importlib
import os
import re
import sys
import warnings
from collections.abc import Iterator
from typing import TYPE_CHECKING

from rigc import __version__
from rigc.commands.options import HelpFormatter
from rigc.diagnostics import (
    EXIT_BUG,
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_MISMATCH,
    EXIT_OK,
    SpecError,
    UsageError,
    format_note,
    print_diagnostics,
)

if TYPE_CHECKING:  # every command this CLI loads by name, so import-linter sees the top layer's edges
    from rigc.commands import check, compile, expand, import_robot, info, render, validate, view  # noqa: F401

COMMANDS = {
    "validate": "check specs for errors (exit 0 valid, 2 invalid)",
    "compile": "compile a spec into USD / OBJ / glTF",
    "render": "render poses to PNG, headless",
    "check": "render every pose and compare with golden images (exit 1 on mismatch)",
    "info": "print the joint tree, parts and poses of a spec",
    "expand": "print the spec with symmetry, repeats and mirrored poses written out (plain v1 YAML)",
    "view": "serve the interactive poser in the browser (DOF-limited sliders, named poses, live reload)",
    "import": "write a spec from a robot description (rigc import urdf ROBOT.urdf -o SPEC.yaml)",
}
MODULES = {"import": "import_robot"}  # `import` is a Python keyword: its module has another name


class _ArgumentError(Exception):
    """A command line argparse refuses, raised instead of printed (with --format json)."""


_SWALLOWED_SPEC = re.compile(r"argument (--[\w-]+): invalid choice: '([^']*\.ya?ml)'", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose errors can be raised (`json_errors`) to be said as a JSON line:
    with --format json, stderr is JSON lines throughout, usage errors included."""

    json_errors = False

    def error(self, message: str):  # type: ignore[override]
        swallowed = _SWALLOWED_SPEC.search(message)
        if swallowed:  # `check --view front char.yaml`: argparse gives --view every word up to an option
            option, spec = swallowed.groups()
            message += f"; {spec} was read as one of {option}'s values: write the specs before {option}"
        if self.json_errors:
            raise _ArgumentError(f"{self.prog}: {message}")
        super().error(message)


def _wants_json(argv: list[str]) -> bool:
    return "--format=json" in argv or any(
        a == "--format" and b == "json" for a, b in zip(argv, argv[1:], strict=False)
    )


def build_parser(command: str | None = None, json_errors: bool = False) -> argparse.ArgumentParser:
    """The parser; with a `command`, only its sub-parser is made (its module imported), else
    every command's, for the list in `rigc --help` and a misspelt command's error. (Each
    sub-parser costs a millisecond: argparse's gettext looks for translation files.)"""
    parser = _Parser(
        prog="rigc",
        formatter_class=HelpFormatter,
        description="rigc: a declarative rig compiler (YAML skeleton + parts -> UsdSkel, OBJ, glTF).",
        epilog=f"Exit codes: {EXIT_OK} success, {EXIT_MISMATCH} golden mismatch, {EXIT_INVALID} invalid spec, bad usage or unreadable input; anything else is a bug in rigc ({EXIT_BUG}).",
    )
    parser.json_errors = json_errors
    parser.add_argument("--version", action="version", version=f"rigc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, help_text in COMMANDS.items():
        if command is not None and name != command:
            continue
        cmd = sub.add_parser(name, help=help_text, description=help_text, formatter_class=HelpFormatter)
        cmd.json_errors = json_errors
        if name == command:
            module = importlib.import_module(f"rigc.commands.{MODULES.get(name, name)}")
            module.add_arguments(cmd)
            cmd.set_defaults(run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    # numpy's floating-point RuntimeWarnings (an overflow on absurd input, in rigc's steps or
    # numpy's own functions they call, which the step then reports as a one-line error) are not
    # for the user: they printed a source line before the error (`weld: 1e308`)
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    command = _command(argv)
    json_errors = _wants_json(argv)
    with _collector_paused(_one_shot(command, argv)):
        parser = build_parser(command if command in COMMANDS else None, json_errors)
        try:
            args = parser.parse_args(argv)
        except _ArgumentError as exc:
            print(format_note(str(exc), "json", severity="error", code="usage"), file=sys.stderr)
            return EXIT_INVALID
        return _run(args)


def console() -> None:
    """The `rigc` command (and `python -m rigc`): `main()`, then, after a one-shot command, a
    fast way out.

    Once a one-shot command has written its outputs and returned, the interpreter's teardown
    (freeing every module's objects, pxr's and manifold3d's static state and thread pool) does
    nothing the user can see but costs time: ~20 ms of a biped compile (0.437 -> 0.415 s,
    medians of 12 alternating runs). So the atexit handlers run (rigc.cache saves what this
    start compiled there), stdout and stderr are flushed and the process ends with os._exit.
    Outputs are complete by then (written and renamed in place by rigc.atomic) and no thread
    of rigc's is left working on one. A bug raises out of main and takes the normal way out,
    with its traceback and EXIT_BUG; `view` and a batch on a Dask cluster exit as usual.
    """
    argv = sys.argv[1:]
    try:
        code = main(argv)
    except KeyboardInterrupt:  # Ctrl-C outside a command's own handling (after its outputs landed)
        code = EXIT_INTERRUPTED
    except Exception:  # a bug: its traceback, and not Python's exit 1, which is check's "mismatch"
        import traceback  # (only on this way out: start-up)

        traceback.print_exc()
        sys.stderr.flush()
        sys.exit(EXIT_BUG)
    if not _one_shot(_command(argv), argv):
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe or stream: nothing to flush
            stream.flush()
    os._exit(code)


def _command(argv: list[str]) -> str | None:
    """The command named on the command line: its first word (no top-level option takes a value)."""
    return next((a for a in argv if not a.startswith("-")), None)


def _one_shot(command: str | None, argv: list[str]) -> bool:
    """A command that ends when its work is done: not the `view` server, nor a batch fed to a
    Dask cluster (whose client runs an event loop)."""
    return command != "view" and not any(a.startswith("--scheduler") for a in argv)


@contextlib.contextmanager
def _collector_paused(pause: bool) -> Iterator[None]:
    """No cyclic garbage collection while a one-shot command runs (then as before: `main` is
    also called in-process). Its passes over the objects the imports make (numpy, pxr, rigc)
    were 10 ms of a biped compile, while compiles leave little cyclic garbage: 1,900 objects
    over a 100k centipede, its smooth variant and every example compiled in one process."""
    was_enabled = gc.isenabled()
    if pause:
        gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _run(args: argparse.Namespace) -> int:
    try:
        return int(args.run(args))
    except SpecError as exc:
        print_diagnostics(exc.diagnostics, getattr(args, "format", "text"))
        return EXIT_INVALID
    except UsageError as exc:
        print(
            format_note(str(exc), getattr(args, "format", "text"), severity="error", code="usage"),
            file=sys.stderr,
        )
        return EXIT_INVALID
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `rigc info SPEC | head`: the reader left; not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


if __name__ == "__main__":
    console()
