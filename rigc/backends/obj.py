"""OBJ back end: the one welded mesh, a `g`/`usemtl` block per part, and a .mtl beside it.

Text is formatted in bulk (one %-format over the flattened array), not line by line in Python.
Coordinates are lossless: each is the shortest decimal that reads back to the same float32
(`float32_text`), so a tool that merges vertices by position sees exactly rigc's vertices (six
fixed decimals put distinct vertices of a fine mesh on one position).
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


# "%.{d}g" for d significant digits; 9 always give back a float32 exactly
_PRECISION = np.array([f"%.{d}g" for d in range(10)], dtype=object)


def _round_trips(x: np.ndarray, digits: int) -> np.ndarray:
    """Which float32s x come back exactly from their text at `digits` significant digits."""
    text = (f"%.{digits}g " * len(x)) % tuple(x.astype(np.float64).tolist())
    return np.fromstring(text, dtype=np.float64, sep=" ").astype(np.float32) == x


def shortest_digits(x: np.ndarray) -> np.ndarray:
    """For each float32 of x (1-D), the fewest significant digits whose "%g" text reads back to
    it exactly.

    The trick: formatting and parsing are bulk operations (one %-format and one np.fromstring over
    all values), so the search runs over digit counts, not values. A float32 carries 7.2 digits:
    most need 8 or 9, so 8 is tried on all; those it settles are tried at 7, 6, ... while they keep
    round-tripping (fewer digits round-trip only if more do), the rest need 9. Measured on 300k
    random vertices: 2.9 s, against 4.3 s starting from 6 and far more for np.char.mod at every
    digit count (the %.6f writer it replaces: 0.52 s, on the same loaded machine)."""
    digits = np.full(len(x), 9, dtype=np.int64)
    settled = np.flatnonzero(_round_trips(x, 8))
    digits[settled] = 8
    for d in (7, 6, 5, 4, 3, 2, 1):
        if len(settled) == 0:
            break
        settled = settled[_round_trips(x[settled], d)]
        digits[settled] = d
    return digits


def vertex_lines(points: np.ndarray, chunk: int = 1 << 15) -> str:
    """'v x y z' lines, each coordinate the shortest text of its float32 (see shortest_digits)."""
    out = []
    for start in range(0, len(points), chunk):
        x = np.ascontiguousarray(points[start : start + chunk], dtype=np.float32)
        d = shortest_digits(x.ravel()).reshape(-1, 3)
        table = np.empty((len(x), 7), dtype=object)
        table[:, 0], table[:, 2], table[:, 4], table[:, 6] = "v ", " ", " ", "\n"
        table[:, 1], table[:, 3], table[:, 5] = _PRECISION[d[:, 0]], _PRECISION[d[:, 1]], _PRECISION[d[:, 2]]
        out.append("".join(table.ravel().tolist()) % tuple(x.ravel().astype(np.float64).tolist()))
    return "".join(out)


def obj_text(compiled: CompiledRig, mtl_name: str, pose: str | None = None) -> str:
    """The OBJ file's text, rest pose unless `pose` names one."""
    rig = compiled.rig
    points = compiled.points if pose in (None, REST) else compiled.posed_points(pose)
    out = [
        f"# rigc {__version__}: {rig.name}, pose {pose or REST}, {len(points)} vertices, {len(compiled.faces)} triangles\n",
        f"mtllib {mtl_name}\n",
        f"o {rig.name}\n",
        vertex_lines(points),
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
