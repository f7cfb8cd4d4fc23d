"""OBJ back end: the one welded mesh, a `g`/`usemtl` block per part, and a .mtl beside it.

Text is formatted in bulk (one %-format over the flattened array), not line by line in Python.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.backends.output import Output
from rigc.compiler import CompiledRig
from rigc.model import REST


def _block(fmt: str, rows: np.ndarray, chunk: int = 1 << 15) -> str:
    """Rows formatted with `fmt`, a chunk of rows per %-operation (keeps temporaries small)."""
    if len(rows) == 0:
        return ""
    whole = fmt * min(chunk, len(rows))
    parts = []
    for start in range(0, len(rows), chunk):
        block = rows[start : start + chunk]
        parts.append((whole if len(block) == chunk else fmt * len(block)) % tuple(block.ravel().tolist()))
    return "".join(parts)


def obj_text(compiled: CompiledRig, mtl_name: str, pose: str | None = None) -> str:
    """The OBJ file's text, rest pose unless `pose` names one."""
    rig = compiled.rig
    points = compiled.points if pose in (None, REST) else compiled.posed_points(pose)
    out = [
        f"# rigc {__version__}: {rig.name}, pose {pose or REST}, {len(points)} vertices, {len(compiled.faces)} triangles\n",
        f"mtllib {mtl_name}\n",
        f"o {rig.name}\n",
        _block("v %.6f %.6f %.6f\n", np.asarray(points, dtype=np.float64)),
    ]
    faces = compiled.faces.astype(np.int64) + 1
    for k, part in enumerate(rig.parts):
        own = faces[compiled.part_faces(k)]
        if len(own) == 0:
            continue  # wholly inside other parts: no faces, no group (a warning says so)
        out.append(f"g {part.name}\nusemtl {part.name}\n")
        out.append(_block("f %d %d %d\n", own))
    return "".join(out)


def mtl_text(compiled: CompiledRig) -> str:
    lines = [f"# rigc {__version__}: materials of {compiled.rig.name}\n"]
    for part in compiled.rig.parts:
        r, g, b = part.color
        lines.append(f"newmtl {part.name}\nKd {r:.6f} {g:.6f} {b:.6f}\nKa 0 0 0\nKs 0 0 0\nd 1\nillum 1\n\n")
    return "".join(lines)


def write_obj(compiled: CompiledRig, out: Output, pose: str | None = None) -> None:
    """The OBJ and its .mtl (a companion staged with every other output of the compile)."""
    mtl_name = out.target.with_suffix(".mtl").name
    Path(out.temp).write_text(obj_text(compiled, mtl_name, pose), encoding="utf-8")
    Path(out.companions[".mtl"]).write_text(mtl_text(compiled), encoding="utf-8")
