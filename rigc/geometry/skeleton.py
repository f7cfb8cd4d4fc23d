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

from rigc.geometry.transforms import half_turn_rows, matmul, rigid_inverse, rotation_xyz, shortest_arcs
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
    depth_of: list[int] = []
    for p in parents.tolist():  # parents first
        depth_of.append(depth_of[p] + 1 if p >= 0 else 0)
    depth = np.array(depth_of, dtype=np.int64)
    rolls = rotation_xyz(np.array([[0.0, j.roll, 0.0] for j in rig.joints]).reshape(-1, 3))
    frames = np.zeros((n, 3, 3))
    # Every joint's arc from its parent's direction (the root's from +Y) in one call: an arc
    # needs the parent's frame only for exactly opposite directions (its half turn is about
    # the parent's X), so those few are redone level by level below. A long chain has a level
    # per joint, and one shortest_arcs call per level was ~20 numpy calls each (100k bench
    # centipede: skeleton 10 -> 2 ms); the rows are computed alike, so the frames are the same bits.
    has_parent = parents >= 0
    arc_from = np.where(has_parent[:, None], dirs[np.maximum(parents, 0)], [0.0, 1.0, 0.0])
    arcs = shortest_arcs(arc_from, dirs, np.broadcast_to([1.0, 0.0, 0.0], (n, 3)))
    opposite = np.flatnonzero(has_parent & half_turn_rows(arc_from, dirs))
    explicit = np.array([j.frame is not None for j in rig.joints], dtype=bool)
    # Level by level (all joints of one depth at once): a frame needs its parent's frame.
    by_level = np.argsort(depth, kind="stable")  # ascending joint order within a level
    level_start = np.searchsorted(depth[by_level], np.arange(int(depth.max(initial=0)) + 2))
    for level in range(len(level_start) - 1):
        idx = by_level[level_start[level] : level_start[level + 1]]
        if level == 0:
            unrolled = arcs[idx]
        else:
            p = parents[idx]
            flip = opposite[depth[opposite] == level]
            if len(flip):
                fp = parents[flip]
                arcs[flip] = shortest_arcs(dirs[fp], dirs[flip], frames[fp][:, :, 0])
            # Under an explicit frame the arc starts from that frame's +Y, which need not be the
            # parent's direction: so the child's +Y still points from its head to its tail.
            after_given = idx[explicit[p]]
            if len(after_given):
                fp = parents[after_given]
                arcs[after_given] = shortest_arcs(frames[fp][:, :, 1], dirs[after_given], frames[fp][:, :, 0])
            unrolled = matmul(arcs[idx], frames[p])
        frames[idx] = matmul(unrolled, rolls[idx])
        if explicit[idx].any():
            _explicit_frames(rig, idx, frames)
    rest_world = np.zeros((n, 4, 4))
    rest_world[:, :3, :3] = frames
    rest_world[:, :3, 3] = heads
    rest_world[:, 3, 3] = 1.0
    offsets = rest_world.copy()
    offsets[has_parent] = matmul(rigid_inverse(rest_world[parents[has_parent]]), rest_world[has_parent])
    return Skeleton(parents, heads, tails, lengths, rest_world, offsets, depth)


def _explicit_frames(rig: Rig, idx: np.ndarray, frames: np.ndarray) -> None:
    """Replace the derived frames of the joints in `idx` that give `frame: {x, y}` (unit model
    directions, checked orthogonal by the front end): columns x, y, x cross y. Their children
    derive from these frames by the shortest arc from the frame's +Y (a level later)."""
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
    local = matmul(skel.offsets, s)
    roots = skel.parents < 0
    local[roots, :3, 3] += translate
    return local


def posed_world(
    skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray, slides: np.ndarray | None = None
) -> np.ndarray:
    """SC_i = SC_parent * O_i * S_i for every joint, (J, 4, 4): level by level (every joint of
    one depth at once), each product by `matmul` (the same bits on every machine)."""
    local = posed_local(skel, rotations_deg, translate, slides)
    world = local.copy()
    by_level = np.argsort(skel.depth, kind="stable")
    level_start = np.searchsorted(skel.depth[by_level], np.arange(1, int(skel.depth.max(initial=0)) + 2))
    for lo, hi in zip(level_start[:-1].tolist(), level_start[1:].tolist(), strict=True):
        idx = by_level[lo:hi]
        world[idx] = matmul(world[skel.parents[idx]], local[idx])
    return world


def skinning_transforms(
    skel: Skeleton, rotations_deg: np.ndarray, translate: np.ndarray, slides: np.ndarray | None = None
) -> np.ndarray:
    """T_i = SC_i * OC_i^-1, (J, 4, 4): the matrix moving a rest vertex bound to joint i."""
    return matmul(posed_world(skel, rotations_deg, translate, slides), rigid_inverse(skel.rest_world))


def pose_skinning(skel: Skeleton, pose: Pose) -> np.ndarray:
    """Skinning transforms T_i of a pose."""
    return skinning_transforms(skel, *pose_arrays(pose))
