"""The viser scene of a rig: software-WebGL friendly lights, one skinned mesh per colour in
fixed slots, the skeleton as line segments, and pose updates that send only the bones that moved.

Two viser 1.1.1 facts shape it:
- Removing a skinned mesh (`handle.remove()`, removing a parent frame, `scene.reset()`) makes
  the web client throw and unmount the whole page until the tab is reloaded. So meshes are never
  removed: each lives in a slot `/rig/mesh_<k>` that a reload or a colouring change re-adds
  under the same name (viser replaces the node in place), and slots no longer needed get a
  hidden one-triangle stub.
- A bone setter drops a value `np.allclose` to the current one (relative tolerance 1e-5), which
  would leave a bone of a rig far from the origin slightly behind. Such a bone is first set to
  an equivalent or distant value, in the same atomic batch, so the true value is always sent.

Lighting: no environment map and no shadow maps (each costs seconds per frame under
SwiftShader, the software WebGL of headless and GPU-less browsers), plus a soft hemisphere fill
so the sides away from the key light stay readable.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rigc.compiler import CompiledRig
from rigc.view.layout import Framing, MeshGroup, bone_poses, mesh_groups, skeleton_segments

SKELETON_COLOR = (255, 60, 200)
XRAY_OPACITY = 0.35  # the mesh while the skeleton is shown


class ViewScene:
    """The rig's meshes and skeleton in a viser server's scene."""

    def __init__(self, server: Any):
        self.server = server
        scene = server.scene
        scene.configure_environment_map(hdri=None)
        scene.configure_default_lights(enabled=True, cast_shadow=False)
        scene.add_light_hemisphere(
            "/lights/fill", sky_color=(255, 255, 255), ground_color=(150, 150, 150), intensity=1.0
        )
        self.meshes: list[Any] = []
        self.groups: list[MeshGroup] = []
        self.lines: Any = None
        self.slots = 0
        self.skeleton_visible = False
        self._compiled: CompiledRig | None = None
        self._sent: list[tuple[np.ndarray, np.ndarray]] = []  # per mesh: bone wxyz, positions

    def show(self, compiled: CompiledRig, color_by: str, world: np.ndarray) -> None:
        """Replace the rig shown (same slot names, never a removal) and pose it."""
        scene = self.server.scene
        groups = mesh_groups(compiled, color_by)
        rest_q, rest_p = bone_poses(compiled.skeleton.rest_world)
        with self.server.atomic():
            if self._compiled is None or self._compiled.rig.up_axis != compiled.rig.up_axis:
                scene.set_up_direction("+z" if compiled.rig.up_axis == "Z" else "+y")
            self.meshes = [
                scene.add_mesh_skinned(
                    f"/rig/mesh_{k}",
                    compiled.points[g.vertex_ids],
                    g.faces,
                    bone_wxyzs=rest_q[g.bone_joints],  # bones start at the rest world matrices
                    bone_positions=rest_p[g.bone_joints],
                    skin_weights=g.weights,
                    color=g.color,
                    side="double",
                    opacity=XRAY_OPACITY if self.skeleton_visible else None,
                    cast_shadow=False,
                    receive_shadow=False,
                )
                for k, g in enumerate(groups)
            ]
            for k in range(len(groups), self.slots):
                _hidden_stub(scene, f"/rig/mesh_{k}")
            self.slots = max(self.slots, len(groups))
            self.lines = scene.add_line_segments(
                "/rig/skeleton",
                skeleton_segments(compiled.skeleton, compiled.skeleton.rest_world),
                SKELETON_COLOR,
                thickness=2.0,
                thickness_units="screen",
                visible=self.skeleton_visible,
            )
            self.groups, self._compiled = groups, compiled
            self._sent = [(rest_q[g.bone_joints].copy(), rest_p[g.bone_joints].copy()) for g in groups]
            self.set_world(world)

    def set_world(self, world: np.ndarray) -> int:
        """Move every mesh's bones to posed world matrices (J, 4, 4); returns how many bones were
        sent. Loops run over the bones that moved, never over vertices."""
        q, p = bone_poses(world)
        sent = 0
        with self.server.atomic():
            for handle, group, (old_q, old_p) in zip(self.meshes, self.groups, self._sent, strict=True):
                new_q, new_p = q[group.bone_joints], p[group.bone_joints]
                moved_q = np.any(new_q != old_q, axis=1)
                moved_p = np.any(new_p != old_p, axis=1)
                dropped_q = moved_q & _within_viser_tolerance(new_q, old_q)
                dropped_p = moved_p & _within_viser_tolerance(new_p, old_p)
                for b in np.flatnonzero(moved_q):
                    if dropped_q[b]:
                        handle.bones[b].wxyz = -new_q[b]  # the same rotation, not allclose to it
                    handle.bones[b].wxyz = new_q[b]
                for b in np.flatnonzero(moved_p):
                    if dropped_p[b]:
                        handle.bones[b].position = new_p[b] + 1.0 + np.abs(new_p[b])
                    handle.bones[b].position = new_p[b]
                old_q[:], old_p[:] = new_q, new_p
                sent += int(np.count_nonzero(moved_q | moved_p))
            if sent and self._compiled is not None:
                self.lines.points = skeleton_segments(self._compiled.skeleton, world)
        return sent

    def set_skeleton_visible(self, visible: bool) -> None:
        """Skeleton lines on, with the mesh see-through so the bones inside show."""
        self.skeleton_visible = visible
        with self.server.atomic():
            for handle in self.meshes:
                handle.opacity = XRAY_OPACITY if visible else None
            self.lines.visible = visible

    def frame(self, framing: Framing, clients: bool) -> None:
        """The camera of new tabs (and of the "Reset View" button); open tabs too if `clients`."""
        initial = self.server.initial_camera
        cameras = [(initial, "up")]
        if clients:
            cameras += [(c.camera, "up_direction") for c in self.server.get_clients().values()]
        with self.server.atomic():
            for camera, up in cameras:
                camera.fov = framing.fov
                camera.near, camera.far = framing.near, framing.far
                setattr(camera, up, framing.up)
                camera.look_at = framing.look_at
                camera.position = framing.position


def _within_viser_tolerance(new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Rows that viser's `np.allclose(new, old)` (rtol 1e-5, atol 1e-8) would not send."""
    return np.all(np.abs(new - old) <= 1e-8 + 1e-5 * np.abs(old), axis=1)


def _hidden_stub(scene: Any, name: str) -> None:
    scene.add_mesh_skinned(
        name,
        np.zeros((3, 3), dtype=np.float32),
        np.array([[0, 1, 2]], dtype=np.int32),
        bone_wxyzs=np.array([[1.0, 0.0, 0.0, 0.0]]),
        bone_positions=np.zeros((1, 3)),
        skin_weights=np.ones((3, 1), dtype=np.float32),
        visible=False,
        cast_shadow=False,
        receive_shadow=False,
    )
