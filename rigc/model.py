"""The typed, immutable rig model that every pass after the front end works from.

Plain frozen dataclasses of tuples: cheap to build, hashable, and safe to share between passes
and processes. Joints are stored parents-first; every index into `joints` is that order.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

Vec3 = tuple[float, float, float]
Limit = tuple[float, float]

AXES = ("x", "y", "z")
SHAPES = ("capsule", "cylinder", "box", "sphere", "mesh")


@dataclass(frozen=True)
class Joint:
    name: str
    parent: int  # index into Rig.joints, -1 for the root
    at: Vec3  # root: head in model space; others: offset from the parent's head (model axes)
    tail: Vec3 | None  # offset from its own head, model axes; None = derived
    roll: float  # degrees about the bone's own +Y
    limits: tuple[Limit | None, Limit | None, Limit | None]  # per local axis; None = locked
    dof_given: bool  # False: the spec omitted dof (free within [-180, 180])
    spec_index: int  # position in the spec's skeleton list (tie-breaker of the seam rule)
    line: int
    column: int


@dataclass(frozen=True)
class Part:
    name: str
    bone: int  # index into Rig.joints
    shape: str  # one of SHAPES
    radius: float | None
    length: float | None  # capsule/cylinder length between cap centres; None = bone length
    size: Vec3 | None  # box
    file: Path | None  # mesh, resolved absolute path inside the asset root
    file_label: str | None  # the path as written in the spec, for messages
    space: str  # "bone" or "model"
    at: Vec3 | None  # None = the shape's default centre
    rotate: Vec3
    scale: Vec3
    color: Vec3  # linear 0..1
    segments: int
    line: int
    column: int


@dataclass(frozen=True)
class Pose:
    name: str
    rotations: tuple[Vec3, ...]  # degrees per joint (parents-first), X then Y then Z
    translate: Vec3  # root translation, model axes
    line: int


@dataclass(frozen=True)
class Rig:
    name: str
    up_axis: str  # "Y" or "Z"
    meters_per_unit: float
    joints: tuple[Joint, ...]
    parts: tuple[Part, ...]
    poses: tuple[Pose, ...]  # named poses in spec order; time code k = poses[k-1]
    spec_path: Path
    asset_root: Path
    display_path: str = ""  # the spec path as the user wrote it, for diagnostics

    def joint_index(self, name: str) -> int:
        return next(i for i, j in enumerate(self.joints) if j.name == name)

    def joint_paths(self) -> list[str]:
        """USD-style joint paths ("hips/spine/chest"), parents before children."""
        paths: list[str] = []
        for joint in self.joints:
            paths.append(joint.name if joint.parent < 0 else f"{paths[joint.parent]}/{joint.name}")
        return paths

    def pose(self, name: str) -> Pose:
        """A pose by name; 'rest' is the implicit all-zero pose."""
        if name == "rest":
            return Pose("rest", tuple((0.0, 0.0, 0.0) for _ in self.joints), (0.0, 0.0, 0.0), 0)
        return next(p for p in self.poses if p.name == name)

    def all_poses(self) -> tuple[Pose, ...]:
        """rest first, then the named poses: index k is time code k."""
        return (self.pose("rest"), *self.poses)
