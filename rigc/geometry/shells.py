"""Parts kept out of the union (`union: false`) and the part pairs that meet in it.

A robot's links are separate rigid bodies: welding a gripper to the forearm it sits inside binds
the gripper's seam vertices to the forearm, and every pose then stretches triangles across the
robot. A `union: false` part skips the boolean: its placed solid's own closed mesh joins the
union's mesh as further shells, every vertex on its bone (no seam can form, since no vertex is
shared). The combined arrays go through the union's canonical order, so the bytes do not depend
on manifold3d's scheduling.
"""

from __future__ import annotations

import numpy as np

from rigc.geometry.parts import PartInstances
from rigc.geometry.union import UnionMesh, canonical_order, union_with_provenance


def union_with_shells(parts: PartInstances, unite: np.ndarray) -> UnionMesh:
    """The union of the parts with `unite[k]` True, plus every other part as its own shell(s).

    `face_part` indexes all parts (spec order). The unioned subset runs through
    `union_with_provenance` unchanged; the separate parts' meshes are appended as they are
    (float32, as manifold3d writes every mesh)."""
    kept = np.flatnonzero(unite)
    chunks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    slivers: tuple[int, ...] = ()
    if len(kept):
        sub = PartInstances(
            [parts.solids[k] for k in kept],
            parts.shape_ids[kept],
            parts.placements[kept],
            parts.triangles[kept],
        )
        union = union_with_provenance(sub)
        chunks.append((union.points, union.faces.astype(np.int64), kept[union.face_part]))
        slivers = tuple(int(kept[k]) for k in union.sliver_parts)
    for k in np.flatnonzero(~np.asarray(unite, dtype=bool)).tolist():
        mesh = parts.solids[k].to_mesh()
        faces = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
        points = np.asarray(mesh.vert_properties, dtype=np.float32)[:, :3]
        chunks.append((points, faces, np.full(len(faces), k, dtype=np.int64)))
    offsets = np.cumsum([0] + [len(c[0]) for c in chunks])
    points = np.concatenate([c[0] for c in chunks]).astype(np.float32)
    faces = np.concatenate([c[1] + offsets[n] for n, c in enumerate(chunks)])
    face_part = np.concatenate([c[2] for c in chunks])
    return UnionMesh(*canonical_order(points, faces, face_part), slivers)


def seam_part_pairs(
    faces: np.ndarray, face_part: np.ndarray, seam_vertex: np.ndarray | None = None
) -> np.ndarray:
    """(K, 2) sorted unique pairs of parts that share a vertex of the mesh (where the union
    welded them: they overlap or touch). Vectorised over the (vertex, part) incidences: each
    vertex's distinct parts are a run of the sorted incidences, and pairs within a run are
    taken at every distance d up to the longest run (a vertex has a handful of parts).

    Only seam vertices can pair parts, so the corners are first cut down to those of seam
    vertices: `seam_vertex` (V,) when the caller has it (the binding finds them on its way,
    `Binding.seam_vertex`), else the vertices whose lowest and highest part differ
    (`minimum.at` / `maximum.at` over the corners, no sort). A sixth of the corners on the
    bench centipede; their incidences are one key each (int32 where it fits: half the sort),
    with each corner's part read from its face, not from a per-corner copy (`np.unique(axis=0)`
    sorts rows as opaque records, far slower). 1M bench centipede (643k faces, 600 parts):
    43 -> 12 ms given the binding's seam vertices (with bind_rigid: 65 -> 40 ms); 100k: 6.9 ->
    4.4 ms with bind_rigid.
    """
    corners = faces.reshape(-1)
    if len(corners) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    face_part = np.asarray(face_part, dtype=np.int64)
    n_parts = int(face_part.max()) + 1
    n_vertices = int(corners.max()) + 1
    if seam_vertex is None:
        parts = np.repeat(face_part, 3)
        lo = np.full(n_vertices, n_parts, dtype=np.int64)
        hi = np.full(n_vertices, -1, dtype=np.int64)
        np.minimum.at(lo, corners, parts)
        np.maximum.at(hi, corners, parts)
        seam_vertex = lo != hi
    at = np.flatnonzero(np.take(seam_vertex, corners))
    key_type = np.int32 if n_vertices * n_parts < np.iinfo(np.int32).max else np.int64
    incid = _sorted_unique(
        np.take(corners, at).astype(key_type) * key_type(n_parts)
        + np.take(face_part, at // 3).astype(key_type)
    )
    vertex, part = incid // n_parts, (incid % n_parts).astype(np.int64)
    out = []
    for d in range(1, len(incid)):
        same = vertex[d:] == vertex[:-d]
        if not same.any():
            break
        out.append(part[:-d][same] * n_parts + part[d:][same])
    if not out:
        return np.zeros((0, 2), dtype=np.int64)
    keys = _sorted_unique(np.concatenate(out))
    return np.stack([keys // n_parts, keys % n_parts], axis=1)


def _sorted_unique(keys: np.ndarray) -> np.ndarray:
    """np.unique of integer keys by one sort (numpy 2's hashing unique is ~3x slower here)."""
    keys = np.sort(keys)
    keep = np.empty(len(keys), dtype=bool)
    keep[:1] = True
    np.not_equal(keys[1:], keys[:-1], out=keep[1:])
    return keys[keep]
