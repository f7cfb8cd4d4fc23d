"""Image files: PNG written and read with OpenImageIO (imported lazily), rigc's PNG metadata,
contact sheets of several renders."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.render.raster import DEFAULT_BACKGROUND


def pose_image_name(pose: str, view: str) -> str:
    """`<pose>-<view>.png`: a pose's render, as `rigc render --all` and the goldens name it."""
    return f"{pose}-{view}.png"


def pose_of_image(filename: str, views: Sequence[str]) -> tuple[str, str] | None:
    """(pose, view) of a file named by `pose_image_name` with one of `views`, else None."""
    stem = filename.removesuffix(".png")
    if stem == filename:
        return None
    view = next((v for v in views if stem.endswith(f"-{v}")), None)
    return (stem[: -len(view) - 1], view) if view is not None else None


def contact_sheet(
    images: list[np.ndarray], labels: list[str], background: tuple[float, float, float] = DEFAULT_BACKGROUND
) -> np.ndarray:
    """A grid of equally sized uint8 images, each labelled at its top left (OpenImageIO text)."""
    import OpenImageIO as oiio

    n = len(images)
    cols = max(1, math.ceil(math.sqrt(n)))
    rows = max(1, math.ceil(n / cols))
    h, w = images[0].shape[:2]
    gap = max(2, w // 64)
    sheet = np.empty((rows * h + (rows + 1) * gap, cols * w + (cols + 1) * gap, 3), dtype=np.float32)
    sheet[:] = np.asarray(background, dtype=np.float32) * 0.8
    for k, img in enumerate(images):
        r, c = divmod(k, cols)
        y, x = gap + r * (h + gap), gap + c * (w + gap)
        sheet[y : y + h, x : x + w] = img.astype(np.float32) / 255.0
    buf = oiio.ImageBuf(np.ascontiguousarray(sheet))
    font = max(12, w // 18)
    # The font file OpenImageIO ships, by path: its default ("") is looked up in
    # $OPENIMAGEIO_FONTS and the system's font folders first, so a sheet's labels (its pixels)
    # depended on what else the machine had installed.
    typeface = str(Path(oiio.__file__).parent / "share" / "fonts" / "OpenImageIO" / "DroidSans.ttf")
    if not Path(typeface).is_file():
        typeface = ""  # a build without its fonts: OpenImageIO's own lookup
    for k, label in enumerate(labels):
        r, c = divmod(k, cols)
        y, x = gap + r * (h + gap), gap + c * (w + gap)
        if not oiio.ImageBufAlgo.render_text(
            buf, x + font // 2, y + font + font // 3, label, font, typeface, [0.1, 0.1, 0.1]
        ):
            raise RuntimeError(f"OpenImageIO could not draw text: {oiio.geterror()}")
    out = buf.get_pixels(oiio.FLOAT)
    return np.floor(np.clip(out, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"  # the IEND chunk: length 0, type, CRC


def write_png(path: Path, pixels: np.ndarray, metadata: dict[str, str] | None = None) -> None:
    """Write a (H, W, 3) uint8 image as PNG with string metadata (OpenImageIO)."""
    import OpenImageIO as oiio

    h, w, ch = pixels.shape
    spec = oiio.ImageSpec(w, h, ch, oiio.UINT8)
    for key, value in (metadata or {}).items():
        spec.attribute(key, str(value))
    out = oiio.ImageOutput.create(str(path))
    if out is None:
        raise OSError(None, oiio.geterror() or "no PNG writer", str(path))
    closed = False
    try:
        if not out.open(str(path), spec) or not out.write_image(np.ascontiguousarray(pixels)):
            # (errno None, OpenImageIO's reason, the file: staged_outputs names the target)
            raise OSError(None, _reason(out.geterror()), str(path))
        closed = True
        if not out.close():  # the last bytes reach the file here: a full disk says so now
            raise OSError(None, out.geterror() or "the file could not be finished (disk full?)", str(path))
    finally:
        if not closed:
            out.close()
    with open(path, "rb") as written:  # OpenImageIO's PNG writer does not report a full disk:
        written.seek(max(0, os.path.getsize(path) - len(_PNG_END)))  # a PNG ends with its IEND chunk
        if written.read() != _PNG_END:
            raise OSError(None, "the file was cut short (is the disk full?)", str(path))


def _reason(error: str) -> str:
    """OpenImageIO's 'Could not open file "x.png"' says no more than the file; the folder's
    permissions are the usual cause."""
    return "could not create the file (is its folder writable?)" if "Could not open file" in error else error


def read_png(path: Path) -> tuple[np.ndarray, dict[str, str]]:
    """(pixels (H, W, C) uint8, string metadata) of an image file; OSError if unreadable."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise OSError(f"cannot read {path}: {oiio.geterror()}")
    try:
        spec = inp.spec()
        pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8)
        meta = {p.name: p.value for p in spec.extra_attribs if isinstance(p.value, str)}
    finally:
        inp.close()
    if pixels is None:
        raise OSError(f"cannot read {path}")
    return np.asarray(pixels).reshape(spec.height, spec.width, spec.nchannels), meta


def image_metadata(rig_name: str, pose: str, view: str, color_by: str, **extra: str) -> dict[str, str]:
    """The PNG metadata of a rigc render: spec name, pose, view and rigc version."""
    meta = {
        "ImageDescription": f"rigc {__version__} render: spec {rig_name}, pose {pose}, view {view}, colour by {color_by}",
        "Software": f"rigc {__version__}",
        "rigc:spec": rig_name,
        "rigc:pose": pose,
        "rigc:view": view,
        "rigc:color_by": color_by,
        "rigc:version": __version__,
    }
    meta.update(extra)
    return meta
