"""Wavefront OBJ: geometry only (materials and textures are ignored, never loaded)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from rigc.frontend.meshes import MeshFileError


def read(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3) float64, triangles (M, 3) int64) of an OBJ file; polygons are fanned."""
    import trimesh

    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise MeshFileError(f"cannot be read: {exc.strerror or exc}") from None
    try:
        loaded = trimesh.exchange.obj.load_obj(
            io.BytesIO(raw), resolver=None, skip_materials=True, maintain_order=True, group_material=False
        )
    except Exception as exc:  # trimesh raises many types for malformed text
        raise MeshFileError(f"is not a readable OBJ file ({type(exc).__name__}: {exc})") from None
    geometry = loaded.get("geometry", loaded) if isinstance(loaded, dict) else {}
    if "vertices" in geometry:
        geometry = {"mesh": geometry}
    verts_list, faces_list, offset = [], [], 0
    for _, g in sorted(geometry.items()):
        v = np.asarray(g.get("vertices", np.zeros((0, 3))), dtype=np.float64).reshape(-1, 3)
        f = np.asarray(g.get("faces", np.zeros((0, 3))), dtype=np.int64)
        f = fan_triangulate(f.reshape(len(f), -1) if f.size else np.zeros((0, 3), np.int64))
        verts_list.append(v)
        faces_list.append(f + offset)
        offset += len(v)
    vertices = np.vstack(verts_list) if verts_list else np.zeros((0, 3))
    faces = np.vstack(faces_list) if faces_list else np.zeros((0, 3), dtype=np.int64)
    return vertices, faces


def fan_triangulate(polygons: np.ndarray) -> np.ndarray:
    """(n, k) polygons of equal size -> (n * (k - 2), 3) triangles, fanned from corner 0."""
    k = polygons.shape[1]
    if k == 3:
        return polygons
    fans = [polygons[:, [0, i, i + 1]] for i in range(1, k - 1)]
    return np.stack(fans, axis=1).reshape(-1, 3)
