"""The front end: YAML -> JSON Schema -> semantic checks -> the immutable rig model.

Every check appends a Diagnostic instead of raising, so one run reports every error. Semantic
checks are written defensively: after schema errors they still run on whatever is well-formed.
"""

from __future__ import annotations

import difflib
import json
import math
import os
from functools import cache
from pathlib import Path
from typing import Any

from rigc.diagnostics import Diagnostic, SpecError, did_you_mean
from rigc.loader import Path_, Positions, load_yaml, paused_gc
from rigc.model import AXES, SHAPES, Joint, Part, Pose, Rig

# A fixed palette (Tableau 10, muted) so default colours are stable across runs and machines.
PALETTE = (
    (0.306, 0.475, 0.655),
    (0.949, 0.557, 0.169),
    (0.882, 0.341, 0.349),
    (0.463, 0.718, 0.698),
    (0.349, 0.631, 0.310),
    (0.929, 0.788, 0.282),
    (0.690, 0.478, 0.631),
    (1.000, 0.616, 0.655),
    (0.612, 0.459, 0.373),
    (0.729, 0.690, 0.675),
)


def schema_path() -> Path:
    """The spec's JSON Schema: inside the wheel, or the repository's schemas/ folder."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "schemas", here.parent / "schemas"):
        path = candidate / "rigc-1.schema.json"
        if path.is_file():
            return path
    raise FileNotFoundError("rigc-1.schema.json not found next to the rigc package")


@cache
def _fast_validator() -> Any:
    """The same schema compiled to Python by fastjsonschema: ~15x faster than jsonschema.

    It stops at the first error, so it only answers "valid?"; an invalid spec is then run
    through jsonschema, which reports every error with its path. Our schema uses only keywords
    whose meaning is the same in draft-07, which fastjsonschema implements. The compiled code
    ships as rigc/_schema_fast.py (see rigc.schema_codegen), used while it matches the schema.
    """
    from rigc.schema_codegen import draft07, schema_digest

    text = schema_path().read_text(encoding="utf-8")
    try:
        from rigc import _schema_fast
    except ImportError:
        _schema_fast = None
    if _schema_fast is not None and schema_digest(text) == _schema_fast.SCHEMA_SHA256:
        return _schema_fast.validate
    import fastjsonschema

    return fastjsonschema.compile(draft07(text))


def schema_accepts(data: Any) -> bool:
    """True if the spec data is valid under the JSON Schema (fast path)."""
    import fastjsonschema

    try:
        _fast_validator()(data)
    except fastjsonschema.JsonSchemaException:
        return False
    return True


@cache
def _validator() -> Any:
    import jsonschema

    schema = json.loads(schema_path().read_text())
    return jsonschema.Draft202012Validator(schema)


def _type_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _got(value: Any) -> str:
    """The value as a message shows it: 'a string "x"', 'a number 5', 'null', 'a list'."""
    if value is None or isinstance(value, (list, dict)):
        return _type_name(value)
    return f"{_type_name(value)} {_show(value)}"


def _show(value: Any) -> str:
    text = (
        json.dumps(value)
        if isinstance(value, (str, int, float, bool)) or value is None
        else _type_name(value)
    )
    return text if len(text) <= 40 else text[:37] + "..."


class _Checker:
    def __init__(self, data: Any, positions: Positions, shown: str, spec_path: Path, asset_root: Path):
        self.data = data
        self.pos = positions
        self.shown = shown
        self.spec_path = spec_path
        self.asset_root = asset_root
        self.diags: list[Diagnostic] = []

    # -- reporting ------------------------------------------------------------------------
    def error(self, path: Path_, code: str, message: str, *, at_key: bool = False) -> None:
        line, col = self.pos.key(path) if at_key else self.pos.value(path)
        self.diags.append(Diagnostic(self.shown, line, col, "error", code, message))

    def where(self, path: Path_) -> str:
        """A human name for the thing a path is inside: joint 'spine', part 'belly', pose 'x'."""
        if len(path) >= 2 and path[0] in ("skeleton", "parts") and isinstance(path[1], int):
            items = self.data.get(path[0]) if isinstance(self.data, dict) else None
            item = items[path[1]] if isinstance(items, list) and path[1] < len(items) else None
            kind = "joint" if path[0] == "skeleton" else "part"
            name = item.get("name") if isinstance(item, dict) else None
            label = f"{kind} '{name}'" if isinstance(name, str) else f"{kind} #{path[1] + 1}"
            rest = ".".join(str(p) for p in path[2:])
            return f"{label}{' ' + rest if rest else ''}"
        if len(path) >= 2 and path[0] == "poses":
            rest = ".".join(str(p) for p in path[2:])
            return f"pose '{path[1]}'{' ' + rest if rest else ''}"
        return ".".join(str(p) for p in path) if path else "the top level"

    # -- schema ---------------------------------------------------------------------------
    def check_schema(self) -> None:
        if not isinstance(self.data, dict):
            self.error(
                (),
                "not-mapping",
                f"the top level must be a mapping (rigc: 1, name, skeleton, parts), got {_type_name(self.data)}",
            )
            return
        if schema_accepts(self.data):
            return  # the common case, decided by the compiled fast validator
        errors = sorted(_validator().iter_errors(self.data), key=lambda e: list(map(str, e.absolute_path)))
        misspelt = set()
        for err in errors:
            if err.validator == "additionalProperties":
                allowed = list(err.schema.get("properties", {}))
                for key in set(err.instance) - set(allowed):
                    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                    misspelt.update((tuple(err.absolute_path), c) for c in close)
        for err in errors:
            if err.validator == "required" and (tuple(err.absolute_path), _required_key(err)) in misspelt:
                continue
            self.schema_error(err)

    def schema_error(self, err: Any) -> None:
        path = tuple(err.absolute_path)
        kind = err.validator
        inst = err.instance
        what = self.where(path)
        if (
            kind in ("exclusiveMinimum", "minimum", "maximum")
            and isinstance(inst, float)
            and not math.isfinite(inst)
        ):
            return  # check_finite reports it, once
        if kind in ("anyOf", "oneOf") and err.context:
            # Pick the branch whose type matches the value, so the message is specific.
            matching = [e for e in err.context if e.validator != "type" or e.relative_path]
            if matching:
                best = min(matching, key=lambda e: (-len(e.absolute_path), str(e.message)))
                self.schema_error(best)
            else:
                self.error(path, "type", f"{what}: expected {self.expected_of(path)}, got {_got(inst)}")
            return
        if kind == "additionalProperties":
            allowed = list(err.schema.get("properties", {}))
            for key in sorted(set(inst) - set(allowed)):
                hint = did_you_mean(key, allowed) or (
                    f"; allowed keys: {', '.join(allowed)}" if allowed else ""
                )
                self.error((*path, key), "unknown-key", f"unknown key '{key}' in {what}{hint}", at_key=True)
        elif kind == "required":
            missing = _required_key(err)
            self.error(path, "missing-key", f"{what}: missing required key '{missing}'")
        elif kind == "type":
            self.error(
                path,
                "type",
                f"{what}: expected {self.expected_of(path, err.validator_value)}, got {_got(inst)}",
            )
        elif kind == "const":
            self.error(
                path, "version", f"unsupported format version {_show(inst)}; this rigc reads 'rigc: 1'"
            )
        elif kind == "enum":
            opts = ", ".join(map(str, err.validator_value))
            self.error(
                path,
                "enum",
                f"{what}: {_show(inst)} is not one of {opts}{did_you_mean(inst, map(str, err.validator_value))}",
            )
        elif kind == "minItems" and path in (("skeleton",), ("parts",)):
            what_item = "joint" if path == ("skeleton",) else "part"
            self.error(path, "empty", f"{path[0]} is empty; it needs at least one {what_item}")
        elif kind in ("minItems", "maxItems"):
            n = 2 if path and path[-1] in AXES and len(path) >= 4 else 3
            self.error(path, "length", f"{what}: expected {n} numbers, got {len(inst)}")
        elif kind in ("exclusiveMinimum",):
            self.error(path, "not-positive", f"{what} must be positive, got {_show(inst)}")
        elif kind in ("minimum", "maximum"):
            if path and path[-1] == "segments":
                self.error(path, "segments", f"{what}: segments must be in 3..512, got {_show(inst)}")
            elif "dof" in path:
                self.error(path, "limit-range", f"{what}: limit {_show(inst)} is outside [-180, 180] degrees")
            elif "color" in path:
                self.error(path, "color", f"{what}: colour components must be in 0..1, got {_show(inst)}")
            else:
                self.error(path, "range", f"{what}: {err.message}")
        elif kind == "pattern":
            if "color" in path:
                self.error(
                    path, "color", f'{what}: invalid colour {_show(inst)}; use "#rrggbb" or [r, g, b] in 0..1'
                )
            else:
                self.error(
                    path,
                    "identifier",
                    f"{what}: {_show(inst)} is not a valid name; use letters, digits and _, not starting with a digit",
                )
        elif kind == "minLength":
            self.error(path, "empty", f"{what} must not be empty")
        else:
            self.error(path, kind, f"{what}: {err.message}")

    def expected_of(self, path: Path_, validator_value: Any = None) -> str:
        last = path[-1] if path else None
        if last in ("at", "tail", "rotate", "translate"):
            return "[x, y, z] (three numbers)"
        if last == "color":
            return '"#rrggbb" or [r, g, b] in 0..1'
        if last == "scale":
            return "a positive number or [x, y, z]"
        if len(path) == 3 and path[0] == "poses":
            return "[x, y, z] degrees or {x, y, z, translate}"
        names = {
            "object": "a mapping",
            "array": "a list",
            "number": "a number",
            "string": "a string",
            "integer": "an integer",
        }
        if isinstance(validator_value, str):
            return names.get(validator_value, validator_value)
        return "a different value"

    # -- semantic checks ------------------------------------------------------------------
    def check_finite(self, value: Any, path: Path_) -> None:
        if isinstance(value, float) and not math.isfinite(value):
            self.error(path, "not-finite", f"{self.where(path)}: {value} is not a finite number")
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
            self.error(
                path, "not-finite", f"{self.where(path)}: {_show(value)} is too large; use a finite number"
            )
        elif isinstance(value, dict):
            for k, v in value.items():
                self.check_finite(v, (*path, k))
        elif isinstance(value, list):
            for i, v in enumerate(value):
                self.check_finite(v, (*path, i))

    def items(self, key: str) -> list[tuple[int, dict]]:
        seq = self.data.get(key) if isinstance(self.data, dict) else None
        if not isinstance(seq, list):
            return []
        return [(i, item) for i, item in enumerate(seq) if isinstance(item, dict)]

    def joint_names_complete(self) -> bool:
        """True if every joint has a readable name, so a name not among them is really unknown.

        (With a missing or malformed skeleton, "bone 'x' is not a joint" would be a false alarm.)
        """
        seq = self.data.get("skeleton") if isinstance(self.data, dict) else None
        return (
            isinstance(seq, list)
            and bool(seq)
            and all(isinstance(item, dict) and isinstance(item.get("name"), str) for item in seq)
        )

    def check_semantics(self) -> Rig | None:
        if not isinstance(self.data, dict):
            return None
        self.check_finite(self.data, ())
        joints = self.check_skeleton()
        parts = self.check_parts(joints)
        poses = self.check_poses(joints)
        if self.diags or joints is None:
            return None
        joint_objs, index_of = joints
        mpu = self.data.get("meters_per_unit", 1.0)
        rig = Rig(
            name=self.data["name"],
            up_axis=self.data.get("up_axis", "Y"),
            meters_per_unit=float(mpu),
            joints=joint_objs,
            parts=tuple(parts),
            poses=tuple(poses),
            spec_path=self.spec_path,
            asset_root=self.asset_root,
            display_path=self.shown,
        )
        self.check_lengths(rig)
        return None if self.diags else rig

    def check_skeleton(self) -> tuple[tuple[Joint, ...], dict[str, int]] | None:
        entries = self.items("skeleton")
        by_name: dict[str, tuple[int, dict]] = {}
        for i, item in entries:
            name = item.get("name")
            if not isinstance(name, str):
                continue
            if name in by_name:
                first_line = self.pos.value(("skeleton", by_name[name][0], "name"))[0]
                self.error(
                    ("skeleton", i, "name"),
                    "duplicate-name",
                    f"joint name '{name}' is already used on line {first_line}; joint names must be unique",
                )
            else:
                by_name[name] = (i, item)
        roots = [i for i, item in entries if "parent" not in item]
        if entries and not roots:
            self.error(
                ("skeleton",), "no-root", "the skeleton has no root: exactly one joint must have no 'parent'"
            )
        for i in roots[1:]:
            first = entries[[k for k, _ in entries].index(roots[0])][1].get("name")
            self.error(
                ("skeleton", i, "name"),
                "several-roots",
                f"joint '{entries[[k for k, _ in entries].index(i)][1].get('name')}' has no parent, but '{first}' is already the root; give it a 'parent'",
            )
        ok = True
        reported: set[str] = set()  # joints already named in a cycle error
        for i, item in entries:
            parent = item.get("parent")
            if parent is None or not isinstance(parent, str):
                continue
            if parent not in by_name:
                ok = False
                if not self.joint_names_complete():
                    continue
                self.error(
                    ("skeleton", i, "parent"),
                    "unknown-joint",
                    f"joint '{item.get('name')}': parent '{parent}' is not a joint{did_you_mean(parent, by_name)}",
                )
                ok = False
            elif parent == item.get("name"):
                self.error(
                    ("skeleton", i, "parent"),
                    "cycle",
                    f"joint '{parent}' is its own parent; give it another joint as parent, or remove 'parent' to make it the root",
                )
                reported.add(parent)
                ok = False
        # Cycles: every joint must reach the root by following parents. Each joint is walked
        # once (joints already known to reach the root or a loop end the walk), so this is
        # linear in the number of joints even for a 500-joint chain.
        settled: set[str] = set()
        for _, item in entries:
            name = item.get("name")
            if not isinstance(name, str) or name in settled or "parent" not in item:
                continue
            chain = [name]
            on_chain = {name}
            cur = item
            while isinstance(cur.get("parent"), str) and cur["parent"] in by_name:
                nxt = cur["parent"]
                if nxt in settled:
                    break
                if nxt in on_chain:
                    loop = chain[chain.index(nxt) :] + [nxt]
                    if not reported.intersection(loop):
                        # point at a joint of the loop itself, not at a joint hanging from it
                        self.error(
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
        for i, item in entries:
            self.check_dof(i, item)
        if not ok or len(roots) != 1 or len(by_name) != len(entries) or not entries:
            return None
        if any(not isinstance(item.get("name"), str) for _, item in entries):
            return None
        if self.diags:
            return None  # schema errors: values may have the wrong type; do not build joints
        # Parents-first order that keeps spec order wherever the spec allows (Kahn with a heap).
        import heapq

        children: dict[str, list[int]] = {}
        for i, item in entries:
            if "parent" in item:
                children.setdefault(item["parent"], []).append(i)
        heap = [roots[0]]
        order: list[int] = []
        while heap:
            i = heapq.heappop(heap)
            order.append(i)
            for c in children.get(entries[i][1]["name"], []):
                heapq.heappush(heap, c)
        index_of = {entries[i][1]["name"]: k for k, i in enumerate(order)}
        joints = []
        for i in order:
            item = entries[i][1]
            dof = item.get("dof")
            if isinstance(dof, dict):
                limits = tuple(tuple(map(float, dof[a])) if a in dof else None for a in AXES)
            else:
                limits = ((-180.0, 180.0),) * 3
            line, col = self.pos.value(("skeleton", i))
            joints.append(
                Joint(
                    name=item["name"],
                    parent=index_of[item["parent"]] if "parent" in item else -1,
                    at=_vec3(item.get("at", (0, 0, 0))),
                    tail=_vec3(item["tail"]) if "tail" in item else None,
                    roll=float(item.get("roll", 0.0)),
                    limits=limits,  # type: ignore[arg-type]
                    dof_given=isinstance(dof, dict),
                    spec_index=i,
                    line=line,
                    column=col,
                )
            )
        return tuple(joints), index_of

    def check_dof(self, i: int, item: dict) -> None:
        dof = item.get("dof")
        if not isinstance(dof, dict):
            return
        for axis in AXES:
            lim = dof.get(axis)
            if isinstance(lim, list) and len(lim) == 2 and all(_is_num(v) for v in lim) and lim[0] > lim[1]:
                self.error(
                    ("skeleton", i, "dof", axis),
                    "limit-order",
                    f"joint '{item.get('name')}': {axis} limit [{lim[0]}, {lim[1]}] has min > max; write [min, max]",
                )

    def check_lengths(self, rig: Rig) -> None:
        from rigc.bones import bone_lengths, derive_heads_tails

        lengths = bone_lengths(*derive_heads_tails(rig))
        parents = {j.parent for j in rig.joints}
        for k in (k for k, length in enumerate(lengths) if length <= 1e-9):
            joint = rig.joints[k]
            if (
                joint.tail is None
                and k not in parents
                and joint.parent >= 0
                and lengths[joint.parent] <= 1e-9
            ):
                continue  # a leaf continuing a zero-length parent: report only the parent
            path: Path_ = ("skeleton", joint.spec_index, "tail" if joint.tail is not None else "name")
            self.error(
                path,
                "zero-length",
                f"joint '{joint.name}' has zero length (its tail is at its head); give it a 'tail' or move its child",
            )

    def check_parts(self, joints: tuple[tuple[Joint, ...], dict[str, int]] | None) -> list[Part]:
        joint_names = {
            item.get("name") for _, item in self.items("skeleton") if isinstance(item.get("name"), str)
        }
        names_complete = self.joint_names_complete()
        index_of = joints[1] if joints else {}
        parts: list[Part] = []
        used: dict[str, int] = {}
        explicit: set[str] = set()  # names written in the spec, not defaults
        per_bone: dict[str, int] = {}
        for i, item in self.items("parts"):
            base = ("parts", i)
            bone = item.get("bone")
            if isinstance(bone, str) and names_complete and bone not in joint_names:
                self.error(
                    (*base, "bone"),
                    "unknown-joint",
                    f"part #{i + 1}: bone '{bone}' is not a joint{did_you_mean(bone, joint_names)}",
                )
            n = per_bone.get(bone, 0) if isinstance(bone, str) else 0
            if isinstance(bone, str):
                per_bone[bone] = n + 1
            name = item.get("name", f"{bone}_{n}")
            if isinstance(name, str):
                if name in used:
                    first_line = self.pos.value(("parts", used[name]))[0]
                    first_named = name in explicit
                    if "name" not in item:
                        msg = f"part #{i + 1} gets the default name '{name}', which the part on line {first_line} already uses; give one of them another 'name'"
                    elif not first_named:
                        msg = f"part name '{name}' is already the default name of the part on line {first_line} (<bone>_<n>); choose another name"
                    else:
                        msg = f"part name '{name}' is already used by the part on line {first_line}; part names must be unique"
                    self.error((*base, "name") if "name" in item else base, "duplicate-name", msg)
                else:
                    used[name] = i
                    if "name" in item:
                        explicit.add(name)
            shapes = [k for k in SHAPES if k in item]
            if not shapes:
                self.error(
                    base, "no-shape", f"part '{name}' has no shape; add exactly one of {', '.join(SHAPES)}"
                )
                continue
            if len(shapes) > 1:
                self.error(
                    (*base, shapes[1]),
                    "several-shapes",
                    f"part '{name}' has several shapes ({', '.join(shapes)}); a part has exactly one, so split it into {len(shapes)} parts",
                    at_key=True,
                )
                continue
            shape = shapes[0]
            spec = item[shape] if isinstance(item[shape], dict) else {}
            file_path = None
            space = "bone"
            if shape == "mesh":
                space = spec.get("space", "bone")
                if space == "model":
                    for key in ("at", "rotate", "scale"):
                        if key in item:
                            self.error(
                                (*base, key),
                                "model-space",
                                f"part '{name}': '{key}' is not allowed with mesh space: model (its coordinates are already in model space)",
                                at_key=True,
                            )
                if isinstance(spec.get("file"), str) and spec["file"]:
                    file_path = self.check_mesh_file((*base, shape, "file"), spec["file"])
            if (
                joints is None
                or not isinstance(bone, str)
                or bone not in index_of
                or not isinstance(name, str)
            ):
                continue
            if self.diags:
                continue  # do not build model objects from a spec that is already invalid
            color = item.get("color")
            line, col = self.pos.value(base)
            parts.append(
                Part(
                    name=name,
                    bone=index_of[bone],
                    shape=shape,
                    radius=float(spec["radius"]) if "radius" in spec else None,
                    length=float(spec["length"]) if "length" in spec else None,
                    size=_vec3(spec["size"]) if "size" in spec else None,
                    file=file_path,
                    file_label=spec.get("file") if shape == "mesh" else None,
                    space=space,
                    at=_vec3(item["at"]) if "at" in item else None,
                    rotate=_vec3(item.get("rotate", (0, 0, 0))),
                    scale=_scale3(item.get("scale", 1.0)),
                    color=_color(color) if color is not None else PALETTE[len(parts) % len(PALETTE)],
                    segments=int(item.get("segments", 32)),
                    line=line,
                    column=col,
                )
            )
        return parts

    def check_mesh_file(self, path: Path_, label: str) -> Path | None:
        base_dir = self.spec_path.parent
        candidate = Path(label) if os.path.isabs(label) else base_dir / label
        try:
            resolved = candidate.resolve(strict=True)
        except (OSError, RuntimeError):
            self.error(path, "mesh-missing", f"mesh file '{label}' does not exist (looked for {candidate})")
            return None
        root = self.asset_root.resolve()
        if not resolved.is_relative_to(root):
            self.error(
                path,
                "outside-root",
                f"mesh file '{label}' resolves to {resolved}, outside the asset root {root}; move it inside or pass --root",
            )
            return None
        if not resolved.is_file():
            self.error(path, "mesh-unreadable", f"mesh file '{label}' is not a regular file")
            return None
        if resolved.suffix.lower() != ".obj":
            self.error(
                path, "mesh-format", f"mesh file '{label}' is not an .obj file; rigc v1 reads OBJ meshes"
            )
            return None
        try:
            with open(resolved, "rb") as fh:
                fh.read(1)
        except OSError as exc:
            self.error(path, "mesh-unreadable", f"mesh file '{label}' cannot be read: {exc.strerror or exc}")
            return None
        return resolved

    def check_poses(self, joints: tuple[tuple[Joint, ...], dict[str, int]] | None) -> list[Pose]:
        poses_data = self.data.get("poses") if isinstance(self.data, dict) else None
        if not isinstance(poses_data, dict):
            return []
        entries = dict(self.items("skeleton"))
        by_name = {
            item.get("name"): (i, item) for i, item in entries.items() if isinstance(item.get("name"), str)
        }
        poses: list[Pose] = []
        for pose_name, body in poses_data.items():
            base: Path_ = ("poses", pose_name)
            if pose_name == "rest":
                self.error(
                    base,
                    "rest-redefined",
                    "pose 'rest' is implicit (every joint at 0) and may not be redefined; rename this pose",
                    at_key=True,
                )
                continue
            if not isinstance(body, dict):
                continue
            rotations: dict[str, list[float]] = {}
            translate = (0.0, 0.0, 0.0)
            for joint_name, value in body.items():
                jpath = (*base, joint_name)
                if joint_name not in by_name:
                    if not self.joint_names_complete():
                        continue
                    self.error(
                        jpath,
                        "unknown-joint",
                        f"pose '{pose_name}': '{joint_name}' is not a joint{did_you_mean(joint_name, by_name)}",
                        at_key=True,
                    )
                    continue
                _, joint_item = by_name[joint_name]
                angles: dict[str, tuple[float, Path_]] = {}
                if isinstance(value, list) and len(value) == 3 and all(_is_num(v) for v in value):
                    for k, axis in enumerate(AXES):
                        angles[axis] = (float(value[k]), (*jpath, k))
                elif isinstance(value, dict):
                    for axis in AXES:
                        if _is_num(value.get(axis)):
                            angles[axis] = (float(value[axis]), (*jpath, axis))
                    if "translate" in value:
                        if "parent" in joint_item:
                            self.error(
                                (*jpath, "translate"),
                                "translate-non-root",
                                f"pose '{pose_name}': only the root may be translated, and '{joint_name}' is not the root",
                                at_key=True,
                            )
                        elif (
                            isinstance(value["translate"], list)
                            and len(value["translate"]) == 3
                            and all(map(_is_num, value["translate"]))
                        ):
                            translate = _vec3(value["translate"])
                else:
                    continue
                self.check_pose_limits(pose_name, joint_name, joint_item, angles)
                rotations[joint_name] = [angles.get(a, (0.0, ()))[0] for a in AXES]
            if joints is not None:
                joint_objs, index_of = joints
                rot = [(0.0, 0.0, 0.0)] * len(joint_objs)
                for jn, angle in rotations.items():
                    rot[index_of[jn]] = tuple(angle)  # type: ignore[assignment]
                poses.append(Pose(pose_name, tuple(rot), translate, self.pos.key(base)[0]))
        return poses

    def check_pose_limits(
        self, pose: str, joint: str, item: dict, angles: dict[str, tuple[float, Path_]]
    ) -> None:
        dof = item.get("dof")
        for axis, (angle, path) in angles.items():
            if isinstance(dof, dict):
                lim = dof.get(axis)
                if lim is None:
                    if angle != 0.0:
                        self.error(
                            path,
                            "locked-axis",
                            f"pose '{pose}': joint '{joint}' is locked about {axis} (its dof has no '{axis}'), but the pose turns it {_num(angle)} degrees",
                        )
                    continue
                if not (isinstance(lim, list) and len(lim) == 2 and all(map(_is_num, lim))):
                    continue
                lo, hi = lim
            else:
                lo, hi = -180, 180
            if not lo <= angle <= hi:
                self.error(
                    path,
                    "outside-limit",
                    f"pose '{pose}': joint '{joint}' {axis} = {_num(angle)} is outside its limit [{_num(lo)}, {_num(hi)}]",
                )


def _required_key(err: Any) -> str:
    return err.message.split("'")[1] if "'" in err.message else err.message


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _num(v: float) -> str:
    return f"{v:g}"


def _vec3(v: Any) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _scale3(v: Any) -> tuple[float, float, float]:
    return (float(v),) * 3 if isinstance(v, (int, float)) else _vec3(v)  # type: ignore[return-value]


def _color(v: Any) -> tuple[float, float, float]:
    if isinstance(v, str):
        return tuple(int(v[k : k + 2], 16) / 255.0 for k in (1, 3, 5))  # type: ignore[return-value]
    return _vec3(v)


@paused_gc()  # the semantic checks add as many small objects again as the YAML load
def load_rig(path: str | Path, root: str | Path | None = None, display_path: str | None = None) -> Rig:
    """Parse, validate and model a spec file. Raises SpecError with every diagnostic found."""
    spec_path = Path(path).absolute()
    shown = display_path or str(path)
    data, positions = load_yaml(spec_path, shown)
    asset_root = Path(root).absolute() if root is not None else spec_path.parent
    checker = _Checker(data, positions, shown, spec_path, asset_root)
    checker.check_schema()
    rig = checker.check_semantics()
    if checker.diags:
        raise SpecError(_dedupe(checker.diags))
    assert rig is not None
    return rig


def _dedupe(diags: list[Diagnostic]) -> list[Diagnostic]:
    seen: set[Diagnostic] = set()
    out = []
    for d in diags:
        if d not in seen:
            seen.add(d)
            out.append(d)
    return out
