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

from rigc.geometry.transforms import rigid_inverse, rotation_xyz, shortest_arcs
from rigc.meshes.measure import diagonal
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
        return diagonal(np.vstack([self.heads, self.tails]), floor=1e-9)


def compute_skeleton(rig: Rig) -> Skeleton:
    """Heads, tails, frames (with roll) and offset matrices of a validated rig."""
    parents = np.array([j.parent for j in rig.joints], dtype=np.int64)
    heads = np.array(rig.heads, dtype=np.float64).reshape(-1, 3)
    tails = np.array(rig.tails, dtype=np.float64).reshape(-1, 3)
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


def pose_arrays(pose: Pose) -> tuple[np.ndarray, np.ndarray]:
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


def pose_skinning(skel: Skeleton, pose: Pose) -> np.ndarray:
    """Skinning transforms T_i of a pose."""
    rot, trans = pose_arrays(pose)
    return skinning_transforms(skel, rot, trans)
