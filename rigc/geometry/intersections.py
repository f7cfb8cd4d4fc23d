"""Intersecting triangle pairs of a (posed) mesh: an exact test, candidates from a grid.

What a viewer sees go wrong when a joint bends: triangles of the bent seam pushed through the
body. `intersecting_pairs` lists pairs of triangles that cross each other; pairs sharing a
vertex (hence also those sharing an edge) are not counted.

Broad phase: a uniform grid over small boxes ("pieces") that cover each triangle tightly. A long
triangle (a capsule's needle between its end rings, a box side) is cut into slices across its
length, from the vertex opposite its shortest edge, each about half a cell long, and every
slice's box goes into the grid: a diagonal needle's own box would cover hundreds of cells and
meet every triangle nearby, its slices cover a few each. The cell is 4x the median triangle
extent; a piece still covering more than 64 cells (a wide triangle) goes up a level (cell x4).
Within a cell, a sweep along x plus y/z box tests lists each piece pair once; a pair is kept
only in the cell that holds the low corner of its boxes' overlap, and one unique runs over the
few survivors. Measured on the 73k-triangle bench rig: whole-triangle boxes 2.0 s, pieces 1.2 s,
column-wise box tests 0.8 s, the 4x cell 0.35 s.

Narrow phase: two non-coplanar triangles cross iff an edge of one crosses the other, so six
segment/triangle tests by signs of orientation determinants (float64, centred coordinates). An
edge must pass more than 1e-9 of the model size through the other's plane: the sub-faces of one
refined face, or two faces of one rigidly moved part, are coplanar only up to rounding (with a
zero tolerance the refined biped showed 359 false pairs at rest). Validated against brute force
on random triangle soups and an independent parametric segment/triangle solve.
"""

from __future__ import annotations

import numpy as np

from rigc.meshes.measure import diagonal, unique_sorted

_CHUNK = 1 << 18  # candidate pairs per vectorized block
_MAX_CELLS = 64  # a piece covering more grid cells than this moves to a coarser level
_CELL_FACTOR = 4.0  # grid cell / median triangle extent (1x: 0.66 s, 2x: 0.54, 4x: 0.35, 8x: 0.26 CPU s
# on the 73k rig at rest; 8x lists more pairs on denser meshes)
_TOUCH = 1e-9  # depth (x model size) below which two triangles only touch


def intersecting_pairs(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(K, 2) int64 pairs (i < j, rows sorted) of triangles that cross each other."""
    p = np.asarray(points, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if len(f) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    p = p - 0.5 * (p.min(axis=0) + p.max(axis=0))
    eps = _TOUCH * diagonal(p)
    tri = np.stack([np.take(p, f[:, k], axis=0) for k in range(3)], axis=1)  # (F, 3, 3)
    extent = (tri.max(axis=1) - tri.min(axis=1)).max(axis=1)
    h0 = _CELL_FACTOR * float(np.median(extent))
    if not h0 > 0:
        h0 = float(extent.max()) or 1.0
    owner, lo, hi = _pieces(tri, h0 / 2.0)
    origin = lo.min(axis=0)
    level = np.zeros(len(owner), dtype=np.int64)
    while True:  # a few rounds at most: each moves the wide pieces up one level
        h = (h0 * 4.0**level)[:, None]
        cells = np.prod(np.floor((hi - origin) / h) - np.floor((lo - origin) / h) + 1, axis=1)
        grow = cells > _MAX_CELLS
        if not grow.any():
            break
        level[grow] += 1
    boxes = (lo, hi, origin)
    found = [
        _grid_pairs(boxes, h0 * 4.0**lev, level == lev, level <= lev, owner, f)
        for lev in unique_sorted(level)
    ]
    cand = np.concatenate(found)
    key = unique_sorted(cand[:, 0] * len(f) + cand[:, 1])  # i < j already: one key per pair
    cand = np.stack([key // len(f), key % len(f)], axis=1)
    hits = [
        cand[s : s + _CHUNK][_crossing(tri[cand[s : s + _CHUNK, 0]], tri[cand[s : s + _CHUNK, 1]], eps)]
        for s in range(0, len(cand), _CHUNK)
    ]
    return np.concatenate(hits) if hits else np.zeros((0, 2), dtype=np.int64)


def _pieces(tri: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(owner triangle, box lo, box hi) of slices covering each triangle, each ~h long.

    Slices run from the apex (the vertex opposite the shortest edge) towards that edge: slice i
    is the trapezoid between parameters i/k and (i+1)/k, and its box is the box of its four
    corners, which bounds it exactly (the slice is their convex hull)."""
    e = np.stack([tri[:, 2] - tri[:, 1], tri[:, 0] - tri[:, 2], tri[:, 1] - tri[:, 0]], axis=1)
    shortest = np.argmin(np.einsum("fkj,fkj->fk", e, e), axis=1)  # edge k is opposite vertex k
    rows = np.arange(len(tri))
    a = tri[rows, shortest]
    b = tri[rows, (shortest + 1) % 3] - a
    c = tri[rows, (shortest + 2) % 3] - a
    reach = np.sqrt(np.maximum(np.einsum("fj,fj->f", b, b), np.einsum("fj,fj->f", c, c)))
    k = np.clip(np.ceil(reach / h), 1, 1 << 12).astype(np.int64)
    owner = np.repeat(rows, k)
    i = np.arange(len(owner)) - np.repeat(np.cumsum(k) - k, k)
    s0 = (i / k[owner])[:, None]
    s1 = ((i + 1) / k[owner])[:, None]
    ao, bo, co = a[owner], b[owner], c[owner]
    corners = (ao + s0 * bo, ao + s0 * co, ao + s1 * bo, ao + s1 * co)
    lo = np.minimum(np.minimum(corners[0], corners[1]), np.minimum(corners[2], corners[3]))
    hi = np.maximum(np.maximum(corners[0], corners[1]), np.maximum(corners[2], corners[3]))
    pad = 1e-12 * (np.abs(lo).max() + np.abs(hi).max() + 1.0)  # a slice box never misses by an ulp
    return owner, lo - pad, hi + pad


def _cells_of(lo, hi, origin, h, pieces):
    """(piece, cell key) entries: every grid cell each piece's box overlaps."""
    a = np.floor((lo[pieces] - origin) / h).astype(np.int64)
    b = np.floor((hi[pieces] - origin) / h).astype(np.int64)
    n = b - a + 1  # (T, 3) cells per axis
    count = n[:, 0] * n[:, 1] * n[:, 2]
    row = np.repeat(np.arange(len(pieces)), count)
    local = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    nz, ny = n[row, 2], n[row, 1]
    cz = a[row, 2] + local % nz
    cy = a[row, 1] + (local // nz) % ny
    cx = a[row, 0] + local // (nz * ny)
    return pieces[row], _cell_key(cx, cy, cz)


_AXIS = np.int64(1 << 21)  # cells per axis of a key (21 bits each: far beyond any level's need)


def _cell_key(cx, cy, cz):
    return (cx * _AXIS + cy) * _AXIS + cz


def _grid_pairs(boxes, h, is_owner, is_member, owner_tri, faces) -> np.ndarray:
    """Candidate triangle pairs (i < j) at one grid level: pieces living at this level (owners)
    against pieces of this or finer levels (members) sharing a cell.

    Entries are sorted by (cell, box low x); an entry pairs only with the later entries of its
    cell whose low x is at most its high x (a sweep along x inside each cell, found for all
    entries at once by one searchsorted on a (cell rank, x) key), which lists each piece pair
    once. Pairs of two finer pieces are left to their own level."""
    lo, hi, origin = boxes
    own = np.flatnonzero(is_owner)
    p_own, key_own = _cells_of(lo, hi, origin, h, own)
    finer = np.flatnonzero(is_member & ~is_owner)
    if len(finer):
        p_fin, key_fin = _cells_of(lo, hi, origin, h, finer)
        keep = np.isin(key_fin, key_own)  # only cells where an owner lives
        piece = np.concatenate([p_own, p_fin[keep]])
        key = np.concatenate([key_own, key_fin[keep]])
    else:
        piece, key = p_own, key_own
    cell_x = key >> np.int64(42)  # the cell's x index (see _cell_key)
    x_lo = (lo[piece, 0] - origin[0]) / h - cell_x + 1.0  # in [0, 2) for a box touching the cell
    x_hi = (hi[piece, 0] - origin[0]) / h - cell_x + 1.0  # in (0, 3)
    order = np.lexsort((piece, x_lo, key))  # deterministic
    piece, key, x_lo, x_hi = piece[order], key[order], x_lo[order], x_hi[order]
    rank = np.cumsum(np.r_[0, key[1:] != key[:-1]]).astype(np.float64) * 4.0
    n_after = np.searchsorted(rank + x_lo, rank + x_hi, side="right") - np.arange(len(key)) - 1
    entries = _Entries.build(lo, hi, origin, h, piece, key, owner_tri, is_owner, faces)
    cum = np.cumsum(n_after)
    out = []
    start = 0
    while start < len(key):  # blocks of about _CHUNK raw pairs
        stop = max(
            int(np.searchsorted(cum, (cum[start - 1] if start else 0) + _CHUNK, side="right")), start + 1
        )
        out.append(entries.pairs(np.arange(start, stop), n_after[start:stop]))
        start = stop
    return np.concatenate(out) if out else np.zeros((0, 2), dtype=np.int64)


class _Entries:
    """Per grid entry (in sweep order), contiguous copies of what the pair test reads: the pair
    loop then reads nearly sequentially (an entry pairs with the entries just after it)."""

    @classmethod
    def build(cls, lo, hi, origin, h, piece, key, owner_tri, is_owner, faces) -> _Entries:
        e = cls()
        down, up = np.float32(-np.inf), np.float32(np.inf)
        # float32 box sides rounded outwards; the sweep already ensures the x overlap
        e.ylo, e.zlo = (np.nextafter(lo[piece, k].astype(np.float32), down) for k in (1, 2))
        e.yhi, e.zhi = (np.nextafter(hi[piece, k].astype(np.float32), up) for k in (1, 2))
        # Bit k of `corner`: the entry's box starts in this cell along axis k. Both boxes start at
        # or before the cell, so the overlap's low corner lies in it iff on every axis one of the
        # two starts here: corner_a | corner_b == 7.
        start_cell = np.floor((lo[piece] - origin) / h).astype(np.int64)
        mask = np.int64((1 << 21) - 1)
        here = start_cell == np.stack([key >> np.int64(42), (key >> np.int64(21)) & mask, key & mask], axis=1)
        e.corner = (here[:, 0] * 1 + here[:, 1] * 2 + here[:, 2] * 4).astype(np.uint8)
        e.tri = owner_tri[piece]
        e.own = is_owner[piece]
        e.face = [np.ascontiguousarray(faces[e.tri, k]) for k in range(3)]
        return e

    def pairs(self, src: np.ndarray, n_after: np.ndarray) -> np.ndarray:
        """The triangle pairs (i < j) of entries `src` with the next n_after entries each that
        pass the cell, box and level tests and share no vertex."""
        total = int(n_after.sum())
        first = np.repeat(src, n_after)
        second = first + 1 + (np.arange(total) - np.repeat(np.cumsum(n_after) - n_after, n_after))
        ok = (self.corner[first] | self.corner[second]) == 7  # this cell reports the pair
        ok &= (self.ylo[first] <= self.yhi[second]) & (self.ylo[second] <= self.yhi[first])
        ok &= (self.zlo[first] <= self.zhi[second]) & (self.zlo[second] <= self.zhi[first])
        ok &= self.own[first] | self.own[second]
        first, second = first[ok], second[ok]
        shared = self.tri[first] == self.tri[second]
        for r in range(3):
            fa = self.face[r][first]
            for s in range(3):
                shared |= fa == self.face[s][second]
        ti, tj = self.tri[first[~shared]], self.tri[second[~shared]]
        return np.stack([np.minimum(ti, tj), np.maximum(ti, tj)], axis=1)


def _orient(a, b, c, d):
    """Signed volume (x6) of tetrahedra (a, b, c, d), rows of (n, 3) arrays."""
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)


def _segment_crosses(p, q, a, b, c, n_abc, eps):
    """Segment pq crosses triangle abc: p and q on opposite sides of its plane by more than
    `eps`, and the line pq passes inside or on the boundary of abc (the three line-edge
    orientations agree in sign)."""
    sp = np.einsum("ij,ij->i", n_abc, p - a)
    sq = np.einsum("ij,ij->i", n_abc, q - a)
    straddle = ((sp > eps) & (sq < -eps)) | ((sp < -eps) & (sq > eps))
    u, v, w = _orient(p, q, a, b), _orient(p, q, b, c), _orient(p, q, c, a)
    inside = ((u >= 0) & (v >= 0) & (w >= 0)) | ((u <= 0) & (v <= 0) & (w <= 0))
    return straddle & inside


def _crossing(ta: np.ndarray, tb: np.ndarray, eps: float = 0.0) -> np.ndarray:
    """Triangles ta[k] and tb[k] ((n, 3, 3) each) cross: an edge of one passes through the other
    with its ends more than `eps` (a distance) on either side of the other's plane."""
    na = np.cross(ta[:, 1] - ta[:, 0], ta[:, 2] - ta[:, 0])
    nb = np.cross(tb[:, 1] - tb[:, 0], tb[:, 2] - tb[:, 0])
    na /= np.maximum(np.linalg.norm(na, axis=1), 1e-300)[:, None]
    nb /= np.maximum(np.linalg.norm(nb, axis=1), 1e-300)[:, None]
    db = np.einsum("nj,nkj->nk", na, tb - ta[:, :1])  # corners of b from a's plane
    da = np.einsum("nj,nkj->nk", nb, ta - tb[:, :1])
    # a triangle not reaching both sides of the other's plane (by eps) cannot cross it
    maybe = (db.max(1) > eps) & (db.min(1) < -eps) & (da.max(1) > eps) & (da.min(1) < -eps)
    out = np.zeros(len(ta), dtype=bool)
    idx = np.flatnonzero(maybe)
    if len(idx) == 0:
        return out
    a, b = ta[idx], tb[idx]
    hit = np.zeros(len(idx), dtype=bool)
    for s, t, n_t in ((a, b, nb[idx]), (b, a, na[idx])):
        for k in range(3):
            hit |= _segment_crosses(s[:, k], s[:, (k + 1) % 3], t[:, 0], t[:, 1], t[:, 2], n_t, eps)
    out[idx] = hit
    return out
