"""Bone frames and posing, as the contract defines them (column vectors, 4x4 matrices).

- W_i = OC_i: rest world transform of bone i (rotation = its frame, translation = its head).
- O_i = W_parent^-1 * W_i: the offset matrix (local rest transform).
- Posed local = O_i * S_i with S_i = Tr(tx, ty, tz) * Rz(z) * Ry(y) * Rx(x) (a sliding joint's
  translation along its own local axes; zero for every other joint); the root also gets its
  translate on the left, in model axes. SC_i = SC_parent * O_i * S_i, and a vertex bound to i moves by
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
        _explicit_frames(rig, idx, frames)
    rest_world = np.zeros((n, 4, 4))
    rest_world[:, :3, :3] = frames
    rest_world[:, :3, 3] = heads
    rest_world[:, 3, 3] = 1.0
    offsets = rest_world.copy()
    has_parent = parents >= 0
    offsets[has_parent] = rigid_inverse(rest_world[parents[has_parent]]) @ rest_world[has_parent]
    return Skeleton(parents, heads, tails, lengths, rest_world, offsets, depth)


def _explicit_frames(rig: Rig, idx: np.ndarray, frames: np.ndarray) -> None:
    """Replace the derived frames of the joints in `idx` that give `frame: {x, y}` (unit model
    directions, checked orthogonal by the front end): columns x, y, x cross y. Their children
    derive from these frames by the usual shortest arc (they are computed a level later)."""
    for i in idx.tolist():
        given = rig.joints[i].frame
        if given is not None:
            x, y = np.array(given[0], dtype=np.float64), np.array(given[1], dtype=np.float64)
            frames[i] = np.column_stack([x, y, np.cross(x, y)])


def pose_arrays(pose: Pose) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(rotations in degrees (J, 3), root translate (3,), slides (J, 3) model units along each
    joint's local axes or None when no joint slides) of a pose."""
    slides = np.array(pose.slides, dtype=np.float64).reshape(-1, 3) if pose.slides else None
    return np.array(pose.rotations, dtype=np.float64).reshape(-1, 3), np.array(pose.translate), slides


def posed_local(
    skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray, slides: np.ndarray | None = None
) -> np.ndarray:
    """Joint-local posed transforms O_i * S_i (root: Tr(t) * O_0 * S_0), (J, 4, 4), with
    S_i = Tr(slides_i) * R_i (`slides`: (J, 3) model units along local X, Y, Z, or None).

    These are what a SkelAnimation authors: full local transforms replacing the rest pose.
    """
    n = len(skel.parents)
    s = np.zeros((n, 4, 4))
    s[:, :3, :3] = rotation_xyz(rotations_deg)
    s[:, 3, 3] = 1.0
    if slides is not None:
        s[:, :3, 3] = slides
    local = skel.offsets @ s
    roots = skel.parents < 0
    local[roots, :3, 3] += translate
    return local


def posed_world(
    skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray, slides: np.ndarray | None = None
) -> np.ndarray:
    """SC_i = SC_parent * O_i * S_i for every joint, (J, 4, 4)."""
    local = posed_local(skel, rotations_deg, translate, slides)
    world = np.empty_like(local)
    for i, p in enumerate(skel.parents):  # parents first
        world[i] = local[i] if p < 0 else world[p] @ local[i]
    return world


def skinning_transforms(
    skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray, slides: np.ndarray | None = None
) -> np.ndarray:
    """T_i = SC_i * OC_i^-1, (J, 4, 4): the matrix moving a rest vertex bound to joint i."""
    return posed_world(skel, rotations_deg, translate, slides) @ rigid_inverse(skel.rest_world)


def pose_skinning(skel: Skeleton, pose: Pose) -> np.ndarray:
    """Skinning transforms T_i of a pose."""
    return skinning_transforms(skel, *pose_arrays(pose))
