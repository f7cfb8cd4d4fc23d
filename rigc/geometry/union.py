"""Union of all part solids with manifold3d, keeping the part of every output triangle.

One batch union (manifold3d parallelises it), of the parts or, on a large rig, of unions of
contiguous chunks of them along the skeleton (`_chunk_unions`); provenance comes from
`as_original()` ids, which manifold3d carries through booleans, nested ones included, as
triangle runs (`run_index` / `run_original_id`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from rigc.geometry.parts import PartInstances
from rigc.geometry.quality import signed_volume
from rigc.geometry.transforms import column_bounds
from rigc.meshes.measure import unique_sorted, vector_length

THREADED_FACES = 1 << 16  # from this many faces the sliver check runs in a second thread


@dataclass(frozen=True)
class UnionMesh:
    points: np.ndarray  # (V, 3) float32, welded
    faces: np.ndarray  # (F, 3) int32, outward-wound
    face_part: np.ndarray  # (F,) int32 index into the parts list
    sliver_parts: tuple[int, ...] = ()  # parts left with near-zero-area triangles (see below)


def union_with_provenance(
    parts: PartInstances,
    steps: dict[str, float] | None = None,
    skeleton: tuple[np.ndarray, np.ndarray] | None = None,
) -> UnionMesh:
    """Union placed part solids into one welded mesh with the part of every triangle.

    `skeleton` = (bone of each part, parent of each joint): on a large rig the parts are first
    unioned in chunks along the skeleton (`_chunk_unions`), which a generic union cannot do.

    The result is in canonical order (vertices by a key of their position, faces by part then
    vertex indices), so the bytes written later do not depend on manifold3d's thread scheduling or on
    the original ids earlier compiles in the same process consumed. `steps`, if given, gets
    the seconds of each step (the benchmark's breakdown of this very function).
    """
    from manifold3d import Error, Manifold, Mesh, OpType

    clock = _Clock(steps)
    result = Manifold.batch_boolean(_chunk_unions(parts.solids, skeleton, parts.triangles), OpType.Add)
    if result.status() != Error.NoError:
        raise RuntimeError(f"manifold3d union failed: {result.status()}")
    mesh = result.to_mesh()
    clock.lap("boolean")
    run_part = runs_to_parts(mesh, parts.shape_ids, parts.placements)
    raw = _mesh_arrays(mesh, run_part)
    clock.lap("provenance")
    # The sliver check does not depend on the order, so on a large mesh it runs on manifold3d's
    # arrays in a second thread while this one sorts them (both are numpy work that releases
    # the GIL, and manifold3d's own threads are idle by now): ~45% off these two steps on two
    # cores. A small mesh does both here: the thread (and importing concurrent.futures, ~6 ms
    # of a small rig's start) would cost more than it saves.
    if len(raw[1]) >= THREADED_FACES:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=1) as pool:
            slivers = pool.submit(clock.timed, "sliver_check", has_slivers, raw[0], raw[1])
            points, faces, face_part = canonical_order(*raw)
            clock.lap("canonical")
            thin = slivers.result()
    else:
        thin = clock.timed("sliver_check", has_slivers, raw[0], raw[1])
        clock.last = time.perf_counter()
        points, faces, face_part = canonical_order(*raw)
        clock.lap("canonical")
    if not thin:
        clock.lap("rebuild", 0.0)
        return UnionMesh(points, faces, face_part)
    # Where parts meet flush (tangent faces) the float32 mesh can hold zero-area slivers.
    # Rebuilding from it (one run per part, so provenance survives) lets manifold3d collapse
    # them, so the output is one that manifold3d itself accepts unchanged. Faces that are only
    # nearly coincident (1e-12 .. 1e-10 apart) can make that collapse eat real volume (seen:
    # -0.4%; manifold3d simplifies float32 input at 1e-6 of its size, elalish/manifold#1744);
    # then the rebuild is refused and the mesh kept as the union made it: closed and
    # manifold, with a few near-degenerate triangles that the caller warns about.
    present, starts = np.unique(face_part, return_index=True)
    base = Manifold.reserve_ids(len(present))
    mesh = Mesh(
        vert_properties=points,
        tri_verts=faces.astype(np.uint32),
        run_index=np.append(starts, len(faces)).astype(np.uint32) * 3,
        run_original_id=(base + np.arange(len(present))).astype(np.uint32),
    )
    rebuilt = Manifold(mesh).to_mesh()
    run_part = present[np.asarray(rebuilt.run_original_id, dtype=np.int64) - base]
    clean = canonical_order(*_mesh_arrays(rebuilt, run_part))
    clock.lap("rebuild")
    before = signed_volume(points.astype(np.float64), faces)
    after = signed_volume(clean[0].astype(np.float64), clean[1])
    if abs(after - before) <= 1e-6 * abs(before) and not has_slivers(clean[0], clean[1]):
        return UnionMesh(*clean)
    thin = unique_sorted(face_part[sliver_mask(points, faces)])
    return UnionMesh(points, faces, face_part, tuple(int(k) for k in thin))


CHUNK_TRIANGLES = 40_000  # at least this many input triangles per chunk of a chunked union
CHUNK_PARTS = 16  # at least this many parts per chunk
MIN_CHUNKS = 4  # fewer would-be chunks: one batch union of every part
MAX_CHUNKS = 10  # a larger rig gets larger chunks, not more of them


def _chunk_unions(
    solids: list, skeleton: tuple[np.ndarray, np.ndarray] | None, triangles: np.ndarray | None = None
) -> list:
    """The solids to union in one batch: the parts themselves, or on a large rig the unions of
    contiguous chunks of them along the skeleton.

    A part overlaps only parts of nearby bones, so parts listed depth first (each joint's
    smaller subtrees before its larger ones: a limb before the chain carrying on) and cut into
    runs of equal input triangles (at least CHUNK_TRIANGLES, at most MAX_CHUNKS runs) make
    chunks that each touch only their neighbours. Each chunk is unioned (and evaluated) on its
    own, small meshes being cheaper per vertex than large ones in manifold3d's booleans, then
    the chunks are unioned. Chunking needs at least MIN_CHUNKS chunks of CHUNK_PARTS parts
    (none of the examples comes close), so smaller rigs keep the one batch union; the chunk
    bounds depend on the spec alone, so the result is deterministic.

    Measured against one batch union of every part (wall time, medians of alternating runs):
    1M bench centipede, 600 parts: 10 chunks of ~100k triangles 0.935x, 25 chunks of 40k
    0.980x (12 runs each; 16 chunks 0.96x); a 400k centipede of 600 parts, 10 chunks of 40k:
    0.89x; the 100k centipede, 2 to 12 chunks: 1.05x to 1.34x (so it keeps the one union).

    Regrouping does not help either (measured on the 100k centipede): manifold3d's batch union
    already composes bounding-box-disjoint parts into groups (three here: 50k, 32k and 18k
    triangles) and unions them smallest first. Its 239 overlapping box pairs are all true
    overlaps (capsule axes closer than the radii) and form odd cycles (hip, knee, segment), so no
    two groups suffice; the three orders of the groups cost 212-217 ms in one sitting (the
    smallest-first one least in another); and one 720-triangle part against the 50k group costs
    27 ms, two lone capsules 1.3 ms. A boolean's cost is a pass over both operands plus a share
    for every overlapping pair, which no order or grouping removes.
    """
    if skeleton is None or len(solids) < MIN_CHUNKS * CHUNK_PARTS:
        return list(solids)
    part_bone, parents = skeleton
    # Each part's triangle count comes from its canonical shape (PartInstances.triangles): asking
    # the placed solids (num_tri) evaluated all 600 of the 1M centipede one by one before the
    # union, 0.2-0.5 s more than letting the chunk unions evaluate them (3 alternating pairs of
    # compile_rig: 3.00/2.80, 3.16/2.63 s). Evaluating a canonical shape before placing it can
    # change the last bits of the union of distinct shapes (the 100k bench centipede with every
    # capsule different); the output is as deterministic as before.
    if triangles is None:
        triangles = np.array([s.num_tri() for s in solids], dtype=np.int64)
    total = int(triangles.sum())
    n_chunks = min(len(solids) // CHUNK_PARTS, total // CHUNK_TRIANGLES, MAX_CHUNKS)
    if n_chunks < MIN_CHUNKS:
        return list(solids)
    order = np.argsort(skeleton_rank(parents)[part_bone], kind="stable")
    cum = np.cumsum(triangles[order])
    cuts = np.searchsorted(cum, total * np.arange(1, n_chunks) / n_chunks)
    from manifold3d import Error, Manifold, OpType

    chunks = []
    for chunk in np.split(order, cuts):
        if len(chunk):
            union = Manifold.batch_boolean([solids[k] for k in chunk], OpType.Add)
            union.num_tri()  # evaluated here: measured faster than leaving the whole tree lazy
            if union.status() != Error.NoError:
                raise RuntimeError(f"manifold3d union failed: {union.status()}")
            chunks.append(union)
    return chunks


def skeleton_rank(parents: np.ndarray) -> np.ndarray:
    """(J,) each joint's position in a depth-first walk of the skeleton that visits a joint's
    children smallest subtree first (ties: joint order), so chains stay contiguous."""
    n = len(parents)
    size = np.ones(n, dtype=np.int64)
    for j in range(n - 1, -1, -1):  # joints are parents-first: children sum into parents
        if parents[j] >= 0:
            size[parents[j]] += size[j]
    children: list[list[int]] = [[] for _ in range(n)]
    for j in range(n):
        if parents[j] >= 0:
            children[int(parents[j])].append(j)
    rank = np.empty(n, dtype=np.int64)
    stack = [j for j in range(n - 1, -1, -1) if parents[j] < 0]
    visited = 0
    while stack:
        j = stack.pop()
        rank[j] = visited
        visited += 1
        stack.extend(sorted(children[j], key=lambda c: (size[c], c), reverse=True))
    return rank


class _Clock:
    """Seconds per step into an optional dict; no cost when there is none."""

    def __init__(self, steps: dict[str, float] | None):
        self.steps = steps
        self.last = time.perf_counter()

    def lap(self, name: str, seconds: float | None = None) -> None:
        now = time.perf_counter()
        if self.steps is not None:
            self.steps[name] = now - self.last if seconds is None else seconds
        self.last = now

    def timed(self, name: str, fn, *args):
        """fn(*args), its own duration recorded (it runs in the second thread)."""
        start = time.perf_counter()
        try:
            return fn(*args)
        finally:
            if self.steps is not None:
                self.steps[name] = time.perf_counter() - start


def sliver_mask(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Per face: is it degenerate by `has_slivers`' rule (the rare path: every chunk kept)."""
    columns, tolerance = _sliver_setup(points)
    return _sliver_block(*columns, faces, tolerance)


def runs_to_parts(mesh, shape_ids: np.ndarray, placements: np.ndarray) -> np.ndarray:
    """The part of each triangle run: its original id names the canonical shape, its transform
    the placement. (Exactly coincident copies of one shape are one solid: the first part
    listed takes it.) Never a loop over triangles.

    All (run, candidate part) pairs at once: the parts sorted by shape id (stable, so each
    run's candidates stay in spec order), each run's candidates a range of them found by
    `searchsorted`, one transform error per pair and each run's first smallest error by a
    segmented minimum. About 8x faster than a loop over the runs (100k bench centipede: 200
    runs, 4.0 -> 0.5 ms). Up to PAIRS_AT_ONCE pairs per block, so a rig of thousands of copies
    of one shape stays bounded in memory.
    """
    run_ids = np.asarray(mesh.run_original_id, dtype=np.int64)
    run_xf = np.swapaxes(np.asarray(mesh.run_transform, dtype=np.float64).reshape(-1, 4, 3), 1, 2)
    if len(run_xf) == 0:  # manifold3d leaves it empty when every run is untransformed
        run_xf = np.broadcast_to(np.eye(4)[:3], (len(run_ids), 3, 4))
    by_shape = np.argsort(shape_ids, kind="stable")
    sorted_ids = np.asarray(shape_ids)[by_shape]
    lo = np.searchsorted(sorted_ids, run_ids, side="left")
    counts = np.searchsorted(sorted_ids, run_ids, side="right") - lo
    unknown = np.flatnonzero(counts == 0)
    if len(unknown):
        oid = run_ids[unknown[0]]
        raise RuntimeError(f"manifold3d returned a triangle run with an unknown original id {oid}")
    flat = np.ascontiguousarray(placements[:, :3, :4]).reshape(-1, 12)
    run_flat = np.ascontiguousarray(run_xf).reshape(-1, 12)
    run_part = np.empty(len(run_ids), dtype=np.int64)
    r0 = 0
    while r0 < len(run_ids):  # blocks of runs with at most PAIRS_AT_ONCE pairs (at least one run)
        cum = np.cumsum(counts[r0:])
        r1 = r0 + max(1, int(np.searchsorted(cum, PAIRS_AT_ONCE, side="right")))
        n = counts[r0:r1]
        starts = np.concatenate([[0], np.cumsum(n)[:-1]])
        pair_run = np.repeat(np.arange(r0, r1), n)
        pair_part = by_shape[np.repeat(lo[r0:r1] - starts, n) + np.arange(int(n.sum()))]
        error = np.abs(flat[pair_part] - run_flat[pair_run]).max(axis=1)
        least = np.minimum.reduceat(error, starts)
        first = np.flatnonzero(error == np.repeat(least, n))  # argmin's first of equal errors
        best = first[np.searchsorted(first, starts)]
        run_part[r0:r1] = pair_part[best]
        tolerance = 1e-4 * (1.0 + np.abs(run_flat[r0:r1]).max(axis=1))
        far = np.flatnonzero(least > tolerance)
        if len(far):
            raise RuntimeError(f"triangle run {r0 + int(far[0])}: its transform matches no part placement")
        r0 = r1
    return run_part


PAIRS_AT_ONCE = 1 << 16  # (run, candidate) pairs per block of `runs_to_parts`


def _mesh_arrays(mesh, run_part: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points float32, faces int64, part per face) of a manifold3d MeshGL, given run parts."""
    faces = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    points = np.asarray(mesh.vert_properties, dtype=np.float32)[:, :3]
    run_index = np.asarray(mesh.run_index, dtype=np.int64)
    face_part = np.repeat(run_part, np.diff(run_index) // 3)
    if len(face_part) != len(faces):
        raise RuntimeError("triangle runs do not cover the union's triangles")
    return points, faces, face_part


_MIX = np.uint64(0x9E3779B97F4A7C15)  # odd (2^64 / golden ratio): x -> x * _MIX is a bijection


def vertex_order(points: np.ndarray, faces: np.ndarray | None = None) -> np.ndarray:
    """A canonical order of float32 points: by a 64-bit key of their coordinates' bits.

    The key packs x and y (order-preserving bit patterns) and XORs in z times an odd constant,
    so points differing in only one coordinate never collide; one quicksort of int keys is ~5x
    faster than a three-key lexsort. Where two points share a key (exactly duplicated
    positions, which manifold3d makes where parts touch along an edge or at a point, or a 2^-64
    chance) the order is the lexicographic one of the same bit patterns (so -0.0 and +0.0 stay
    apart), and copies of one position are told apart by their surroundings when `faces` is
    given: sums of the keys of the corners that follow them in their faces, then precede them.
    """
    bits = np.ascontiguousarray(points, dtype=np.float32).view(np.uint32)
    # order-preserving unsigned keys: flip every bit of a negative float, the sign bit of others
    keys = bits ^ np.where(bits >> 31 == 1, np.uint32(0xFFFFFFFF), np.uint32(0x80000000))
    wide = keys.astype(np.uint64)
    mixed = ((wide[:, 0] << np.uint64(32)) | wide[:, 1]) ^ (wide[:, 2] * _MIX)
    order = _packed_argsort(mixed)
    if order is not None:  # the keys' top bits already differ: no ties
        return order
    order = np.argsort(mixed)
    ranked = mixed[order]
    if not np.any(ranked[1:] == ranked[:-1]):
        return order
    tie_breaks = ()
    if faces is not None and len(faces):
        # order-free sums (mod 2^64) of the keys of each vertex's successors and predecessors
        # in its faces: copies of one position on different sheets have different neighbours
        after = np.zeros(len(points), dtype=np.uint64)
        before = np.zeros(len(points), dtype=np.uint64)
        for k in range(3):
            np.add.at(after, faces[:, k], mixed[faces[:, (k + 1) % 3]] * _MIX)
            np.add.at(before, faces[:, k], mixed[faces[:, (k + 2) % 3]] * _MIX)
        tie_breaks = (before, after)
    return np.lexsort((*tie_breaks, keys[:, 2], keys[:, 1], keys[:, 0]))


def _packed_argsort(keys: np.ndarray, bound: int | None = None) -> np.ndarray | None:
    """`np.argsort(keys)` of distinct keys (non-negative int64 below `bound`, or any uint64 when
    `bound` is None), or None when this cannot tell it (then the caller argsorts).

    The trick: each key's index goes into its low bits (the key shifted up when it leaves room,
    else in place of the key's own low bits) and the packed values are sorted by value, which
    numpy does with SIMD: 2-3x faster than an argsort of the same keys. The indices read back
    off the sorted values are argsort's order exactly when no two keys share what was kept of
    them (checked on the sorted values; with distinct keys argsort's order is the only one).
    Why: `canonical_order` sorts every vertex and face of the union; measured on the bench mesh
    rig's union (271k faces, 136k vertices, medians): faces 3.4 ms instead of 8.7, vertices
    1.9 ms instead of 4.3.
    """
    n = len(keys)
    if n < 2:
        return None
    shift = (n - 1).bit_length()
    mask = (1 << shift) - 1
    index = np.arange(n, dtype=keys.dtype)
    if bound is not None and bound << shift < 2**63:
        packed = (keys << shift) | index  # every bit of the key kept
    elif bound is None and keys.dtype == np.uint64:
        packed = (keys & keys.dtype.type(~mask & 0xFFFF_FFFF_FFFF_FFFF)) | index  # its top bits kept
    else:
        return None
    packed.sort()
    kept = packed >> keys.dtype.type(shift)
    if np.any(kept[1:] == kept[:-1]):
        return None
    return (packed & keys.dtype.type(mask)).astype(np.intp)


def canonical_order(
    points: np.ndarray, faces: np.ndarray, face_part: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices in `vertex_order`; each face rotated to start at its lowest vertex (winding
    kept); faces sorted by (part, first two vertices). Identical geometry then gives identical
    arrays, whatever order manifold3d produced them in."""
    vorder = vertex_order(points, faces)
    n = len(points)
    rank = np.empty(n, dtype=np.int32)
    rank[vorder] = np.arange(n, dtype=np.int32)
    f = np.take(rank, faces)
    f0, f1, f2 = f[:, 0], f[:, 1], f[:, 2]
    # rotate (f0, f1, f2) so the smallest index leads (a face's three indices are distinct)
    one_first = (f1 < f0) & (f1 < f2)
    two_first = (f2 < f0) & (f2 < f1)
    a = np.where(one_first, f1, np.where(two_first, f2, f0))
    b = np.where(one_first, f2, np.where(two_first, f0, f1))
    c = np.where(one_first, f0, np.where(two_first, f1, f2))
    # In a manifold every directed edge (v0, v1) belongs to one face, so (part, v0, v1) orders
    # the faces completely (unique keys: any sort gives the same order): one int64 key when it
    # fits, else a three-key lexsort.
    m = max(n, 1)
    bound = (int(face_part.max(initial=0)) + 1) * m * m
    if bound < 2**62:
        key = (face_part.astype(np.int64) * m + a) * m + b
        forder = _packed_argsort(key, bound)
        if forder is None:
            forder = np.argsort(key)
    else:
        forder = np.lexsort((c, b, a, face_part))
    out_faces = np.empty((len(f), 3), dtype=np.int32)
    for k, column in enumerate((a, b, c)):
        out_faces[:, k] = np.take(column, forder)
    return (
        np.take(np.asarray(points, dtype=np.float32), vorder, axis=0),
        out_faces,
        np.take(face_part, forder).astype(np.int32),
    )


def has_slivers(points: np.ndarray, faces: np.ndarray, chunk: int = 1 << 16) -> bool:
    """True if some triangle is degenerate at manifold3d's precision: its height over its
    longest edge is below 1e-11 of the mesh size (manifold3d collapses below ~1e-12; healthy
    triangles of a 1M-triangle union go down to ~2e-10).

    In chunks of faces, so the temporaries stay in cache; stops at the first chunk with one.
    """
    if len(faces) == 0:
        return False
    columns, tolerance = _sliver_setup(points)
    return any(
        _sliver_block(*columns, faces[s : s + chunk], tolerance).any() for s in range(0, len(faces), chunk)
    )


def _sliver_setup(points: np.ndarray) -> tuple[tuple[np.ndarray, ...], float]:
    """(x, y, z float64 columns, squared tolerance factor) for `_sliver_block`."""
    pts = np.asarray(points, dtype=np.float64)
    lo, hi = column_bounds(pts)
    columns = tuple(np.ascontiguousarray(pts[:, k]) for k in range(3))
    return columns, (1e-11 * vector_length(hi - lo)) ** 2


def _sliver_block(
    xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, block: np.ndarray, tolerance: float
) -> np.ndarray:
    """The degenerate-triangle mask of a block of faces, in float64 (float32 cannot resolve such
    heights), one coordinate column at a time."""
    i0, i1, i2 = block[:, 0], block[:, 1], block[:, 2]
    x0, y0, z0 = np.take(xs, i0), np.take(ys, i0), np.take(zs, i0)
    x1, y1, z1 = np.take(xs, i1) - x0, np.take(ys, i1) - y0, np.take(zs, i1) - z0
    x2, y2, z2 = np.take(xs, i2) - x0, np.take(ys, i2) - y0, np.take(zs, i2) - z0
    cx, cy, cz = y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2
    doubled_area_sq = cx * cx + cy * cy + cz * cz
    x3, y3, z3 = x2 - x1, y2 - y1, z2 - z1
    longest_sq = np.maximum(
        np.maximum(x1 * x1 + y1 * y1 + z1 * z1, x2 * x2 + y2 * y2 + z2 * z2), x3 * x3 + y3 * y3 + z3 * z3
    )
    # height = doubled area / longest edge <= 1e-11 * scale, compared squared (no roots)
    return doubled_area_sq <= tolerance * longest_sq
