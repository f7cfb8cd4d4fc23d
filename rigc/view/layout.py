"""What the browser's 3D view shows, as plain arrays (no viser here, so it tests without one).

viser draws one colour per skinned mesh, so the compiled mesh is split into one mesh per colour
(part colours, or one colour per joint). Its bones are flat, and a vertex moves by each bone's
current transform times the inverse of the bone's first one: bones are created at the joints'
rest world matrices and then set to their posed world matrices, which reproduces rigc's
T_i = SC_i * OC_i^-1. Each mesh gets only the bones its vertices use ("compact" bones): viser
sends skin weights as a dense (vertices x bones) array and one message per bone update, so
sharing all J bones across meshes would cost J times the meshes on every pose change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rigc.compiler import CompiledRig
from rigc.geometry.skeleton import Skeleton
from rigc.geometry.transforms import column_bounds, facing_turn, quaternions_from_matrices, to_y_up
from rigc.render.scene import COLOR_BY, bone_palette

FOV_DEGREES = 40.0
# The camera looks at the model from the front-right and a little above: the examples face +Z
# (Y-up) or -Y (Z-up).
_VIEW_DIRECTION = {"Y": (0.55, 0.35, 1.0), "Z": (0.55, -1.0, 0.35)}


@dataclass(frozen=True)
class MeshGroup:
    """The faces of one colour, re-indexed onto their own vertices, with compact bones."""

    color: tuple[int, int, int]  # sRGB 0..255
    vertex_ids: np.ndarray  # (Vk,) int64 indices into compiled.points
    faces: np.ndarray  # (Fk, 3) int32 indices into vertex_ids
    bone_joints: np.ndarray  # (B,) int64: the joint each bone of this mesh follows
    weights: np.ndarray  # (Vk, B) float32, dense as viser wants it; rows sum to 1


def mesh_groups(compiled: CompiledRig, color_by: str = "part") -> list[MeshGroup]:
    """The compiled mesh split by colour: part colours, or (by bone) the palette colour of each
    triangle's joint (the strongest influence that most of its corners share)."""
    if color_by not in COLOR_BY:
        raise ValueError(f"unknown colouring '{color_by}'; use one of {', '.join(COLOR_BY)}")
    influences = compiled.influences
    if color_by == "part":
        palette = np.array([p.color for p in compiled.rig.parts], dtype=np.float64)
        face_key = np.asarray(compiled.face_part)
    else:
        palette = bone_palette(len(compiled.rig.joints))
        corner = influences.joints[:, 0][compiled.faces]  # (F, 3)
        c0, c1, c2 = corner[:, 0], corner[:, 1], corner[:, 2]
        face_key = np.where((c1 == c2) & (c0 != c1), c1, c0)
    colors = np.clip(np.round(palette * 255.0), 0, 255).astype(np.int64)
    unique_colors, color_of_face = np.unique(colors[face_key], axis=0, return_inverse=True)
    color_of_face = color_of_face.reshape(-1)
    order = np.argsort(color_of_face, kind="stable")
    starts = np.searchsorted(color_of_face[order], np.arange(len(unique_colors) + 1))
    groups = []
    for k, rgb in enumerate(unique_colors):
        faces = compiled.faces[order[starts[k] : starts[k + 1]]]
        groups.append(_group(tuple(int(c) for c in rgb), faces, influences.joints, influences.weights))
    return groups


def _group(
    color: tuple[int, int, int], faces: np.ndarray, joints: np.ndarray, weights: np.ndarray
) -> MeshGroup:
    vertex_ids, local_faces = np.unique(faces, return_inverse=True)
    vj, vw = joints[vertex_ids], weights[vertex_ids]
    bone_joints = np.unique(vj)  # unused slots repeat a real joint with weight 0
    dense = np.zeros((len(vertex_ids), len(bone_joints)), dtype=np.float32)
    rows = np.repeat(np.arange(len(vertex_ids)), vj.shape[1])
    np.add.at(dense, (rows, np.searchsorted(bone_joints, vj).reshape(-1)), vw.reshape(-1))
    return MeshGroup(
        color,
        vertex_ids.astype(np.int64),
        local_faces.reshape(-1, 3).astype(np.int32),
        bone_joints.astype(np.int64),
        dense,
    )


def bone_poses(world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(J, 4, 4) world matrices -> (wxyz quaternions with w >= 0 (J, 4), positions (J, 3))."""
    xyzw = quaternions_from_matrices(world[:, :3, :3])
    return np.ascontiguousarray(xyzw[:, [3, 0, 1, 2]]), np.ascontiguousarray(world[:, :3, 3])


def skeleton_segments(skeleton: Skeleton, world: np.ndarray) -> np.ndarray:
    """(J, 2, 3) float32 head-to-tail segments of the posed bones (a bone's +Y points at its tail)."""
    heads = world[:, :3, 3]
    tails = heads + world[:, :3, 1] * skeleton.lengths[:, None]
    return np.stack([heads, tails], axis=1).astype(np.float32)


@dataclass(frozen=True)
class Framing:
    """A perspective camera that sees every pose of the rig, in model axes."""

    look_at: tuple[float, float, float]
    position: tuple[float, float, float]
    up: tuple[float, float, float]
    fov: float  # radians
    near: float
    far: float
    radius: float  # of the sphere around all poses' bounds


def frame_all_poses(compiled: CompiledRig) -> Framing:
    """Framing of the bounds of all poses (rest included), like `rigc render`, so choosing a pose
    never leaves the picture; the spec's up axis is the camera's up."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for pose in compiled.rig.all_poses():
        p_lo, p_hi = column_bounds(compiled.posed_points(pose))
        lo, hi = np.minimum(lo, p_lo), np.maximum(hi, p_hi)
    center = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-9)
    fov = math.radians(FOV_DEGREES)
    dist = radius / math.sin(fov / 2.0) * 1.05
    direction = np.array(_VIEW_DIRECTION[compiled.rig.up_axis])
    if compiled.rig.facing is not None:  # turned about the up axis as the rig's face is
        y_up = to_y_up(compiled.rig.up_axis)
        direction = y_up.T @ facing_turn(compiled.rig.up_axis, compiled.rig.facing).T @ y_up @ direction
    position = center + direction / np.linalg.norm(direction) * dist
    up = (0.0, 0.0, 1.0) if compiled.rig.up_axis == "Z" else (0.0, 1.0, 0.0)
    return Framing(_floats(center), _floats(position), up, fov, dist / 100.0, dist * 10.0, radius)


def _floats(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def pick_joint(
    compiled: CompiledRig,
    world: np.ndarray,
    origin: np.ndarray,
    direction: np.ndarray,
    bones: bool = False,
) -> int | None:
    """The joint a click ray selects: the nearest triangle the ray hits in the posed mesh (its
    first corner's strongest joint), or with `bones`, the posed bone segment passing nearest the
    ray (within 3% of the skeleton's size). Möller-Trumbore over all triangles at once."""
    origin, direction = np.asarray(origin, float), np.asarray(direction, float)
    direction = direction / max(float(np.linalg.norm(direction)), 1e-300)
    skel = compiled.skeleton
    if bones:
        seg = skeleton_segments(skel, world).astype(np.float64)
        a, b = seg[:, 0], seg[:, 1]
        dist = _ray_segment_distance(origin, direction, a, b)
        best = int(np.argmin(dist))
        if dist[best] <= 0.03 * skel.size:
            return best
    transforms = world @ np.linalg.inv(skel.rest_world)
    joint_of = compiled.influences.joints[:, 0]
    pts = (
        np.einsum("vij,vj->vi", transforms[joint_of][:, :3, :3], compiled.points)
        + transforms[joint_of][:, :3, 3]
    )
    tri = pts[compiled.faces]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    p = np.cross(direction, e2)
    det = np.einsum("fi,fi->f", e1, p)
    ok = np.abs(det) > 1e-15
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - tri[:, 0]
    u = np.einsum("fi,fi->f", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ direction) * inv
    t = np.einsum("fi,fi->f", e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    if not hit.any():
        return None
    face = int(np.flatnonzero(hit)[np.argmin(t[hit])])
    return int(joint_of[compiled.faces[face, 0]])


def _ray_segment_distance(o: np.ndarray, d: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from a ray (unit d) to each segment a-b, sampled at 16 points per segment."""
    ts = np.linspace(0.0, 1.0, 16)
    pts = a[:, None] + (b - a)[:, None] * ts[None, :, None]  # (J, 16, 3)
    rel = pts - o
    along = np.maximum(rel @ d, 0.0)
    return np.linalg.norm(rel - along[..., None] * d, axis=-1).min(axis=1)
