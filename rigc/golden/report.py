"""The HTML report of a failed check: per failing pose, what changed in numbers (the cause
first), above its golden / actual / difference images in every view."""

from __future__ import annotations

import html
from pathlib import Path

from rigc.atomic import make_folder, write_atomic
from rigc.golden.images import DIFF_GAIN, ImageResult, diff_image
from rigc.golden.poses import PoseResult
from rigc.render.images import image_metadata, write_png

_STYLE = """
body { font-family: sans-serif; background: #f4f4f4; margin: 1.5em; }
h2 { font-size: 1.1em; margin: 1.6em 0 0.3em; }
.summary { font-family: monospace; margin: 0 0 0.4em; }
ul.changes { font-family: monospace; margin: 0.2em 0 0.6em; }
ul.changes li.cause { font-weight: bold; }
table { border-collapse: collapse; }
th { text-align: left; font-family: monospace; font-weight: normal; padding: 0.6em 0 0.2em; }
td { padding: 4px; vertical-align: top; }
td img { image-rendering: pixelated; width: 320px; border: 1px solid #999; }
.none { width: 320px; color: #888; }
.ok { color: #276927; } .fail { color: #a31515; }
"""


def image_files(report_dir: Path, image: ImageResult) -> dict[str, Path]:
    """The report's files of one image: golden copy, actual render, amplified difference."""
    return {kind: Path(report_dir) / f"{image.name}.{kind}.png" for kind in ("golden", "actual", "diff")}


def write_report(
    report_dir: Path, results: list[PoseResult], title: str, rig_name: str, color_by: str
) -> Path:
    """index.html and the images of every failing pose; returns the index."""
    report_dir = Path(report_dir)
    make_folder(report_dir)
    failed = [r for r in results if not r.ok]
    sections = [_pose_section(report_dir, r, rig_name, color_by) for r in failed]
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>
<h1>{html.escape(title)}</h1>
<p>{len(failed)} of {len(results)} poses failed. Per pose: what changed in numbers (the joints whose
own rotation or offset changed first), then golden, actual and |actual - golden| x {DIFF_GAIN:g} in every
view.</p>
{"".join(sections)}
</body></html>
"""
    index = report_dir / "index.html"
    write_atomic(index, lambda tmp: tmp.write_text(page, encoding="utf-8"))
    return index


def _pose_section(report_dir: Path, result: PoseResult, rig_name: str, color_by: str) -> str:
    changes = result.changes.lines() if result.changes is not None else [result.fingerprint_detail]
    causes = set(result.changes.causes + result.changes.joints) if result.changes is not None else set()
    items = "".join(
        f'<li class="{"cause" if line in causes else ""}">{html.escape(line)}</li>'
        for line in changes
        if line
    )
    rows = [_image_row(report_dir, image, rig_name, color_by) for image in result.images]
    return f"""<h2 class="fail">pose '{html.escape(result.pose)}'</h2>
<p class="summary">{html.escape(result.summary())}</p>
<ul class="changes">{items}</ul>
<table>
<tr><td><b>golden</b></td><td><b>actual</b></td><td><b>diff x {DIFF_GAIN:g}</b></td></tr>
{"".join(rows)}
</table>
"""


def _image_row(report_dir: Path, image: ImageResult, rig_name: str, color_by: str) -> str:
    meta = image_metadata(rig_name, image.pose, image.view, color_by)
    pixels = {"actual": image.actual}
    if image.golden is not None:
        pixels["golden"] = image.golden
        if image.golden.shape == image.actual.shape:
            pixels["diff"] = diff_image(image.actual, image.golden)
    cells = []
    for kind, path in image_files(report_dir, image).items():
        if kind in pixels:
            write_atomic(path, lambda tmp, px=pixels[kind]: write_png(tmp, px, meta))
            cells.append(f'<td><img src="{html.escape(path.name)}" alt="{kind}"></td>')
        else:
            cells.append(f"<td class=none>no {kind} image</td>")
    status = "ok" if image.ok else "fail"
    return f'<tr><th colspan=3 class="{status}">{html.escape(image.line())}</th></tr>\n<tr>{"".join(cells)}</tr>\n'
