"""`rigc render SPEC [--pose NAME|--all|--sheet] [--view V] [--size N] [--color-by part|bone] -o OUT`.

Headless CPU rendering to PNG (see rigc.render): orthographic, framed on the bounds of all
poses so every pose of a spec shares one framing. The PNG metadata holds the spec name, pose,
view and rigc version (ImageDescription, Software and rigc:* attributes).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rigc.atomic import make_folder, staged_outputs
from rigc.commands import options
from rigc.diagnostics import EXIT_OK, UsageError, format_note, print_diagnostics
from rigc.frontend.values import hex_color
from rigc.model import REST, Rig
from rigc.pipeline import build
from rigc.render.camera import VIEWS
from rigc.render.images import contact_sheet, image_metadata, pose_image_name, write_png
from rigc.render.scene import COLOR_BY, RigScene


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.add_argument("spec", metavar="SPEC")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--pose", metavar="NAME", help="the pose to render (default rest)")
    which.add_argument(
        "--all",
        action="store_true",
        help="render every pose (rest first); -o names a folder that gets <pose>-<view>.png",
    )
    which.add_argument(
        "--sheet", action="store_true", help="one contact sheet of every pose, labelled, in a grid"
    )
    parser.add_argument(
        "--view",
        choices=VIEWS,
        default="front",
        help="camera (default front: looking along -Z for Y-up specs, along +Y for Z-up; side: from +X)",
    )
    options.add_size(parser, 512, "each cell of a --sheet")
    options.add_color_by(parser, COLOR_BY)
    parser.add_argument(
        "--background",
        default="#d9d9d9",
        metavar="'#rrggbb'",
        help="background colour (default #d9d9d9, light grey)",
    )
    parser.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        help="output PNG (a folder with --all); default <name>-<pose>-<view>.png, <name>-renders/ with --all, <name>-sheet-<view>.png with --sheet",
    )
    options.add_root(parser)


def run(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    options.check_size("render", args.size)
    try:
        background = hex_color(args.background)
    except ValueError as exc:
        raise UsageError(f"rigc render: --background: {exc}") from None
    planned: list[tuple[list[Path], str]] = []

    def usable(rig: Rig) -> None:  # usage errors before the compile
        names = rig.pose_names()
        if args.pose is not None and args.pose not in names:
            raise UsageError(f"rigc render: no pose '{args.pose}' in {args.spec}; poses: {', '.join(names)}")
        planned.append(_targets(args, rig))

    compiled = build(args.spec, args.root, check=usable).require()
    rig, names = compiled.rig, compiled.rig.pose_names()
    targets, shown = planned[0]
    print_diagnostics(compiled.warnings, args.format)
    scene = RigScene.from_compiled(compiled)
    camera = scene.camera(args.view)

    def render(pose: str):
        return scene.render(pose, args.view, args.size, args.color_by, background, camera=camera)

    if args.sheet:
        images = [contact_sheet([render(p) for p in names], names, background)]
        metas = [image_metadata(rig.name, "all", args.view, args.color_by, **{"rigc:poses": ",".join(names)})]
    else:
        poses = names if args.all else [args.pose or REST]
        images = [render(p) for p in poses]
        metas = [image_metadata(rig.name, p, args.view, args.color_by) for p in poses]
    if args.all:
        make_folder(targets[0].parent)
    with staged_outputs(targets) as temps:
        for tmp, pixels, meta in zip(temps, images, metas, strict=True):
            write_png(tmp, pixels, meta)

    if not args.quiet:
        what = "a sheet of " if args.sheet else ""
        n = len(names) if (args.all or args.sheet) else 1
        h, w = images[0].shape[:2]
        summary = f"rigc: {rig.name}: {what}{n} pose{'s' if n != 1 else ''}, {args.view} view, {w}x{h}, colour by {args.color_by} -> {shown} ({time.perf_counter() - start:.2f} s)"
        print(format_note(summary, args.format, str(args.spec)), file=sys.stderr)
    return EXIT_OK


def _targets(args: argparse.Namespace, rig: Rig) -> tuple[list[Path], str]:
    """(the PNG files to write, how to name them in the summary), checked before rendering."""
    if args.all:
        folder = Path(args.output or f"{rig.name}-renders")
        if folder.exists() and not folder.is_dir():
            raise UsageError(f"rigc render: --all writes a folder, but '{folder}' is a file")
        return [folder / pose_image_name(pose, args.view) for pose in rig.pose_names()], f"{folder}/"
    default = (
        f"{rig.name}-sheet-{args.view}.png"
        if args.sheet
        else f"{rig.name}-{args.pose or REST}-{args.view}.png"
    )
    out = Path(args.output or default)
    if out.suffix.lower() != ".png":
        raise UsageError(f"rigc render: output '{out}' must end in .png")
    if not out.parent.exists():
        raise UsageError(f"rigc render: output folder '{out.parent}' does not exist; create it first")
    return [out], str(out)
