"""Mesh maths and the tolerances built on it, in one place for every stage: the size of a set of
points, triangle normals, signed volumes, and what counts as float noise.

Every tolerance is relative to a size (the bounding-box diagonal of the points concerned), so a
rig in millimetres and the same rig in metres are judged alike.
"""

from __future__ import annotations

import math

import numpy as np

NOISE = 1e-9
"""Float noise, relative to a mesh's size: vertices closer than NOISE x size are one vertex, and a
triangle thinner than that is a line. Float32 coordinates carry ~6e-8 relative error, float64
~1e-16: CAD exporters leave cracks of 1e-16..1e-10 of the part's size between faces that should
share an edge (trimesh's own test models, a quadruped's legs), so 1e-9 closes them, while the
smallest real feature of a part (a 0.1 mm chamfer on a 1 m link is 1e-4) is five orders above."""

BLOCK = 1 << 13
"""Faces per block in the mesh stage's per-face arithmetic: each temporary is then 64 KB, below
glibc's threshold for giving an allocation its own fresh pages (128 KB). Larger temporaries are
mapped anew each time and every first touch of a page faults: measured on a 50k-face part, the
line prefilter took 7.9 ms in blocks of 32k faces and 1.6 ms in blocks of 8k."""

FLAT = 1e-12
"""A closed shell whose |volume| is below FLAT x size^3 encloses nothing (two-sided faces, or
all faces in one plane)."""


def matmul(a, b) -> np.ndarray:
    """`a @ b` in float64 ((..., n, k) @ (..., k, m) stacks, broadcast; a (k,) vector `b` too) as
    IEEE products summed in index order, each one numpy operation: the same bits on every
    machine. Why: numpy's `@` calls BLAS, whose kernel is chosen for the CPU (OpenBLAS's Haswell
    kernel fuses multiply-adds, its Sandybridge one does not), so bind transforms and placed
    tessellations, hence unions, differed in their last bits between machines: 47 of 91 outputs
    of the examples and test rigs under OPENBLAS_CORETYPE=Sandybridge. k is 3 or 4 here (k
    passes). Slower than `@` (measured: 600 4x4 products 236 vs 101 us, a (100k, 3) by 3-vector
    product 0.29 vs 0.11 ms), which is nothing beside a compile; large tables go elsewhere
    (rigc.geometry.fields forms its own in reused buffers)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.ndim == 1:
        return matmul(a[None], b)[..., 0, :]
    if b.ndim == 1:
        terms = [(a[..., j], b[j]) for j in range(len(b))]
    else:
        terms = [(a[..., :, j, None], b[..., None, j, :]) for j in range(a.shape[-1])]
    out = np.multiply(*terms[0])
    step = np.empty_like(out)  # one buffer for every later term: no allocation (and page faults) per term
    for x, y in terms[1:]:
        np.multiply(x, y, out=step)
        out += step
    return out


def column_bounds(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of each column of an (N, k) array, in its dtype.

    Column by column: numpy reduces `a.min(axis=0)` of a C-ordered (N, 3) array through a slow
    strided loop (~9x slower for 300k points); a strided column reduces at full speed.
    """
    columns = range(points.shape[1])
    return (
        np.array([points[:, k].min() for k in columns], dtype=points.dtype),
        np.array([points[:, k].max() for k in columns], dtype=points.dtype),
    )


def vector_length(v: np.ndarray) -> float:
    """|v| of one vector as sqrt(sum of squares) in index order: np.linalg.norm of a vector is
    BLAS's dot, whose kernel (and so its last bit) depends on the CPU (see `matmul`)."""
    v = np.asarray(v, dtype=np.float64)
    return math.sqrt(float((v * v).sum()))


def diagonal(points: np.ndarray, floor: float = 0.0) -> float:
    """The bounding-box diagonal of the points (model units), at least `floor`: the scale of
    every relative tolerance."""
    p = np.asarray(points, dtype=np.float64)
    if len(p) == 0:
        return floor
    lo, hi = column_bounds(p)
    return max(vector_length(hi - lo), floor)


def triangle_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unnormalised normals (F, 3) = cross(b - a, c - a), twice the area long, in float64.
    Written out per component: np.cross on (F, 3) arrays is ~3x slower for the same products."""
    p = np.asarray(points, dtype=np.float64)
    a, b, c = (np.take(p, faces[:, k], axis=0) for k in range(3))
    u, w = b - a, c - a
    out = np.empty_like(u)
    out[:, 0] = u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1]
    out[:, 1] = u[:, 2] * w[:, 0] - u[:, 0] * w[:, 2]
    out[:, 2] = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    return out


def unit_normals(tri: np.ndarray) -> np.ndarray:
    """(F, 3, 3) triangle corners -> (F, 3) unit normals (float64); degenerate faces get +Y."""
    n = triangle_normals(tri.reshape(-1, 3), np.arange(3 * len(tri)).reshape(-1, 3))
    length = np.linalg.norm(n, axis=1)
    ok = length > 1e-30
    out = np.zeros_like(n)
    out[:, 1] = 1.0
    out[ok] = n[ok] / length[ok, None]
    return out


def signed_volumes(
    points: np.ndarray, faces: np.ndarray, shell: np.ndarray, n_shells: int, terms: np.ndarray | None = None
) -> np.ndarray:
    """Enclosed volume of each closed shell (faces labelled by `shell`), positive when wound
    outward. Summed about the bounding box's centre: far from the origin, a x (b x c) of each
    face is huge and the sum cancels to noise. `terms`: `volume_terms(points, faces)` when the
    caller has them already."""
    det = volume_terms(points, faces) if terms is None else terms
    return np.bincount(shell, weights=det, minlength=n_shells) / 6.0


def volume_terms(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F,) a . (b x c) of each face's corners about the points' bounding-box centre (six times
    the signed volume of the tetrahedron it makes with the centre)."""
    p = np.asarray(points, dtype=np.float64)
    # corners gathered one coordinate column at a time and in blocks of BLOCK faces: the same
    # numbers as gathering (F, 3) rows at once, in 0.32x the time (50k faces, medians); each
    # column centred on its own (the numbers of p - centre, without that (N, 3) temporary)
    centre = box_centre(p)
    x, y, z = (p[:, k] - centre[k] for k in range(3))
    det = np.empty(len(faces))
    for s in range(0, len(faces), BLOCK):
        f = faces[s : s + BLOCK]
        i0, i1, i2 = f[:, 0], f[:, 1], f[:, 2]
        a = np.take(x, i0), np.take(y, i0), np.take(z, i0)
        b = np.take(x, i1), np.take(y, i1), np.take(z, i1)
        d = np.take(x, i2), np.take(y, i2), np.take(z, i2)
        det[s : s + BLOCK] = triple_product(a, b, d)
    return det


def box_centre(p: np.ndarray) -> np.ndarray:
    """The centre of the bounding box of (N, 3) points (`volume_terms`' origin)."""
    lo, hi = column_bounds(p)
    return (lo + hi) / 2.0


def triple_product(a, b, d) -> np.ndarray:
    """a . (b x d) of three corners given as (x, y, z) column triples, written out in one fixed
    order (so every caller gets the same numbers)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    d0, d1, d2 = d
    return a0 * (b1 * d2 - b2 * d1) + a1 * (b2 * d0 - b0 * d2) + a2 * (b0 * d1 - b1 * d0)


def signed_volume(points: np.ndarray, faces: np.ndarray) -> float:
    """Enclosed volume of a closed triangle mesh, positive when it is wound outward."""
    if len(faces) == 0:
        return 0.0
    return float(signed_volumes(points, faces, np.zeros(len(faces), dtype=np.int64), 1)[0])


def row_ids(rows: np.ndarray) -> np.ndarray:
    """An int64 id per row of an (M, 3) array of vertex indices, equal for equal rows: the three
    indices packed into one integer when they fit 21 bits each (a 1-D np.unique is ~10x faster
    than np.unique(axis=0)), else np.unique(axis=0)'s own labels."""
    rows = np.asarray(rows, dtype=np.int64)
    if len(rows) == 0:
        return np.zeros(0, dtype=np.int64)
    top = int(rows.max()) + 1
    if top < 2**21:
        return (rows[:, 0] * top + rows[:, 1]) * top + rows[:, 2]
    return np.unique(rows, axis=0, return_inverse=True)[1].reshape(-1)


def unique_sorted(values: np.ndarray) -> np.ndarray:
    """`np.unique(values)` (the distinct values, ascending, flattened), by one sort and a mask.

    Why: numpy 2.4's np.unique without return_* options goes through a hash table, which on
    this machine is ~14x slower than sorting: 200k random int64 keys, 36.7 ms against 2.6 ms
    (the 100k smooth centipede made 47 such calls, 15 ms); it also imports numpy.ma (~12 ms of
    a start). The same array comes out, so outputs do not change.
    """
    flat = np.sort(np.ravel(values))
    if len(flat) < 2:
        return flat
    keep = np.empty(len(flat), dtype=bool)
    keep[0] = True
    np.not_equal(flat[1:], flat[:-1], out=keep[1:])
    return flat[keep]
