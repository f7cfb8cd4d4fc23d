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


def union_with_provenance(solids: list) -> UnionMesh:
    """Union solids (manifold3d Manifolds, one per part) into one welded mesh with provenance."""
    from manifold3d import Error, Manifold, OpType

    originals = [s.as_original() for s in solids]
    ids = np.array([s.original_id() for s in originals], dtype=np.int64)
    result = Manifold.batch_boolean(originals, OpType.Add)
    if result.status() != Error.NoError:
        raise RuntimeError(f"manifold3d union failed: {result.status()}")
    mesh = result.to_mesh()
    if _has_degenerate(mesh):
        # The float32 mesh can hold zero-area slivers where parts meet flush (tangent faces).
        # Rebuilding from it (runs included, so provenance survives) lets manifold3d collapse
        # them, so the output is one that manifold3d itself accepts unchanged.
        mesh = Manifold(mesh).to_mesh()
    faces = np.asarray(mesh.tri_verts, dtype=np.int32).reshape(-1, 3)
    points = np.asarray(mesh.vert_properties, dtype=np.float32)[:, :3]
    run_index = np.asarray(mesh.run_index, dtype=np.int64)
    run_ids = np.asarray(mesh.run_original_id, dtype=np.int64)
    order = np.argsort(ids)
    pos = np.searchsorted(ids[order], run_ids)
    if np.any(pos >= len(ids)) or np.any(ids[order][np.minimum(pos, len(ids) - 1)] != run_ids):
        raise RuntimeError("manifold3d returned a triangle run with an unknown original id")
    run_part = order[pos]
    face_part = np.repeat(run_part, np.diff(run_index) // 3).astype(np.int32)
    if len(face_part) != len(faces):
        raise RuntimeError("triangle runs do not cover the union's triangles")
    return UnionMesh(np.array(points, dtype=np.float32, order="C"), faces, face_part)


def _has_degenerate(mesh) -> bool:
    """True if some triangle is (nearly) zero-area relative to the mesh's size."""
    pts = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    tri = np.asarray(mesh.tri_verts, dtype=np.int64)
    if len(tri) == 0:
        return False
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    doubled_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    longest = np.sqrt(np.max([((b - a) ** 2).sum(1), ((c - b) ** 2).sum(1), ((a - c) ** 2).sum(1)], axis=0))
    scale = float(np.linalg.norm(pts.max(0) - pts.min(0)))
    # height of each triangle over its longest edge, against manifold's float32 precision
    return bool(np.any(doubled_area <= 1e-6 * scale * np.maximum(longest, 1e-30)))
