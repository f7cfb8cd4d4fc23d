"""Skinning: which joints move each vertex, with which weights, and the one function that poses
points by them (OBJ --pose, the renderer, the fingerprints and the tests all call it).

A vertex bound rigidly has one influence of weight 1 and moves by T_j = SC_j * OC_j^-1, the
paper's formula; a blended vertex moves by the weighted sum of its joints' T (linear blend
skinning, as UsdSkel and glTF do).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.geometry.transforms import matmul


@dataclass(frozen=True)
class Influences:
    """Up to 4 joints per vertex. Rows of `weights` sum to 1, heaviest first; unused slots have
    weight 0 and joint 0 (a valid index, as the file formats want: glTF's [j, 0, 0, 0])."""

    joints: np.ndarray  # (V, K) int32 indices into rig.joints, K in 1..4; column 0 the strongest
    weights: np.ndarray  # (V, K) float32

    @classmethod
    def rigid(cls, joint_of_vertex: np.ndarray) -> Influences:
        n = len(joint_of_vertex)
        return cls(
            np.asarray(joint_of_vertex, dtype=np.int32).reshape(n, 1), np.ones((n, 1), dtype=np.float32)
        )

    @property
    def width(self) -> int:
        """K: influences per vertex (1 for a rigid rig)."""
        return int(self.joints.shape[1])


def skin_points(transforms: np.ndarray, influences: Influences, points: np.ndarray) -> np.ndarray:
    """Rest points (V, 3) posed by (J, 4, 4) skinning transforms: float64 (V, 3).

    Vertices with one influence of weight 1 (all of a rigid rig, most of a smooth one) take the
    exact rigid path, one matrix product per joint; the rest blend their joints' transforms,
    weights renormalized in float64 first (float32 rows sum to 1 only within ~6e-8, which at 40
    units from the origin moves a vertex by ~1e-6 even at rest).
    """
    points = np.asarray(points, dtype=np.float64)
    if influences.width == 1:
        return apply_skinning(transforms, influences.joints[:, 0], points)
    out = apply_skinning(transforms, influences.joints[:, 0], points)
    blended = np.flatnonzero(influences.weights[:, 0] < 1.0)
    if len(blended):
        joints = influences.joints[blended]
        weights = influences.weights[blended].astype(np.float64)
        weights /= weights.sum(axis=1, keepdims=True)
        matrices = np.einsum("vk,vkij->vij", weights, transforms[joints][:, :, :3, :])  # (B, 3, 4)
        p = points[blended]
        out[blended] = np.einsum("vij,vj->vi", matrices[:, :, :3], p) + matrices[:, :, 3]
    return out


def apply_skinning(transforms: np.ndarray, joint_of_vertex: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Move rest points by their one joint's transform; one matrix product per joint, not per vertex."""
    points = np.asarray(points, dtype=np.float64)
    out = np.empty_like(points)
    order = np.argsort(joint_of_vertex, kind="stable")
    sorted_joints = joint_of_vertex[order]
    starts = np.searchsorted(sorted_joints, np.arange(len(transforms) + 1))
    for j in range(len(transforms)):
        idx = order[starts[j] : starts[j + 1]]
        if len(idx):
            m = transforms[j]
            out[idx] = matmul(points[idx], m[:3, :3].T) + m[:3, 3]
    return out


def vertex_linear(transforms: np.ndarray, influences: Influences) -> np.ndarray:
    """(V, 3, 3) linear part of each vertex's blended skinning matrix, sum_k w_k R_k: how a
    small patch around the vertex is mapped (what rigc.geometry.quality judges normals by)."""
    w = influences.weights.astype(np.float64)
    w = w / w.sum(axis=1, keepdims=True)
    return np.einsum(
        "vk,vkij->vij", w, np.asarray(transforms, dtype=np.float64)[influences.joints][:, :, :3, :3]
    )
