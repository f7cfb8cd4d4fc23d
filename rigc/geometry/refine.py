"""Refinement near seams: split the edges along which a smooth band's weight changes steeply,
so the blend has vertices to live on (a capsule has none between its end rings).

An edge is *steep* when some field's band coordinate z = distance / band width changes along
it by more than a target (judged per field, over faces of the field's own bone only; a vertex
the field does not reach counts as at the band's reach). Not by length: edges along the seam
(a capsule's rings) carry no change of weight, and halving them quadruples the band's faces.

How, and why it stays a valid mesh:
- Only a zone is touched: the faces with a steep edge plus two rings. The zone's boundary edges
  are frozen (never split or flipped), so the faces outside keep their edges and the result is
  conforming; distances run on the zone alone, and each round costs about what it changes
  (`_Zone.refine`). When nothing is steep (smooth
  capsules already carry rows, see rigc.geometry.rows) the refinement ends after one pass.
- Longest-edge bisection: each face with a steep edge marks its longest edge (on a needle strip,
  the diagonal; splitting the steep sides too doubled the ring resolution each round, 19x more
  triangles on the biped). Marked edges get one midpoint shared by both their faces, and each
  face splits by its pattern (1 marked edge -> 2 faces, 2 -> 3, 3 -> 4): no hanging vertex;
  sub-faces list corners in their parent's order (winding kept) and keep its part.
- After each round, Delaunay flips between coplanar faces of one part turn the needles and
  slivers that bisection leaves into well-shaped triangles without changing the surface; on
  the examples this, more than anything else, removed the stretched and inverted triangles.
- Midpoints in float64 and flips only between coplanar faces (within 1e-6 of the model size):
  the rest surface is kept (part areas within ~5e-9, volume within ~6e-10, relative).
Deterministic: new vertices are numbered by (round, edge key); faces come out sorted by part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.geometry.fields import Fields, merge_fields, seam_fields, vertices_by_bone
from rigc.geometry.seams import Seams
from rigc.meshes.measure import diagonal, unique_sorted

_KEY = np.int64(1 << 32)  # (low vertex, high vertex) packed in one int64: vertex ids < 2^32


@dataclass(frozen=True)
class Refined:
    points: np.ndarray  # (V', 3) float64: the input's vertices first, then the new midpoints
    faces: np.ndarray  # (F', 3) int64, sorted by part
    face_part: np.ndarray  # (F',) int64, non-decreasing
    parents: np.ndarray  # (V' - V, 2): new vertex V + k is the midpoint of parents[k]
    fields: Fields  # the input's field entries and those of the new vertices
    rounds: int  # bisection rounds run (0: nothing was steep)


@dataclass(frozen=True)
class Band:
    """What steepness is measured in: per field (2 pair + side), its home bone, the width that
    turns a distance into z, and its reach in z (a vertex the field misses counts as there)."""

    home: np.ndarray  # (2P,) joint whose faces the field lives on
    width: np.ndarray  # (2P,) band width of the pair
    reach: np.ndarray  # (2P,) in band widths
    target: float  # largest change of z along an edge


def steep_edges(
    faces: np.ndarray, face_bone: np.ndarray, fields: Fields, band: Band, n_vertices: int
) -> np.ndarray:
    """(F, 3) bool: edge k of face f (corner k to k + 1) is steep for a field of f's bone.

    A loop over fields, each looking at the faces of its home bone through one scratch array
    of z per vertex (set for the field's entries, then cleared): O(faces of the bone) each. The
    faces are put in bone order once, so each field reads and marks a contiguous run of them
    (views, not a gather and a scatter per field; nothing to reorder when the faces come in
    bone order, as the bench centipedes' do).
    Every field at once over the whole mesh was tried and lost (37 ms against 17 at 100k): the
    per-field runs stay in cache."""
    order = np.argsort(face_bone, kind="stable")
    n_bones = int(max(face_bone.max(initial=0), band.home.max(initial=0))) + 1
    bone_start = np.searchsorted(face_bone[order], np.arange(n_bones + 1))
    in_order = bool(np.all(order == np.arange(len(order))))
    by_bone = faces if in_order else faces[order]
    marked = np.zeros(faces.shape, dtype=bool)
    starts = np.searchsorted(fields.field, np.arange(len(band.home) + 1))
    z = np.full(n_vertices, np.nan)
    nxt = [1, 2, 0]
    for f in np.flatnonzero(np.diff(starts) > 0):
        bone = band.home[f]
        lo, hi = bone_start[bone], bone_start[bone + 1]
        if hi == lo:
            continue
        entries = slice(starts[f], starts[f + 1])
        vert = fields.vertex[entries]
        z[vert] = np.minimum(fields.dist[entries] / band.width[f], band.reach[f])
        zc = z[by_bone[lo:hi]]
        z[vert] = np.nan
        found = ~np.isnan(zc)
        if not found.any():
            continue
        zc = np.where(found, zc, band.reach[f])
        marked[lo:hi] |= (np.abs(zc - zc[:, nxt]) > band.target) & (found | found[:, nxt])
    if in_order:
        return marked
    out = np.empty_like(marked)
    out[order] = marked
    return out


def refine_near_seams(
    points: np.ndarray,
    faces: np.ndarray,
    face_part: np.ndarray,
    part_bone: np.ndarray,
    seams: Seams,
    fields: Fields,
    band: Band,
    max_rounds: int = 40,
    seed_cache: dict | None = None,
) -> Refined:
    """Split steep edges (see the module's doc) until none is left. `fields` must reach 1.5
    bands (so vertices just outside a band get their true z); the new vertices are measured
    the same way, from the same seam vertices (`seed_cache`: `seam_fields`' cache of them)."""
    pts = np.asarray(points, dtype=np.float64)
    f_all = np.asarray(faces, dtype=np.int64)
    fp_all = np.asarray(face_part, dtype=np.int64)
    pb = np.asarray(part_bone, dtype=np.int64)
    half = steep_edges(f_all, pb[fp_all], fields, band, len(pts))
    steep = half.any(axis=1)
    if not steep.any():
        return Refined(pts, f_all, fp_all, np.zeros((0, 2), dtype=np.int64), fields, 0)
    in_zone = _rings(f_all, steep, len(pts), 4)
    zone = _Zone.extract(pts, f_all[in_zone], fp_all[in_zone], pb, fields, seams)
    zone.seed_cache = {} if seed_cache is None else seed_cache
    rounds = zone.refine(band, 1e-6 * diagonal(pts), max_rounds, half[in_zone])
    n_new = len(zone.points) - len(zone.to_global)
    to_global = np.concatenate([zone.to_global, len(pts) + np.arange(n_new)])
    parents = to_global[np.concatenate(zone.parent_rows)]
    out_faces, out_part = _merge_by_part(f_all[~in_zone], fp_all[~in_zone], to_global[zone.faces], zone.part)
    outside = np.ones(len(pts), dtype=bool)
    outside[zone.to_global] = False
    zf = zone.fields
    fields = merge_fields(
        fields.subset(outside[fields.vertex]), Fields(zf.field, to_global[zf.vertex], zf.dist, zf.source)
    )
    new_points = np.concatenate([pts, zone.points[len(zone.to_global) :]])
    return Refined(new_points, out_faces, out_part, parents, fields, rounds)


def compact_ids(values: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """`np.unique(values, return_inverse=True)` of ints in [0, n): (the distinct values,
    ascending; each value's index among them, flat), by a mask over 0..n-1 and its running
    count instead of a sort of the values, unless the values are few against n: the same
    arrays. The 100k smooth bench rig's zone (63k corners of 79k vertices) 2.5 -> 0.4 ms, its
    new vertices' faces (15k corners of 80k) 0.6 -> 0.3 ms."""
    flat = np.asarray(values).reshape(-1)
    if n > 8 * len(flat):
        ids, inverse = np.unique(flat, return_inverse=True)
        return ids, inverse.reshape(-1)
    present = np.zeros(n, dtype=bool)
    present[flat] = True
    return np.flatnonzero(present), (np.cumsum(present) - 1)[flat]


def _merge_by_part(
    faces_a: np.ndarray, part_a: np.ndarray, faces_b: np.ndarray, part_b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The faces of a then b, stably sorted by part. When a (the mesh outside the zone) is sorted
    already, only b is sorted, and each part's run of a is followed by its run of b, copied as
    blocks (a loop over the parts b touches): on the 100k smooth bench rig 2 ms against 13 ms
    for a stable sort of every face."""
    if np.any(np.diff(part_a) < 0):
        faces, part = np.concatenate([faces_a, faces_b]), np.concatenate([part_a, part_b])
        order = np.argsort(part, kind="stable")
        return faces[order], part[order]
    order_b = np.argsort(part_b, kind="stable")
    faces_b, part_b = faces_b[order_b], part_b[order_b]
    n_parts = int(max(part_a.max(initial=-1), part_b.max(initial=-1))) + 1
    end_a = np.searchsorted(part_a, np.arange(1, n_parts + 1))  # a's faces of parts <= k
    bounds_b = np.searchsorted(part_b, np.arange(n_parts + 1))
    runs_a, runs_b = [], []
    done_a = 0
    for k in np.flatnonzero(np.diff(bounds_b) > 0):
        runs_a.append(slice(done_a, int(end_a[k])))
        runs_b.append(slice(int(bounds_b[k]), int(bounds_b[k + 1])))
        done_a = int(end_a[k])
    runs_a.append(slice(done_a, len(part_a)))
    pieces_f, pieces_p = [], []
    for k, run in enumerate(runs_a):
        pieces_f.append(faces_a[run])
        pieces_p.append(part_a[run])
        if k < len(runs_b):
            pieces_f.append(faces_b[runs_b[k]])
            pieces_p.append(part_b[runs_b[k]])
    return np.concatenate(pieces_f), np.concatenate(pieces_p)


def _rings(faces: np.ndarray, seed: np.ndarray, n_vertices: int, rings: int) -> np.ndarray:
    """Faces sharing a vertex with `seed` faces, grown `rings` times (gathers only, no sort; the
    three corner columns ORed rather than `.any(axis=1)` over (F, 3), about 2x faster)."""
    grown = seed.copy()
    cols = [np.ascontiguousarray(faces[:, k]) for k in range(3)]
    for _ in range(rings):
        near = np.zeros(n_vertices, dtype=bool)
        for c in cols:
            near[c[grown]] = True
        grown = near[cols[0]] | near[cols[1]] | near[cols[2]]
    return grown


@dataclass
class _Zone:
    """The refined part of the mesh in local vertex ids (the zone's vertices first, then the
    new midpoints), with its field entries; mutated round by round by `refine`."""

    points: np.ndarray
    faces: np.ndarray
    part: np.ndarray
    part_bone: np.ndarray
    fields: Fields  # vertices in local ids, sources in global ones
    sources: np.ndarray  # the whole mesh's points (where the sources are)
    seams: Seams
    to_global: np.ndarray  # the zone's original vertices
    frozen_keys: np.ndarray  # edges on the zone's rim
    parent_rows: list
    seed_cache: dict | None = None  # seam_fields' cache of the seams' seed points
    twin: np.ndarray | None = None  # (3F,) halfedge twins of `faces` when extracted

    @classmethod
    def extract(cls, pts, faces, part, part_bone, fields: Fields, seams: Seams) -> _Zone:
        to_global, local = compact_ids(faces, len(pts))
        local = local.reshape(-1, 3)
        to_local = np.full(len(pts), -1, dtype=np.int64)
        to_local[to_global] = np.arange(len(to_global))
        inside = to_local[fields.vertex] >= 0
        zf = Fields(
            fields.field[inside], to_local[fields.vertex[inside]], fields.dist[inside], fields.source[inside]
        )
        # the rim: the edges with one face in the zone, i.e. the halfedges without a twin there
        twin = _twins(local)
        rim = np.sort(_halfedge_keys(local).reshape(-1)[twin < 0])
        zone = cls(pts[to_global], local, part, part_bone, zf, pts, seams, to_global, rim, [])
        zone.twin = twin
        return zone

    def refine(self, band: Band, flat_tol: float, max_rounds: int, half: np.ndarray) -> int:
        """Bisection rounds until no unfrozen edge is steep; returns how many ran. `half` (F, 3)
        is `steep_edges` of the zone's faces.

        Incremental, so a round costs about what it changes, not the whole zone:
        - a face the round leaves alone keeps its steep flags (they read only its corners'
          field entries, and only new midpoints get entries); new and flipped faces are
          measured again by `_steep_rows`, without a loop over fields;
        - edges are named by their vertex-pair keys (in the order of the edge table's ids), so
          no edge table is sorted each round;
        - the flips look only at the edges of new faces and of the quads that were still
          flippable when the last flips stopped (`_flip_rounds`).
        The same rounds and the same results as measuring everything again each round (checked
        bit for bit by tests/test_smooth_speed.py). Measured (in-process, CPU time, medians of
        5, the flips' own speed-ups below included): the rounds of the 100k smooth bench rig
        (5 rounds, a 21k-face zone) 0.25 s -> 0.105 s, of the smooth biped (9) 0.29 -> 0.15 s."""
        n_bones = int(max(self.part_bone.max(initial=0), band.home.max(initial=0))) + 1
        by_home = _fields_by_home(band.home, n_bones)
        recheck = None  # per face: its edges must be looked at by the next flips (None: all)
        twin = self.twin
        for done in range(max_rounds):
            # steep halfedges off the rim; a face has a steep edge if it holds one or its twin
            hs = np.flatnonzero(half.reshape(-1))
            hs = hs[~_member(_keys_of(self.faces, hs), self.frozen_keys)]
            if len(hs) == 0:
                return done
            tw = twin[hs]
            sel = unique_sorted(np.concatenate([hs // 3, tw[tw >= 0] // 3]))
            keys = _halfedge_keys(self.faces[sel])
            col = _argmax_rows(_edge_lengths(self.points, self.faces[sel]), keys)
            longest = keys[np.arange(len(sel)), col]
            free = ~_member(longest, self.frozen_keys)
            chosen, longest = 3 * sel[free] + col[free], longest[free]
            split = unique_sorted(longest)  # key order: the midpoints' numbering
            a, b = split // _KEY, split % _KEY
            n_old = len(self.points)
            mid = np.full(3 * len(self.faces), -1, dtype=np.int64)  # per halfedge: its midpoint
            at = n_old + np.searchsorted(split, longest)
            mid[chosen] = at
            tw = twin[chosen]
            mid[tw[tw >= 0]] = at[tw >= 0]
            mid = mid.reshape(-1, 3)
            self.points = np.concatenate([self.points, 0.5 * (self.points[a] + self.points[b])])
            self.parent_rows.append(np.stack([a, b], axis=1))
            self._measure(mid, band)
            split_faces, self.part, kept = _split_faces(self.faces, self.part, mid, self.points[:n_old])
            look = None
            if recheck is not None:
                look = np.ones(len(split_faces), dtype=bool)
                look[: len(kept)] = recheck[kept]
            twin = _carry_twins(twin, kept, split_faces)
            self.faces, recheck, flipped = _flip_rounds(
                self.points, split_faces, self.part, flat_tol, look, twin
            )
            half = self._steep_after(half, kept, flipped, band, by_home)
        raise RuntimeError("seam refinement did not converge")

    def _steep_after(self, half, kept, flipped, band: Band, by_home) -> np.ndarray:
        """`steep_edges` of the zone's faces after a round, from `half` before it: the kept
        faces (`kept`: their rows before; they come first) that no flip changed (`flipped`)
        keep theirs."""
        redo = flipped.copy()
        redo[len(kept) :] = True
        fresh = np.zeros(self.faces.shape, dtype=bool)
        fresh[: len(kept)] = half[kept]
        rows = np.flatnonzero(redo)
        fresh[rows] = _steep_rows(
            self.faces[rows], self.part_bone[self.part[rows]], self.fields, band, by_home
        )
        return fresh

    def _measure(self, mid: np.ndarray, band: Band) -> None:
        """Field entries of this round's midpoints: exact distances from the seam vertices, for
        the bones of the (one or two) faces around each split edge. `mid` (F, 3): the midpoint
        on edge k of face f, or -1."""
        f, _ = np.nonzero(mid >= 0)
        n_bones = int(max(self.part_bone.max(initial=0), band.home.max(initial=0))) + 1
        key = unique_sorted(mid[mid >= 0] * n_bones + self.part_bone[self.part[f]])
        by_bone = vertices_by_bone(key // n_bones, key % n_bones, n_bones)
        reach = 1.5 * (band.reach * band.width).reshape(-1, 2)
        fresh = seam_fields(
            self.points, self.seams, by_bone, reach, seed_points=self.sources, cache=self.seed_cache
        )
        self.fields = merge_fields(self.fields, fresh)


def _fields_by_home(home: np.ndarray, n_bones: int) -> tuple[np.ndarray, np.ndarray]:
    """(starts (B + 1,), fields): the fields living on bone b are fields[starts[b]:starts[b + 1]]."""
    order = np.argsort(home, kind="stable")
    return np.searchsorted(home[order], np.arange(n_bones + 1)), order


def _steep_rows(
    faces: np.ndarray,
    face_bone: np.ndarray,
    fields: Fields,
    band: Band,
    by_home: tuple[np.ndarray, np.ndarray],
) -> np.ndarray:
    """`steep_edges` of a few faces, vectorized over (face, field of its bone) pairs instead of
    looping over every field: each corner's entry found by a search of the (field, vertex) keys.
    The same z and the same comparisons, so the same flags."""
    starts, order = by_home
    count = starts[face_bone + 1] - starts[face_bone]
    row = np.repeat(np.arange(len(faces)), count)
    ramp = np.arange(len(row)) - np.repeat(np.cumsum(count) - count, count)
    fld = order[np.repeat(starts[face_bone], count) + ramp]
    out = np.zeros(faces.shape, dtype=bool)
    keys = fields.field * _KEY + fields.vertex
    if len(row) == 0 or len(keys) == 0:
        return out
    q = fld[:, None] * _KEY + faces[row]
    at = np.searchsorted(keys, q).clip(max=len(keys) - 1)
    found = keys[at] == q
    reach = band.reach[fld][:, None]
    zc = np.where(found, np.minimum(fields.dist[at] / band.width[fld][:, None], reach), reach)
    nxt = [1, 2, 0]
    steep = (np.abs(zc - zc[:, nxt]) > band.target) & (found | found[:, nxt])
    np.logical_or.at(out, row, steep)
    return out


def _keys_of(faces: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The vertex-pair keys of halfedges h (3f + k: corner k to k + 1 of face f)."""
    flat = faces.reshape(-1)
    u, v = flat[h], flat[_next(h)]
    return np.minimum(u, v) * _KEY + np.maximum(u, v)


def _halfedge_keys(faces: np.ndarray) -> np.ndarray:
    """(F, 3): the key (low vertex, high vertex) of edge k of each face, corner k to k + 1."""
    nxt = faces[:, [1, 2, 0]]
    return np.minimum(faces, nxt) * _KEY + np.maximum(faces, nxt)


def _member(values: np.ndarray, sorted_keys: np.ndarray) -> np.ndarray:
    """values in sorted_keys, elementwise (a search of the few keys, not a sort of the values)."""
    if len(sorted_keys) == 0:
        return np.zeros(values.shape, dtype=bool)
    return sorted_keys[np.searchsorted(sorted_keys, values).clip(max=len(sorted_keys) - 1)] == values


def _edge_lengths(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F, 3) length of edge k of each face, low end minus high end as the edge table has it."""
    nxt = faces[:, [1, 2, 0]]
    lo, hi = np.minimum(faces, nxt).reshape(-1), np.maximum(faces, nxt).reshape(-1)
    return np.sqrt(((points[lo] - points[hi]) ** 2).sum(axis=1)).reshape(faces.shape)


def _argmax_rows(values: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Column of each row's largest value; ties go to the smaller id (deterministic)."""
    rows = np.arange(len(values))
    best = np.zeros(len(values), dtype=np.int64)
    for k in (1, 2):
        v_best, i_best = values[rows, best], ids[rows, best]
        better = (values[:, k] > v_best) | ((values[:, k] == v_best) & (ids[:, k] < i_best))
        best[better] = k
    return best


def _split_faces(faces, face_part, mid, points):
    """Split every face with marked edges (`mid` (F, 3) >= 0: the midpoint on edge k) by its
    pattern; returns (faces, parts, the rows of the unsplit faces, which come first).

    Each face is rotated so its marked edges come first, as (a, b, c) with edges ab, bc, ca,
    then one vectorized rule per pattern emits its sub-faces, corners in the parent's order.
    Only the marked faces are rotated and measured (`points`: the vertices before this round).
    """
    marks_all = mid >= 0
    n_all = marks_all.sum(axis=1)
    kept = np.flatnonzero(n_all == 0)
    split = np.flatnonzero(n_all > 0)
    marks, n_marks, fs, ps = marks_all[split], n_all[split], faces[split], face_part[split]
    # rotation putting the pattern in canonical position
    #   1 mark: the marked edge is ab; 2 marks: the unmarked edge is ca; 3: unchanged
    shift = np.zeros(len(split), dtype=np.int64)
    one = n_marks == 1
    shift[one] = np.argmax(marks[one], axis=1)
    two = n_marks == 2
    shift[two] = (np.argmin(marks[two], axis=1) + 1) % 3  # unmarked edge k -> position 2
    idx = (np.arange(3)[None, :] + shift[:, None]) % 3
    rows = np.arange(len(split))[:, None]
    f = fs[rows, idx]
    mm = mid[split][rows, idx]
    ln = _edge_lengths(points, fs)[rows, idx]
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    m_ab, m_bc, m_ca = mm[:, 0], mm[:, 1], mm[:, 2]
    out = [faces[kept]]
    part = [face_part[kept]]

    def emit(sel, *tris):
        for t in tris:
            out.append(np.stack([x[sel] for x in t], axis=1))
            part.append(ps[sel])

    emit(one, (a, m_ab, c), (m_ab, b, c))
    # two marks (ab, bc): cut off the corner at b, then the quad's diagonal from the midpoint
    # of the longer marked edge (ties: ab), which is what bisecting the longer edge first gives
    ab_long = two & (ln[:, 0] >= ln[:, 1])
    bc_long = two & ~ab_long
    emit(ab_long, (m_ab, b, m_bc), (a, m_ab, c), (m_ab, m_bc, c))
    emit(bc_long, (m_ab, b, m_bc), (a, m_ab, m_bc), (a, m_bc, c))
    three = n_marks == 3
    emit(three, (a, m_ab, m_ca), (m_ab, b, m_bc), (m_ca, m_bc, c), (m_ab, m_bc, m_ca))
    return np.concatenate(out), np.concatenate(part), kept


def _twins(faces: np.ndarray) -> np.ndarray:
    """(3F,) for halfedge 3f + k (from faces[f, k] to faces[f, k + 1]) the opposite halfedge,
    -1 on a boundary (the zone's frozen rim)."""
    u = faces.reshape(-1)
    v = np.roll(faces, -1, axis=1).reshape(-1)
    key = np.minimum(u, v) * _KEY + np.maximum(u, v)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    twin = np.full(len(u), -1, dtype=np.int64)
    pair = np.flatnonzero(ks[1:] == ks[:-1])
    twin[order[pair]] = order[pair + 1]
    twin[order[pair + 1]] = order[pair]
    return twin


def _carry_twins(twin: np.ndarray, kept: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """`_twins` of the faces after a split (`kept`: the rows before of the unsplit faces, which
    come first) from the twins before: a kept halfedge whose twin was kept too keeps it,
    renumbered; only the new faces' halfedges and those that faced a split face are paired
    again by key. The mesh is manifold, so the pairing is the one `_twins` finds (on the smooth
    biped, 9 rounds: 26 ms of sorting every halfedge again, 2 ms so)."""
    new_of = np.full(len(twin) // 3, -1, dtype=np.int64)
    new_of[kept] = np.arange(len(kept))
    t = twin[(3 * kept[:, None] + np.arange(3)).reshape(-1)]
    t_face = np.where(t >= 0, new_of[t // 3], -1)
    out = np.full(3 * len(faces), -1, dtype=np.int64)
    ok = t_face >= 0
    out[: len(t)][ok] = 3 * t_face[ok] + t[ok] % 3
    redo = np.concatenate([np.flatnonzero((t >= 0) & ~ok), np.arange(len(t), len(out))])
    flat = faces.reshape(-1)
    u, v = flat[redo], flat[_next(redo)]
    key = np.minimum(u, v) * _KEY + np.maximum(u, v)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    pair = np.flatnonzero(ks[1:] == ks[:-1])
    out[redo[order[pair]]] = redo[order[pair + 1]]
    out[redo[order[pair + 1]]] = redo[order[pair]]
    return out


def _cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """np.cross of rows of (n, 3), by the same products and differences (so the same bits),
    without its axis juggling: 4x faster on the few hundred rows of a late flip round."""
    x0, x1, x2 = x[:, 0], x[:, 1], x[:, 2]
    y0, y1, y2 = y[:, 0], y[:, 1], y[:, 2]
    return np.stack([x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0], axis=1)


def _cot(p, q, r):
    """Cotangent of the angle at p between q and r, rows of (n, 3)."""
    x, y = q - p, r - p
    c = _cross(x, y)
    return np.einsum("ij,ij->i", x, y) / np.maximum(np.sqrt(np.einsum("ij,ij->i", c, c)), 1e-300)


def coplanar_flips(
    points: np.ndarray, faces: np.ndarray, face_part: np.ndarray, tol: float, max_rounds: int = 200
) -> np.ndarray:
    """Delaunay edge flips between coplanar faces of one part, until none improves.

    Splitting needles leaves needles and slivers, and a sliver's normal is ill-conditioned: any
    non-affine blend turns it over. Flipping the diagonal of a planar convex quad whose two
    opposite angles sum past 180 degrees removes them without changing the surface: only faces
    of one part whose four corners are coplanar within `tol` are flipped, so the rest shape,
    the parts around every vertex (its rigid joint, the seams) and the winding are kept.
    Half-edge twins are built once and patched locally after each round; a round flips quads
    that neither share nor touch a face, worst first, and only edges next to the last round's
    flips are looked at again. Deterministic.
    """
    return _flip_rounds(points, faces, face_part, tol, None, _twins(faces), max_rounds)[0]


def _flip_rounds(
    points: np.ndarray,
    faces: np.ndarray,
    face_part: np.ndarray,
    tol: float,
    look: np.ndarray | None,
    twin: np.ndarray,
    max_rounds: int = 200,
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """`coplanar_flips`, looking first only at the edges of the faces in `look` (F,) (None:
    every edge), with the faces' halfedge `twin`s (patched in place as the faces flip); returns
    (faces, the faces of the quads left flippable or None if the rounds ran out, the faces
    flipped).

    Whether a quad is flippable (and its score) depends on its two faces alone, so each edge's
    verdict is kept (`known`, per halfedge, on both of an edge's halfedges) until a flip changes
    one of its faces; a round measures only the edges it looks at whose verdict is not known
    (the flipped quads' five edges, not the dozen around them the round looks at). The same
    candidates each round as measuring every edge looked at, so the same flips.
    When the flips end, the quads still flippable are the known candidates (found, not taken:
    they lost the independent set to a neighbour's neighbour, and no later round looked at them
    again). After a refinement round the next flips need look only at the new faces and those.
    Measured (in-process, CPU time, with the incremental look and the carried twins): the
    smooth biped's flips (9 calls, 137 rounds) 195 -> 79 ms, the 100k bench rig's 133 -> 43 ms.
    """
    f = faces.copy()
    if look is None:
        h = np.arange(len(twin))
        active = h[twin > h]  # each interior edge once, sorted
    else:
        h = (3 * np.flatnonzero(look)[:, None] + np.arange(3)).reshape(-1)
        h = np.where(twin[h] > h, h, twin[h])
        active = unique_sorted(h[(h >= 0) & (twin[h] > h)])
    verdict = (np.zeros(len(twin), dtype=bool), np.zeros(len(twin), dtype=bool), np.zeros(len(twin)))
    known, flippable, _ = verdict
    flipped = np.zeros(len(f), dtype=bool)
    for _ in range(max_rounds):
        quads = _flip_candidates(points, f, face_part, twin, active, tol, verdict)
        if quads is None:
            left = np.flatnonzero(known & flippable)
            out = np.zeros(len(f), dtype=bool)
            out[left // 3] = True
            return f, out, flipped
        active = _flip(f, twin, *quads)
        f0, f1, outer = quads[0], quads[1], quads[-1]
        flipped[f0] = flipped[f1] = True
        changed = np.concatenate([(3 * np.concatenate([f0, f1])[:, None] + np.arange(3)).reshape(-1), *outer])
        known[changed[changed >= 0]] = False
    return f, None, flipped


def _quad_test(points, f, face_part, twin, h0, tol) -> tuple[np.ndarray, np.ndarray]:
    """(flippable, score) of the quads across halfedges h0 (each with twin > h0).

    Corners are read through halfedge ids on the flat face array, the four corners' points in
    one gather, and the angle and convexity tests run only on the coplanar quads (on curved
    parts most quads are not): the same values for every quad tested."""
    h1 = twin[h0]
    flippable = np.zeros(len(h0), dtype=bool)
    score = np.zeros(len(h0))
    same = np.flatnonzero(face_part[h0 // 3] == face_part[h1 // 3])
    h0, h1 = h0[same], h1[same]
    flat = f.reshape(-1)
    a, b, o0, o1 = flat[h0], flat[_next(h0)], flat[_prev(h0)], flat[_prev(h1)]
    pa, pb, p0, p1 = points[np.stack([a, b, o0, o1])]
    n0 = _cross(pb - pa, p0 - pa)
    n0_len = np.sqrt(np.einsum("ij,ij->i", n0, n0))
    planar = np.abs(np.einsum("ij,ij->i", n0, p1 - pa)) <= tol * n0_len
    test = np.flatnonzero(planar & (o0 != o1))
    pa, pb, p0, p1, n0 = pa[test], pb[test], p0[test], p1[test], n0[test]
    sc = _cot(p0, pa, pb) + _cot(p1, pb, pa)  # < 0: the opposite angles sum past 180
    # the new faces (a, o1, o0) and (b, o0, o1) must face as the old ones (a convex quad)
    convex = (np.einsum("ij,ij->i", _cross(p1 - pa, p0 - pa), n0) > 0) & (
        np.einsum("ij,ij->i", _cross(p0 - pb, p1 - pb), n0) > 0
    )
    flippable[same[test]] = convex & (sc < -1e-9)
    score[same[test]] = sc
    return flippable, score


def _flip_candidates(points, f, face_part, twin, active, tol, verdict):
    """The quads to flip this round (an independent set, worst first), or None. `verdict`:
    (known, flippable, score) per halfedge, filled in for the edges looked at."""
    known, flippable, score = verdict
    h0 = active[twin[active] > active] if len(active) else active
    need = h0[~known[h0]]
    if len(need):
        ok, sc = _quad_test(points, f, face_part, twin, need, tol)
        for h in (need, twin[need]):
            known[h], flippable[h], score[h] = True, ok, sc
    h0 = h0[flippable[h0]]
    if len(h0) == 0:
        return None
    h0 = h0[np.lexsort((h0, score[h0]))]  # worst first; ties by halfedge
    h1 = twin[h0]
    f0, f1 = h0 // 3, h1 // 3
    flat = f.reshape(-1)
    a, b, o0, o1 = flat[h0], flat[_next(h0)], flat[_prev(h0)], flat[_prev(h1)]
    cand = h0
    outer = [twin[_next(h0)], twin[_prev(h0)], twin[_next(h1)], twin[_prev(h1)]]
    # independent set: a quad claims its two faces and its four neighbours
    rank = np.arange(len(cand))
    claim = np.full(len(f), len(cand))
    touched = np.stack([f0, f1] + [np.where(t >= 0, t // 3, f0) for t in outer])  # (6, n)
    np.minimum.at(claim, touched.reshape(-1), np.tile(rank, 6))
    take = (claim[touched] == rank).all(axis=0)
    return f0[take], f1[take], a[take], b[take], o0[take], o1[take], [t[take] for t in outer]


_STEP_NEXT = np.array([1, 1, -2])
_STEP_PREV = np.array([2, -1, -1])


def _next(h: np.ndarray) -> np.ndarray:
    """The halfedge after h in its face (3f + k -> 3f + (k + 1) % 3)."""
    return h + _STEP_NEXT[h % 3]


def _prev(h: np.ndarray) -> np.ndarray:
    """The halfedge before h in its face (3f + k -> 3f + (k + 2) % 3)."""
    return h + _STEP_PREV[h % 3]


def _flip(f, twin, f0, f1, a, b, o0, o1, outer) -> np.ndarray:
    """Flip the quads in place (faces and twins); returns the edges to look at next round."""
    t0b, t0c, t1b, t1c = outer  # twins of b->o0, o0->a (face f0) and a->o1, o1->b (face f1)
    f[f0] = np.stack([a, o1, o0], axis=1)
    f[f1] = np.stack([b, o0, o1], axis=1)
    twin[3 * f0 + 1], twin[3 * f1 + 1] = 3 * f1 + 1, 3 * f0 + 1
    for h, t in ((3 * f0, t1b), (3 * f0 + 2, t0c), (3 * f1, t0b), (3 * f1 + 2, t1c)):
        twin[h] = t
        ok = t >= 0
        twin[t[ok]] = h[ok]
    around = np.concatenate([f0, f1] + [t[t >= 0] // 3 for t in outer])
    active = (3 * around[:, None] + np.arange(3)).reshape(-1)
    active = np.where(twin[active] > active, active, twin[active])
    return unique_sorted(active[active >= 0])  # one unique: the set is the same either way
