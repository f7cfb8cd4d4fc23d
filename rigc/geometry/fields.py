"""Distance fields around blending seams: how far each vertex near a seam is from it.

Every blending seam (pair p = [ancestor, descendant], see rigc.geometry.seams) has two fields:
field 2p + 0 on the ancestor's side, 2p + 1 on the descendant's. A field holds, for the
vertices of its side's bone (`home`) within its reach, the Euclidean distance to the nearest
vertex of the seam, and which seam vertex that is (`source`).

Why this distance: it is what the weights need (a falloff from the seam), it never jumps to
another bone (only the side bone's own vertices are measured), and it is exact and cheap: per
field, a bounding-box cut of the bone's vertices, then a brute force against the seam's few
hundred vertices by one matrix product per block. The prototype propagated the same distance
along the mesh by a multi-source relaxation (about 50 rounds of merges over the band): measured
on the 1M-triangle bench rig, 3.85 s for its weights there against 0.47 s for these fields here
(bench/skinning.py; 0.13 to 0.21 s with one BLAS thread, see `seam_fields`); on the biped's union the two agree on every entry within 3% of a band
width (the prototype's fields were exact along the mesh; this differs only where a part folds
back towards its own seam, which no example has).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.geometry.seams import Seams

_BLOCK = 1 << 22  # distance-table entries per block of the brute force
_VERTEX_KEY = np.int64(1 << 32)  # (field, vertex) packed in one int64: vertex ids < 2^32


@dataclass(frozen=True)
class Fields:
    """Field entries sorted by (field, vertex)."""

    field: np.ndarray  # (E,) int64: 2 pair + side
    vertex: np.ndarray  # (E,) int64
    dist: np.ndarray  # (E,) float64 model units
    source: np.ndarray  # (E,) int64: the nearest seam vertex

    @classmethod
    def empty(cls) -> Fields:
        none = np.zeros(0, dtype=np.int64)
        return cls(none, none, np.zeros(0), none)

    def subset(self, keep: np.ndarray) -> Fields:
        return Fields(self.field[keep], self.vertex[keep], self.dist[keep], self.source[keep])


def bone_vertices(
    joint_of_vertex: np.ndarray, seam_vertex: np.ndarray, seam_bone: np.ndarray, n_bones: int
) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, starts (J + 1,)): the vertices on faces of bone b are
    vertices[starts[b]:starts[b + 1]], ascending. A vertex off every seam has one bone, its
    rigid joint; a seam vertex has the bones `seam_vertex_bones` lists (sorted by vertex, then
    bone). The (vertex, bone) pairs are laid out in vertex order by counts (no sort), so
    `vertices_by_bone` needs only a stable sort by bone."""
    n = len(joint_of_vertex)
    seam_vertex = np.asarray(seam_vertex, dtype=np.int64)
    count = np.ones(n, dtype=np.int64)
    count[seam_vertex] = 0
    np.add.at(count, seam_vertex, 1)
    first = np.cumsum(count) - count
    bones = np.asarray(joint_of_vertex, dtype=np.int64)[np.repeat(np.arange(n), count)]
    run = (
        np.flatnonzero(np.r_[True, seam_vertex[1:] != seam_vertex[:-1]]) if len(seam_vertex) else seam_vertex
    )
    rank = np.arange(len(seam_vertex)) - np.repeat(run, np.diff(np.r_[run, len(seam_vertex)]))
    bones[first[seam_vertex] + rank] = seam_bone
    return vertices_by_bone(np.repeat(np.arange(n), count), bones, n_bones)


def nearest_seed(
    queries: np.ndarray, seeds: np.ndarray, centred: tuple | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(distance, index into seeds) of the nearest seed to each query point (rows of (n, 3)).

    Candidates from |q|^2 - 2 q.s + |s|^2 on centred coordinates (one matrix product per block),
    then the distance to the chosen seed recomputed directly, so it is exact to rounding. The
    product is taken with -2 s, and |s|^2 added to it in place: scaling by -2 is exact, so these
    are the bits of |s|^2 - 2 (q.s) with one pass over the table instead of three (the 100k
    smooth bench rig's 199 fields: 12.0 -> 10.7 ms, the 1M rig's 599: 93 -> 80 ms).
    `centred`: `centred_seeds(seeds)`, when the same seeds are asked again."""
    centre, s, s2, minus_2s = centred_seeds(seeds) if centred is None else centred
    rows = max(1, _BLOCK // max(len(seeds), 1))
    table = np.empty((min(rows, len(queries)), len(seeds)))  # reused by every block
    term = np.empty_like(table)
    if len(queries) <= rows:  # one block (nearly always): no output arrays to fill
        q = queries - centre
        j = np.argmin(_squared_table(q, s2, minus_2s, table, term), axis=1)
        return np.sqrt(((q - s[j]) ** 2).sum(axis=1)), j
    dist = np.empty(len(queries))
    best = np.empty(len(queries), dtype=np.int64)
    for lo in range(0, len(queries), rows):
        q = queries[lo : lo + rows] - centre
        j = np.argmin(_squared_table(q, s2, minus_2s, table[: len(q)], term[: len(q)]), axis=1)
        best[lo : lo + rows] = j
        dist[lo : lo + rows] = np.sqrt(((q - s[j]) ** 2).sum(axis=1))
    return dist, best


def _squared_table(q: np.ndarray, s2: np.ndarray, minus_2s: np.ndarray, table: np.ndarray, term: np.ndarray):
    """|s|^2 - 2 (q.s) for every (query, seed) into `table`, as IEEE products and sums in a fixed
    order (not BLAS's: its kernel, hence near-ties between seeds, depended on the CPU; see
    rigc.meshes.measure.matmul), in two preallocated tables (a fresh one per term cost 3x)."""
    np.multiply(q[:, 0, None], minus_2s[:, 0], out=table)
    for k in (1, 2):
        np.multiply(q[:, k, None], minus_2s[:, k], out=term)
        table += term
    table += s2
    return table


def centred_seeds(seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(centre, seeds - centre, their squared norms, -2 (seeds - centre)): what `nearest_seed`
    needs of its seeds."""
    centre = seeds.mean(axis=0)
    s = seeds - centre
    return centre, s, np.einsum("ij,ij->i", s, s), -2.0 * s


def seam_fields(
    points: np.ndarray,
    seams: Seams,
    by_bone: tuple[np.ndarray, np.ndarray],
    reach: np.ndarray,
    seed_points: np.ndarray | None = None,
    cache: dict | None = None,
) -> Fields:
    """The fields of every pair side whose `reach` (P, 2) is positive: entries for the vertices
    of the side's bone (`by_bone`, e.g. from `bone_vertices`) nearer than the reach to the seam.

    `seed_points` holds the seam vertices' positions when `points` are another vertex set (the
    new vertices of a refinement zone, measured from the union's seam vertices); sources are
    always indices into it. A loop over fields (two per blending seam) for the nearest seeds
    alone; the seeds' entries (`_seed_entries`), the box cut and the entries kept are made
    for every field at once (the 100k smooth bench rig's fields: 33 -> 17 ms, 1M 200 -> 142).
    `cache` keeps each seam's seed positions, bounds and centred copy between calls with the
    same seed points (the refinement measures its new vertices round by round from the same
    seams): a third of a small field's cost.

    Once a field's distance table is big enough for OpenBLAS to spread its product over threads
    (the 1M-triangle bench rig's largest: 1,092 vertices x 224 seam vertices), the rest of the
    loop runs with one BLAS thread: waking threads for products this small cost more than they
    do (on the shared 2-core machine, the 1M rig's fields took 0.71 to 0.81 s of wall time with
    2 threads, 0.13 to 0.21 s with one). The products' bits are the same either way (checked on
    all 599 of that rig's fields: OpenBLAS splits the rows, not the sum over coordinates)."""
    pts = np.asarray(points, dtype=np.float64)
    seed_pts = pts if seed_points is None else np.asarray(seed_points, dtype=np.float64)
    verts, starts = by_bone
    flat_reach = np.asarray(reach, dtype=np.float64).reshape(-1)
    # only the sides whose bone has vertices here: a refinement round's few new vertices lie on
    # a few bones, and looping over every side cost the smooth biped 2 ms a round
    has = np.diff(starts)[seams.pairs.reshape(-1)] > 0 if len(seams.pairs) else np.zeros(0, dtype=bool)
    slot = np.flatnonzero((flat_reach > 0) & has)
    cache = {} if cache is None else cache
    missing = [p for p in np.unique(slot // 2).tolist() if p not in cache]
    if missing:
        cache.update(_seed_entries(seams, np.array(missing, dtype=np.int64), seed_pts))
    seed_of = [cache[p] for p in (slot // 2).tolist()]
    filled = np.array([len(e[0]) > 0 for e in seed_of], dtype=bool)
    if not filled.any():
        return Fields.empty()
    slot, seed_of = slot[filled], [e for e, f in zip(seed_of, filled.tolist(), strict=True) if f]
    r = flat_reach[slot]
    cand_all, queries, bounds = _box_cut(pts, by_bone, seams.pairs.reshape(-1)[slot], r, seed_of)
    dist = np.empty(len(queries))
    nearest = np.empty(len(queries), dtype=np.int64)
    for k in np.flatnonzero(np.diff(bounds) > 0).tolist():
        seeds, centred = seed_of[k][1], seed_of[k][4]
        lo, hi = bounds[k], bounds[k + 1]
        dist[lo:hi], nearest[lo:hi] = nearest_seed(queries[lo:hi], seeds, centred)
    # the entries nearer than their side's reach, every side at once
    count = np.diff(bounds)
    keep = dist < np.repeat(r, count)
    first_seed = np.searchsorted(seams.seed_pair, slot // 2)  # seed_of[k][0] is seed_vertex from there
    source = seams.seed_vertex[(np.repeat(first_seed, count) + nearest)[keep]]
    return Fields(np.repeat(slot, count)[keep], cand_all[keep], dist[keep], source)


def _box_cut(pts, by_bone, bone, r, seed_of) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices, their points, bounds): the vertices of each side's `bone` inside its seam's
    bounding box grown by the side's reach `r`, side k's at [bounds[k], bounds[k + 1]); every
    side at once, in one pass over the bones' vertices. Axis by axis on 1-D gathers, with each
    side's bounds repeated over its run (not (n, 3) gathers, compared and reduced along rows),
    and only the vertices inside gathered whole: 100k smooth bench rig 8.6-16 -> 4 ms, 1M 90 ->
    48 ms."""
    verts, starts = by_bone
    count = starts[bone + 1] - starts[bone]
    row = np.repeat(starts[bone] - np.cumsum(count) + count, count) + np.arange(int(count.sum()))
    v = verts[row]
    low = np.stack([e[2] for e in seed_of]) - r[:, None]
    high = np.stack([e[3] for e in seed_of]) + r[:, None]
    inside = np.ones(len(v), dtype=bool)
    for axis in range(3):
        c = pts[:, axis][v]
        inside &= c >= np.repeat(low[:, axis], count)
        inside &= c <= np.repeat(high[:, axis], count)
    kept = v[inside]
    bounds = np.concatenate([[0], np.cumsum(inside)])[np.concatenate([[0], np.cumsum(count)])]
    return kept, pts[kept], bounds


def _seed_entries(seams: Seams, pairs: np.ndarray, seed_pts: np.ndarray) -> dict[int, tuple]:
    """Pair -> (seed ids, their points, their lower and upper corner, `centred_seeds` of them)
    for each of `pairs`: one gather, the corners by one reduceat and the centred copies by one
    subtraction for all of them; each centre is its own seeds' mean (the same call, so the same
    bits). 199 seams of the 100k smooth bench rig: 7.5 -> 2.8 ms (a loop over them, each with
    its own gather, corners and centred copy)."""
    start = np.searchsorted(seams.seed_pair, pairs)
    n = np.searchsorted(seams.seed_pair, pairs + 1) - start
    first = np.cumsum(n) - n
    ids = seams.seed_vertex[np.repeat(start - first, n) + np.arange(int(n.sum()))]
    seeds = seed_pts[ids]
    some = np.flatnonzero(n > 0)
    lo = np.minimum.reduceat(seeds, first[some], axis=0) if len(some) else seeds
    hi = np.maximum.reduceat(seeds, first[some], axis=0) if len(some) else seeds
    centre = np.zeros((len(pairs), 3))
    for k in some.tolist():
        centre[k] = seeds[first[k] : first[k] + n[k]].copy().mean(axis=0)
    s = seeds - np.repeat(centre, n, axis=0)
    s2 = np.einsum("ij,ij->i", s, s)
    minus_2s = -2.0 * s
    out: dict[int, tuple] = {}
    at = dict(zip(some.tolist(), range(len(some)), strict=True))
    for k, p in enumerate(pairs.tolist()):
        run = slice(int(first[k]), int(first[k] + n[k]))
        if k not in at:
            out[p] = (ids[run], seeds[run], None, None, None)
            continue
        centred = (centre[k], s[run], s2[run], minus_2s[run])
        out[p] = (ids[run], seeds[run], lo[at[k]], hi[at[k]], centred)
    return out


def vertices_by_bone(vertex: np.ndarray, bone: np.ndarray, n_bones: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, starts) of (vertex, bone) pairs, as `bone_vertices` gives them. The pairs are
    distinct, so one sort of an int64 (bone, vertex) key orders them as a 2-key lexsort would;
    when the pairs come in vertex order (as `bone_vertices` and the refinement's midpoints
    make them), a stable sort by bone alone gives that order, by radix for int16 bones
    (`bone_vertices` of the 100k smooth bench rig: 3.4 -> 1.8 ms; 1M: 33 -> 18 ms)."""
    vertex, bone = np.asarray(vertex, dtype=np.int64), np.asarray(bone, dtype=np.int64)
    if n_bones < 1 << 15 and bool(np.all(vertex[1:] >= vertex[:-1])):
        order = np.argsort(bone.astype(np.int16), kind="stable")
    else:
        n_vertex = np.int64(int(vertex.max(initial=0)) + 1)
        order = np.argsort(bone * n_vertex + vertex)
    return vertex[order], np.searchsorted(bone[order], np.arange(n_bones + 1))


def merge_fields(a: Fields, b: Fields) -> Fields:
    """Entries of both (no (field, vertex) in both), sorted by (field, vertex).

    Both are sorted already wherever rigc merges (a refinement round's new entries, the zone's
    entries back into the mesh's): then the two are merged by position, a search of one in the
    other instead of a lexsort of both (the refinement merged 6 times, 9 ms on the 100k smooth
    bench rig; about 2 ms so)."""
    ka, kb = a.field * _VERTEX_KEY + a.vertex, b.field * _VERTEX_KEY + b.vertex
    n = len(ka) + len(kb)
    if np.any(np.diff(ka) <= 0) or np.any(np.diff(kb) <= 0):
        order = np.lexsort((np.concatenate([a.vertex, b.vertex]), np.concatenate([a.field, b.field])))
        at = np.empty(n, dtype=np.int64)
        at[order] = np.arange(n)
    else:
        at = np.concatenate(
            [np.arange(len(ka)) + np.searchsorted(kb, ka), np.arange(len(kb)) + np.searchsorted(ka, kb)]
        )
    out = []
    for x, y in ((a.field, b.field), (a.vertex, b.vertex), (a.dist, b.dist), (a.source, b.source)):
        merged = np.empty(n, dtype=np.result_type(x, y))
        merged[at] = np.concatenate([x, y])
        out.append(merged)
    return Fields(*out)
