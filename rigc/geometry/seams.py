"""Seams of the unioned mesh: which joints' seams blend, where their seam vertices are, and how
wide each joint's smooth band is.

A seam vertex is shared by triangles of parts of several bones. Smooth skinning blends the two
joints of a seam over a band around it; this module decides which seams blend (`blend_pairs`),
and how wide each band is from the parts' own sizes (`seam_thickness`, `seam_spans`,
`default_blend`).

Which seams blend, and why (measured on the examples, see the README's skinning section):
- Only along the chain: the two joints are ancestor and descendant (usually parent and child;
  also an upper arm touching the chest past a short clavicle). Their relative motion is the
  joint's own rotation, which a blend spreads over the band.
- Never between siblings or cousins (two thighs, two clavicles): they move independently (in a
  walk, oppositely), so a blend would shear the band by the sum of both motions; their seam
  keeps the rigid rule, and each still blends with the parent they share.
- Only if the deeper joint is smooth: its `skinning` and `blend` govern "the seams of this
  joint", its seams with its ancestors.

Everything is numpy on plain arrays; loops run over joints and seams, never over vertices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.meshes.measure import unique_sorted
from rigc.model import Rig

TARGET_RATIO = 0.25  # largest change of band coordinate (distance / band width) along an edge


@dataclass(frozen=True)
class Seams:
    """The blending seams of a mesh: pairs (P, 2) [ancestor, descendant], sorted, and their
    seam vertices (`seed_vertex`, sorted by (pair, vertex); `seed_pair` names the pair)."""

    pairs: np.ndarray  # (P, 2) int64 joint indices
    seed_pair: np.ndarray  # (S,) int64 index into pairs
    seed_vertex: np.ndarray  # (S,) int64 vertex index

    def seeds_of(self, p: int) -> np.ndarray:
        """The seam vertices of pair p."""
        lo, hi = np.searchsorted(self.seed_pair, [p, p + 1])
        return self.seed_vertex[lo:hi]


def seam_vertex_parts(
    faces: np.ndarray, face_part: np.ndarray, part_bone: np.ndarray, n_vertices: int
) -> tuple[np.ndarray, np.ndarray]:
    """(vertex, part) pairs, sorted, for every vertex whose faces belong to several bones (a
    seam vertex): each part with a corner there.

    The seam vertices are found without a reduction: every corner writes its bone to its vertex
    (the last one wins), and a vertex is on a seam exactly when some corner's bone differs from
    what was written (2x faster than a min and a max by ufunc.at, 11 ms at 100k); only their
    corners go through the unique, so the O(F log F) part is on the seams alone. One pass over
    the mesh gives both the bones of each seam vertex (`seam_vertex_bones`) and the parts
    touching each seam (`seam_thickness`), which made a pass each (the 1M smooth bench rig:
    53 + 51 -> 45 + 24 ms; 100k 6.7 + 7.2 -> 5.2 + 3.4 ms).
    """
    corners = np.asarray(faces, dtype=np.int64).reshape(-1)
    part = np.asarray(face_part, dtype=np.int64)
    corner_bone = np.repeat(np.asarray(part_bone, dtype=np.int64)[part], 3)
    label = np.zeros(n_vertices, dtype=np.int64)
    label[corners] = corner_bone
    seam = np.zeros(n_vertices, dtype=bool)
    seam[corners[corner_bone != label[corners]]] = True
    at = np.flatnonzero(seam[corners])  # the seam vertices' corners; their parts by face
    n_parts = np.int64(len(part_bone))
    key = unique_sorted(corners[at] * n_parts + part[at // 3])
    return key // n_parts, key % n_parts


def seam_vertex_bones(
    vertex_parts: tuple[np.ndarray, np.ndarray], part_bone: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(vertex, bone) pairs, sorted, for every seam vertex, from `seam_vertex_parts`."""
    vertex, part = vertex_parts
    part_bone = np.asarray(part_bone, dtype=np.int64)
    n_bones = np.int64(int(part_bone.max(initial=0)) + 1)
    key = unique_sorted(vertex * n_bones + part_bone[part])
    return key // n_bones, key % n_bones


def is_ancestor(anc: np.ndarray, desc: np.ndarray, parents: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Elementwise: is anc a proper ancestor of desc? (a walk up from desc, one depth level per
    step, vectorized over the pairs: at most max-depth steps)."""
    x = np.asarray(desc, dtype=np.int64).copy()
    target = depth[anc]
    for _ in range(int(depth.max(initial=0))):
        up = depth[x] > target
        if not up.any():
            break
        x[up] = parents[x[up]]
    return (x == anc) & (depth[desc] > depth[anc])


def _seam_bone_pairs(vert: np.ndarray, bone: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(bone b1, bone b2, vertex) with b1 < b2 for every two bones meeting at a seam vertex,
    from the sorted (vertex, bone) table of `seam_vertex_bones`."""
    if len(vert) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    starts = np.flatnonzero(np.r_[True, vert[1:] != vert[:-1]])
    ends = np.r_[starts[1:], len(vert)]
    n_after = np.repeat(ends, ends - starts) - np.arange(len(vert)) - 1
    first = np.repeat(np.arange(len(vert)), n_after)
    second = first + 1 + (np.arange(len(first)) - np.repeat(np.cumsum(n_after) - n_after, n_after))
    return bone[first], bone[second], vert[first]  # the bones of a vertex are sorted: b1 < b2


def blend_pairs(
    seam_table: tuple[np.ndarray, np.ndarray], parents: np.ndarray, depth: np.ndarray, smooth: np.ndarray
) -> Seams:
    """The seams that blend (see the module's doc) and their seam vertices, from the mesh's
    (vertex, bone) seam table (`seam_vertex_bones`).

    `smooth` (J,) bool says which joints' seams blend; all True gives every ancestor-descendant
    seam (what `seam_thickness` and `seam_spans` measure)."""
    parents = np.asarray(parents, dtype=np.int64)
    depth = np.asarray(depth, dtype=np.int64)
    b1, b2, v = _seam_bone_pairs(*seam_table)
    deep = np.where(depth[b1] >= depth[b2], b1, b2)
    shallow = np.where(depth[b1] >= depth[b2], b2, b1)
    ok = np.asarray(smooth, dtype=bool)[deep] & is_ancestor(shallow, deep, parents, depth)
    n_joints = len(parents)
    keys = unique_sorted(shallow[ok] * n_joints + deep[ok])
    pairs = np.stack([keys // n_joints, keys % n_joints], axis=1)
    # the seam vertices of each pair: (b1, b2) keys looked up among the pairs' sorted keys
    pair_key = np.minimum(pairs[:, 0], pairs[:, 1]) * n_joints + np.maximum(pairs[:, 0], pairs[:, 1])
    order = np.argsort(pair_key)
    query = b1 * n_joints + b2
    where = np.searchsorted(pair_key[order], query).clip(max=max(len(pairs) - 1, 0))
    hit = pair_key[order][where] == query if len(pairs) else np.zeros(len(v), dtype=bool)
    seed_pair, seed_vertex = order[where[hit]], v[hit]
    k = np.lexsort((seed_vertex, seed_pair))
    return Seams(pairs, seed_pair[k], seed_vertex[k])


def seam_thickness(
    vertex_parts: tuple[np.ndarray, np.ndarray],
    part_bone: np.ndarray,
    part_thickness: np.ndarray,
    part_round: np.ndarray,
    seams: Seams,
    n_vertices: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(thickness (P, 2), round (P, 2)) of the given seams; column 0 is the ancestor's side,
    column 1 the descendant's.

    Thickness: that of the thickest of the side's bone's parts touching the seam (with a corner
    at one of its vertices), a part's thickness being 2 x volume / surface area of its own solid
    (`part_thickness`): the radius of the infinite cylinder with the same ratio. One formula for
    every shape, read off the solid, so scale and mesh parts need no case of their own: a long
    capsule gives about its radius, a sphere 2/3 r, a box about half its smallest side.

    Round: every part of the side's bone touching the seam is round (`part_round`: a capsule,
    cylinder or sphere), so a blend may bend it without denting a flat face. `vertex_parts`:
    `seam_vertex_parts` of the mesh."""
    is_seed = np.zeros(n_vertices, dtype=bool)
    is_seed[seams.seed_vertex] = True
    at = is_seed[vertex_parts[0]]  # seam vertices are the seeds' superset
    vp_vertex, vp_part = vertex_parts[0][at], vertex_parts[1][at]
    lo = np.searchsorted(vp_vertex, seams.seed_vertex, side="left")
    count = np.searchsorted(vp_vertex, seams.seed_vertex, side="right") - lo
    row = np.repeat(np.arange(len(seams.seed_vertex)), count)
    part = vp_part[np.repeat(lo, count) + (np.arange(len(row)) - np.repeat(np.cumsum(count) - count, count))]
    pair = seams.seed_pair[row]
    bone = np.asarray(part_bone, dtype=np.int64)[part]
    pairs = seams.pairs
    side = np.where(bone == pairs[pair, 1], 1, np.where(bone == pairs[pair, 0], 0, -1))
    ok = side >= 0
    thick = np.zeros((len(pairs), 2))
    np.maximum.at(thick, (pair[ok], side[ok]), np.asarray(part_thickness, dtype=np.float64)[part[ok]])
    round_ = np.ones((len(pairs), 2), dtype=bool)
    np.logical_and.at(round_, (pair[ok], side[ok]), np.asarray(part_round, dtype=bool)[part[ok]])
    return thick, round_


_GAP_ROUNDING = 16 * 2.0**-53  # |E - d^2| <= this x (|a|^2 + |b|^2) (E: `seam_spans`); about
# 9 u bounds it (two sums of three squares and a dot product, 3 u each; then a sum and a difference)


def seam_spans(
    points: np.ndarray, seams: Seams, joint_length: np.ndarray, need: np.ndarray | None = None
) -> np.ndarray:
    """(P, 2) span of each pair side (column 0 the ancestor's, 1 the descendant's): how far the
    side's bone reaches from this seam before another of its seams begins, the smallest
    distance from a vertex of this seam to one of the bone's other seams, or the bone's length
    if it has none. A band must end within it: past the next seam the grandchild's side knows
    nothing of this band, and the weight would jump there (a short clavicle carried 0.72 of the
    chest's weight onto the upper arm's seam when capped by bone length alone).

    A distance is the smallest E = (|a|^2 + |b|^2) - 2 a.b over the two seams' vertex pairs, on
    coordinates about the centre of the bone's seams (so the cancellation stays small), the dot
    product summed x, y, z in that order (not a BLAS product: the same bits on every machine),
    then sqrt(max(E, 0)).

    `need` (P, 2): the span is exact where it is below need (None: everywhere), and elsewhere
    at least need: a band of width w reads its sides' spans only through min(w, span), so with
    w as the need nothing changes. Then two seams whose bounding boxes are further apart than
    both sides' need (or bone length), E's rounding (at most `_GAP_ROUNDING` (|a|^2 + |b|^2))
    included, are not measured vertex by vertex: their boxes' distance stands in. Measured on
    the smooth bench centipedes, where most seams of a bone are several band widths apart:
    100k (120 bones, 1.2M vertex pairs) 14.6 -> 5.7 ms; 1M (360 bones, 16M pairs, 3.8M of them
    measured) 100 -> 36 ms, against every vertex pair of every two seams of a bone; the same
    bands, bit for bit (tests/test_smooth_speed.py)."""
    pts = np.asarray(points, dtype=np.float64)
    pairs = seams.pairs
    span = np.asarray(joint_length, dtype=np.float64)[pairs].copy()
    flat = span.reshape(-1)
    limit = flat.copy() if need is None else np.minimum(flat, np.asarray(need, dtype=np.float64).reshape(-1))
    seed_start = np.searchsorted(seams.seed_pair, np.arange(len(pairs) + 1))
    side_bone = pairs.reshape(-1)
    order = np.argsort(side_bone, kind="stable")
    order = order[np.diff(seed_start)[order // 2] > 0]  # a seam without vertices is no nearer
    bounds = np.flatnonzero(np.r_[True, side_bone[order][1:] != side_bone[order][:-1], True])
    groups = [order[lo:hi] for lo, hi in zip(bounds[:-1], bounds[1:], strict=True) if hi - lo > 1]
    groups = [g for g in groups if limit[g].max() > 0]  # the slots (2 pair + side) of a bone's seams
    if not groups:
        return span
    slots = np.concatenate(groups)
    lo_seed, n = seed_start[slots // 2], np.diff(seed_start)[slots // 2]
    first = np.cumsum(n) - n  # each set's first point
    p = pts[seams.seed_vertex[np.repeat(lo_seed - first, n) + np.arange(int(n.sum()))]]
    group_size = np.array([len(g) for g in groups])
    group_first = np.cumsum(group_size) - group_size  # each group's first set
    ends = np.r_[first[group_first[1:]], len(p)]
    centres = np.stack([p[a:b].copy().mean(axis=0) for a, b in zip(first[group_first], ends, strict=True)])
    set_group = np.repeat(np.arange(len(groups)), group_size)
    c = p - centres[np.repeat(set_group, n)]
    x, y, z = (np.ascontiguousarray(c[:, k]) for k in range(3))
    sq = x * x + y * y + z * z
    max_sq = np.maximum.reduceat(sq, first[group_first])
    box_lo, box_hi = np.minimum.reduceat(c, first, axis=0), np.maximum.reduceat(c, first, axis=0)
    # every two seams of a bone: (i, k) set indices, i < k, by group size
    i_all, k_all = [], []
    for size in np.unique(group_size).tolist():
        base = group_first[group_size == size][:, None]
        i, k = np.triu_indices(size, 1)
        i_all.append((base + i).reshape(-1))
        k_all.append((base + k).reshape(-1))
    i, k = np.concatenate(i_all), np.concatenate(k_all)
    near = np.maximum(np.maximum(box_lo[k] - box_hi[i], box_lo[i] - box_hi[k]), 0.0)
    # a lower bound of the pair's E, past every rounding in it and in the boxes' distance
    low = (near * near).sum(axis=1) * (1.0 - 2.0**-20) - 4.0 * _GAP_ROUNDING * max_sq[set_group[i]]
    reach = np.maximum(limit[slots[i]], limit[slots[k]])
    measure = np.flatnonzero((reach > 0) & (low < reach * reach * (1.0 + 2.0**-20)))
    d2 = low.copy()
    for m in measure.tolist():
        a, b = slice(first[i[m]], first[i[m]] + n[i[m]]), slice(first[k[m]], first[k[m]] + n[k[m]])
        dot = x[a][:, None] * x[b][None, :] + y[a][:, None] * y[b][None, :] + z[a][:, None] * z[b][None, :]
        d2[m] = (sq[a][:, None] + sq[b][None, :] - 2.0 * dot).min(initial=np.inf)
    gap = np.sqrt(np.where(d2 < 0.0, 0.0, d2))  # max(d2, 0.0), as a loop took it
    # two seams where the bone is the descendant both times and that meet are one place (their
    # bands combine): not each other's next seam (an arm at chest and clavicle had band 0)
    gap = np.where((slots[i] % 2 == 1) & (slots[k] % 2 == 1) & (gap == 0.0), np.inf, gap)
    best = np.full(len(slots), np.inf)
    np.minimum.at(best, i, gap)
    np.minimum.at(best, k, gap)
    flat[slots] = np.minimum(flat[slots], best)
    return span


def joint_bend(rig: Rig) -> np.ndarray:
    """(J,) the largest bend (degrees) each joint's dof allows about an axis across its bone
    (local x or z; y, the bone's own axis, is twist); 180 for a joint without dof."""
    out = np.zeros(len(rig.joints))
    for k, j in enumerate(rig.joints):
        for lim in (j.limits[0], j.limits[2]):
            if lim is not None:
                out[k] = max(out[k], abs(lim[0]), abs(lim[1]))
    return out


MIN_BLEND_SHARE = 0.1  # the narrowest band a given blend makes, as a share of the parts' thickness


def joint_blend(rig: Rig) -> np.ndarray:
    """(J,) the spec's `blend` per joint, NaN where it leaves the width to the parts' sizes."""
    return np.array([np.nan if j.blend is None else j.blend for j in rig.joints], dtype=np.float64)


def bend_factor(bend_degrees: np.ndarray) -> np.ndarray:
    """max(1, 3 tan(b / 2)): how much wider than its parts' size a band must be for a bend of b
    degrees not to fold its inside under linear blending.

    On the inner surface at distance r from the joint, the blended tangent's component along
    the limb is (1 - t) + t cos b - t' r sin b; with the smoothstep's steepest slope t' = 1.5 / w
    at t = 1/2 it turns back (a fold) once w < 3 r tan(b / 2). Without this factor the biped
    got 3,769 stretched-or-inverted triangles and 1,586 intersecting pairs, rigid 224 and 495.
    """
    b = np.radians(np.clip(np.asarray(bend_degrees, dtype=np.float64), 0.0, 170.0))
    return np.maximum(1.0, 3.0 * np.tan(b / 2.0))


def seam_width(
    pairs: np.ndarray,
    thickness: np.ndarray,
    joint_bend: np.ndarray,
    joint_blend: np.ndarray,
    scale: float = 1.5,
) -> np.ndarray:
    """(P,) each seam's band width before its sides' spans cut it (see `default_blend`). A
    given `blend` is at least MIN_BLEND_SHARE of the seam's thinner side: the refinement splits
    edges down to a quarter of the band, so the mesh grew as 1 / blend (5 bones, blend 1e-4:
    570k triangles; 1e-6 ran out of memory) for a band no thinner than a crease to the eye."""
    child = pairs[:, 1]
    given = np.asarray(joint_blend, dtype=np.float64)[child]
    thinner = thickness.min(axis=1)
    width = scale * thinner * bend_factor(np.asarray(joint_bend)[child])
    floor = MIN_BLEND_SHARE * np.where(np.isfinite(thinner), thinner, 0.0)
    return np.where(np.isfinite(given), np.maximum(given, floor), width)


def default_blend(
    pairs: np.ndarray,
    thickness: np.ndarray,
    span: np.ndarray,
    parent_round: np.ndarray,
    n_joints: int,
    joint_bend: np.ndarray,
    joint_blend: np.ndarray,
    scale: float = 1.5,
) -> tuple[np.ndarray, np.ndarray]:
    """(band width (J,), parent share (J,)) per joint from its seams: NaN width for a joint
    with no blending seam.

    - Width: the joint's `blend` where the spec gives one (`joint_blend`, NaN otherwise), else
      `scale` x the thinner side's thickness (the band lives on both parts and must not outgrow
      the thin one) x `bend_factor` of the largest bend the joint's dof allows.
    - Each side's reach stays within its span, so it ends by the bone's next seam, where another
      band starts (the weight reaches exactly 0 or 1 there, with zero slope: no crease).
    - Parent share (where the band sits): on the child, up to its span; only what does not fit
      spills onto the parent, up to the parent's span. The parent then stays exactly rigid
      wherever the bend allows, as in rigid mode (where the seam itself goes to the parent): a
      big part's broad face dragged along with a thin limb (a chest box with an arm) swings into
      the limb, and a parent shared by several children would be pulled several ways at once.
      Measured, this beat a symmetric band everywhere but at the quadruped's 125 degree knee,
      and the spill is what handles that one. It spills only onto a round parent
      (`parent_round` (P,)): a blend bends the parent's surface near the seam, which a tube
      takes as a bend but a box's flat face or corner takes as a dent (a palm box with a short
      finger at its corner, bent 40 degrees, had its corner pulled in by 4% of the model's
      size); there the band stays on the child, however short.
    Per joint: the smallest width and share over its seams.
    """
    width = seam_width(pairs, thickness, joint_bend, joint_blend, scale)
    child = pairs[:, 1]
    child_reach = np.minimum(width, span[:, 1])
    parent_reach = np.where(parent_round, np.minimum(width - child_reach, span[:, 0]), 0.0)
    width = child_reach + parent_reach
    share = np.where(width > 0, parent_reach / np.where(width > 0, width, 1.0), 0.0)
    out_w = np.full(n_joints, np.nan)
    out_s = np.zeros(n_joints)
    np.fmin.at(out_w, child, width)
    s = np.full(n_joints, np.inf)
    np.minimum.at(s, child, share)
    seen = np.isfinite(s)
    out_s[seen] = s[seen]
    return out_w, out_s
