"""`rigc render SPEC [--pose NAME|--all|--sheet] [--view V] [--size N] [--color-by part|bone] -o OUT`.

Headless CPU rendering to PNG (see rigc.render): orthographic, framed on the bounds of all
poses so every pose of a spec shares one framing. The PNG metadata holds the spec name, pose,
view and rigc version (ImageDescription, Software and rigc:* attributes).
"""

from __future__ import annotations

import argparse

VIEWS = ("front", "side", "top", "three-quarter")


def add_arguments(parser: argparse.ArgumentParser) -> None:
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
    parser.add_argument(
        "--size",
        type=int,
        default=512,
        metavar="N",
        help="image width and height in pixels, 16..4096 (default 512; each cell of a --sheet)",
    )
    parser.add_argument(
        "--color-by",
        choices=("part", "bone"),
        default="part",
        help="part: the parts' colours; bone: a distinct colour per joint, from each vertex's binding",
    )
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
    parser.add_argument(
        "--root", metavar="DIR", help="asset root for mesh files (default: the spec's folder)"
    )


def run(args: argparse.Namespace) -> int:
    import sys
    import time
    from pathlib import Path

    from rigc.atomic import staged_outputs
    from rigc.cli import report
    from rigc.compiler import compile_rig
    from rigc.diagnostics import UsageError
    from rigc.frontend import load_rig
    from rigc.render import RigScene, contact_sheet, image_metadata, parse_color, write_png

    start = time.perf_counter()
    if not 16 <= args.size <= 4096:
        raise UsageError(f"rigc render: --size must be between 16 and 4096, got {args.size}")
    try:
        background = parse_color(args.background)
    except ValueError as exc:
        raise UsageError(f"rigc render: --background: {exc}") from None
    rig = load_rig(args.spec, root=args.root)
    names = ["rest", *(p.name for p in rig.poses)]
    if args.pose is not None and args.pose not in names:
        raise UsageError(f"rigc render: no pose '{args.pose}' in {args.spec}; poses: {', '.join(names)}")

    view = args.view
    if args.all:
        folder = Path(args.output or f"{rig.name}-renders")
        if folder.exists() and not folder.is_dir():
            raise UsageError(f"rigc render: --all writes a folder, but '{folder}' is a file")
        targets = [folder / f"{pose}-{view}.png" for pose in names]
        shown = f"{folder}/"
    else:
        default = (
            f"{rig.name}-sheet-{view}.png" if args.sheet else f"{rig.name}-{args.pose or 'rest'}-{view}.png"
        )
        out = Path(args.output or default)
        if out.suffix.lower() != ".png":
            raise UsageError(f"rigc render: output '{out}' must end in .png")
        if not out.parent.exists():
            raise UsageError(f"rigc render: output folder '{out.parent}' does not exist; create it first")
        targets = [out]
        shown = str(out)

    compiled = compile_rig(rig)
    report(list(compiled.warnings), args.format)
    scene = RigScene.from_compiled(compiled)
    camera = scene.camera(view)

    def render(pose: str):
        return scene.render(pose, view, args.size, args.color_by, background, camera=camera)

    if args.sheet:
        images = [contact_sheet([render(p) for p in names], names, background)]
        metas = [image_metadata(rig.name, "all", view, args.color_by, **{"rigc:poses": ",".join(names)})]
    elif args.all:
        images = [render(p) for p in names]
        metas = [image_metadata(rig.name, p, view, args.color_by) for p in names]
    else:
        pose = args.pose or "rest"
        images = [render(pose)]
        metas = [image_metadata(rig.name, pose, view, args.color_by)]

    if args.all:
        folder.mkdir(parents=True, exist_ok=True)
    with staged_outputs(targets) as temps:
        for tmp, pixels, meta in zip(temps, images, metas, strict=True):
            write_png(tmp, pixels, meta)

    if not args.quiet:
        what = "a sheet of " if args.sheet else ""
        n = len(names) if (args.all or args.sheet) else 1
        h, w = images[0].shape[:2]
        elapsed = time.perf_counter() - start
        print(
            f"rigc: {rig.name}: {what}{n} pose{'s' if n != 1 else ''}, {view} view, {w}x{h}, colour by {args.color_by} -> {shown} ({elapsed:.2f} s)",
            file=sys.stderr,
        )
    return 0
