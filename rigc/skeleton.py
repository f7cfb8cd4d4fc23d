"""Bone frames and posing, as the contract defines them (column vectors, 4x4 matrices).

- W_i = OC_i: rest world transform of bone i (rotation = its frame, translation = its head).
- O_i = W_parent^-1 * W_i: the offset matrix (local rest transform).
- Posed local = O_i * S_i with S_i = Rz(z) * Ry(y) * Rx(x); the root also gets its translate on
  the left, in model axes. SC_i = SC_parent * O_i * S_i, and a vertex bound to i moves by
  T_i = SC_i * OC_i^-1 (the paper's formula).

Loops here run over joints (hundreds), never over vertices; applying transforms to points is
vectorized per joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.bones import derive_heads_tails
from rigc.model import Pose, Rig

_EPS = 1e-12


@dataclass(frozen=True)
class Skeleton:
    """Derived rest geometry of a rig's skeleton; arrays indexed by joint (parents-first)."""

    parents: np.ndarray  # (J,) int, -1 for the root
    heads: np.ndarray  # (J, 3)
    tails: np.ndarray  # (J, 3)
    lengths: np.ndarray  # (J,)
    rest_world: np.ndarray  # (J, 4, 4) W_i = OC_i
    offsets: np.ndarray  # (J, 4, 4) O_i
    depth: np.ndarray  # (J,) number of ancestors

    @property
    def size(self) -> float:
        """A length scale for tolerances: the diagonal of the joints' bounding box (>= 1e-9)."""
        pts = np.vstack([self.heads, self.tails])
        return max(float(np.linalg.norm(pts.max(0) - pts.min(0))), 1e-9)


def shortest_arc(a: np.ndarray, b: np.ndarray, half_turn_axis: np.ndarray) -> np.ndarray:
    """The 3x3 rotation taking unit vector a to unit vector b by the smallest angle.

    For exactly opposite vectors the arc is not unique; the contract fixes it as a half turn
    about `half_turn_axis` (which must be perpendicular to a).
    """
    return shortest_arcs(np.asarray(a)[None], np.asarray(b)[None], np.asarray(half_turn_axis)[None])[0]


def shortest_arcs(a: np.ndarray, b: np.ndarray, half_turn_axes: np.ndarray) -> np.ndarray:
    """`shortest_arc` for (n, 3) rows at once; returns (n, 3, 3)."""
    v = np.cross(a, b)
    c = np.einsum("ij,ij->i", a, b)
    s2 = np.einsum("ij,ij->i", v, v)  # sin^2 of the angle
    vx = np.zeros((len(v), 3, 3))
    vx[:, 0, 1], vx[:, 0, 2] = -v[:, 2], v[:, 1]
    vx[:, 1, 0], vx[:, 1, 2] = v[:, 2], -v[:, 0]
    vx[:, 2, 0], vx[:, 2, 1] = -v[:, 1], v[:, 0]
    general = s2 >= 1e-24
    # 1 / (1 + c) written as (1 - c) / sin^2: no cancellation near opposite directions.
    factor = np.where(general, (1.0 - c) / np.where(general, s2, 1.0), 0.0)
    out = np.eye(3) + vx + (vx @ vx) * factor[:, None, None]
    opposite = ~general & (c <= 0)
    if opposite.any():
        k = half_turn_axes[opposite] / np.linalg.norm(half_turn_axes[opposite], axis=1)[:, None]
        out[opposite] = 2.0 * k[:, :, None] * k[:, None, :] - np.eye(3)
    out[~general & (c > 0)] = np.eye(3)
    return out


def rotation_xyz(degrees: np.ndarray) -> np.ndarray:
    """R = Rz(z) * Ry(y) * Rx(x) for (..., 3) degree triples; returns (..., 3, 3)."""
    rad = np.radians(np.asarray(degrees, dtype=np.float64))
    cx, cy, cz = np.cos(rad[..., 0]), np.cos(rad[..., 1]), np.cos(rad[..., 2])
    sx, sy, sz = np.sin(rad[..., 0]), np.sin(rad[..., 1]), np.sin(rad[..., 2])
    out = np.empty(rad.shape[:-1] + (3, 3))
    out[..., 0, 0] = cz * cy
    out[..., 0, 1] = cz * sy * sx - sz * cx
    out[..., 0, 2] = cz * sy * cx + sz * sx
    out[..., 1, 0] = sz * cy
    out[..., 1, 1] = sz * sy * sx + cz * cx
    out[..., 1, 2] = sz * sy * cx - cz * sx
    out[..., 2, 0] = -sy
    out[..., 2, 1] = cy * sx
    out[..., 2, 2] = cy * cx
    return out


def rigid_inverse(m: np.ndarray) -> np.ndarray:
    """Inverse of (..., 4, 4) rigid transforms (rotation + translation)."""
    r = m[..., :3, :3]
    t = m[..., :3, 3]
    out = np.zeros_like(m)
    rt = np.swapaxes(r, -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t)
    out[..., 3, 3] = 1.0
    return out


def derive_tails(rig: Rig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(parents, heads, tails) by the contract's rules (`rigc.bones`), as arrays."""
    heads, tails = derive_heads_tails(rig)
    parents = np.array([j.parent for j in rig.joints], dtype=np.int64)
    return (
        parents,
        np.array(heads, dtype=np.float64).reshape(-1, 3),
        np.array(tails, dtype=np.float64).reshape(-1, 3),
    )


def compute_skeleton(rig: Rig) -> Skeleton:
    """Heads, tails, frames (with roll) and offset matrices of a validated rig."""
    parents, heads, tails = derive_tails(rig)
    n = len(parents)
    vecs = tails - heads
    lengths = np.linalg.norm(vecs, axis=1)
    dirs = vecs / np.maximum(lengths, _EPS)[:, None]
    depth = np.zeros(n, dtype=np.int64)
    for i in range(n):  # parents first
        if parents[i] >= 0:
            depth[i] = depth[parents[i]] + 1
    rolls = rotation_xyz(np.array([[0.0, j.roll, 0.0] for j in rig.joints]).reshape(-1, 3))
    frames = np.zeros((n, 3, 3))
    # Level by level (all joints of one depth at once): a frame needs its parent's frame.
    for level in range(int(depth.max(initial=0)) + 1):
        idx = np.flatnonzero(depth == level)
        if level == 0:
            unrolled = shortest_arcs(
                np.broadcast_to([0.0, 1.0, 0.0], (len(idx), 3)),
                dirs[idx],
                np.broadcast_to([1.0, 0.0, 0.0], (len(idx), 3)),
            )
        else:
            p = parents[idx]
            unrolled = shortest_arcs(dirs[p], dirs[idx], frames[p][:, :, 0]) @ frames[p]
        frames[idx] = unrolled @ rolls[idx]
    rest_world = np.zeros((n, 4, 4))
    rest_world[:, :3, :3] = frames
    rest_world[:, :3, 3] = heads
    rest_world[:, 3, 3] = 1.0
    offsets = rest_world.copy()
    has_parent = parents >= 0
    offsets[has_parent] = rigid_inverse(rest_world[parents[has_parent]]) @ rest_world[has_parent]
    return Skeleton(parents, heads, tails, lengths, rest_world, offsets, depth)


def pose_arrays(rig: Rig, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
    """(rotations in degrees (J, 3), root translate (3,)) of a pose."""
    return np.array(pose.rotations, dtype=np.float64).reshape(-1, 3), np.array(pose.translate)


def posed_local(skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray) -> np.ndarray:
    """Joint-local posed transforms O_i * S_i (root: Tr(t) * O_0 * S_0), (J, 4, 4).

    These are what a SkelAnimation authors: full local transforms replacing the rest pose.
    """
    n = len(skel.parents)
    s = np.zeros((n, 4, 4))
    s[:, :3, :3] = rotation_xyz(rotations_deg)
    s[:, 3, 3] = 1.0
    local = skel.offsets @ s
    roots = skel.parents < 0
    local[roots, :3, 3] += translate
    return local


def posed_world(skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray) -> np.ndarray:
    """SC_i = SC_parent * O_i * S_i for every joint, (J, 4, 4)."""
    local = posed_local(skel, rotations_deg, translate)
    world = np.empty_like(local)
    for i, p in enumerate(skel.parents):  # parents first
        world[i] = local[i] if p < 0 else world[p] @ local[i]
    return world


def skinning_transforms(skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray) -> np.ndarray:
    """T_i = SC_i * OC_i^-1, (J, 4, 4): the matrix moving a rest vertex bound to joint i."""
    return posed_world(skel, rotations_deg, translate) @ rigid_inverse(skel.rest_world)


def apply_skinning(transforms: np.ndarray, joint_of_vertex: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Move rest points by their joint's transform; one matrix product per joint, not per vertex."""
    points = np.asarray(points, dtype=np.float64)
    out = np.empty_like(points)
    order = np.argsort(joint_of_vertex, kind="stable")
    sorted_joints = joint_of_vertex[order]
    starts = np.searchsorted(sorted_joints, np.arange(len(transforms) + 1))
    for j in range(len(transforms)):
        idx = order[starts[j] : starts[j + 1]]
        if len(idx):
            m = transforms[j]
            out[idx] = points[idx] @ m[:3, :3].T + m[:3, 3]
    return out


def pose_skinning(rig: Rig, skel: Skeleton, pose: Pose) -> np.ndarray:
    """Skinning transforms T_i of a named pose of a rig."""
    rot, trans = pose_arrays(rig, pose)
    return skinning_transforms(skel, rot, trans)
