"""`rigc view SPEC [--pose NAME] [--host 127.0.0.1] [--port N] [--root DIR] [--color-by part|bone]
[--read-only] [--edit]`.

The interactive poser (rigc.view) in the browser: compiles the spec, serves the page on
127.0.0.1 unless another host is asked for, prints the URL, recompiles on every save of the
spec or a mesh file it reads, and runs until Ctrl-C (exit 0). Needs the `view` extra (viser);
without it, one line says so (exit 2).
"""

from __future__ import annotations

import argparse
import sys

from rigc.commands import options
from rigc.diagnostics import EXIT_OK, UsageError, print_diagnostics
from rigc.model import REST, Rig
from rigc.pipeline import build
from rigc.render.scene import COLOR_BY
from rigc.view.controls import FOLDER_JOINTS_MAX
from rigc.view.poser import Poser
from rigc.view.reload import LiveReload
from rigc.view.server import (
    client_path,
    edit_token,
    is_loopback,
    page_url,
    require_viser,
    start_server,
    stop_server,
)

DEFAULT_PORT = 8080


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC")
    options.add_root(parser)
    parser.add_argument("--pose", metavar="NAME", help="the pose the sliders start at (default rest)")
    _add_address(parser)
    options.add_color_by(parser, COLOR_BY)
    parser.add_argument(
        "--layout",
        choices=("auto", "folders", "selector"),
        default="auto",
        help=f"joint sliders: a folder per joint, or a joint dropdown with one slider per axis (auto: folders up to {FOLDER_JOINTS_MAX} joints)",
    )
    parser.add_argument(
        "--read-only", action="store_true", help="no editing or saving from the page, even on loopback"
    )
    parser.add_argument(
        "--edit",
        action="store_true",
        help="allow editing from another --host: the printed URL carries a token every edit must present",
    )
    options.add_common(parser)


def _add_address(parser: argparse.ArgumentParser) -> None:
    """--host and --port: this machine only unless asked; a busy port is an error."""
    parser.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve on (default 127.0.0.1: this machine only; 0.0.0.0 shares it on the network)",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=DEFAULT_PORT,
        metavar="N",
        help=f"port to serve on (default {DEFAULT_PORT}; 0: any free port); a busy port is an error",
    )


def run(args: argparse.Namespace) -> int:
    require_viser()
    try:
        return _serve(args)
    except KeyboardInterrupt:  # Ctrl-C is how the viewer ends: not an error, no traceback
        return EXIT_OK


def _serve(args: argparse.Namespace) -> int:
    def usable(rig: Rig) -> None:
        names = rig.pose_names()
        if args.pose is not None and args.pose not in names:
            raise UsageError(f"rigc view: no pose '{args.pose}' in {args.spec}; poses: {', '.join(names)}")

    compiled = build(args.spec, args.root, check=usable).require()
    rig = compiled.rig
    print_diagnostics(compiled.warnings, args.format)
    if args.read_only and args.edit:
        raise UsageError("rigc view: --read-only and --edit contradict each other; pass one")
    loopback = is_loopback(args.host)
    editable = not args.read_only and (loopback or args.edit)
    token = edit_token() if editable and not loopback else None
    server = start_server(args.host, args.port)
    poser = None
    try:
        poser = Poser(
            server,
            compiled,
            pose=args.pose or REST,
            color_by=args.color_by,
            layout=args.layout,
            echo=lambda text: print(text, flush=True),
            spec=args.spec,
            root=args.root,
            editable=editable,
            token=token,
            client_path=lambda client_id: client_path(server, client_id),
        )
        url = page_url(args.host, server.get_port(), token)
        mode = "editing on" if editable else "read-only"
        print(f"rigc: {rig.name}: the poser is at {url} ({mode}; Ctrl-C to stop)", flush=True)
        reload = LiveReload(poser, args.spec, args.root, _to_stderr, quiet=args.quiet, fmt=args.format)
        reload.run()
    finally:
        if poser is not None:
            poser.stop()
        stop_server(server)
    return EXIT_OK


def _to_stderr(text: str) -> None:
    print(text, file=sys.stderr, flush=True)
