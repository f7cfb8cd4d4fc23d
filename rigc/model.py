"""The typed, immutable rig model that every pass after the front end works from.

Plain frozen dataclasses of tuples: cheap to build, hashable, and safe to share between passes
and processes. Joints are stored parents-first; every index into `joints` is that order.
Lengths are in model units, angles in degrees, unless a comment says otherwise.
Every class has a docstring: without one, @dataclass makes it from inspect.signature, 0.7 ms
per class on every start.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from rigc.diagnostics import Diagnostic

if TYPE_CHECKING:
    import numpy as np

Vec3 = tuple[float, float, float]
Limit = tuple[float, float]

AXES = ("x", "y", "z")
REST = "rest"  # the implicit pose of every rig: every joint at 0, time code 0
SLIDES = ("tx", "ty", "tz")  # sliding axes: translation along the bone's local X, Y, Z
SHAPES = ("capsule", "cylinder", "box", "sphere", "mesh")


@dataclass(frozen=True)
class Generated:
    """Where a joint or part that the spec did not write comes from (`symmetry`, `repeat`):
    what an editor changes to change it, and how the written values map onto it."""

    written: int  # index of the written entry in the spec's own list (skeleton or parts)
    how: str  # e.g. "twin of 'thigh_l' by symmetry", "link 3 of 'tail' by repeat"
    signs: tuple[int, int, int] | None = None  # twins: per pose axis x, y, z, +1 kept or -1 negated
    plane: str | None = None  # twins: the symmetry plane, "x", "y" or "z"
    link: int = 0  # repeat: the link number i (its values are the written ones times scale**i)
    scale: float = 1.0  # repeat: the chain's scale s


@dataclass(frozen=True)
class Joint:
    """One joint of the skeleton (a bone from its head to its tail), as the spec wrote it or
    generated it."""

    name: str
    parent: int  # index into Rig.joints, -1 for the root
    at: Vec3  # root: head in model space; others: offset from the parent's head (model axes)
    tail: Vec3 | None  # offset from its own head, model axes; None = derived
    roll: float  # degrees about the bone's own +Y
    limits: tuple[Limit | None, Limit | None, Limit | None]  # degrees per local axis; None = locked
    dof_given: bool  # False: the spec omitted dof (free within [-180, 180])
    spec_index: int  # position in the spec's skeleton list (tie-breaker of the seam rule)
    line: int  # of the joint's entry in the spec (1-based)
    column: int
    skinning: str | None = None  # "rigid" or "smooth" for this joint's seams; None = the rig's
    blend: float | None = None  # smooth band width, model units; None = from the parts' sizes
    # Robot joints (additive: rigs without them keep these defaults).
    slides: tuple[Limit | None, Limit | None, Limit | None] = (None, None, None)  # model units per
    # local axis (tx, ty, tz); None = locked (the default: a joint does not slide)
    frame: tuple[Vec3, Vec3] | None = None  # explicit rest frame: unit local +X, +Y in model axes;
    # None = derived from head, tail and roll
    generated_from: Generated | None = field(default=None, compare=False)  # None: written in the spec
    entry: int = field(default=-1, compare=False)  # index of the skeleton entry as written that holds
    # this joint's values (its own, or the one it is generated from); -1: not from a spec

    @property
    def slides_any(self) -> bool:
        """Whether some local axis of this joint slides."""
        return any(lim is not None for lim in self.slides)

    def limits_record(self) -> dict:
        """The spec's limits as the assets carry them (USD customData and glTF extras
        `rigc:limits`): [min, max] degrees per axis of rigc's bone frame, or "locked"; the
        roll; whether the spec left the joint free (no dof given)."""
        entry: dict = {"roll": float(self.roll), "free": not self.dof_given}
        for axis, lim in zip(AXES, self.limits, strict=True):
            entry[axis] = [float(lim[0]), float(lim[1])] if lim is not None else "locked"
        for axis, lim in zip(SLIDES, self.slides, strict=True):
            if lim is not None:  # only sliding axes appear: older assets' records stay as they were
                entry[axis] = [float(lim[0]), float(lim[1])]
        return entry


@dataclass(frozen=True, eq=False)
class MeshData:
    """A mesh part's geometry as the front end read and checked it: closed, manifold and
    outward-wound, in the file's own coordinates (bone frame or model space, see Part.space).
    Compared by identity: the arrays are the part's, never copied."""

    vertices: np.ndarray  # (N, 3) float64, duplicates merged
    faces: np.ndarray  # (M, 3) int64 indices into vertices, counter-clockwise seen from outside
    repaired: str | None = None  # what the part's `repair` did (for the compile summary), or None


@dataclass(frozen=True)
class Part:
    """One solid on a bone: a primitive shape or a mesh file, placed in the bone's frame or in
    model space."""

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
    rotate: Vec3  # degrees, X then Y then Z, in the bone frame
    scale: Vec3
    color: Vec3  # sRGB-encoded, 0..1, as the spec writes it
    segments: int
    line: int  # of the part's entry in the spec (1-based)
    column: int
    mesh: MeshData | None = field(default=None, compare=False)  # mesh parts: the file's geometry
    union: bool = True  # False: kept as its own closed shell(s), not unioned with the other parts
    generated_from: Generated | None = field(default=None, compare=False)  # None: written in the spec


@dataclass(frozen=True)
class Pose:
    """A named pose: rotations (and slides) per joint and the root's translation."""

    name: str
    rotations: tuple[Vec3, ...]  # degrees per joint (parents-first), X then Y then Z
    translate: Vec3  # root translation, model axes
    line: int  # of the pose's key in the spec; 0 for the implicit rest pose
    slides: tuple[Vec3, ...] = ()  # model units per joint (parents-first) along local X, Y, Z
    # (tx, ty, tz); () = no joint slides in this pose

    def slide_of(self, joint: int) -> Vec3:
        """The joint's sliding offsets (model units along its local X, Y, Z); zeros if none."""
        return self.slides[joint] if self.slides else (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Rig:
    """A whole validated spec: skeleton, parts, poses and where it came from."""

    name: str
    up_axis: str  # "Y" or "Z"
    meters_per_unit: float
    joints: tuple[Joint, ...]
    parts: tuple[Part, ...]
    poses: tuple[Pose, ...]  # named poses in spec order; time code k = poses[k-1]
    heads: tuple[Vec3, ...]  # per joint, model space at rest, by the contract's rules
    tails: tuple[Vec3, ...]  # per joint, model space at rest
    spec_path: Path  # absolute
    asset_root: Path  # absolute; mesh files must resolve inside it
    display_path: str  # the spec path as the user wrote it, for diagnostics
    skinning: str = "rigid"  # the rig's default: "rigid" or "smooth"
    warnings: tuple[Diagnostic, ...] = field(default=(), compare=False)  # the front end's
    facing: Vec3 | None = None  # unit model-space direction the rig faces; None = the up axis's
    # default (+Z for Y-up, -Y for Z-up), which the render views are named after

    def facing_direction(self) -> Vec3:
        """The direction the rig faces (model axes, unit): `facing`, else the up axis's default."""
        if self.facing is not None:
            return self.facing
        return (0.0, -1.0, 0.0) if self.up_axis == "Z" else (0.0, 0.0, 1.0)

    def joint_index(self, name: str) -> int:
        return next(i for i, j in enumerate(self.joints) if j.name == name)

    def joint_paths(self) -> list[str]:
        """USD-style joint paths ("hips/spine/chest"), parents before children."""
        paths: list[str] = []
        for joint in self.joints:
            paths.append(joint.name if joint.parent < 0 else f"{paths[joint.parent]}/{joint.name}")
        return paths

    def smooth_joints(self) -> tuple[bool, ...]:
        """Per joint: do its seams blend (its own `skinning`, else the rig's)?"""
        return tuple((j.skinning or self.skinning) == "smooth" for j in self.joints)

    def pose_names(self) -> list[str]:
        """'rest' first, then the named poses in spec order: index k is time code k."""
        return [REST, *(p.name for p in self.poses)]

    def pose(self, name: str) -> Pose:
        """A pose by name; 'rest' is the implicit all-zero pose."""
        if name == REST:
            return Pose(REST, tuple((0.0, 0.0, 0.0) for _ in self.joints), (0.0, 0.0, 0.0), 0)
        return next(p for p in self.poses if p.name == name)

    def all_poses(self) -> tuple[Pose, ...]:
        """rest first, then the named poses: index k is time code k."""
        return (self.pose(REST), *self.poses)
