"""What every DCC importer does to a mesh before anyone looks at it, done here by default: merge
vertices that only float noise keeps apart, drop faces of zero area and exact duplicate faces,
and, with `weld: D`, merge by distance and drop the faces that collapse. Each change is counted
(`Cleaned.changes`: one sentence per kind, for a warning); nothing is refused here.

Order: (1) vertices merged within a body (a glTF/Collada node instance; RawMesh.bodies) when
closer than NOISE x the mesh's size (exact duplicates, as every STL has, are merged silently);
(2) with `weld`, merged again by D (single linkage, see rigc.meshes.weld); (3) faces whose
corners became one vertex dropped (zero-area if noise did it, collapsed if the weld did);
(4) faces of three distinct corners on one line (height below the noise) dropped, and the face
across their long edge split at the middle corner, so the surface stays closed where such a
sliver sat in a T-junction (what Blender's "degenerate dissolve" does); (5) a face that repeats
another with the same corners in the same cyclic order dropped. Opposite-wound twins are two
faces, not a duplicate: they stay, and the solid check names them.

Speed: nearly every mesh part is clean, so each step first proves cheaply that it has nothing to
do and runs in full only when the proof fails (the full steps alone write the messages):
projected noise pairs (rigc.meshes.weld), a squared-height prefilter before the line test
(`_thin_candidates`), and one edge sort (`edges_pair_up`) that proves the mesh a solid, which
also rules out duplicated faces and lets rigc.meshes.solid skip its defect count. Measured on
the bench's 50k-face mesh parts (side by side, medians): `clean` 12 ms instead of 44 ms, with
the same result (tests/test_mesh_fast_paths.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.meshes.base import RawMesh, fail, plural
from rigc.meshes.measure import BLOCK, NOISE, box_centre, diagonal, row_ids, triangle_normals, triple_product
from rigc.meshes.weld import merge_vertices


@dataclass(frozen=True, eq=False)
class Cleaned:
    """faces (M, 3) int64 on `positions` (K, 3) float64 (merged); `origin` (K, 3): a file
    position of each merged vertex (for messages in the file's coordinates); `size`: the
    mesh's bounding-box diagonal; `changes`: what was merged or dropped, one sentence each."""

    positions: np.ndarray
    faces: np.ndarray
    origin: np.ndarray
    size: float
    changes: tuple[str, ...]
    welded: tuple[int, int] = (0, 0)  # `weld`: (vertices merged into others, faces collapsed)
    solid: bool = False  # proven closed, manifold and consistently wound (`edges_pair_up`)
    # (M,) measure.volume_terms(positions, faces) when the hygiene has them (else None)
    volume_terms: np.ndarray | None = None


def checked_weld(weld) -> float | None:
    if weld is None:
        return None
    if (
        isinstance(weld, bool)
        or not isinstance(weld, (int, float, np.floating, np.integer))
        or not (np.isfinite(weld) and weld > 0)
    ):
        raise fail(f"weld must be a positive number, not {weld!r}")
    return float(weld)


def clean(raw: RawMesh, weld: float | None = None) -> Cleaned:
    """The mesh with the hygiene above applied (see the module docstring)."""
    weld = checked_weld(weld)
    v = np.asarray(raw.vertices, dtype=np.float64)
    f = np.asarray(raw.faces)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
        raise ValueError("RawMesh needs vertices (N, 3) and faces (M, 3)")
    f = f.astype(np.int64, copy=False)
    if len(f) == 0:
        raise fail("the mesh has no faces")
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError("RawMesh faces refer to vertices that do not exist")
    vu, fu = _used(v, f)
    if not np.isfinite(vu).all():
        raise fail("the mesh has a vertex coordinate that is not a finite number")
    group = None
    if raw.bodies is not None:
        group = np.zeros(len(vu), dtype=np.int64)
        group[fu.ravel()] = np.repeat(raw.bodies, 3)
    size = diagonal(vu)
    noise = NOISE * size if size > 0 else None

    labels, positions, first, distinct = merge_vertices(vu, noise, group)
    changes = []
    merged_by_noise = distinct - len(positions)
    if merged_by_noise:
        changes.append(
            f"merged {plural(merged_by_noise, 'vertex', 'vertices')} closer than {noise:.3g} "
            f"(float noise: 1e-9 of the mesh's size) to another"
        )
    faces = labels[fu]
    zero = _repeats(faces)
    if weld is not None and weld > (noise or 0.0):
        labels2, positions, first2, _ = merge_vertices(positions, weld, _first_group(group, first))
        first = first[first2]
        by_weld = len(labels2) - len(positions)
        faces = labels2[faces]
        collapsed = _repeats(faces) & ~zero
        changes.append(
            f"weld {weld:g} merged {plural(by_weld, 'vertex', 'vertices')} into others"
            + (
                f" and dropped {plural(int(collapsed.sum()), 'face')} that collapsed"
                if collapsed.any()
                else ""
            )
        )
        zero_faces = int(zero.sum())
        faces = faces[~(zero | collapsed)]
        welded = (by_weld, int(collapsed.sum()))
    else:
        zero_faces = int(zero.sum())
        faces = faces[~zero] if zero_faces else faces
        welded = (0, 0)
    faces, lines, split, terms = _drop_collinear(positions, faces, noise)
    zero_faces += lines
    if zero_faces:
        what = f"dropped {plural(zero_faces, 'face')} of zero area (a repeated corner, or three corners on a line)"
        changes.append(
            what
            + (f"; split {plural(split, 'face')} across them to keep the surface closed" if split else "")
        )
    # a mesh whose edges pair up has no duplicated face (its directed edges would repeat), so
    # the proof that it is a solid also replaces the duplicate search
    solid = edges_pair_up(faces, len(positions))
    faces, dups = (faces, 0) if solid else _drop_duplicates(faces)
    if dups:
        changes.append(f"dropped {plural(dups, 'duplicated face')} (the same triangle twice)")
    if len(faces) == 0:
        if welded[1]:
            raise fail(
                f"weld {weld:g} collapsed every face of the mesh (it is {size:.3g} across); use a smaller weld",
                no_volume=True,
            )
        raise fail("the mesh has no faces of any area (every face is a point or a line)", no_volume=True)
    if not (zero_faces or welded[1] or dups):
        # no face dropped: every merged position is a corner of some face (no compaction pass),
        # and the faces are those the line prefilter took the volume terms of
        return Cleaned(positions, faces, vu[first], size, tuple(changes), welded, solid, terms)
    return compacted(positions, faces, vu[first], size, tuple(changes), welded, solid)


def _used(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the vertices some face uses, the faces on them), in their order."""
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    if used.all():  # the usual case: no renumbering (the same arrays, without two copies)
        return v, f
    used_idx = np.flatnonzero(used)
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used_idx] = np.arange(len(used_idx))
    return v[used_idx], remap[f]


def compacted(
    positions, faces, origin, size: float, changes: tuple[str, ...], welded=(0, 0), solid: bool = False
) -> Cleaned:
    """A Cleaned mesh of only the vertices its faces use (in their order). `solid`: the faces
    are proven to pair up (`edges_pair_up`; renumbering keeps that)."""
    used = np.zeros(len(positions), dtype=bool)
    used[faces.ravel()] = True
    if used.all():
        return Cleaned(positions, faces, origin, size, changes, welded, solid)
    remap = np.cumsum(used) - 1
    return Cleaned(positions[used], remap[faces], origin[used], size, changes, welded, solid)


def edges_pair_up(faces: np.ndarray, nv: int) -> bool:
    """True when every edge of the faces is shared by exactly two faces that run along it in
    opposite directions: the mesh is closed, manifold and consistently wound, which is all
    `rigc.meshes.solid.defects` checks (so it finds nothing), and no face repeats another.

    The trick: one sort of the 3M directed edges keyed (undirected edge, direction bit); the
    property holds exactly when the sorted keys come in pairs (2k, 2k + 1). Why: nearly every
    mesh part is clean, and this one pass proves it where the duplicate search and the defect
    count (which names each defect and its place, for the message) took two sorts and a dozen
    passes; measured on a 50k-face part (side by side, medians): 1.7 ms instead of 16 ms. On
    False the full checks run (they alone produce the messages).
    """
    if len(faces) == 0 or nv >= 2**31:
        return False
    # the edges column by column (a set: their order does not matter), in 32 bits when the keys
    # fit (a uint32 sort is twice as fast as an int64 one)
    dtype = np.uint32 if 2 * nv * nv < 2**32 else np.int64
    f = [np.ascontiguousarray(faces[:, k], dtype=dtype) for k in range(3)]
    n = len(faces)
    key = np.empty(3 * n, dtype=dtype)  # written in place, block by block (see measure.BLOCK)
    for k in range(3):
        for s in range(0, n, BLOCK):
            a, b = f[k][s : s + BLOCK], f[(k + 1) % 3][s : s + BLOCK]
            out = key[k * n + s : k * n + s + len(a)]
            np.minimum(a, b, out=out)
            out *= dtype(2 * nv)
            out += 2 * np.maximum(a, b)
            out += a > b
    key.sort()
    for s in range(0, 3 * n, 2 * BLOCK):
        first, second = key[s : s + 2 * BLOCK : 2], key[s + 1 : s + 2 * BLOCK : 2]
        if len(first) != len(second) or (first & 1).any() or not ((second - first) == 1).all():
            return False
    return True


def _first_group(group: np.ndarray | None, first: np.ndarray) -> np.ndarray | None:
    return None if group is None else group[first]


def _repeats(faces: np.ndarray) -> np.ndarray:
    return (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])


def _drop_collinear(
    p: np.ndarray, faces: np.ndarray, noise: float | None
) -> tuple[np.ndarray, int, int, np.ndarray | None]:
    """(faces without those whose corners lie on a line, how many dropped, how many faces across
    their long edge were split at the middle corner, `measure.volume_terms(p, faces)` when no
    face changed and the prefilter gave them, else None). A line's height is its twice-area over
    its longest edge; below the noise it has no area."""
    if noise is None or len(faces) == 0:
        return faces, 0, 0, None
    rows, terms = _thin_candidates(p, faces, noise)
    if len(rows) == 0:
        return faces, 0, 0, terms
    twice_area, elen = _height_terms(p, faces[rows])
    line_rows = twice_area <= noise * elen.max(axis=1)
    rows, elen = rows[line_rows], elen[line_rows]
    if len(rows) == 0:
        return faces, 0, 0, terms
    line = np.zeros(len(faces), dtype=bool)
    line[rows] = True
    k = np.argmax(elen, axis=1)  # the long edge runs from corner k to corner k+1
    a = faces[rows, k]
    b = faces[rows, (k + 1) % 3]
    mid = faces[rows, (k + 2) % 3]
    # the face across the long edge runs b -> a; split it at `mid` when it is the only one
    keep = ~line
    nv = len(p)
    d0, d1 = faces[:, [0, 1, 2]].ravel(), faces[:, [1, 2, 0]].ravel()
    dkey = d0 * nv + d1
    order = np.argsort(dkey, kind="stable")
    sk = dkey[order]
    want = b * nv + a
    lo = np.searchsorted(sk, want, side="left")
    hi = np.searchsorted(sk, want, side="right")
    single = hi - lo == 1
    target = np.where(single, order[np.minimum(lo, len(order) - 1)] // 3, -1)
    ok = single & (target >= 0)
    ok &= keep[np.maximum(target, 0)]
    # each neighbour split once
    _, first_use = np.unique(target[ok], return_index=True)
    use = np.flatnonzero(ok)[first_use]
    if len(use) == 0:
        return faces[keep], len(rows), 0, None
    t = target[use]
    nb = faces[t]
    # rotate each neighbour so it reads (b, a, x)
    pos_b = np.argmax(nb == b[use][:, None], axis=1)
    x = nb[np.arange(len(t)), (pos_b + 2) % 3]
    new = np.concatenate([np.stack([b[use], mid[use], x], 1), np.stack([mid[use], a[use], x], 1)])
    keep[t] = False
    return np.concatenate([faces[keep], new]), len(rows), len(use), None


def _height_terms(p: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(twice the area (F,), the three edge lengths (F, 3)) of each face: the line test's terms,
    row by row (so a subset of faces gets the very same values)."""
    twice_area = np.linalg.norm(triangle_normals(p, faces), axis=1)
    e = np.stack(
        [p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 1]], p[faces[:, 0]] - p[faces[:, 2]]], 1
    )
    return twice_area, np.linalg.norm(e, axis=2)


def _thin_candidates(p: np.ndarray, faces: np.ndarray, noise: float) -> tuple[np.ndarray, np.ndarray]:
    """(the faces that may be lines (`_drop_collinear`'s test): every face whose squared height
    is not clearly above noise^2 (a margin of 1e-6, far above the rounding of either form);
    `measure.volume_terms(p, faces)`, the same numbers).

    The trick: squared areas and edge lengths from coordinate columns (no square roots, no
    (F, 3, 3) temporaries, in blocks of `BLOCK` faces), so the exact test runs on these few
    rows only; the corners gathered for it also give each face's volume term (centred as
    `volume_terms` centres), which the solid check needs next (`Cleaned.volume_terms`). Why:
    every mesh part goes through the test and almost no face is a line; measured on a 50k-face
    part (side by side, medians): `_drop_collinear` 4.0 ms instead of 24 ms with the test on
    every face; the volume terms with it add 0.9 ms where `volume_terms` takes 1.5 ms.
    """
    xs, ys, zs = (np.ascontiguousarray(p[:, k]) for k in range(3))
    c0, c1, c2 = box_centre(p)
    # the third edge is the difference of the first two, so |e3|^2 <= 2 |e1|^2 + 2 |e2|^2 and
    # the longest squared edge is below 2 (|e1|^2 + |e2|^2): a bound that needs no third edge
    limit = 2.0 * (noise * (1.0 + 1e-6)) ** 2
    out = []
    terms = np.empty(len(faces))
    block = BLOCK
    for s in range(0, len(faces), block):
        f = faces[s : s + block]
        i0, i1, i2 = f[:, 0], f[:, 1], f[:, 2]
        x0, y0, z0 = np.take(xs, i0), np.take(ys, i0), np.take(zs, i0)
        xb, yb, zb = np.take(xs, i1), np.take(ys, i1), np.take(zs, i1)
        xd, yd, zd = np.take(xs, i2), np.take(ys, i2), np.take(zs, i2)
        terms[s : s + block] = triple_product(
            (x0 - c0, y0 - c1, z0 - c2), (xb - c0, yb - c1, zb - c2), (xd - c0, yd - c1, zd - c2)
        )
        x1, y1, z1 = xb - x0, yb - y0, zb - z0
        x2, y2, z2 = xd - x0, yd - y0, zd - z0
        cx, cy, cz = y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2
        edges = x1 * x1 + y1 * y1 + z1 * z1 + x2 * x2 + y2 * y2 + z2 * z2
        out.append(s + np.flatnonzero(cx * cx + cy * cy + cz * cz <= limit * edges))
    return np.concatenate(out), terms


def _drop_duplicates(faces: np.ndarray) -> tuple[np.ndarray, int]:
    """Faces without repeats of an earlier face with the same corners in the same cyclic order."""
    k = np.argmin(faces, axis=1)
    r = np.arange(len(faces))
    canon = np.stack([faces[r, k], faces[r, (k + 1) % 3], faces[r, (k + 2) % 3]], axis=1)
    _, first = np.unique(row_ids(canon), return_index=True)
    if len(first) == len(faces):
        return faces, 0
    keep = np.zeros(len(faces), dtype=bool)
    keep[first] = True
    return faces[keep], len(faces) - len(first)
