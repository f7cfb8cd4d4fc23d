"""Mesh parts in the spec: each part's file through the mesh stage (rigc.meshes) into the
model, its defects as errors at the spec's `file` value and what the stage changed as warnings;
and the hint for a `space: bone` mesh that was exported in model coordinates.

The front end reads every mesh part, so `rigc validate` rejects exactly what `rigc compile`
would, with the same messages (both run this code). Light at import: no numpy here (the arrays
of a mesh part are only used through their own methods).
"""

from __future__ import annotations

import math
from pathlib import Path

from rigc import meshes
from rigc.frontend.context import SpecContext
from rigc.frontend.yaml_source import Path_
from rigc.model import Joint, MeshData, Part, Vec3


def read_part_mesh(
    ctx: SpecContext, where: Path_, file: Path, label: str, weld: float | None, repair: str | None = None
) -> MeshData | None:
    """Read, clean, repair (if asked) and check one part's mesh file; on a defect, report it at
    `where` (the spec's `file` value) as '<label>: <what is wrong>' and return None. The
    reader's notes, each change of the hygiene and an inside-out mesh turned outward are
    warnings."""
    try:
        solid = meshes.load_mesh(file, weld, repair)
    except meshes.MeshFileError as exc:
        ctx.error(where, "mesh-invalid", f"{label}: {exc}")
        return None
    for note in solid.notes:
        ctx.warning(where, "mesh-note", f"{label}: {note}")
    for change in solid.changes:
        ctx.warning(where, "mesh-cleaned", f"{label}: {change}")
    if solid.flipped:
        ctx.warning(where, "mesh-inverted", f"{label} is wound inside out; rigc turned it outward")
    return MeshData(solid.vertices, solid.faces, solid.repaired)


def check_mesh_spaces(
    ctx: SpecContext, joints: tuple[Joint, ...], parts: list[Part], heads: list[Vec3], tails: list[Vec3]
) -> None:
    """Warn when a `space: bone` mesh placed by default looks as if it were in model
    coordinates: its bounds lie far from the bone's head (where a bone-frame mesh sits, at the
    origin) but around the bone itself in model space. That is how an exported robot link or a
    scene-placed glTF looks; the part would otherwise come out displaced, or lying on its side."""
    index = {ctx.entry_name("parts", i): i for i, _ in ctx.items("parts")}
    for part in parts:
        i = index.get(part.name)
        if part.shape != "mesh" or part.space != "bone" or part.mesh is None or i is None:
            continue
        if any(key in ctx.section("parts")[i] for key in ("at", "rotate", "scale")):
            continue  # placed on purpose
        v = part.mesh.vertices
        lo, hi = v.min(axis=0).tolist(), v.max(axis=0).tolist()
        size = math.dist(lo, hi)
        if not size > 0:
            continue
        origin = _box_distance(lo, hi, (0.0, 0.0, 0.0))
        bone = min(_box_distance(lo, hi, heads[part.bone]), _box_distance(lo, hi, tails[part.bone]))
        if origin > 2.0 * size and bone <= 0.25 * size:
            ctx.warning(
                ("parts", i, "mesh", "file"),
                "mesh-space",
                f"part '{part.name}': mesh file '{part.file_label}' looks like it is in model coordinates: "
                f"its bounds lie {origin:.3g} from the bone's head (the bone frame's origin), but around "
                f"bone '{joints[part.bone].name}' in model space; add `space: model` to the part's mesh",
            )


def _box_distance(lo: list[float], hi: list[float], p) -> float:
    """Distance from point p to the box [lo, hi] (0 inside)."""
    return math.sqrt(sum(max(a - x, 0.0, x - b) ** 2 for a, b, x in zip(lo, hi, p, strict=True)))
