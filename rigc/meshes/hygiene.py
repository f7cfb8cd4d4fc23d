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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.meshes.base import RawMesh, fail, plural
from rigc.meshes.measure import NOISE, diagonal, row_ids, triangle_normals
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
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    used_idx = np.flatnonzero(used)
    if not np.isfinite(v[used_idx]).all():
        raise fail("the mesh has a vertex coordinate that is not a finite number")
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used_idx] = np.arange(len(used_idx))
    vu, fu = v[used_idx], remap[f]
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
        faces = faces[~zero]
        welded = (0, 0)
    faces, lines, split = _drop_collinear(positions, faces, noise)
    zero_faces += lines
    if zero_faces:
        what = f"dropped {plural(zero_faces, 'face')} of zero area (a repeated corner, or three corners on a line)"
        changes.append(
            what
            + (f"; split {plural(split, 'face')} across them to keep the surface closed" if split else "")
        )
    faces, dups = _drop_duplicates(faces)
    if dups:
        changes.append(f"dropped {plural(dups, 'duplicated face')} (the same triangle twice)")
    if len(faces) == 0:
        raise fail("the mesh has no faces of any area (every face is a point or a line)")
    return compacted(positions, faces, vu[first], size, tuple(changes), welded)


def compacted(positions, faces, origin, size: float, changes: tuple[str, ...], welded=(0, 0)) -> Cleaned:
    """A Cleaned mesh of only the vertices its faces use (in their order)."""
    used = np.zeros(len(positions), dtype=bool)
    used[faces.ravel()] = True
    if used.all():
        return Cleaned(positions, faces, origin, size, changes, welded)
    remap = np.cumsum(used) - 1
    return Cleaned(positions[used], remap[faces], origin[used], size, changes, welded)


def _first_group(group: np.ndarray | None, first: np.ndarray) -> np.ndarray | None:
    return None if group is None else group[first]


def _repeats(faces: np.ndarray) -> np.ndarray:
    return (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])


def _drop_collinear(p: np.ndarray, faces: np.ndarray, noise: float | None) -> tuple[np.ndarray, int, int]:
    """(faces without those whose corners lie on a line, how many dropped, how many faces across
    their long edge were split at the middle corner). A line's height is its twice-area over its
    longest edge; below the noise it has no area."""
    if noise is None or len(faces) == 0:
        return faces, 0, 0
    twice_area = np.linalg.norm(triangle_normals(p, faces), axis=1)
    e = np.stack(
        [p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 1]], p[faces[:, 0]] - p[faces[:, 2]]], 1
    )
    elen = np.linalg.norm(e, axis=2)
    longest = elen.max(axis=1)
    line = twice_area <= noise * longest
    if not line.any():
        return faces, 0, 0
    rows = np.flatnonzero(line)
    k = np.argmax(elen[rows], axis=1)  # the long edge runs from corner k to corner k+1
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
        return faces[keep], len(rows), 0
    t = target[use]
    nb = faces[t]
    # rotate each neighbour so it reads (b, a, x)
    pos_b = np.argmax(nb == b[use][:, None], axis=1)
    x = nb[np.arange(len(t)), (pos_b + 2) % 3]
    new = np.concatenate([np.stack([b[use], mid[use], x], 1), np.stack([mid[use], a[use], x], 1)])
    keep[t] = False
    return np.concatenate([faces[keep], new]), len(rows), len(use)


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
