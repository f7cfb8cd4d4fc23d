"""A compiled rig ready to render: its posed vertices for every pose, one camera per view
framing all poses, and the colourings (by part, or by bone to show the binding).

By bone: each vertex's joint gets a colour from a fixed golden-ratio hue palette, and every
sample takes the joint of the triangle corner nearest to it (largest barycentric weight), so a
wrongly bound vertex shows as a wrong-coloured patch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.compiler import CompiledRig
from rigc.render.camera import Camera, frame_camera
from rigc.render.raster import DEFAULT_BACKGROUND, render_mesh, supersample_for

COLOR_BY = ("part", "bone")


def bone_palette(n: int) -> np.ndarray:
    """n distinct sRGB colours (n, 3): hues stepped by the golden ratio, fixed saturations."""
    i = np.arange(n, dtype=np.float64)
    h = (0.08 + i * 0.6180339887498949) % 1.0
    s = np.where(i % 2 == 0, 0.75, 0.5)
    v = np.where(i % 3 == 1, 0.75, 0.95)
    return _hsv_to_rgb(h, s, v)


def _hsv_to_rgb(h: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    k = np.stack([(5.0 + h * 6.0) % 6.0, (3.0 + h * 6.0) % 6.0, (1.0 + h * 6.0) % 6.0], axis=1)
    return v[:, None] - v[:, None] * s[:, None] * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)


@dataclass(frozen=True)
class RigScene:
    """A compiled rig with its posed vertices for every pose (rest first), ready to render."""

    compiled: CompiledRig
    pose_names: tuple[str, ...]
    posed: tuple[np.ndarray, ...]

    @classmethod
    def from_compiled(cls, compiled: CompiledRig) -> RigScene:
        poses = compiled.rig.all_poses()
        return cls(compiled, tuple(p.name for p in poses), tuple(compiled.posed_points(p) for p in poses))

    def camera(self, view: str) -> Camera:
        """The shared camera of a view: it frames every pose of the spec."""
        rig = self.compiled.rig
        return frame_camera(list(self.posed), view, rig.up_axis, rig.facing)

    def render(
        self,
        pose: str,
        view: str = "front",
        size: int = 512,
        color_by: str = "part",
        background: tuple[float, float, float] = DEFAULT_BACKGROUND,
        camera: Camera | None = None,
        supersample: int | None = None,
    ) -> np.ndarray:
        """One pose as (size, size, 3) uint8; supersampling by default from `supersample_for`."""
        compiled = self.compiled
        supersample = supersample or supersample_for(size)
        points = self.posed[self.pose_names.index(pose)]
        camera = camera or self.camera(view)
        common = {"background": background, "supersample": supersample}
        if color_by == "bone":
            palette = bone_palette(len(compiled.rig.joints))
            corners = np.asarray(compiled.joint_of_vertex)[compiled.faces]
            return render_mesh(points, compiled.faces, camera, size, palette, corner_color=corners, **common)
        if color_by != "part":
            raise ValueError(f"unknown colouring '{color_by}'; use one of {', '.join(COLOR_BY)}")
        palette = np.array([p.color for p in compiled.rig.parts], dtype=np.float64)
        return render_mesh(
            points, compiled.faces, camera, size, palette, face_color=compiled.face_part, **common
        )
