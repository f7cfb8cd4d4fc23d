"""Smooth skinning near seams: the pass that turns the unioned, rigidly bound mesh into one
whose vertices near the seams of smooth joints blend up to 4 joints.

The rigid binding gives every vertex one joint, so a bent joint shears the triangles of its
seam into long fans that cut through the body. Here, for the seams of smooth joints:
1. which seams blend and how wide their bands are (rigc.geometry.seams);
2. each band's distance field (rigc.geometry.fields);
3. refinement where the weight would change steeply along an edge (rigc.geometry.refine);
4. the rigid binding again on the refined mesh (original vertices keep their joints), and the
   weights from the fields (rigc.geometry.weights).
Outside every band a vertex keeps its rigid joint with weight 1.0 and poses exactly as rigid.
Deterministic: every sort has a tie-break, every loop runs over joints, fields or rounds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from rigc.geometry.binding import bind_rigid
from rigc.geometry.fields import bone_vertices, seam_fields
from rigc.geometry.refine import Band, compact_ids, refine_near_seams
from rigc.geometry.seams import (
    TARGET_RATIO,
    Seams,
    blend_pairs,
    default_blend,
    joint_bend,
    joint_blend,
    seam_spans,
    seam_thickness,
    seam_vertex_bones,
    seam_vertex_parts,
    seam_width,
)
from rigc.geometry.skeleton import Skeleton
from rigc.geometry.skinning import Influences
from rigc.geometry.weights import smooth_weights
from rigc.model import Rig

ROUND_SHAPES = ("capsule", "cylinder", "sphere")  # what a band may bend without denting a flat face
FIELD_REACH = 1.5  # fields are measured to 1.5 bands, so vertices just outside get their true z


@dataclass(frozen=True)
class SmoothMesh:
    """The mesh as smooth skinning refined it, its rigid binding and its influences."""

    points: np.ndarray  # (V, 3) float32
    faces: np.ndarray  # (F, 3) int32, sorted by part
    face_part: np.ndarray  # (F,) int32
    joint_of_vertex: np.ndarray  # (V,) int32: the seam rule's binding of the refined mesh
    influences: Influences
    width: np.ndarray  # (J,) band width per joint (NaN: no blending seam)
    share: np.ndarray  # (J,) share of the band on the parent's side
    stats: dict = field(default_factory=dict, compare=False)  # counts and seconds per step


def band_widths(
    rig: Rig,
    skel: Skeleton,
    mesh: tuple[np.ndarray, np.ndarray, np.ndarray],
    part_thickness: np.ndarray,
    vertex_parts: tuple[np.ndarray, np.ndarray],
    seam_table: tuple[np.ndarray, np.ndarray],
) -> tuple[Seams, np.ndarray, np.ndarray]:
    """(seams of the smooth joints, width (J,), share (J,)) of a unioned mesh whose seam
    vertices' parts are `vertex_parts` (`seam_vertex_parts`) and bones `seam_table`.

    Sizes are measured over every ancestor-descendant seam, smooth or not: a smooth joint's
    band must end by the next seam of its bone even where that seam is rigid. Spans are exact
    only up to the band's width (all `default_blend` reads of them), which spares measuring
    the distance between most of a long bone's seams."""
    points = mesh[0]
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    every = blend_pairs(seam_table, skel.parents, skel.depth, np.ones(len(rig.joints), bool))
    part_round = np.array([p.shape in ROUND_SHAPES for p in rig.parts], dtype=bool)
    thickness, round_ = seam_thickness(
        vertex_parts, part_bone, part_thickness, part_round, every, len(points)
    )
    smooth = np.array(rig.smooth_joints(), dtype=bool)
    keep = smooth[every.pairs[:, 1]] if len(every.pairs) else np.zeros(0, dtype=bool)
    bend, blend = joint_bend(rig), joint_blend(rig)
    # a band reads its sides' spans only up to its width: past it they need not be exact
    need = np.where(keep, seam_width(every.pairs, thickness, bend, blend), 0.0)
    span = seam_spans(points, every, skel.lengths, np.stack([need, need], axis=1))
    width, share = default_blend(
        every.pairs[keep], thickness[keep], span[keep], round_[keep, 0], len(rig.joints), bend, blend
    )
    renumber = np.cumsum(keep) - 1
    on = keep[every.seed_pair] if len(every.seed_pair) else np.zeros(0, dtype=bool)
    seams = Seams(every.pairs[keep], renumber[every.seed_pair[on]], every.seed_vertex[on])
    return seams, width, share


def side_radius(seams: Seams, width: np.ndarray, share: np.ndarray) -> np.ndarray:
    """(P, 2) reach of each pair's ancestor and descendant side: its share of the band."""
    w = width[seams.pairs[:, 1]]
    w = np.where(np.isfinite(w) & (w > 0), w, 0.0)
    s = share[seams.pairs[:, 1]]
    return np.stack([s * w, (1.0 - s) * w], axis=1)


def smooth_skinning(
    rig: Rig,
    skel: Skeleton,
    mesh: tuple[np.ndarray, np.ndarray, np.ndarray],
    part_thickness: np.ndarray,
    rank: np.ndarray,
    rigid: np.ndarray,
) -> SmoothMesh:
    """Refine a unioned mesh (points, faces, face_part) near the seams of smooth joints and
    weight it. `part_thickness` (P,) is 2 volume / area of each part's solid; `rank` the seam
    rule's bone rank (rigc.geometry.binding.bone_rank); `rigid` (V,) the mesh's rigid binding."""
    clock = [time.perf_counter()]
    stats: dict = {}

    def lap(name: str) -> None:
        now = time.perf_counter()
        stats[f"t_{name}"] = now - clock[0]
        clock[0] = now

    points = np.asarray(mesh[0], dtype=np.float64)
    faces, face_part = np.asarray(mesh[1], dtype=np.int64), np.asarray(mesh[2], dtype=np.int64)
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    n_joints = len(rig.joints)
    vertex_parts = seam_vertex_parts(faces, face_part, part_bone, len(points))
    seam_table = seam_vertex_bones(vertex_parts, part_bone)
    seams, width, share = band_widths(
        rig, skel, (points, faces, face_part), part_thickness, vertex_parts, seam_table
    )
    radius = side_radius(seams, width, share)
    lap("bands")
    seeds: dict = {}  # the seams' seed points, kept for the refinement's measures
    by_bone = bone_vertices(rigid, *seam_table, n_joints)
    fields = seam_fields(points, seams, by_bone, FIELD_REACH * radius, cache=seeds)
    lap("fields")
    band = _band(seams, width, radius)
    refined = refine_near_seams(points, faces, face_part, part_bone, seams, fields, band, seed_cache=seeds)
    lap("refine")
    rigid = _rebind(refined, rigid, part_bone, rank)
    fields = refined.fields.subset(refined.fields.dist < radius.reshape(-1)[refined.fields.field])
    influences = smooth_weights(fields, seams.pairs, rigid, width, share, n_joints)
    lap("weights")
    stats.update(
        triangles_in=len(faces),
        triangles=len(refined.faces),
        vertices=len(refined.points),
        blended=int((influences.weights[:, 0] < 1.0).sum()),
        rounds=refined.rounds,
        seams=len(seams.pairs),
    )
    return SmoothMesh(
        refined.points.astype(np.float32),
        refined.faces.astype(np.int32),
        refined.face_part.astype(np.int32),
        rigid.astype(np.int32),
        influences,
        width,
        share,
        stats,
    )


def _rebind(refined, rigid: np.ndarray, part_bone: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """The seam rule's binding of the refined mesh (`bind_rigid` of it), binding only the new
    midpoints: splits and flips keep every original vertex's parts (sub-faces keep their
    face's part, flips stay within a part), so those keep the union's joints (`rigid`); a
    midpoint's parts are those of the faces around it. 1 ms instead of 6 at 100k."""
    n_old = len(rigid)
    if len(refined.points) == n_old:
        return rigid
    around = (refined.faces >= n_old).any(axis=1)
    faces = refined.faces[around]
    ids, local = compact_ids(faces, len(refined.points))
    new = bind_rigid(
        local.reshape(-1, 3), refined.face_part[around], part_bone, rank, len(ids)
    ).joint_of_vertex
    first_new = int(np.searchsorted(ids, n_old))
    return np.concatenate([np.asarray(rigid), new[first_new:].astype(np.asarray(rigid).dtype)])


def _band(seams: Seams, width: np.ndarray, radius: np.ndarray) -> Band:
    w = np.repeat(width[seams.pairs[:, 1]], 2)
    w = np.where(np.isfinite(w) & (w > 0), w, 1.0)
    return Band(seams.pairs.reshape(-1), w, radius.reshape(-1) / w, TARGET_RATIO)
