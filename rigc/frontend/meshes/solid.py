"""From a raw triangle mesh to a closed, manifold, outward-wound solid, or a clear error.

Order: merge vertices (exact duplicates, or `weld`), then refuse degenerate faces, holes and
cracks (boundary edges), non-manifold edges, inconsistent winding, shells without volume; then
orient: a mesh whose signed volume is negative is reversed as a whole; then a shell that
still encloses negative volume is kept when it lies inside a positive shell (a cavity) and
reversed otherwise; positive shells are never turned, even when they overlap (stacked
primitives); `flipped` tells the caller. Nothing is
dropped except vertices no face uses. manifold3d is not consulted: fed open or non-manifold
triangles it has returned "no error" while silently dropping faces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.frontend.meshes.base import MeshFileError, RawMesh, fail, fmt_point, plural
from rigc.frontend.meshes.weld import close_pairs, components, merge_vertices


@dataclass(frozen=True, eq=False)
class SolidMesh:
    """A closed, manifold, consistently outward-wound triangle mesh.

    vertices float64 (K, 3) (merged; in order of first use by `faces`), faces int64 (M, 3) in
    the file's face order, volume > 0 (model units cubed), flipped: some or all of the file's
    faces were wound inside out and have been reversed (worth a warning).
    """

    vertices: np.ndarray
    faces: np.ndarray
    volume: float
    flipped: bool


def solid_mesh(raw: RawMesh, weld: float | None = None) -> SolidMesh:
    """Merge duplicate (or, with `weld`, close) vertices and check the result is a solid."""
    return _solid(raw, weld, suggest=True)


def _solid(raw: RawMesh, weld, suggest: bool) -> SolidMesh:
    v, f, weld = _checked_input(raw, weld)
    faces, positions, origin = _merged(v, f, weld)
    order, run_start = _check_edges(raw, weld, suggest, faces, positions, origin)
    _check_winding(faces, order, run_start, origin)
    faces, volume, flipped = _orient(positions, faces)
    # vertices in order of first use, faces in the file's order
    nv = len(positions)
    order_first = np.full(nv, faces.size, dtype=np.int64)
    np.minimum.at(order_first, faces.ravel(), np.arange(faces.size))
    new_order = np.argsort(order_first, kind="stable")
    rank = np.empty(nv, dtype=np.int64)
    rank[new_order] = np.arange(nv)
    return SolidMesh(
        np.ascontiguousarray(positions[new_order]),
        np.ascontiguousarray(rank[faces]),
        float(volume),
        bool(flipped),
    )


def _checked_input(raw: RawMesh, weld) -> tuple[np.ndarray, np.ndarray, float | None]:
    """(vertices, faces, weld) once the shapes, the weld, finiteness and repeated corners pass."""
    v = np.asarray(raw.vertices, dtype=np.float64)
    f = np.asarray(raw.faces)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
        raise ValueError("RawMesh needs vertices (N, 3) and faces (M, 3)")
    f = f.astype(np.int64, copy=False)
    if weld is not None:
        if (
            isinstance(weld, bool)
            or not isinstance(weld, (int, float, np.floating, np.integer))
            or not (np.isfinite(weld) and weld > 0)
        ):
            raise fail(f"weld must be a positive number, not {weld!r}")
        weld = float(weld)
    if len(f) == 0:
        raise fail("the mesh has no faces")
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError("RawMesh faces refer to vertices that do not exist")
    if not np.isfinite(v).all():
        raise fail("the mesh has a vertex coordinate that is not a finite number")
    same = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    if same.any():
        k = int(np.argmax(same))
        raise fail(
            f"the mesh has {plural(int(same.sum()), 'degenerate face')} (a face that uses one vertex twice), "
            f"e.g. the triangle with corners {_corners(v, f[k])}"
        )
    return v, f, weld


def _merged(v: np.ndarray, f: np.ndarray, weld: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(faces on merged vertices, merged positions, a file vertex per merged vertex for
    messages in the file's coordinates); refuses faces that merging collapses."""
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    used_idx = np.flatnonzero(used)
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used_idx] = np.arange(len(used_idx))
    vu = v[used_idx]
    labels, positions, first, _ = merge_vertices(vu, weld)
    faces = labels[remap[f]]
    collapsed = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    if collapsed.any():
        k = int(np.argmax(collapsed))
        where = _corners(v, f[k])
        if weld is None:
            raise fail(
                f"the mesh has {plural(int(collapsed.sum()), 'degenerate face')} (two corners at the same "
                f"position), e.g. the triangle with corners {where}"
            )
        corners = v[f[collapsed]]
        shortest = float(np.min(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2)))
        raise fail(
            f"weld {weld:g} collapses {plural(int(collapsed.sum()), 'face')} (corners closer than the weld become "
            f"one vertex), e.g. the triangle with corners {where}, whose shortest edge is {shortest:.3g} long; "
            f"use a weld smaller than the mesh's shortest edges"
        )
    return faces, positions, vu[first]


def _check_edges(raw, weld, suggest: bool, faces: np.ndarray, positions: np.ndarray, origin: np.ndarray):
    """Every undirected edge in exactly two faces, else holes / non-manifold edges are refused.
    Returns (the order sorting the directed edges by undirected key, where each key's run starts)."""
    nv = len(positions)
    d0, d1 = faces.ravel(), faces[:, [1, 2, 0]].ravel()
    lo, hi = np.minimum(d0, d1), np.maximum(d0, d1)
    key = lo * nv + hi
    # one sort of the 3M edge keys; runs of equal keys are the undirected edges
    order = np.argsort(key)
    ks = key[order]
    run_start = np.flatnonzero(np.concatenate(([True], ks[1:] != ks[:-1])))
    run_len = np.diff(np.concatenate((run_start, [len(ks)])))
    if (run_len == 2).all():
        return order, run_start
    per_edge = np.empty(len(key), dtype=np.int64)
    per_edge[order] = np.repeat(run_len, run_len)
    boundary, nonmanifold = per_edge == 1, per_edge > 2
    problems = []

    def edge(e: int) -> str:
        return f"the edge from {fmt_point(origin[d0[e]])} to {fmt_point(origin[d1[e]])}"

    if boundary.any():
        nb = int((run_len == 1).sum())
        e = int(np.argmax(boundary))  # the first in the file's face order
        text = f"the mesh is not closed: it has {plural(nb, 'boundary edge')} (holes or cracks in the surface), e.g. {edge(e)}"
        problems.append(text + (_suggest_weld(raw, weld, positions, lo, hi, boundary) if suggest else ""))
    if nonmanifold.any():
        nn = int((run_len > 2).sum())
        text = f"the mesh is not manifold: {plural(nn, 'edge is', 'edges are')} shared by more than two faces, e.g. {edge(int(np.argmax(nonmanifold)))}"
        dup = _duplicate_faces(faces)
        problems.append(
            text
            + (f" ({plural(dup, 'face is', 'faces are')} duplicated: the same triangle twice)" if dup else "")
        )
    if len(problems) == 2:
        raise fail(f"{problems[0]}; it is also {problems[1].removeprefix('the mesh is ')}")
    raise fail(problems[0])


def _check_winding(faces: np.ndarray, order: np.ndarray, run_start: np.ndarray, origin: np.ndarray) -> None:
    """Every edge is in exactly two faces: they must run along it in opposite directions."""
    d0, d1 = faces.ravel(), faces[:, [1, 2, 0]].ravel()
    forward = d0 < d1
    first, second = order[run_start], order[run_start + 1]
    wrong = forward[first] == forward[second]
    if wrong.any():
        e = int(np.minimum(first[wrong], second[wrong]).min())
        raise fail(
            f"the mesh is not consistently wound: {plural(int(wrong.sum()), 'edge joins', 'edges join')} faces "
            f"whose corners run the same way along it (some faces are flipped), e.g. the edge "
            f"from {fmt_point(origin[d0[e]])} to {fmt_point(origin[d1[e]])}; make the face normals "
            "consistent in your modelling tool"
        )


def _corners(v: np.ndarray, face: np.ndarray) -> str:
    return ", ".join(fmt_point(v[i]) for i in face)


def _duplicate_faces(faces: np.ndarray) -> int:
    s = np.sort(faces, axis=1)
    _, counts = np.unique(s, axis=0, return_counts=True)
    return int((counts[counts > 1] - 1).sum())


def _signed_volumes(p: np.ndarray, faces: np.ndarray, shell: np.ndarray, n_shells: int) -> np.ndarray:
    c = (p.min(axis=0) + p.max(axis=0)) / 2.0  # centred: less cancellation
    q = p - c
    a, b, d = q[faces[:, 0]], q[faces[:, 1]], q[faces[:, 2]]
    det = (
        a[:, 0] * (b[:, 1] * d[:, 2] - b[:, 2] * d[:, 1])
        + a[:, 1] * (b[:, 2] * d[:, 0] - b[:, 0] * d[:, 2])
        + a[:, 2] * (b[:, 0] * d[:, 1] - b[:, 1] * d[:, 0])
    )
    return np.bincount(shell, weights=det, minlength=n_shells) / 6.0


def _orient(p: np.ndarray, faces: np.ndarray):
    """Shells, their volumes and orientation. Returns (faces, volume, flipped)."""
    nv = len(p)
    shell_of_vertex = _shells(nv, faces)
    roots, vshell = np.unique(shell_of_vertex, return_inverse=True)
    fshell = vshell[faces[:, 0]]
    n_shells = len(roots)
    vol = _signed_volumes(p, faces, fshell, n_shells)
    lo = np.full((n_shells, 3), np.inf)
    hi = np.full((n_shells, 3), -np.inf)
    np.minimum.at(lo, vshell, p)
    np.maximum.at(hi, vshell, p)
    size = np.linalg.norm(hi - lo, axis=1)
    flat = np.abs(vol) <= 1e-12 * size**3
    if flat.any():
        s = int(np.argmax(flat))
        where = f" (the shell around {fmt_point((lo[s] + hi[s]) / 2)})" if n_shells > 1 else ""
        what = (
            f"{plural(int(flat.sum()), 'shell')} of the mesh's {n_shells} enclose"
            if n_shells > 1
            else "the mesh encloses"
        )
        raise fail(f"{what} no volume{where}: it is flat (two-sided faces, or all in one plane)")
    # inside out as a whole (negative total): turn every shell first
    whole = vol.sum() < 0
    if whole:
        vol = -vol
    negative = vol < 0
    reverse = np.full(n_shells, whole)
    if negative.any():
        # a negative shell inside a positive one is a cavity (a hollow part); one that is not
        # inside any positive shell is inside out. Positive shells are never turned, even when
        # they overlap (stacked primitives are common and mean "the union")
        lone = negative & ~_inside_positive(p, faces, fshell, vshell, lo, hi, vol)
        reverse ^= lone
        vol = np.where(lone, -vol, vol)
    if reverse.any():
        rf = reverse[fshell]
        faces = faces.copy()
        faces[rf] = faces[rf][:, ::-1]
    volume = float(vol.sum())
    if not volume > 0:
        raise fail("the mesh encloses no volume")
    return faces, volume, bool(reverse.any())


def _shells(nv: int, faces: np.ndarray) -> np.ndarray:
    a = np.concatenate([faces[:, 0], faces[:, 1]])
    b = np.concatenate([faces[:, 1], faces[:, 2]])
    return components(nv, a, b)


def _inside_positive(p, faces, fshell, vshell, lo, hi, vol) -> np.ndarray:
    """For each negative shell, whether one of its vertices lies inside a positive shell
    (generalized winding number of that shell > 1/2; only shells whose bounding box contains
    the vertex are evaluated). False for positive shells."""
    n_shells = len(vol)
    order = np.argsort(fshell, kind="stable")
    fs = faces[order]
    bounds = np.searchsorted(fshell[order], np.arange(n_shells + 1))
    probe_vertex = np.full(n_shells, len(p), dtype=np.int64)
    np.minimum.at(probe_vertex, vshell, np.arange(len(p)))
    out = np.zeros(n_shells, dtype=bool)
    for s in np.flatnonzero(vol < 0).tolist():
        q = p[probe_vertex[s]]
        boxes = np.flatnonzero((lo <= q).all(axis=1) & (hi >= q).all(axis=1) & (vol > 0))
        for t in boxes.tolist():
            if abs(_winding(p, fs[bounds[t] : bounds[t + 1]], q)) > 0.5:
                out[s] = True
                break
    return out


def _winding(p, tri, q) -> float:
    """Generalized winding number of the closed triangle set `tri` at point q."""
    a = p[tri[:, 0]] - q
    b = p[tri[:, 1]] - q
    c = p[tri[:, 2]] - q
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("ij,ij->i", a, b) * lc
        + np.einsum("ij,ij->i", a, c) * lb
        + np.einsum("ij,ij->i", b, c) * la
    )
    return float(np.arctan2(det, den).sum() * 2.0 / (4.0 * np.pi))


def _suggest_weld(raw, weld, positions, lo, hi, boundary) -> str:
    """'; the cracks are at most X wide: try `weld: Y`' when such a weld provably closes the
    mesh (checked by running the whole check with it), else ''."""
    nv = len(positions)
    bverts = np.unique(np.concatenate([lo[boundary], hi[boundary]]))
    if len(bverts) > 2_000_000:
        return ""
    edge_len = np.linalg.norm(positions[lo] - positions[hi], axis=1)
    shortest = float(edge_len.min())
    if not shortest > 0:
        return ""
    pb = positions[bverts]
    i, j = close_pairs(pb, shortest)
    if len(i) == 0:
        return ""
    # pairs joined by a mesh edge are neighbours along a hole's rim, not across a crack
    gi, gj = bverts[i], bverts[j]
    keys = np.minimum(gi, gj) * nv + np.maximum(gi, gj)
    edge_keys = np.unique(lo * nv + hi)
    adjacent = np.isin(keys, edge_keys)
    i, j = i[~adjacent], j[~adjacent]
    d = np.linalg.norm(pb[i] - pb[j], axis=1)
    nearest = np.full(len(pb), np.inf)
    np.minimum.at(nearest, i, d)
    np.minimum.at(nearest, j, d)
    if not np.isfinite(nearest).all():
        return ""  # some rim vertex has no partner across a crack: a real hole
    widest = float(nearest.max())
    base = max(widest * 1.5, weld * 2 if weld else 0.0)
    for candidate in _nice_above(base, shortest):
        try:
            _solid(raw, candidate, suggest=False)
        except MeshFileError:
            continue
        return f"; the cracks are at most {widest:.3g} wide: try `weld: {candidate:g}`"
    return ""


def _nice_above(x: float, limit: float):
    """1, 2, 5 x 10^k values from just above x, below limit (at most 4)."""
    if not x > 0:
        return []
    k = int(np.floor(np.log10(x)))
    out = []
    for e in range(k, k + 3):
        for m in (1, 2, 5):
            y = float(f"{m}e{e}")
            if x < y < limit and len(out) < 4:
                out.append(y)
    return out
