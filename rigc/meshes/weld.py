"""Merging vertices: exact duplicates, or every vertex closer than `weld` to another.

Exact duplicates: positions (with -0.0 made 0.0) are sorted by their projection on a fixed
irrational direction and neighbours compared bit for bit; if two different positions share a
projection, a lexicographic sort is used instead. The unique positions come out in that
order ("key order"), which depends on the positions only, never on the order of the file's
vertices.

Welding (`weld` > 0, model units): the clusters are the connected components of the graph
joining every two unique positions closer than `weld` (single linkage). That is exactly the
guarantee "any two vertices closer than weld end up as one vertex", and a property of the set
of positions, so it cannot depend on vertex order. Found with a grid of cubic cells of side
weld (a hair more, against rounding): two points closer than weld differ by at most one cell
along each axis, so every such pair lies in one cell or in two neighbouring cells; each cell is
compared with itself and its 13 "forward" neighbours (the other 13 are covered from the other
side). Cells are keyed by a linear packing of their integer coordinates (exact when the grid
fits 63 bits, a linear hash modulo 2**64 otherwise: colliding cells only add candidate pairs,
and neighbour lookups stay exact because the packing is linear). Candidate pairs are tested
with the exact distance. Components come from vectorized union-find (hooking on the smaller
label, then pointer jumping), labelled by their smallest member in key order. A cluster's
position is the mean of its distinct member positions, summed in key order (deterministic).

Single linkage can chain: with a weld as long as the mesh's edges, whole faces collapse. The
caller drops them (rigc.meshes.hygiene), and a weld whose cells would hold so many vertices
that the pair count explodes is refused up front.
"""

from __future__ import annotations

import numpy as np

from rigc.meshes.base import fail
from rigc.meshes.measure import column_bounds, matmul

MAX_WELD_PAIRS = 60_000_000
_OFFSETS = [
    (dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) if (dx, dy, dz) > (0, 0, 0)
]
# A fixed direction with no rational relation between its components (powers of the plastic
# number, normalised): projecting on it orders positions by content only, and two different
# positions almost never project to the same float; when they do, the exact order is used.
_KEY_DIRECTION = np.array([0.7548776662466927, 0.5698402909980532, 0.3247179572447460])


def unique_positions(v: np.ndarray, group: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(labels (N,), representative (K,)): label of each vertex among the K distinct positions
    (within its `group`, when given: equal positions of two groups stay two), and for each
    distinct position the smallest vertex index holding it. Order: key order (by group first)."""
    v = np.ascontiguousarray(v + 0.0)  # -0.0 -> 0.0
    bits = v.view(np.uint64).reshape(-1, 3)
    g = None if group is None else np.asarray(group, dtype=np.int64)
    key = matmul(v, _KEY_DIRECTION)
    order = np.lexsort((key, g)) if g is not None else np.argsort(key)

    def same_group(order, out):  # without groups every vertex is in one: nothing to compare
        if g is not None:
            gs = g[order]
            out &= gs[1:] == gs[:-1]
        return out

    def same_rows(order):
        rows = bits[order]
        same = (rows[1:, 0] == rows[:-1, 0]) & (rows[1:, 1] == rows[:-1, 1]) & (rows[1:, 2] == rows[:-1, 2])
        return same_group(order, same)

    same = same_rows(order)
    ks = key[order]
    if same_group(order, (ks[1:] == ks[:-1]) & ~same).any():  # two positions share a key
        columns = (bits[:, 2], bits[:, 1], bits[:, 0])
        order = np.lexsort(columns if g is None else (*columns, g))
        same = same_rows(order)
    new = np.concatenate(([True], ~same))
    gid = np.cumsum(new) - 1
    labels = np.empty(len(v), dtype=np.int64)
    labels[order] = gid
    rep = np.minimum.reduceat(order, np.flatnonzero(new))  # smallest vertex index per position
    return labels, rep


def components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected components of n nodes with edges (a[k], b[k]): each node's smallest member."""
    parent = np.arange(n, dtype=np.int64)
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    while len(a):
        pa, pb = parent[a], parent[b]
        live = pa != pb
        if not live.any():
            break
        if not live.all():  # all are, the first time round on a mesh: 0.77x the time without the copies
            a, b, pa, pb = a[live], b[live], pa[live], pb[live]
        lo = np.minimum(pa, pb)
        hi = np.maximum(pa, pb)
        np.minimum.at(parent, hi, lo)  # hook each root on the smallest root it touches
        while True:  # pointer jumping until every node points at a root
            nxt = parent[parent]
            if np.array_equal(nxt, parent):
                break
            parent = nxt
    return parent


def close_pairs(p: np.ndarray, weld: float, max_pairs: int = MAX_WELD_PAIRS) -> tuple[np.ndarray, np.ndarray]:
    """All pairs (i < j or i > j, each pair once, in no particular order) of rows of p closer
    than weld; refused (a MeshFileError) when the grid below would compare more than
    `max_pairs` candidate pairs.

    First tried along one axis (`_projected_pairs`): when that proves the grid would not be
    refused and finds few candidates, its pairs are the answer (the same set); else the grid.
    """
    k = len(p)
    if k < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    cell = weld * (1.0 + 2.0**-20)
    lo, hi = column_bounds(p)
    # floor((p - lo) / cell) is monotone in p, so its largest value is that of the upper corner
    if np.floor((hi - lo) / cell).max() >= 2.0**52:
        raise fail(
            f"weld {weld:g} is too small for coordinates this large (up to {np.abs(p).max():g}); "
            "leave weld out to merge only exact duplicates"
        )
    projected = _projected_pairs(p, weld, cell, lo, hi, max_pairs)
    if projected is not None:
        return projected
    q = np.floor((p - lo) / cell).astype(np.int64) + 1
    dims = q.max(axis=0) + 2
    d1, d2 = np.uint64(dims[1]), np.uint64(dims[2])
    with np.errstate(over="ignore"):
        key = (q[:, 0].astype(np.uint64) * d1 + q[:, 1].astype(np.uint64)) * d2 + q[:, 2].astype(np.uint64)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    new = np.concatenate(([True], ks[1:] != ks[:-1]))
    bstart = np.flatnonzero(new)
    bcount = np.diff(np.concatenate((bstart, [k])))
    bkey = ks[bstart]

    jobs = []
    multi = np.flatnonzero(bcount >= 2)
    total = int((bcount[multi] * bcount[multi]).sum())
    jobs.append((bstart[multi], bcount[multi], bstart[multi], bcount[multi], True))
    for dx, dy, dz in _OFFSETS:
        with np.errstate(over="ignore"):
            delta = (np.int64(dx) * np.int64(dims[1]) + np.int64(dy)) * np.int64(dims[2]) + np.int64(dz)
            target = bkey + np.array(delta).astype(np.uint64)
        pos = np.searchsorted(bkey, target)
        pos_c = np.minimum(pos, len(bkey) - 1)
        hit = np.flatnonzero(bkey[pos_c] == target)
        b = pos_c[hit]
        total += int((bcount[hit] * bcount[b]).sum())
        jobs.append((bstart[hit], bcount[hit], bstart[b], bcount[b], False))
    if total > max_pairs:
        raise fail(
            f"weld {weld:g} is too large for this mesh: up to {int(bcount.max()):,} vertices fall "
            f"within one weld-sized cell; use a weld well below the mesh's smallest feature"
        )
    out_i, out_j = [], []
    w2 = weld * weld
    for sa, ca, sb, cb, same in jobs:
        if len(sa) == 0:
            continue
        rep = ca * cb
        n = int(rep.sum())
        base = np.arange(n) - np.repeat(np.cumsum(rep) - rep, rep)
        cbr = np.repeat(cb, rep)
        i = np.repeat(sa, rep) + base // cbr
        j = np.repeat(sb, rep) + base % cbr
        if same:
            keep = i < j
            i, j = i[keep], j[keep]
        i, j = order[i], order[j]
        d = p[i] - p[j]
        close = np.einsum("ij,ij->i", d, d) < w2
        out_i.append(i[close])
        out_j.append(j[close])
    if not out_i:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(out_i), np.concatenate(out_j)


def _projected_pairs(p, weld, cell, lo, hi, max_pairs) -> tuple[np.ndarray, np.ndarray] | None:
    """`close_pairs` by one sort along _KEY_DIRECTION, or None when the grid must decide.

    The trick: a unit direction shortens every distance, so two points closer than weld have
    projections closer than weld (plus a bound on the rounding of the projections), and so do
    two points in neighbouring grid cells at 2 sqrt 3 cells (their farthest apart). In sorted
    projections the pairs within that width are counted with one `searchsorted`: the count
    bounds the grid's candidate count (at most N + 2 x the pairs), so above `max_pairs` the
    grid runs (and refuses, as before: this never answers where it would refuse). Otherwise
    those pairs are the candidates (a superset of the close ones), each tested with the grid's
    own exact distance test, so the result is the same set of pairs.
    Why: the hygiene merges float noise (1e-9 of the mesh's size) on every mesh part, where
    measured on a 25k-vertex part (side by side, medians): 0.9 ms instead of the grid's 11.3 ms
    (the noise is far below the spacing of vertices: no candidate, or a handful).
    """
    n = len(p)
    # |computed - exact| of a projection is below 3 ulp of the point's norm; 16 ulp of the
    # largest norm on each side covers both ends of a difference and its own rounding
    slack = 16 * 2.0**-52 * float(np.sqrt(3.0) * np.abs(np.stack([lo, hi])).max())
    key = matmul(p, _KEY_DIRECTION)
    # the hygiene's distinct positions come sorted by this very key (`unique_positions`)
    ascending = bool((key[1:] >= key[:-1]).all())
    order = np.arange(n) if ascending else np.argsort(key, kind="stable")
    ks = key if ascending else key[order]
    width = 2.0 * np.sqrt(3.0) * cell * (1.0 + 2.0**-30) + slack  # > weld + slack
    within = np.searchsorted(ks, ks + width, side="right") - np.arange(n) - 1
    total = int(within.sum())
    if n + 2 * total > max_pairs or total > 4 * n:
        return None  # the grid might refuse, or a real weld has many candidates: the grid decides
    rows = np.flatnonzero(within)
    count = within[rows]
    i = np.repeat(rows, count)
    j = i + 1 + (np.arange(total) - np.repeat(np.cumsum(count) - count, count))
    i, j = order[i], order[j]
    d = p[i] - p[j]
    close = np.einsum("ij,ij->i", d, d) < weld * weld
    return i[close], j[close]


def merge_vertices(v: np.ndarray, weld: float | None, group: np.ndarray | None = None):
    """Cluster vertices (within their `group` only, when given). Returns (labels (N,) cluster
    per vertex, positions (K, 3), first (K,) smallest vertex index in each cluster, the number
    of distinct positions before welding)."""
    labels, rep = unique_positions(v, group)
    positions = v[rep]
    positions += 0.0  # -0.0 -> 0.0, in place (one (K, 3) array, not two)
    first = rep
    distinct = len(positions)
    if weld is None or len(positions) < 2:
        return labels, positions, first, distinct
    i, j = close_pairs(positions, float(weld))
    if group is not None and len(i):
        g = np.asarray(group)[rep]
        keep = g[i] == g[j]
        i, j = i[keep], j[keep]
    if len(i) == 0:
        return labels, positions, first, distinct
    root = components(len(positions), i, j)
    roots, cid = np.unique(root, return_inverse=True)  # roots ascend: clusters in key order
    counts = np.bincount(cid)
    merged = np.stack([np.bincount(cid, weights=positions[:, a]) for a in range(3)], axis=1) / counts[:, None]
    merged = np.where(counts[:, None] == 1, positions[roots], merged)  # singletons stay bit-exact
    new_first = np.full(len(roots), len(v), dtype=np.int64)
    np.minimum.at(new_first, cid, first)
    return cid[labels], merged, new_first, distinct
