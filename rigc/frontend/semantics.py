"""Semantic checks (what a schema cannot say) and the building of the rig model.

One function per section of the spec. Every check appends to the context's diagnostics instead
of raising, and runs defensively on whatever is well-formed after schema errors, so one run
reports every error. Model objects are built only from a spec that has no error so far.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rigc.diagnostics import did_you_mean
from rigc.frontend.bones import bone_lengths, derive_heads_tails
from rigc.frontend.context import SpecContext
from rigc.frontend.mesh_parts import MeshReads, check_mesh_spaces, read_part_mesh
from rigc.frontend.robot import (
    check_facing,
    check_frame,
    check_slide_value,
    joint_slides,
    warn_rest_outside_limits,
)
from rigc.frontend.values import PALETTE, color, is_number, num, scale3, show, vec3
from rigc.frontend.yaml_source import Path_
from rigc.meshes.keys import REPAIRS
from rigc.model import AXES, REST, SHAPES, SLIDES, Joint, Part, Pose, Rig, Vec3


@dataclass(frozen=True)
class Joints:
    """The skeleton as built: joints parents-first, and each name's index in that order."""

    joints: tuple[Joint, ...]
    index_of: dict[str, int]


def check_rig(ctx: SpecContext) -> Rig | None:
    """All semantic checks; the Rig if the spec (schema included) has no error."""
    if not isinstance(ctx.data, dict):
        return None
    check_finite(ctx, ctx.data, ())
    joints = check_skeleton(ctx)
    sound = joints if not ctx.diags else None  # parts and poses are checked against a sound spec only
    parts = check_parts(ctx, sound)
    poses = check_poses(ctx, sound)
    facing = check_facing(ctx)
    if joints is None:
        return None
    # the skeleton's own geometry, whatever else is wrong (the contract: all errors found, so a
    # zero-length bone is not first reported after a typo in a part is fixed)
    heads, tails = derive_heads_tails(joints.joints, ctx.data.get("up_axis", "Y"))
    check_lengths(ctx, joints.joints, heads, tails)
    if ctx.diags:
        return None
    check_skinning(ctx, joints.joints)
    check_mesh_spaces(ctx, joints.joints, parts, heads, tails)
    if ctx.diags:
        return None
    return Rig(
        name=ctx.data["name"],
        up_axis=ctx.data.get("up_axis", "Y"),
        meters_per_unit=float(ctx.data.get("meters_per_unit", 1.0)),
        joints=joints.joints,
        parts=tuple(parts),
        poses=tuple(poses),
        heads=tuple(heads),
        tails=tuple(tails),
        spec_path=ctx.spec_path,
        asset_root=ctx.asset_root,
        display_path=ctx.shown,
        skinning=ctx.data.get("skinning", "rigid"),
        warnings=tuple(ctx.warnings),
        facing=facing,
    )


def check_finite(ctx: SpecContext, value: Any, path: Path_) -> None:
    """No .inf, .nan or integer too large for a float, anywhere in the spec.

    A spec almost never has one, so one flat pass without paths (`_plainly_finite`) answers
    first; only when it finds one, or a value of another type, the walk that names paths runs
    (100k bench centipede: 5.2 -> 0.6 ms on a loaded machine)."""
    if not path and _plainly_finite(value):
        return
    if isinstance(value, float) and not math.isfinite(value):
        ctx.error(path, "not-finite", f"{ctx.where(path)}: {value} is not a finite number")
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
        ctx.error(path, "not-finite", f"{ctx.where(path)}: {show(value)} is too large; use a finite number")
    elif isinstance(value, dict):
        for k, v in value.items():
            check_finite(ctx, v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_finite(ctx, v, (*path, i))


def _plainly_finite(root: Any) -> bool:
    """True if `root` holds only finite floats, ints within 1e300, and strings, booleans,
    None, lists and dicts of them; False if anything else is there (which check_finite then
    examines, path by path)."""
    stack = [root]
    while stack:
        v = stack.pop()
        t = type(v)
        if t is float:
            if not math.isfinite(v):
                return False
        elif t is list:
            stack.extend(v)
        elif t is dict:
            stack.extend(v.values())
        elif t is int:
            if abs(v) > 1e300:
                return False
        elif not (t is str or t is bool or v is None):
            return False
    return True


# ---- skeleton ---------------------------------------------------------------------------------


def check_skeleton(ctx: SpecContext) -> Joints | None:
    """Unique names, one root, known parents, no cycles, ordered limits; then the joints."""
    entries = ctx.items("skeleton")
    by_name = _joints_by_name(ctx, entries)
    roots = _check_roots(ctx, entries)
    parents_ok = _check_parents(ctx, entries, by_name)
    for i, item in entries:
        _check_dof_order(ctx, i, item)
        check_frame(ctx, i, item)
        warn_rest_outside_limits(ctx, i, item)
    if not parents_ok or len(roots) != 1 or len(by_name) != len(entries) or not entries:
        return None
    if any(not isinstance(item.get("name"), str) for _, item in entries):
        return None
    if ctx.error_sections & {"skeleton", "up_axis", ""}:
        return None  # errors in it: values may have the wrong type; do not build joints
    return _build_joints(ctx, entries, roots[0])


def _joints_by_name(ctx: SpecContext, entries: list[tuple[int, dict]]) -> dict[str, tuple[int, dict]]:
    by_name: dict[str, tuple[int, dict]] = {}
    for i, item in entries:
        name = item.get("name")
        if not isinstance(name, str):
            continue
        if name in by_name:
            first_line = ctx.positions.value(("skeleton", by_name[name][0], "name"))[0]
            ctx.error(
                ("skeleton", i, "name"),
                "duplicate-name",
                f"joint name '{name}' is already used on line {first_line}; joint names must be unique",
            )
        else:
            by_name[name] = (i, item)
    _warn_names_blender_cuts(ctx, by_name)
    return by_name


BLENDER_NAME_BYTES = 63  # Blender keeps a bone's, vertex group's or action's name to 63 bytes


def blender_name(name: str) -> str:
    """The name as Blender keeps it: its first 63 UTF-8 bytes, cut at a character."""
    return name.encode("utf-8")[:BLENDER_NAME_BYTES].decode("utf-8", errors="ignore")


def _warn_names_blender_cuts(ctx: SpecContext, by_name: dict[str, tuple[int, dict]]) -> None:
    """Joint names that agree in their first 63 bytes are one name in Blender, which then adds
    .001 to bones and vertex groups in different orders: its USD import bound a whole arm to
    the wrong bone (0.92 of the rig's size off in a pose), while every other client agreed."""
    first: dict[str, str] = {}
    for name, (i, _) in by_name.items():
        cut = blender_name(name)
        if cut in first and cut != name:
            ctx.warning(
                ("skeleton", i, "name"),
                "name-cut-in-blender",
                f"joint names '{first[cut]}' and '{name}' share their first {BLENDER_NAME_BYTES} bytes, "
                "which is all of a name Blender keeps: its import binds their vertices to the wrong bones; "
                "make the names differ within 63 bytes",
            )
        first.setdefault(cut, name)


def _check_roots(ctx: SpecContext, entries: list[tuple[int, dict]]) -> list[int]:
    """Exactly one joint without a parent; returns the entry positions of the roots."""
    roots = [k for k, (_, item) in enumerate(entries) if "parent" not in item]
    if entries and not roots:
        ctx.error(
            ("skeleton",), "no-root", "the skeleton has no root: exactly one joint must have no 'parent'"
        )
    for k in roots[1:]:
        first = entries[roots[0]][1].get("name")
        ctx.error(
            ("skeleton", entries[k][0], "name"),
            "several-roots",
            f"joint '{entries[k][1].get('name')}' has no parent, but '{first}' is already the root; give it a 'parent'",
        )
    return roots


def _check_parents(ctx: SpecContext, entries: list[tuple[int, dict]], by_name: dict) -> bool:
    """Every parent is a joint, no joint is its own parent, and the parents form no cycle."""
    ok = True
    reported: set[str] = set()  # joints already named in a cycle error
    for i, item in entries:
        parent = item.get("parent")
        if not isinstance(parent, str):
            continue
        if parent not in by_name:
            ok = False
            if ctx.joint_names_complete():
                ctx.error(
                    ("skeleton", i, "parent"),
                    "unknown-joint",
                    f"joint '{item.get('name')}': parent '{parent}' is not a joint{did_you_mean(parent, [*by_name, *ctx.chains])}",
                )
        elif parent == item.get("name"):
            ctx.error(
                ("skeleton", i, "parent"),
                "cycle",
                f"joint '{parent}' is its own parent; give it another joint as parent, or remove 'parent' to make it the root",
            )
            reported.add(parent)
            ok = False
    return _check_cycles(ctx, entries, by_name, reported) and ok


def _check_cycles(
    ctx: SpecContext, entries: list[tuple[int, dict]], by_name: dict, reported: set[str]
) -> bool:
    """Every joint must reach the root by following parents. Each joint is walked once (joints
    already known to reach the root or a loop end the walk): linear even for a 500-joint chain."""
    ok = True
    settled: set[str] = set()
    for _, item in entries:
        name = item.get("name")
        if not isinstance(name, str) or name in settled or "parent" not in item:
            continue
        chain, on_chain, cur = [name], {name}, item
        while isinstance(cur.get("parent"), str) and cur["parent"] in by_name:
            nxt = cur["parent"]
            if nxt in settled:
                break
            if nxt in on_chain:
                loop = chain[chain.index(nxt) :] + [nxt]
                if not reported.intersection(loop):
                    # point at a joint of the loop itself, not at a joint hanging from it
                    ctx.error(
                        ("skeleton", by_name[nxt][0], "parent"),
                        "cycle",
                        f"joints form a cycle: {' -> '.join(loop)}; one of them must hang from the root",
                    )
                reported.update(loop)
                ok = False
                break
            chain.append(nxt)
            on_chain.add(nxt)
            cur = by_name[nxt][1]
        settled.update(chain)
    return ok


_DOF_KEYS = (*AXES, *SLIDES)


def _check_dof_order(ctx: SpecContext, i: int, item: dict) -> None:
    dof = item.get("dof")
    if not isinstance(dof, dict):
        return
    for axis in _DOF_KEYS:
        lim = dof.get(axis)
        if (
            isinstance(lim, list)
            and len(lim) == 2
            and is_number(lim[0])
            and is_number(lim[1])
            and lim[0] > lim[1]
        ):
            ctx.error(
                ("skeleton", i, "dof", axis),
                "limit-order",
                f"joint '{item.get('name')}': {axis} limit [{lim[0]}, {lim[1]}] has min > max; write [min, max]",
            )


def _build_joints(ctx: SpecContext, entries: list[tuple[int, dict]], root: int) -> Joints:
    """Joints parents-first, keeping spec order wherever the hierarchy allows (Kahn's algorithm
    with a heap of spec positions)."""
    children: dict[str, list[int]] = {}
    for k, (_, item) in enumerate(entries):
        if "parent" in item:
            children.setdefault(item["parent"], []).append(k)
    heap, order = [root], []
    while heap:
        k = heapq.heappop(heap)
        order.append(k)
        for c in children.get(entries[k][1]["name"], []):
            heapq.heappush(heap, c)
    index_of = {entries[k][1]["name"]: n for n, k in enumerate(order)}
    joints = []
    for k in order:
        i, item = entries[k]
        dof = item.get("dof")
        if isinstance(dof, dict):
            limits = tuple(tuple(map(float, dof[a])) if a in dof else None for a in AXES)
        else:
            limits = ((-180.0, 180.0),) * 3
        line, col = ctx.positions.value(("skeleton", i))
        joints.append(
            Joint(
                name=item["name"],
                parent=index_of[item["parent"]] if "parent" in item else -1,
                at=vec3(item.get("at", (0, 0, 0))),
                tail=vec3(item["tail"]) if "tail" in item else None,
                roll=float(item.get("roll", 0.0)),
                limits=limits,  # type: ignore[arg-type]
                dof_given=isinstance(dof, dict),
                spec_index=i,
                line=line,
                column=col,
                skinning=item.get("skinning"),
                blend=float(item["blend"]) if "blend" in item else None,
                slides=joint_slides(dof),
                frame=check_frame(ctx, i, item),  # checked in check_skeleton: no new errors here
                generated_from=ctx.generated.get(("skeleton", i)),
                entry=ctx.written.get(("skeleton", i), i),
            )
        )
    return Joints(tuple(joints), index_of)


def check_lengths(ctx: SpecContext, joints: tuple[Joint, ...], heads: list, tails: list) -> None:
    """No zero-length bone (its frame would be undefined)."""
    lengths = bone_lengths(heads, tails)
    parents = {j.parent for j in joints}
    for k in (k for k, length in enumerate(lengths) if length <= 1e-9):
        joint = joints[k]
        if joint.tail is None and k not in parents and joint.parent >= 0 and lengths[joint.parent] <= 1e-9:
            continue  # a leaf continuing a zero-length parent: report only the parent
        path: Path_ = ("skeleton", joint.spec_index, "tail" if joint.tail is not None else "name")
        ctx.error(
            path,
            "zero-length",
            f"joint '{joint.name}' has zero length (its tail is at its head); give it a 'tail' or move its child",
        )


TWIST_WARNING = 60.0  # degrees of twist a smooth joint may allow before the candy-wrapper warning


def check_skinning(ctx: SpecContext, joints: tuple[Joint, ...]) -> None:
    """Warnings, not errors: a `blend` that nothing uses, and smooth joints that may twist far.

    Linear blend skinning shrinks a limb twisted by t about its own axis to cos(t / 2) of its
    radius in the middle of the band (measured on the biped's upper arm: 0.92 at 45 degrees,
    0.71 at 90): the "candy wrapper". The contract fixes linear blending, so the user chooses:
    a smaller twist range, the twist spread over several joints, or `skinning: rigid`."""
    default = ctx.data.get("skinning", "rigid")
    for joint in joints:
        mode = joint.skinning or default
        base: Path_ = ("skeleton", joint.spec_index)
        if joint.blend is not None and mode != "smooth":
            ctx.warning(
                (*base, "blend"),
                "blend-unused",
                f"joint '{joint.name}' sets blend, but its seams are rigid (skinning: {mode}); "
                "blend applies only with skinning: smooth",
            )
        twist = joint.limits[1]
        if mode != "smooth" or joint.parent < 0 or twist is None:
            continue
        most = max(abs(twist[0]), abs(twist[1]))
        if most > TWIST_WARNING:
            where: Path_ = (*base, "dof", "y") if joint.dof_given else (*base, "name")
            allows = (
                f"its dof allows {num(most)} degrees of twist"
                if joint.dof_given
                else "it has no dof, so it may twist 180 degrees"
            )
            ctx.warning(
                where,
                "smooth-twist",
                f"joint '{joint.name}' is smooth and {allows} about its own axis; linear blending pinches a "
                f"twisted band like a candy wrapper (to cos(t/2) of its radius: 0.71 at 90 degrees); limit "
                f"the twist (dof y within +-{num(TWIST_WARNING)}), spread it over several joints, or make the "
                "joint skinning: rigid",
            )


# ---- parts ------------------------------------------------------------------------------------


def check_parts(ctx: SpecContext, joints: Joints | None) -> list[Part]:
    """Known bones, unique names (default names included), one shape each, mesh files."""
    joint_names = {item.get("name") for _, item in ctx.items("skeleton") if isinstance(item.get("name"), str)}
    names_complete = ctx.joint_names_complete()
    parts: list[Part] = []
    used: dict[str, int] = {}  # part name -> spec position of the part that has it
    explicit: set[str] = set()  # names written in the spec, not defaults
    per_bone: dict[str, int] = {}
    reads = MeshReads(ctx)
    for i, item in ctx.items("parts"):
        base = ("parts", i)
        bone = item.get("bone")
        if isinstance(bone, str) and names_complete and bone not in joint_names:
            ctx.error(
                (*base, "bone"),
                "unknown-joint",
                f"part #{ctx.written.get(base, i) + 1}: bone '{bone}' is not a joint"
                f"{did_you_mean(bone, joint_names | set(ctx.chains))}",
            )
        n = per_bone.get(bone, 0) if isinstance(bone, str) else 0
        if isinstance(bone, str):
            per_bone[bone] = n + 1
        name = item.get("name", f"{bone}_{n}")
        if isinstance(name, str):
            _check_part_name(ctx, i, item, name, used, explicit)
        shape = _part_shape(ctx, i, item, name)
        if shape is None:
            continue
        mesh = _check_mesh_part(ctx, i, item, name, reads) if shape == "mesh" else None
        if (
            joints is None
            or not isinstance(bone, str)
            or bone not in joints.index_of
            or not isinstance(name, str)
        ):
            continue
        if ctx.diags:
            continue  # do not build model objects from a spec that is already invalid
        parts.append(_build_part(ctx, i, item, name, joints.index_of[bone], shape, mesh, len(parts)))
    return parts


def _check_part_name(
    ctx: SpecContext, i: int, item: dict, name: str, used: dict[str, int], explicit: set[str]
) -> None:
    if name not in used:
        used[name] = i
        if "name" in item:
            explicit.add(name)
        return
    first_line = ctx.positions.value(("parts", used[name]))[0]
    if "name" not in item:
        msg = f"part #{ctx.written.get(('parts', i), i) + 1} gets the default name '{name}', which the part on line {first_line} already uses; give one of them another 'name'"
    elif name not in explicit:
        msg = f"part name '{name}' is already the default name of the part on line {first_line} (<bone>_<n>); choose another name"
    else:
        msg = (
            f"part name '{name}' is already used by the part on line {first_line}; part names must be unique"
        )
    ctx.error(("parts", i, "name") if "name" in item else ("parts", i), "duplicate-name", msg)


def _part_shape(ctx: SpecContext, i: int, item: dict, name: Any) -> str | None:
    """The one shape key of a part, or None (reported) when it has none or several."""
    shapes = [k for k in SHAPES if k in item]
    if not shapes:
        ctx.error(
            ("parts", i), "no-shape", f"part '{name}' has no shape; add exactly one of {', '.join(SHAPES)}"
        )
        return None
    if len(shapes) > 1:
        ctx.error(
            ("parts", i, shapes[1]),
            "several-shapes",
            f"part '{name}' has several shapes ({', '.join(shapes)}); a part has exactly one, so split it into {len(shapes)} parts",
            at_key=True,
        )
        return None
    return shapes[0]


@dataclass(frozen=True)
class _MeshPart:
    """A mesh part's file, as resolved and read for the model."""

    file: Path | None  # resolved inside the asset root; None if it is unusable (reported)
    space: str
    data: Any  # rigc.model.MeshData read from the file, or None


def _check_mesh_part(ctx: SpecContext, i: int, item: dict, name: Any, reads: MeshReads) -> _MeshPart:
    """`space: model` takes no placement; the file must exist inside the asset root and hold a
    closed, manifold mesh after the hygiene, `weld` and `repair` (read here, so `validate`
    rejects what `compile` would)."""
    spec = item["mesh"] if isinstance(item["mesh"], dict) else {}
    space = spec.get("space", "bone")
    if space == "model":
        for key in ("at", "rotate", "scale"):
            if key in item:
                ctx.error(
                    ("parts", i, key),
                    "model-space",
                    f"part '{name}': '{key}' is not allowed with mesh space: model (its coordinates are already in model space)",
                    at_key=True,
                )
    label = spec.get("file")
    if not (isinstance(label, str) and label):
        return _MeshPart(None, space, None)
    path: Path_ = ("parts", i, "mesh", "file")
    resolved = _resolve_mesh_file(ctx, path, label, reads)
    if resolved is None:
        return _MeshPart(None, space, None)
    weld = float(spec["weld"]) if is_number(spec.get("weld")) else None
    repair = spec.get("repair")
    if repair is not None and repair not in REPAIRS:
        return _MeshPart(resolved, space, None)  # the schema names the value; the file is not read
    data = read_part_mesh(ctx, path, resolved, f"part '{name}': mesh file '{label}'", weld, repair, reads)
    return _MeshPart(resolved, space, data)


def _resolve_mesh_file(ctx: SpecContext, path: Path_, label: str, reads: MeshReads) -> Path | None:
    resolved, problem = reads.locate(label)
    if problem is not None:
        ctx.error(path, *problem)
    return resolved


def _build_part(
    ctx: SpecContext, i: int, item: dict, name: str, bone: int, shape: str, mesh: _MeshPart | None, k: int
) -> Part:
    """The model's Part; `k` is its position among built parts (for the default colour)."""
    spec = item[shape] if isinstance(item[shape], dict) else {}
    line, col = ctx.positions.value(("parts", i))
    return Part(
        name=name,
        bone=bone,
        shape=shape,
        radius=float(spec["radius"]) if "radius" in spec else None,
        length=float(spec["length"]) if "length" in spec else None,
        size=vec3(spec["size"]) if "size" in spec else None,
        file=mesh.file if mesh else None,
        file_label=spec.get("file") if shape == "mesh" else None,
        space=mesh.space if mesh else "bone",
        at=vec3(item["at"]) if "at" in item else None,
        rotate=vec3(item.get("rotate", (0, 0, 0))),
        scale=scale3(item.get("scale", 1.0)),
        color=color(item["color"]) if item.get("color") is not None else PALETTE[k % len(PALETTE)],
        segments=int(item.get("segments", 32)),
        line=line,
        column=col,
        mesh=mesh.data if mesh else None,
        union=item.get("union", True),
        generated_from=ctx.generated.get(("parts", i)),
    )


# ---- poses ------------------------------------------------------------------------------------


def check_poses(ctx: SpecContext, joints: Joints | None) -> list[Pose]:
    """Poses name joints, stay inside their dof, translate only the root, leave `rest` alone."""
    poses_data = ctx.section("poses")
    if not isinstance(poses_data, dict):
        return []
    by_name = {
        item.get("name"): item for _, item in ctx.items("skeleton") if isinstance(item.get("name"), str)
    }
    poses: list[Pose] = []
    for pose_name, body in poses_data.items():
        base: Path_ = ("poses", pose_name)
        if pose_name == REST:
            ctx.error(
                base,
                "rest-redefined",
                f"pose '{REST}' is implicit (every joint at 0) and may not be redefined; rename this pose",
                at_key=True,
            )
            continue
        if not isinstance(body, dict):
            continue
        if blender_name(pose_name) != pose_name:
            ctx.warning(
                base,
                "name-cut-in-blender",
                f"pose name '{pose_name}' is longer than the {BLENDER_NAME_BYTES} bytes Blender keeps of an "
                f"animation's name: there it is '{blender_name(pose_name)}'; shorten it to find it by name",
            )
        rotations, translate, slid = _pose_values(ctx, pose_name, body, by_name)
        if joints is not None:
            rot = [(0.0, 0.0, 0.0)] * len(joints.joints)
            for joint_name, angles in rotations.items():
                rot[joints.index_of[joint_name]] = angles
            slides = [(0.0, 0.0, 0.0)] * len(joints.joints) if slid else []
            for joint_name, offsets in slid.items():
                slides[joints.index_of[joint_name]] = offsets
            line = ctx.positions.key(base)[0]
            poses.append(Pose(pose_name, tuple(rot), translate, line, tuple(slides)))
    return poses


def _pose_values(
    ctx: SpecContext, pose: str, body: dict, by_name: dict[str, dict]
) -> tuple[dict[str, Vec3], Vec3, dict[str, Vec3]]:
    """(rotations by joint name, root translate, non-zero slides by joint name) of one pose,
    checking every value."""
    rotations: dict[str, Vec3] = {}
    slides: dict[str, Vec3] = {}
    translate = (0.0, 0.0, 0.0)
    for joint_name, value in body.items():
        path: Path_ = ("poses", pose, joint_name)
        if joint_name not in by_name:
            if ctx.joint_names_complete():
                ctx.error(
                    path,
                    "unknown-joint",
                    f"pose '{pose}': '{joint_name}' is not a joint{did_you_mean(joint_name, [*by_name, *ctx.chains])}",
                    at_key=True,
                )
            continue
        joint = by_name[joint_name]
        angles: dict[str, tuple[float, Path_]] = {}
        if isinstance(value, list) and len(value) == 3 and all(is_number(v) for v in value):
            angles = {axis: (float(value[k]), (*path, k)) for k, axis in enumerate(AXES)}
        elif isinstance(value, dict):
            angles = {a: (float(value[a]), (*path, a)) for a in AXES if is_number(value.get(a))}
            slid = _slide_values(ctx, pose, joint_name, joint, value, path)
            if any(slid):
                slides[joint_name] = slid
            if "translate" in value:
                if "parent" in joint:
                    ctx.error(
                        (*path, "translate"),
                        "translate-non-root",
                        f"pose '{pose}': only the root may be translated, and '{joint_name}' is not the root",
                        at_key=True,
                    )
                elif _is_vec3(value["translate"]):
                    translate = vec3(value["translate"])
        else:
            continue
        _check_pose_limits(ctx, pose, joint_name, joint, angles)
        rotations[joint_name] = tuple(angles[a][0] if a in angles else 0.0 for a in AXES)  # type: ignore[assignment]
    return rotations, translate, slides


def _slide_values(
    ctx: SpecContext, pose: str, joint_name: str, joint: dict, value: dict, path: Path_
) -> Vec3:
    """A pose entry's sliding values (tx, ty, tz; 0 where absent), each checked."""
    out = []
    for axis in SLIDES:
        v = float(value[axis]) if is_number(value.get(axis)) else 0.0
        if is_number(value.get(axis)):
            check_slide_value(ctx, pose, joint_name, joint, axis, v, (*path, axis))
        out.append(v)
    return (out[0], out[1], out[2])


def _is_vec3(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 3 and all(map(is_number, v))


def _check_pose_limits(
    ctx: SpecContext, pose: str, joint: str, item: dict, angles: dict[str, tuple[float, Path_]]
) -> None:
    """A pose angle on a locked axis or outside the joint's limit is an error, never a clamp."""
    dof = item.get("dof")
    for axis, (angle, path) in angles.items():
        if isinstance(dof, dict):
            lim = dof.get(axis)
            if lim is None:
                if angle != 0.0:
                    ctx.error(
                        path,
                        "locked-axis",
                        f"pose '{pose}': joint '{joint}' is locked about {axis} (its dof has no '{axis}'), but the pose turns it {num(angle)} degrees",
                    )
                continue
            if not (isinstance(lim, list) and len(lim) == 2 and all(map(is_number, lim))):
                continue
            lo, hi = lim
        else:
            lo, hi = -180, 180
        if not lo <= angle <= hi:
            ctx.error(
                path,
                "outside-limit",
                f"pose '{pose}': joint '{joint}' {axis} = {num(angle)} is outside its limit [{num(lo)}, {num(hi)}]",
            )
