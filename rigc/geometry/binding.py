"""Rigid binding: one joint per vertex, weight 1.0, by the contract's seam rule.

A vertex whose triangles all come from parts of one bone takes that bone; a seam vertex takes
the candidate bone nearest the root (fewest ancestors), ties broken by skeleton (spec) order.
Done as a per-vertex minimum of a bone rank over incident triangle corners: O(corners).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def bone_rank(depth: np.ndarray, spec_index: np.ndarray) -> np.ndarray:
    """Rank of each joint under the seam rule (lower wins): depth first, then spec order."""
    order = np.lexsort((spec_index, depth))
    rank = np.empty(len(depth), dtype=np.int64)
    rank[order] = np.arange(len(depth))
    return rank


@dataclass(frozen=True)
class Binding:
    """Which joint drives each vertex of the union, and which parts survived or touch others."""

    joint_of_vertex: np.ndarray  # (V,) int32
    present: np.ndarray  # (P,) bool: the part kept triangles in the union (else wholly inside others)
    touching: np.ndarray  # (P,) bool: some vertex of the part is shared with another part (a seam)
    seam_vertex: np.ndarray  # (V,) bool: the vertex is a corner of triangles of two or more parts


def bind_rigid(
    faces: np.ndarray, face_part: np.ndarray, part_bone: np.ndarray, rank: np.ndarray, n_vertices: int
) -> Binding:
    """Bind every vertex to one joint by the seam rule, and find which parts touch others.

    One `np.minimum.at` over the corners does both: its key is (bone rank of the corner's
    part, part), so the per-vertex minimum names the winning bone and one of the vertex's
    parts; a vertex is on a seam exactly when some corner's part differs from that one, and
    both that corner's part and the labelled part then touch another part.
    """
    n_parts = len(part_bone)
    part_key = rank[part_bone].astype(np.int64) * n_parts + np.arange(n_parts)
    dtype = np.int32 if part_key.max(initial=0) < np.iinfo(np.int32).max else np.int64
    corners = faces.reshape(-1)
    # one dtype for ufunc.at: a mismatch sends it down numpy's slow casting path (~12x)
    corner_key = np.repeat(part_key.astype(dtype)[face_part], 3)
    best = np.full(n_vertices, np.iinfo(dtype).max, dtype=dtype)
    np.minimum.at(best, corners, corner_key)
    if np.any(best == np.iinfo(dtype).max):
        raise RuntimeError("the union has vertices that belong to no triangle")
    vertex_part = best % n_parts
    joint_of_vertex = part_bone[vertex_part].astype(np.int32)
    corner_part = np.repeat(face_part, 3)
    other = corner_part != np.take(vertex_part, corners)  # corners at a seam, of a non-winning part
    seam_at = corners[other]
    touching = np.zeros(n_parts, dtype=bool)
    touching[corner_part[other]] = True
    touching[vertex_part[seam_at]] = True  # and the part each such vertex was labelled with
    seam_vertex = np.zeros(n_vertices, dtype=bool)
    seam_vertex[seam_at] = True
    present = np.bincount(face_part, minlength=n_parts) > 0
    return Binding(joint_of_vertex, present, touching, seam_vertex)
