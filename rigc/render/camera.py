"""Orthographic cameras for the renderer: the four views and the framing of all poses.

Views are defined in Y-up axes (front looks along -Z, as Blender's front view does); a Z-up
rig's axes are first turned Y-up, so its +Z is image-up and the front view looks along +Y.
A rig with `facing` is first turned about its up axis so that its face points where the default
facing does (+Z Y-up, -Y Z-up): `front` then looks at the rig's face (a ROS robot faces +X).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rigc.geometry.transforms import column_bounds, facing_turn, matmul, to_y_up
from rigc.meshes.measure import vector_length

VIEWS = ("front", "side", "top", "three-quarter")
_MARGIN = 0.05  # fraction of the framed extent left free on every side


def _view_basis(view: str) -> np.ndarray:
    """Rows: image right, image up, towards the viewer; in canonical Y-up axes."""
    if view == "front":  # camera on +Z looking along -Z
        return np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    if view == "side":  # camera on +X looking along -X
        return np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]])
    if view == "top":  # camera above looking down; the rig's front (+Z) at the image bottom
        return np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    if view == "three-quarter":  # 45 degrees round from the front towards +X, 30 degrees up
        az, el = math.radians(45.0), math.radians(30.0)
        back = np.array([math.sin(az) * math.cos(el), math.sin(el), math.cos(az) * math.cos(el)])
        right = np.cross([0.0, 1.0, 0.0], back)
        right /= vector_length(right)
        up = np.cross(back, right)
        return np.array([right, up, back])
    raise ValueError(f"unknown view '{view}'; use one of {', '.join(VIEWS)}")


def view_rotation(view: str, up_axis: str = "Y", facing=None) -> np.ndarray:
    """The 3x3 rotation from rig (model) axes to camera axes (x right, y up, z to the viewer);
    `facing`: the rig's face direction (model axes, perpendicular to up), None = the default."""
    if facing is None:
        return matmul(_view_basis(view), to_y_up(up_axis))
    return matmul(matmul(_view_basis(view), facing_turn(up_axis, facing)), to_y_up(up_axis))


def rotate_points(points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """points @ rotation.T, elementwise: exact IEEE products and sums, so the same on every
    machine (a BLAS matmul may reorder or fuse them), and no BLAS thread start-up."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    out = np.empty((len(p), len(rotation)))
    for k, (a, b, c) in enumerate(np.asarray(rotation, dtype=np.float64).tolist()):
        out[:, k] = x * a + y * b + z * c
    return out


@dataclass(frozen=True)
class Camera:
    """An orthographic camera: rotation to camera axes, the framed centre and square extent."""

    view: str
    rotation: np.ndarray  # (3, 3) model -> camera
    center: tuple[float, float]  # camera-space (x, y) at the image centre
    extent: float  # model units spanned by the image width (= height)


def frame_camera(point_sets: list[np.ndarray], view: str, up_axis: str = "Y", facing=None) -> Camera:
    """A camera whose square image holds every point of every set (all poses), with a margin."""
    rot = view_rotation(view, up_axis, facing)
    lo = np.full(2, np.inf)
    hi = np.full(2, -np.inf)
    for pts in point_sets:
        if len(pts):
            xy = rotate_points(pts, rot[:2])
            xy_lo, xy_hi = column_bounds(xy)
            lo = np.minimum(lo, xy_lo)
            hi = np.maximum(hi, xy_hi)
    if not np.all(np.isfinite(lo)):
        lo, hi = np.zeros(2), np.ones(2)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
    center = (lo + hi) / 2.0
    return Camera(view, rot, (float(center[0]), float(center[1])), span * (1.0 + 2.0 * _MARGIN))
