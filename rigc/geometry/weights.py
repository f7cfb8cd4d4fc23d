"""Smooth skinning weights from the seams' distance fields.

Per blending seam (ancestor a, descendant c) with band width w and parent share s, the
two-joint crossfade's weight of c at signed distance x from the seam (x > 0 on c's side) is
t(x) = smoothstep((x + s w) / w): 0 at s w into the parent, 1 at (1 - s) w into the child,
with zero slope at both band ends (no crease where the band stops). With s = 0 (the default
wherever the band fits on the child) the parent stays exactly rigid and the seam vertices stay
on the parent, as under the rigid rule: rigid mode is the limit w -> 0.

Several fields at one vertex (a junction of three parts; a short bone inside two bands): every
field gives its other joint o the odds t_o / (1 - t_o) against the vertex's rigid joint r
(odds 1), and the weights are the normalized odds. One field gives back exactly the crossfade;
n equal fields share evenly; a field whose other joint does not blend with r (a sibling) is
ignored. Then the 4 largest are kept and renormalized.
"""

from __future__ import annotations

import numpy as np

from rigc.geometry.fields import Fields
from rigc.geometry.skinning import Influences

MAX_INFLUENCES = 4
MIN_WEIGHT = 1e-5  # a smaller weight moves a vertex by less than 1e-5 of its joint's motion; Blender
# 5.0's USD importer skips such weights (seen: 2.5e-6 on the biped), so every output agrees


def smoothstep(u: np.ndarray) -> np.ndarray:
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _field_odds(
    fields: Fields, pairs: np.ndarray, width: np.ndarray, share: np.ndarray, rigid: np.ndarray, n_joints: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertex, other joint, odds) per (vertex, joint) a field reaches, the largest odds where
    several fields name the same joint; only joints that blend with the vertex's rigid joint."""
    pair, side = fields.field // 2, fields.field % 2
    vert = fields.vertex
    w = width[pairs[pair, 1]]
    s = share[pairs[pair, 1]]
    child_t = smoothstep(np.where(side == 1, fields.dist, -fields.dist) / w + s)
    other = np.where(side == 1, pairs[pair, 0], pairs[pair, 1])
    t_other = np.where(side == 1, 1.0 - child_t, child_t)
    r = rigid[vert]
    pair_keys = np.sort(
        np.minimum(pairs[:, 0], pairs[:, 1]) * n_joints + np.maximum(pairs[:, 0], pairs[:, 1])
    )
    q = np.minimum(r, other) * n_joints + np.maximum(r, other)
    partner = pair_keys[np.searchsorted(pair_keys, q).clip(max=len(pair_keys) - 1)] == q
    keep = partner & (other != r) & (t_other > 0)
    vert, other, t_other = vert[keep], other[keep], t_other[keep]
    odds = t_other / np.maximum(1.0 - t_other, 1e-12)
    key = vert * n_joints + other
    order = np.argsort(key, kind="stable")  # one key, then each run's largest odds: 2x a lexsort
    key, odds = key[order], odds[order]
    first = np.flatnonzero(np.r_[True, key[1:] != key[:-1]]) if len(key) else np.zeros(0, dtype=np.int64)
    best = np.maximum.reduceat(odds, first) if len(first) else odds
    return key[first] // n_joints, key[first] % n_joints, best


def _heaviest_first(vertex: np.ndarray, weight: np.ndarray, joint: np.ndarray) -> np.ndarray:
    """The order of np.lexsort((joint, -weight, vertex)): by vertex, heaviest first, ties by
    joint. As one sort of an int64 key (vertex, dense rank of -weight, joint) after a sort of
    the weights: a 3-key lexsort is three indirect stable sorts, 11 ms of the 100k smooth bench
    rig's 54k candidate influences, 5 ms so."""
    _, rank = np.unique(-weight, return_inverse=True)
    n_rank = np.int64(max(len(rank), 1))
    n_joint = np.int64(int(joint.max(initial=0)) + 1)
    if (int(vertex.max(initial=0)) + 1) * int(n_rank) * int(n_joint) >= 1 << 62:
        return np.lexsort((joint, -weight, vertex))
    return np.argsort((vertex * n_rank + rank) * n_joint + joint)


def smooth_weights(
    fields: Fields,
    pairs: np.ndarray,
    rigid_joint: np.ndarray,
    width: np.ndarray,
    share: np.ndarray,
    n_joints: int,
) -> Influences:
    """Up to 4 influences per vertex, heaviest first (ties: lower joint), weights > 0 summing to
    1 in float32 (the largest absorbs the rounding), padded with (joint 0, weight 0); a vertex
    that no field reaches is exactly (rigid joint, 1.0). `width` and `share` are per joint
    (`default_blend`); the child joint's entry applies to its seams. As many columns as some
    vertex uses (USD's elementSize, at most 4), made at that width rather than cut from 4
    afterwards (3 ms of copies at 100k).

    Past the first pass over the mesh, the arrays are the band's (rows of the blended vertices,
    not of every vertex) and the sorts have one key (`_heaviest_first`): 27 -> 11 ms on the
    100k smooth bench rig (27k blended vertices), 223 -> 82 ms at 1M."""
    rigid = np.asarray(rigid_joint, dtype=np.int64)
    n = len(rigid)
    k = MAX_INFLUENCES
    if len(fields.field) == 0 or len(pairs) == 0:
        return Influences(rigid.astype(np.int32).reshape(-1, 1), np.ones((n, 1), dtype=np.float32))
    vert, other, odds = _field_odds(fields, pairs, width, share, rigid, n_joints)  # sorted by vertex
    blended = vert[np.r_[True, vert[1:] != vert[:-1]]] if len(vert) else vert
    # from here on in rows of `blended` (the band), not of the mesh
    cv = np.concatenate([np.arange(len(blended)), np.searchsorted(blended, vert)])
    cj = np.concatenate([rigid[blended], other])
    co = np.concatenate([np.ones(len(blended)), odds])
    total = np.zeros(len(blended))
    np.add.at(total, cv, co)
    cw = co / total[cv]
    keep = cw >= MIN_WEIGHT
    cv, cj, cw = cv[keep], cj[keep], cw[keep]
    order = _heaviest_first(cv, cw, cj)
    cv, cj, cw = cv[order], cj[order], cw[order]
    starts = np.flatnonzero(np.r_[True, cv[1:] != cv[:-1]])
    rank = np.arange(len(cv)) - np.repeat(starts, np.diff(np.r_[starts, len(cv)]))
    keep = rank < k
    cv, cj, cw, rank = cv[keep], cj[keep], cw[keep], rank[keep]
    dense = np.zeros((len(blended), k))
    joints = np.zeros((len(blended), k), dtype=np.int32)
    dense[cv, rank] = cw
    joints[cv, rank] = cj
    dense /= dense.sum(axis=1, keepdims=True)
    w32 = dense.astype(np.float32)
    # the first (largest) weight absorbs the float32 rounding, so each row sums to 1 in float32
    w32[:, 0] = np.float32(1.0) - w32[:, 1:].sum(axis=1, dtype=np.float32)
    used = max(1, int((w32 > 0).sum(axis=1).max(initial=1)))
    indices = np.zeros((n, used), dtype=np.int32)
    weights = np.zeros((n, used), dtype=np.float32)
    indices[:, 0] = rigid
    weights[:, 0] = 1.0
    indices[blended] = joints[:, :used]
    weights[blended] = w32[:, :used]
    return Influences(indices, weights)
