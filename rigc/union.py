"""Union of all part solids with manifold3d, keeping the part of every output triangle.

One batch union (manifold3d parallelises it); provenance comes from `as_original()` ids, which
manifold3d carries through booleans as triangle runs (`run_index` / `run_original_id`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class UnionMesh:
    points: np.ndarray  # (V, 3) float32, welded
    faces: np.ndarray  # (F, 3) int32, outward-wound
    face_part: np.ndarray  # (F,) int32 index into the parts list


def union_with_provenance(parts) -> UnionMesh:
    """Union placed part solids (a `rigc.parts.PartInstances`) into one welded mesh with the
    part of every triangle.

    The result is in canonical order (vertices sorted by position, faces by part then vertex
    indices), so the bytes written later do not depend on manifold3d's thread scheduling or on
    the original ids earlier compiles in the same process consumed.
    """
    from manifold3d import Error, Manifold, Mesh, OpType

    result = Manifold.batch_boolean(list(parts.solids), OpType.Add)
    if result.status() != Error.NoError:
        raise RuntimeError(f"manifold3d union failed: {result.status()}")
    mesh = result.to_mesh()
    run_part = runs_to_parts(mesh, parts.shape_ids, parts.placements)
    points, faces, face_part = canonical_order(*_mesh_arrays(mesh, run_part))
    if has_slivers(points, faces):
        # Where parts meet flush (tangent faces) the float32 mesh can hold zero-area slivers.
        # Rebuilding from it (one run per part, so provenance survives) lets manifold3d
        # collapse them, so the output is one that manifold3d itself accepts unchanged.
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
        points, faces, face_part = canonical_order(*_mesh_arrays(rebuilt, run_part))
    return UnionMesh(points, faces, face_part)


def runs_to_parts(mesh, shape_ids: np.ndarray, placements: np.ndarray) -> np.ndarray:
    """The part of each triangle run: its original id names the canonical shape, its transform
    the placement. (Exactly coincident copies of one shape are one solid: the first part
    listed takes it.) A loop over runs (about one per part), never over triangles."""
    run_ids = np.asarray(mesh.run_original_id, dtype=np.int64)
    run_xf = np.swapaxes(np.asarray(mesh.run_transform, dtype=np.float64).reshape(-1, 4, 3), 1, 2)
    if len(run_xf) == 0:  # manifold3d leaves it empty when every run is untransformed
        run_xf = np.broadcast_to(np.eye(4)[:3], (len(run_ids), 3, 4))
    run_part = np.empty(len(run_ids), dtype=np.int64)
    flat = placements[:, :3, :4]
    for r, (oid, xf) in enumerate(zip(run_ids, run_xf, strict=True)):
        candidates = np.flatnonzero(shape_ids == oid)
        if len(candidates) == 0:
            raise RuntimeError(f"manifold3d returned a triangle run with an unknown original id {oid}")
        error = np.abs(flat[candidates] - xf).max(axis=(1, 2))
        best = int(np.argmin(error))  # argmin keeps the first of equal errors
        if error[best] > 1e-4 * (1.0 + np.abs(xf).max()):
            raise RuntimeError(f"triangle run {r}: its transform matches no part placement")
        run_part[r] = candidates[best]
    return run_part


def _mesh_arrays(mesh, run_part: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points float32, faces int64, part per face) of a manifold3d MeshGL, given run parts."""
    faces = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    points = np.asarray(mesh.vert_properties, dtype=np.float32)[:, :3]
    run_index = np.asarray(mesh.run_index, dtype=np.int64)
    face_part = np.repeat(run_part, np.diff(run_index) // 3)
    if len(face_part) != len(faces):
        raise RuntimeError("triangle runs do not cover the union's triangles")
    return points, faces, face_part


def canonical_order(
    points: np.ndarray, faces: np.ndarray, face_part: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices sorted by (x, y, z); each face rotated to start at its lowest vertex (winding
    kept); faces sorted by (part, vertices). Identical geometry then gives identical arrays."""
    vorder = np.lexsort((points[:, 2], points[:, 1], points[:, 0]))
    rank = np.empty_like(vorder)
    rank[vorder] = np.arange(len(vorder))
    f = rank[faces]
    first = np.argmin(f, axis=1)
    f = np.take_along_axis(f, (first[:, None] + np.arange(3)) % 3, axis=1)
    # In a manifold every directed edge (v0, v1) belongs to one face, so (part, v0, v1) orders
    # the faces completely: one int64 key when it fits, else a three-key lexsort.
    n = max(len(points), 1)
    if (int(face_part.max(initial=0)) + 1) * n * n < 2**62:
        forder = np.argsort((face_part.astype(np.int64) * n + f[:, 0]) * n + f[:, 1], kind="stable")
    else:
        forder = np.lexsort((f[:, 2], f[:, 1], f[:, 0], face_part))
    return (
        np.ascontiguousarray(points[vorder], dtype=np.float32),
        np.ascontiguousarray(f[forder], dtype=np.int32),
        np.ascontiguousarray(face_part[forder], dtype=np.int32),
    )


def has_slivers(points: np.ndarray, faces: np.ndarray) -> bool:
    """True if some triangle is degenerate at manifold3d's precision: its height over its
    longest edge is below 1e-11 of the mesh size (manifold3d collapses below ~1e-12; healthy
    triangles of a 1M-triangle union go down to ~2e-10)."""
    if len(faces) == 0:
        return False
    pts = points.astype(np.float64)
    a = pts[faces[:, 0]]
    e1 = pts[faces[:, 1]] - a
    e2 = pts[faces[:, 2]] - a
    cross = np.cross(e1, e2)
    doubled_area_sq = np.einsum("ij,ij->i", cross, cross)
    e3 = e2 - e1
    longest_sq = np.maximum(
        np.maximum(np.einsum("ij,ij->i", e1, e1), np.einsum("ij,ij->i", e2, e2)),
        np.einsum("ij,ij->i", e3, e3),
    )
    scale = float(np.linalg.norm(pts.max(0) - pts.min(0)))
    # height = doubled area / longest edge <= 1e-11 * scale, compared squared (no square roots)
    return bool(np.any(doubled_area_sq <= (1e-11 * scale) ** 2 * longest_sq))
