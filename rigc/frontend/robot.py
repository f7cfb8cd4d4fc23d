"""The robot-joint keys of a spec: sliding axes, explicit frames, `facing`, and the warnings for
a rest pose outside a joint's limits.

Kept apart from rigc.frontend.semantics (which calls these) so the joint model robots need is
one small module: each function reads one key of an entry the schema has already checked, and
appends errors to the context instead of raising (one run reports every error).
"""

from __future__ import annotations

import math
from typing import Any

from rigc.frontend.context import SpecContext
from rigc.frontend.values import is_number, num, vec3
from rigc.frontend.yaml_source import Path_
from rigc.model import AXES, SLIDES, Limit, Vec3

ORTHOGONAL_TOLERANCE = 1e-6  # |cos| of the angle between a frame's x and y (unit vectors)


def _is_vec3(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 3 and all(map(is_number, v))


def _unit(v: Vec3) -> Vec3 | None:
    """The direction of v, None for a zero (or non-finite) vector. Components past 1e150 or
    below 1e-150 are scaled first: their squares overflowed to inf or vanished ([1e308, 0, 0]
    became a zero vector that passed the orthogonality test; [1e-13, 0, 0] was "a zero
    vector"). Other vectors take the plain formula, so their bits are what they were."""
    big = max(abs(v[0]), abs(v[1]), abs(v[2]))
    if big == 0 or not math.isfinite(big):
        return None
    if not 1e-150 < big < 1e150:
        v = (v[0] / big, v[1] / big, v[2] / big)
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def joint_slides(dof: Any) -> tuple[Limit | None, Limit | None, Limit | None]:
    """[min, max] model units per sliding axis (tx, ty, tz) of a checked `dof`; None = locked."""
    if not isinstance(dof, dict):
        return (None, None, None)
    return tuple(tuple(map(float, dof[a])) if a in dof else None for a in SLIDES)  # type: ignore[return-value]


def check_frame(ctx: SpecContext, i: int, item: dict) -> tuple[Vec3, Vec3] | None:
    """A joint's explicit `frame: {x, y}` as unit vectors, or None (absent, or reported).

    Two directions are enough: z = x cross y makes the frame right-handed. They must be
    orthogonal as given (within 1e-6 of a right angle): silently re-orthogonalising would turn
    the joint's axes away from what the author (or an importer) meant."""
    frame = item.get("frame")
    if not isinstance(frame, dict) or not (_is_vec3(frame.get("x")) and _is_vec3(frame.get("y"))):
        return None
    base: Path_ = ("skeleton", i, "frame")
    name = item.get("name")
    if is_number(item.get("roll")) and item["roll"] != 0:  # (the schema's default fills in roll: 0)
        ctx.error(
            ("skeleton", i, "roll"),
            "frame-roll",
            f"joint '{name}' gives both 'frame' and 'roll'; an explicit frame already fixes the roll, so remove 'roll'",
            at_key=True,
        )
    units = {}
    for axis in ("x", "y"):
        unit = _unit(vec3(frame[axis]))
        if unit is None:
            ctx.error(
                (*base, axis),
                "frame-zero",
                f"joint '{name}': frame {axis} is a zero vector; give a direction",
            )
        units[axis] = unit
    x, y = units["x"], units["y"]
    if x is None or y is None:
        return None
    cos = x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
    if abs(cos) > ORTHOGONAL_TOLERANCE:
        angle = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
        ctx.error(
            (*base, "y"),
            "frame-not-orthogonal",
            f"joint '{name}': frame x and y are {num(round(angle, 4))} degrees apart, not 90; give two perpendicular directions",
        )
        return None
    return x, y


def check_facing(ctx: SpecContext) -> Vec3 | None:
    """The rig's `facing` as a unit vector, or None (absent, or reported): a direction
    perpendicular to the up axis (the views turn about it)."""
    value = ctx.data.get("facing")
    if not _is_vec3(value):
        return None
    unit = _unit(vec3(value))
    if unit is None:
        ctx.error(("facing",), "facing-zero", "facing is a zero vector; give the direction the rig faces")
        return None
    up = 2 if ctx.data.get("up_axis", "Y") == "Z" else 1
    if abs(unit[up]) > 1e-9:
        axis = "YZ"[up - 1]
        ctx.error(
            ("facing",),
            "facing-not-level",
            f"facing {show_vec(value)} is not perpendicular to the up axis {axis}; set its {axis.lower()} component to 0",
        )
        return None
    return unit


def show_vec(v: list) -> str:
    return "[" + ", ".join(num(float(c)) for c in v) + "]"


def check_slide_value(
    ctx: SpecContext, pose: str, joint: str, item: dict, axis: str, value: float, path: Path_
) -> None:
    """A pose's sliding value: only along an axis the joint's dof lets slide, inside its limit."""
    dof = item.get("dof")
    lim = dof.get(axis) if isinstance(dof, dict) else None
    if lim is None:
        if value != 0.0:
            ctx.error(
                path,
                "locked-axis",
                f"pose '{pose}': joint '{joint}' does not slide along {axis} (its dof has no '{axis}'), but the pose moves it {num(value)}",
            )
        return
    if isinstance(lim, list) and len(lim) == 2 and all(map(is_number, lim)) and not lim[0] <= value <= lim[1]:
        ctx.error(
            path,
            "outside-limit",
            f"pose '{pose}': joint '{joint}' {axis} = {num(value)} is outside its limit [{num(lim[0])}, {num(lim[1])}] (model units)",
        )


def warn_rest_outside_limits(ctx: SpecContext, i: int, item: dict) -> None:
    """A warning per axis whose dof excludes 0: the rest pose (all zeros) is then a pose the
    joint's own limits forbid (URDF arms have such joints), which a rigger should know."""
    dof = item.get("dof")
    if not isinstance(dof, dict):
        return
    for axis in (*AXES, *SLIDES):
        lim = dof.get(axis)
        if isinstance(lim, list) and len(lim) == 2 and all(map(is_number, lim)) and not lim[0] <= 0 <= lim[1]:
            unit = "model units" if axis in SLIDES else "degrees"
            ctx.warning(
                ("skeleton", i, "dof", axis),
                "rest-outside-limit",
                f"joint '{item.get('name')}': the rest pose (0) is outside its {axis} limit [{num(lim[0])}, {num(lim[1])}] {unit}",
            )
