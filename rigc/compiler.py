"""The compile pipeline's middle: a rig model in, the compiled rig (rigc's IR) out.

skeleton (bone frames) -> part solids -> union with provenance -> rigid binding, plus the
warnings only the union can give (floating, hidden and nearly flush parts); when some joint is
smooth, then smooth skinning near its seams (refinement, weights: rigc.geometry.smooth). Pure:
no files, no flags; the back ends and the renderer read the CompiledRig.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from rigc.diagnostics import Diagnostic, SpecError
from rigc.geometry.binding import bind_rigid, bone_rank
from rigc.geometry.parts import build_part_instances, float32_cramped, part_thickness, with_rows
from rigc.geometry.rows import plan_rows
from rigc.geometry.shells import seam_part_pairs, union_with_shells
from rigc.geometry.skeleton import Skeleton, compute_skeleton, pose_skinning
from rigc.geometry.skinning import Influences, skin_points
from rigc.geometry.smooth import SmoothMesh, smooth_skinning
from rigc.geometry.transforms import column_bounds
from rigc.geometry.union import UnionMesh, union_with_provenance
from rigc.model import Pose, Rig


@dataclass(frozen=True)
class CompiledRig:
    """One welded, closed mesh with its part per triangle and joint per vertex."""

    rig: Rig
    skeleton: Skeleton
    points: np.ndarray  # (V, 3) float32, model space at rest
    faces: np.ndarray  # (F, 3) int32 indices into points, outward-wound, sorted by part
    face_part: np.ndarray  # (F,) int32 index into rig.parts, non-decreasing
    part_face_start: np.ndarray  # (P + 1,) int64: part k owns faces[start[k]:start[k + 1]]
    joint_of_vertex: np.ndarray  # (V,) int32 index into rig.joints: the seam rule's rigid binding
    influences: Influences  # what poses each vertex (rigid: joint_of_vertex with weight 1)
    warnings: tuple[Diagnostic, ...] = field(default=())
    timings: dict = field(default_factory=dict, compare=False)  # seconds per stage
    band_width: np.ndarray | None = None  # (J,) smooth band width, NaN: no blend; None: rigid rig

    @property
    def blended_vertices(self) -> int:
        """How many vertices blend several joints (0 for a rigid rig)."""
        return int((self.influences.weights[:, 0] < 1.0).sum())

    def part_faces(self, k: int) -> slice:
        """The faces of part k (empty for a part wholly inside others)."""
        return slice(int(self.part_face_start[k]), int(self.part_face_start[k + 1]))

    def posed_points(self, pose: Pose | str) -> np.ndarray:
        """Vertices (float64) in a pose by rigc's own T_i = SC_i * OC_i^-1."""
        if isinstance(pose, str):
            pose = self.rig.pose(pose)
        return skin_points(pose_skinning(self.skeleton, pose), self.influences, self.points)


def compile_rig(rig: Rig) -> CompiledRig:
    """Build, union and bind a validated rig. Raises SpecError if the union is empty."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    skel = compute_skeleton(rig)
    parts = build_part_instances(rig, skel)
    _refuse_cramped(rig, skel, parts.placements)
    smooth_rig = any(rig.smooth_joints())
    if smooth_rig:
        t_rows = time.perf_counter()
        thickness = part_thickness(parts)
        rows = plan_rows(rig, skel, thickness)
        parts = with_rows(parts, rig, skel, rows) if rows else parts
        timings["t_rows"] = time.perf_counter() - t_rows  # inside `parts`: smooth work before the union
    t1 = time.perf_counter()
    unite = np.array([p.union for p in rig.parts], dtype=bool)
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    if unite.all():
        union = union_with_provenance(parts, skeleton=(part_bone, skel.parents))
    else:
        union = union_with_shells(parts, unite)
    t2 = time.perf_counter()
    spec_index = np.array([j.spec_index for j in rig.joints], dtype=np.int64)
    rank = bone_rank(skel.depth, spec_index)
    binding = bind_rigid(union.faces, union.face_part, part_bone, rank, len(union.points))
    t3 = time.perf_counter()
    timings.update(parts=t1 - t0, union=t2 - t1, binding=t3 - t2)
    if len(union.faces) == 0:
        raise SpecError(
            [Diagnostic.error(rig.display_path, 1, 1, "empty-mesh", "the union of all parts is empty")]
        )
    _refuse_beyond_float32(rig, skel, union.points)
    warnings = (
        *rig.warnings,
        *_union_warnings(rig, union, binding.present, binding.touching | ~unite),
        *_overlap_warnings(rig, union, binding.seam_vertex),
        *_far_from_origin_warnings(rig, skel, union.points),
    )
    if smooth_rig:
        mesh = (union.points, union.faces, union.face_part)
        smooth = smooth_skinning(rig, skel, mesh, thickness, rank, binding.joint_of_vertex)
        if not unite.all():
            smooth = _rigid_shells(smooth, unite, part_bone)
        timings["smooth"] = time.perf_counter() - t3
        timings.update({k: v for k, v in smooth.stats.items() if k.startswith("t_")})
        return _compiled(rig, skel, smooth, (*warnings, *_thin_blend_warnings(rig, smooth.width)), timings)
    return CompiledRig(
        rig,
        skel,
        union.points,
        union.faces,
        union.face_part,
        _part_face_start(union.face_part, len(rig.parts)),
        binding.joint_of_vertex,
        Influences.rigid(binding.joint_of_vertex),
        warnings,
        timings,
    )


def _thin_blend_warnings(rig: Rig, width: np.ndarray) -> list[Diagnostic]:
    """A `blend` the band had to widen (below rigc.geometry.seams.MIN_BLEND_SHARE of its parts'
    thickness): said at the joint, with the width used."""
    return [
        Diagnostic.warning(
            rig.display_path,
            j.line,
            j.column,
            "blend-too-thin",
            f"joint '{j.name}': blend {j.blend:g} is thinner than its parts can carry (under a tenth of "
            f"their thickness at the seam); the band is {float(width[k]):.4g} wide",
        )
        for k, j in enumerate(rig.joints)
        if j.blend is not None and np.isfinite(width[k]) and width[k] > j.blend * (1 + 1e-9)
    ]


FLOAT32_REACH = 1e37  # model units or metres: beyond this (float32's 3.4e38, with room) outputs overflow
FLOAT32_SMALLEST = 1e-30  # metres: a rig smaller than this is below float32's normal range in glTF


def _reach(rig: Rig, skel: Skeleton, points: np.ndarray) -> tuple[float, Pose | None, float]:
    """(the farthest coordinate of the mesh or a joint from the origin, at rest or moved by a
    pose's translate; that pose, None for rest; the mesh's size): model units."""
    with np.errstate(over="ignore", invalid="ignore"):
        lo, hi = column_bounds(points)
        size = float(np.sqrt(((hi.astype(np.float64) - lo) ** 2).sum()))
        rest = float(
            max(np.abs(lo).max(), np.abs(hi).max(), np.abs(skel.heads).max(), np.abs(skel.tails).max())
        )
        moved = [(rest + max(abs(v) for v in p.translate), p) for p in rig.poses if any(p.translate)]
    far, pose = max([(rest, None), *moved], key=lambda item: item[0])
    return far, pose, size


def _refuse_beyond_float32(rig: Rig, skel: Skeleton, points: np.ndarray) -> None:
    """A rig whose outputs cannot hold it: a pose's translate (or a joint) beyond float32's range
    wrote inf into .usda, .glb and .obj with exit 0, and `meters_per_unit` 1e308 broke the glTF
    writer (1e-50 made every glTF position 0). An error, at the pose or the root joint."""
    far, pose, size = _reach(rig, skel, points)
    mpu = rig.meters_per_unit
    with np.errstate(over="ignore"):
        metres = far * mpu
    line, column = (pose.line, 1) if pose is not None else (rig.joints[0].line, rig.joints[0].column)
    where = f" in pose '{pose.name}'" if pose is not None else ""
    if not far <= FLOAT32_REACH:
        why = f"the rig reaches {far:.3g} from the origin{where}, beyond the float32 coordinates of every output (about 3.4e38)"
        fix = "move it nearer the origin"
    elif not metres <= FLOAT32_REACH or not size * mpu >= FLOAT32_SMALLEST:
        why = (
            f"meters_per_unit {mpu:g} makes the rig {size * mpu:.3g} m across and {metres:.3g} m from the origin{where}, "
            "which glTF's float32 metres cannot hold"
        )
        fix, line, column = "give the spec's unit in metres (0.01 for cm, 0.0254 for inches)", 1, 1
    else:
        return
    raise SpecError([Diagnostic.error(rig.display_path, line, column, "beyond-float32", f"{why}; {fix}")])


FLOAT32_KEEPS = 1e-4  # of the rig's size: the float32 spacing past which a warning says so


def _far_from_origin_warnings(rig: Rig, skel: Skeleton, points: np.ndarray) -> list[Diagnostic]:
    """The rig, at rest or moved by a pose's translate, so far from the origin that float32
    (every output's points, USD's and glTF's translations) keeps its vertices only to more than
    FLOAT32_KEEPS of its size: a 1.1 m rig at 1.7 km came out 1e-4 to 7e-4 of its size off in
    every client, while rigc's own float64 posing was exact. One warning, the worst place."""
    far, pose, size = _reach(rig, skel, points)
    spacing = float(np.spacing(np.float32(far)))
    if size <= 0 or spacing <= FLOAT32_KEEPS * size:
        return []
    where = f"in pose '{pose.name}'" if pose is not None else "at rest"
    line, column = (pose.line, 1) if pose is not None else (rig.joints[0].line, rig.joints[0].column)
    return [
        Diagnostic.warning(
            rig.display_path,
            line,
            column,
            "far-from-origin",
            f"the rig lies up to {far:.4g} from the origin {where}, {far / size:.0f} times its size: float32 "
            f"outputs (USD, glTF, OBJ) keep its vertices only to {spacing:.2g} there ({spacing / size:.1g} of its "
            "size); model it near the origin and place it in the scene",
        )
    ]


def _refuse_cramped(rig: Rig, skel: Skeleton, placements: np.ndarray) -> None:
    """A part too small for float32 where it lies is an error at its line, before the union."""
    errors = [
        Diagnostic.error(
            rig.display_path,
            rig.parts[k].line,
            rig.parts[k].column,
            "part-far-from-origin",
            (
                f"part '{rig.parts[k].name}' is {size:.3g} across but lies {far:.3g} from the origin, where "
                f"float32 coordinates (rigc's mesh and its outputs) are {spacing:.3g} apart: it cannot keep its shape"
                if np.isfinite(spacing)
                else f"part '{rig.parts[k].name}' reaches beyond the range of float32 coordinates (rigc's mesh and "
                "its outputs: about 3.4e38 from the origin)"
            )
            + "; move the model nearer the origin (re-export the mesh around it, or place it with `at`)",
        )
        for k, size, far, spacing in float32_cramped(rig, skel, placements)
    ]
    if errors:
        raise SpecError(errors)


def _part_face_start(face_part: np.ndarray, n_parts: int) -> np.ndarray:
    if np.any(np.diff(face_part) < 0):
        raise RuntimeError("the mesh's faces are not sorted by part")
    return np.searchsorted(face_part, np.arange(n_parts + 1)).astype(np.int64)


def _compiled(
    rig: Rig, skel: Skeleton, smooth: SmoothMesh, warnings: tuple[Diagnostic, ...], timings: dict
) -> CompiledRig:
    """The compiled rig of a smooth rig: the refined mesh and its blended influences."""
    return CompiledRig(
        rig,
        skel,
        smooth.points,
        smooth.faces,
        smooth.face_part,
        _part_face_start(smooth.face_part, len(rig.parts)),
        smooth.joint_of_vertex,
        smooth.influences,
        warnings,
        timings,
        smooth.width,
    )


def _union_warnings(
    rig: Rig, union: UnionMesh, present: np.ndarray, touching: np.ndarray
) -> list[Diagnostic]:
    """Parts wholly inside others, parts touching nothing, parts meeting almost flush."""
    out = []
    for k, part in enumerate(rig.parts):
        if not present[k]:
            code, what = "part-hidden", "lies wholly inside other parts and adds nothing to the mesh"
        elif len(rig.parts) > 1 and not touching[k]:
            code, what = "part-floating", "touches no other part; it stays a separate shell of the mesh"
        else:
            continue
        out.append(
            Diagnostic.warning(rig.display_path, part.line, part.column, code, f"part '{part.name}' {what}")
        )
    for k in union.sliver_parts:
        part = rig.parts[k]
        out.append(
            Diagnostic.warning(
                rig.display_path,
                part.line,
                part.column,
                "part-near-flush",
                f"part '{part.name}' meets another part almost exactly flush (surfaces within ~1e-10 of the "
                "model size), which leaves near-zero-area triangles in the mesh; make the parts overlap "
                "clearly or meet exactly",
            )
        )
    return out


def _overlap_warnings(rig: Rig, union: UnionMesh, seam_vertex: np.ndarray) -> list[Diagnostic]:
    """Parts of two bones that are neither one bone nor parent and child, welded at rest (they
    overlap or touch): the vertices where they meet bind to one bone (the seam rule) and stretch
    when the other moves, as a gripper welded inside a forearm does. One warning per pair."""
    out = []
    for a, b in seam_part_pairs(union.faces, union.face_part, seam_vertex).tolist():
        pa, pb = rig.parts[a], rig.parts[b]
        ja, jb = rig.joints[pa.bone], rig.joints[pb.bone]
        if pa.bone == pb.bone or ja.parent == pb.bone or jb.parent == pa.bone:
            continue
        out.append(
            Diagnostic.warning(
                rig.display_path,
                pb.line,
                pb.column,
                "parts-overlap",
                f"part '{pb.name}' (bone '{jb.name}') overlaps part '{pa.name}' (bone '{ja.name}') at rest, "
                "and their bones are not parent and child: the union welds them, so their vertices may bind "
                f"to the wrong bone and stretch when one moves; give one of them 'union: false'",
            )
        )
    return out


def _rigid_shells(smooth: SmoothMesh, unite: np.ndarray, part_bone: np.ndarray) -> SmoothMesh:
    """`union: false` parts follow their bone alone, smooth rig or not: a band measured from a
    nearby seam must not blend a separate shell (it shares no vertex with that seam)."""
    own = np.zeros(len(smooth.points), dtype=bool)
    separate = ~unite[smooth.face_part]
    own[smooth.faces[separate].reshape(-1)] = True
    bone = np.zeros(len(smooth.points), dtype=np.int32)
    bone[smooth.faces[separate].reshape(-1)] = np.repeat(part_bone[smooth.face_part[separate]], 3)
    joints, weights = smooth.influences.joints.copy(), smooth.influences.weights.copy()
    joints[own], weights[own] = 0, 0.0
    joints[own, 0], weights[own, 0] = bone[own], 1.0
    return dataclasses.replace(
        smooth,
        influences=Influences(joints, weights),
        joint_of_vertex=np.where(own, bone, smooth.joint_of_vertex).astype(np.int32),
    )
