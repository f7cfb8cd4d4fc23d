"""The poser's state: an angle per joint and axis and the root's translate, always inside the
spec's limits, and the "Copy pose as YAML" text made from it.

The state, not the sliders, is the truth: sliders are views of it (the big-rig GUI shows one
joint's sliders at a time), the page's number box can send values past a slider's end, and a
live reload carries the state over to the recompiled rig by joint name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rigc.geometry.skeleton import Skeleton, posed_world
from rigc.model import AXES, SLIDES, Limit, Pose, Rig

ROTATION_STEP = 0.1  # degrees: the slider step, and the rounding of "Copy pose as YAML"


def translate_span(rig: Rig, skeleton: Skeleton) -> float:
    """Half-range of the root translate sliders: the skeleton's size or the largest translate of
    a named pose, whichever is more, rounded up to one significant digit."""
    largest = max((abs(v) for p in rig.poses for v in p.translate), default=0.0)
    span = max(skeleton.size, largest)
    unit = 10.0 ** math.floor(math.log10(span))
    return math.ceil(span / unit - 1e-9) * unit


def translate_step(span: float) -> float:
    """A power of ten about a thousandth of the span (1 mm on a 2 m rig)."""
    return 10.0 ** (math.floor(math.log10(span)) - 3)


def slide_step(lim: Limit) -> float:
    """A sliding axis's slider step: a power of ten about a thousandth of its range (0.01 mm on
    a 4 cm gripper travel)."""
    return translate_step(max(lim[1] - lim[0], 1e-9))


@dataclass
class PoseState:
    """Degrees per joint and axis (J, 3), the root translate (3,) and the sliding offsets per
    joint and local axis (J, 3), both in model units."""

    rig: Rig
    rotations: np.ndarray
    translate: np.ndarray
    span: float  # translate values stay in [-span, span]
    slides: np.ndarray = field(default=None)  # type: ignore[assignment]  # (J, 3); None = zeros

    def __post_init__(self) -> None:
        if self.slides is None:
            self.slides = np.zeros((len(self.rig.joints), 3))

    @classmethod
    def at_rest(cls, rig: Rig, skeleton: Skeleton) -> PoseState:
        return cls(rig, np.zeros((len(rig.joints), 3)), np.zeros(3), translate_span(rig, skeleton))

    def limits(self, joint: int, axis: int) -> Limit | None:
        """[min, max] degrees of a free axis (a joint without dof is free within [-180, 180]);
        None for a locked axis."""
        return self.rig.joints[joint].limits[axis]

    def set_rotation(self, joint: int, axis: int, degrees: float) -> float:
        """Store an angle clamped to the axis's limits (0 on a locked axis); returns it."""
        self.rotations[joint, axis] = value = _clamped(degrees, self.limits(joint, axis))
        return value

    def slide_limits(self, joint: int, axis: int) -> Limit | None:
        """[min, max] model units of a sliding axis (tx, ty, tz); None where the joint does not slide."""
        return self.rig.joints[joint].slides[axis]

    def set_slide(self, joint: int, axis: int, value: float) -> float:
        """Store a sliding offset clamped to its limits (0 where the joint does not slide)."""
        self.slides[joint, axis] = clamped = _clamped(value, self.slide_limits(joint, axis))
        return clamped

    def set_translate(self, axis: int, value: float) -> float:
        clamped = min(max(float(value), -self.span), self.span)
        self.translate[axis] = clamped
        return clamped

    def set_pose(self, pose: Pose) -> None:
        self.rotations[:] = np.array(pose.rotations, dtype=np.float64).reshape(-1, 3)
        self.translate[:] = pose.translate
        self.slides[:] = [pose.slide_of(i) for i in range(len(self.rig.joints))]

    def matches(self, pose: Pose) -> bool:
        return bool(
            np.array_equal(self.rotations, np.array(pose.rotations, dtype=np.float64).reshape(-1, 3))
            and np.array_equal(self.translate, np.array(pose.translate, dtype=np.float64))
            and np.array_equal(self.slides, [pose.slide_of(i) for i in range(len(self.rig.joints))])
        )

    def world(self, skeleton: Skeleton) -> np.ndarray:
        """Posed world matrices (J, 4, 4) by rigc's own posing."""
        return posed_world(
            skeleton, self.rotations, self.translate, self.slides if self.slides.any() else None
        )

    def carried_to(self, rig: Rig, skeleton: Skeleton) -> PoseState:
        """The same angles on a recompiled rig, for every joint that still exists (by name),
        clamped to its new limits; the translate stays if the root kept its name."""
        new = PoseState.at_rest(rig, skeleton)
        old_index = {j.name: i for i, j in enumerate(self.rig.joints)}
        for i, joint in enumerate(rig.joints):
            if joint.name in old_index:
                for a in range(3):
                    new.set_rotation(i, a, self.rotations[old_index[joint.name], a])
                    new.set_slide(i, a, self.slides[old_index[joint.name], a])
        if rig.joints[0].name == self.rig.joints[0].name:
            for a in range(3):
                new.set_translate(a, self.translate[a])
        return new

    def as_yaml(self, name: str = "my_pose") -> str:
        """A `poses:` entry to paste into the spec: only non-zero axes, angles rounded to 0.1
        degree (towards the inside of a limit that has finer digits, so it stays valid)."""
        decimals = max(0, -math.floor(math.log10(translate_step(self.span))))
        lines = []
        for i, joint in enumerate(self.rig.joints):
            items = []
            if joint.parent < 0:
                t = [round(float(v), decimals) for v in self.translate]
                if any(t):
                    items.append("translate: [" + ", ".join(_number(v) for v in t) + "]")
            for a, axis in enumerate(AXES):
                angle = self._rounded(i, a)
                if angle != 0.0:
                    items.append(f"{axis}: {_number(angle)}")
            for a, axis in enumerate(SLIDES):
                offset = self.rounded_slide(i, a)
                if offset != 0.0:
                    items.append(f"{axis}: {_number(offset)}")
            if items:
                lines.append(f"    {joint.name}: {{{', '.join(items)}}}")
        if not lines:
            return f"poses:\n  {name}: {{}}\n"
        return f"poses:\n  {name}:\n" + "\n".join(lines) + "\n"

    def _rounded(self, joint: int, axis: int) -> float:
        lim = self.limits(joint, axis)
        value = round(float(self.rotations[joint, axis]), 1)
        if lim is not None and value > lim[1]:
            value = math.floor(lim[1] * 10.0) / 10.0
        if lim is not None and value < lim[0]:
            value = math.ceil(lim[0] * 10.0) / 10.0
        return value

    def rounded_slide(self, joint: int, axis: int) -> float:
        """A sliding offset rounded to its slider's step, towards the inside of its limits."""
        lim = self.slide_limits(joint, axis)
        if lim is None:
            return 0.0
        step = slide_step(lim)
        value = round(float(self.slides[joint, axis]) / step) * step
        value = min(
            max(value, math.ceil(lim[0] / step - 1e-9) * step), math.floor(lim[1] / step + 1e-9) * step
        )
        return round(value, max(0, -math.floor(math.log10(step))))


def _clamped(value: float, lim: Limit | None) -> float:
    """A value inside [min, max]; 0 on a locked axis (lim None)."""
    return 0.0 if lim is None else min(max(float(value), lim[0]), lim[1])


def _number(value: float) -> str:
    """Shortest plain decimal (no exponent, no '-0')."""
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text
