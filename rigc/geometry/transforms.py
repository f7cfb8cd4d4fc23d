"""Transform maths shared by the passes, the back ends and the renderer.

Conventions: column vectors; 4x4 rigid transforms (rotation + translation); rotations in
degrees at the spec's surface, radians inside; quaternions as (x, y, z, w) with w >= 0.
"""

from __future__ import annotations

import math

import numpy as np

from rigc.meshes.measure import column_bounds as column_bounds  # their home is the mesh maths
from rigc.meshes.measure import matmul as matmul

# (x, y, z) -> (x, z, -y): a Z-up model turned Y-up (a -90 degree turn about X). glTF is Y-up,
# and the renderer's views are defined in Y-up axes.
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def affine_inverse(m: np.ndarray) -> np.ndarray:
    """Inverse of (..., 4, 4) affine transforms (any invertible 3x3 part) by the adjugate:
    elementwise IEEE operations, the same bits on every machine (np.linalg.inv is LAPACK's,
    whose BLAS kernel depends on the CPU; see `matmul`)."""
    m = np.asarray(m, dtype=np.float64)
    a = m[..., :3, :3]
    cof = np.empty_like(a)
    for i in range(3):
        for j in range(3):
            r0, r1 = [r for r in range(3) if r != i]
            c0, c1 = [c for c in range(3) if c != j]
            minor = a[..., r0, c0] * a[..., r1, c1] - a[..., r0, c1] * a[..., r1, c0]
            cof[..., i, j] = minor if (i + j) % 2 == 0 else -minor
    det = a[..., 0, 0] * cof[..., 0, 0] + a[..., 0, 1] * cof[..., 0, 1] + a[..., 0, 2] * cof[..., 0, 2]
    out = np.zeros_like(m)
    out[..., :3, :3] = np.swapaxes(cof, -1, -2) / det[..., None, None]
    out[..., :3, 3] = -matmul(out[..., :3, :3], m[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def to_y_up(up_axis: str) -> np.ndarray:
    """The 3x3 rotation taking a spec's model axes (up_axis "Y" or "Z") to Y-up axes."""
    return Z_UP_TO_Y_UP.copy() if up_axis == "Z" else np.eye(3)


def facing_turn(up_axis: str, facing) -> np.ndarray:
    """The turn about canonical +Y (Y-up axes) taking a rig's `facing` (model axes, perpendicular
    to its up axis) to +Z, where the render views and the viewer's camera expect the face."""
    f = matmul(to_y_up(up_axis), np.asarray(facing, dtype=np.float64))
    yaw = math.atan2(f[0], f[2])  # the facing's angle from +Z towards +X
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def shortest_arc(a: np.ndarray, b: np.ndarray, half_turn_axis: np.ndarray) -> np.ndarray:
    """The 3x3 rotation taking unit vector a to unit vector b by the smallest angle.

    For exactly opposite vectors the arc is not unique; the contract fixes it as a half turn
    about `half_turn_axis` (which must be perpendicular to a).
    """
    return shortest_arcs(np.asarray(a)[None], np.asarray(b)[None], np.asarray(half_turn_axis)[None])[0]


_GENERAL_SIN2 = 1e-24  # below this sin^2 the directions count as parallel or opposite


def _arc_terms(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per row: a x b, a . b and |a x b|^2 (sin^2 of the angle)."""
    v = np.cross(a, b)
    return v, np.einsum("ij,ij->i", a, b), np.einsum("ij,ij->i", v, v)


def half_turn_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n,) bool: the rows whose arc `shortest_arcs` takes as a half turn about its
    `half_turn_axes` (exactly opposite directions); no other row reads that axis."""
    _, c, s2 = _arc_terms(a, b)
    return ~(s2 >= _GENERAL_SIN2) & (c <= 0)


def shortest_arcs(a: np.ndarray, b: np.ndarray, half_turn_axes: np.ndarray) -> np.ndarray:
    """`shortest_arc` for (n, 3) rows at once; returns (n, 3, 3)."""
    v, c, s2 = _arc_terms(a, b)
    vx = np.zeros((len(v), 3, 3))
    vx[:, 0, 1], vx[:, 0, 2] = -v[:, 2], v[:, 1]
    vx[:, 1, 0], vx[:, 1, 2] = v[:, 2], -v[:, 0]
    vx[:, 2, 0], vx[:, 2, 1] = -v[:, 1], v[:, 0]
    general = s2 >= _GENERAL_SIN2
    # 1 / (1 + c) written as (1 - c) / sin^2: no cancellation near opposite directions.
    factor = np.where(general, (1.0 - c) / np.where(general, s2, 1.0), 0.0)
    out = np.eye(3) + vx + matmul(vx, vx) * factor[:, None, None]
    opposite = ~general & (c <= 0)
    if opposite.any():
        k = half_turn_axes[opposite] / np.linalg.norm(half_turn_axes[opposite], axis=1)[:, None]
        out[opposite] = 2.0 * k[:, :, None] * k[:, None, :] - np.eye(3)
    out[~general & (c > 0)] = np.eye(3)
    return out


def rotation_xyz(degrees: np.ndarray) -> np.ndarray:
    """R = Rz(z) * Ry(y) * Rx(x) for (..., 3) degree triples; returns (..., 3, 3)."""
    rad = np.radians(np.asarray(degrees, dtype=np.float64))
    cx, cy, cz = np.cos(rad[..., 0]), np.cos(rad[..., 1]), np.cos(rad[..., 2])
    sx, sy, sz = np.sin(rad[..., 0]), np.sin(rad[..., 1]), np.sin(rad[..., 2])
    out = np.empty(rad.shape[:-1] + (3, 3))
    out[..., 0, 0] = cz * cy
    out[..., 0, 1] = cz * sy * sx - sz * cx
    out[..., 0, 2] = cz * sy * cx + sz * sx
    out[..., 1, 0] = sz * cy
    out[..., 1, 1] = sz * sy * sx + cz * cx
    out[..., 1, 2] = sz * sy * cx - cz * sx
    out[..., 2, 0] = -sy
    out[..., 2, 1] = cy * sx
    out[..., 2, 2] = cy * cx
    return out


def rigid_inverse(m: np.ndarray) -> np.ndarray:
    """Inverse of (..., 4, 4) rigid transforms (rotation + translation)."""
    r = m[..., :3, :3]
    t = m[..., :3, 3]
    out = np.zeros_like(m)
    rt = np.swapaxes(r, -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t)
    out[..., 3, 3] = 1.0
    return out


def quaternions_from_matrices(r: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations -> (N, 4) unit quaternions as (x, y, z, w), w >= 0 (Shepperd)."""
    r = np.asarray(r, dtype=np.float64)
    m00, m11, m22 = r[:, 0, 0], r[:, 1, 1], r[:, 2, 2]
    trace = m00 + m11 + m22
    q = np.empty((len(r), 4))
    cases = np.stack([trace, m00, m11, m22], axis=1).argmax(axis=1)
    for case in range(4):
        sel = cases == case
        if not sel.any():
            continue
        m = r[sel]
        if case == 0:
            s = np.sqrt(1.0 + trace[sel]) * 2
            q[sel] = np.stack(
                [
                    (m[:, 2, 1] - m[:, 1, 2]) / s,
                    (m[:, 0, 2] - m[:, 2, 0]) / s,
                    (m[:, 1, 0] - m[:, 0, 1]) / s,
                    0.25 * s,
                ],
                axis=1,
            )
        elif case == 1:
            s = np.sqrt(1.0 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2]) * 2
            q[sel] = np.stack(
                [
                    0.25 * s,
                    (m[:, 0, 1] + m[:, 1, 0]) / s,
                    (m[:, 0, 2] + m[:, 2, 0]) / s,
                    (m[:, 2, 1] - m[:, 1, 2]) / s,
                ],
                axis=1,
            )
        elif case == 2:
            s = np.sqrt(1.0 + m[:, 1, 1] - m[:, 0, 0] - m[:, 2, 2]) * 2
            q[sel] = np.stack(
                [
                    (m[:, 0, 1] + m[:, 1, 0]) / s,
                    0.25 * s,
                    (m[:, 1, 2] + m[:, 2, 1]) / s,
                    (m[:, 0, 2] - m[:, 2, 0]) / s,
                ],
                axis=1,
            )
        else:
            s = np.sqrt(1.0 + m[:, 2, 2] - m[:, 0, 0] - m[:, 1, 1]) * 2
            q[sel] = np.stack(
                [
                    (m[:, 0, 2] + m[:, 2, 0]) / s,
                    (m[:, 1, 2] + m[:, 2, 1]) / s,
                    0.25 * s,
                    (m[:, 1, 0] - m[:, 0, 1]) / s,
                ],
                axis=1,
            )
    q *= np.where(q[:, 3:4] < 0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def unit_quaternions_f32(r: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations -> (N, 4) float32 (x, y, z, w), normalized in float32 (glTF checks
    unit length at float32 precision)."""
    q = quaternions_from_matrices(r).astype(np.float32)
    norm = np.sqrt(np.sum(q * q, axis=1, dtype=np.float32, keepdims=True), dtype=np.float32)
    return (q / norm).astype(np.float32)
