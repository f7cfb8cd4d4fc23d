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
from rigc.frontend.bones import bone_lengths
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
    coordinates: its bounds hold the bone (head and tail) where it is in model space, but not
    where a bone-frame mesh holds it (from the origin along +Y, the bone's length). That is how
    an exported robot link or a scene-placed glTF looks; left in the bone frame it would come out
    displaced, or lying on its side (a bone along model +Z turns the mesh's +Y onto it)."""
    index = {ctx.entry_name("parts", i): i for i, _ in ctx.items("parts")}
    lengths = bone_lengths(heads, tails)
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
        near = 0.25 * size

        def holds(a, b, lo=lo, hi=hi, near=near) -> bool:
            return _box_distance(lo, hi, a) <= near and _box_distance(lo, hi, b) <= near

        in_model = holds(heads[part.bone], tails[part.bone])
        in_bone = holds((0.0, 0.0, 0.0), (0.0, lengths[part.bone], 0.0))
        if in_model and not in_bone:
            ctx.warning(
                ("parts", i, "mesh", "file"),
                "mesh-space",
                f"part '{part.name}': mesh file '{part.file_label}' looks like it is in model coordinates: "
                f"its bounds hold bone '{joints[part.bone].name}' where it is in model space, not where the "
                "bone frame puts it (from the origin along +Y); add `space: model` to the part's mesh",
            )


def _box_distance(lo: list[float], hi: list[float], p) -> float:
    """Distance from point p to the box [lo, hi] (0 inside)."""
    return math.sqrt(sum(max(a - x, 0.0, x - b) ** 2 for a, b, x in zip(lo, hi, p, strict=True)))
