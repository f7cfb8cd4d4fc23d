"""Rigid binding: one joint per vertex, weight 1.0, by the contract's seam rule.

A vertex whose triangles all come from parts of one bone takes that bone; a seam vertex takes
the candidate bone nearest the root (fewest ancestors), ties broken by skeleton (spec) order.
Done as a per-vertex minimum of a bone rank over incident triangle corners: O(corners).
"""

from __future__ import annotations

import numpy as np


def bone_rank(depth: np.ndarray, spec_index: np.ndarray) -> np.ndarray:
    """Rank of each joint under the seam rule (lower wins): depth first, then spec order."""
    order = np.lexsort((spec_index, depth))
    rank = np.empty(len(depth), dtype=np.int64)
    rank[order] = np.arange(len(depth))
    return rank


def bind_vertices(faces: np.ndarray, face_bone: np.ndarray, rank: np.ndarray, n_vertices: int) -> np.ndarray:
    """Joint index per vertex (int32). Every vertex must belong to some face."""
    # int32 throughout: half the memory traffic of int64, and one dtype for ufunc.at (a
    # mismatch sends it down numpy's slow casting path, ~12x)
    corner_rank = np.repeat(rank.astype(np.int32)[face_bone], 3)
    best = np.full(n_vertices, np.iinfo(np.int32).max, dtype=np.int32)
    np.minimum.at(best, faces.reshape(-1), corner_rank)
    if np.any(best == np.iinfo(np.int32).max):
        raise RuntimeError("the union has vertices that belong to no triangle")
    joint_of_rank = np.argsort(rank)
    return joint_of_rank[best].astype(np.int32)


def part_contacts(
    faces: np.ndarray, face_part: np.ndarray, n_parts: int, n_vertices: int
) -> tuple[np.ndarray, np.ndarray]:
    """(present, touching) boolean masks over parts.

    present: the part kept triangles in the union (else it lies wholly inside others).
    touching: some vertex of the part is shared with another part's triangles (a seam).
    """
    corners = faces.reshape(-1)
    # int32 like lo/hi: a dtype mismatch sends ufunc.at down numpy's slow casting path (~12x)
    corner_part = np.repeat(face_part.astype(np.int32, copy=False), 3)
    lo = np.full(n_vertices, n_parts, dtype=np.int32)
    hi = np.full(n_vertices, -1, dtype=np.int32)
    np.minimum.at(lo, corners, corner_part)
    np.maximum.at(hi, corners, corner_part)
    seam = lo != hi
    present = np.bincount(face_part, minlength=n_parts) > 0
    touching = np.zeros(n_parts, dtype=bool)
    at_seam = seam[faces[:, 0]] | seam[faces[:, 1]] | seam[faces[:, 2]]  # 4x faster than .any(axis=1)
    touching[face_part[at_seam]] = True
    return present, touching
