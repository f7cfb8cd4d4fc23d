"""URDF -> rigc spec text: a robot description as a rig that compiles as is.

The contract's mapping ("rigc import urdf"): one rigc joint per moving URDF joint (the root
after the root link); fixed joints fold their child link into the parent's rigc joint; each
joint's explicit `frame` puts the URDF axis on the joint's local +X, so a URDF angle q is the pose
value {x: degrees(q)} and a prismatic displacement d is {tx: d}; limits in degrees (continuous:
CONTINUOUS_TURNS turns each way) or metres; each visual (or collision) geometry a part, placed in
its bone's frame by at/rotate/scale; `up_axis: Z`, metres; parts that overlap a part of another
link at rest get `union: false` (a robot's links are separate rigid bodies: welding them binds
one link's vertices to another).

Why the frame is explicit: with W_i = L_i(0) * A_i (the link's rest frame turned by A_i, whose
first column is the axis), rigc's posed world SC_i = SC_p * O_i * Rx(q) equals L_i(q) * A_i, so
T_i = SC_i * W_i^-1 = L_i(q) * L_i(0)^-1: exactly the URDF's forward kinematics of the link,
with no Euler-angle replay of derived bone frames (which the issue saw break at 90 degrees of
pitch). Only the parts' own rotations go through Euler angles, checked to round-trip to 1e-9.

Real robots' meshes are often open (CAD exports with holes, cracks, non-manifold seams): a
mesh file that is not a closed solid gets the first `repair` that makes it one, `holes` (MeshFix
fills the holes, the rest untouched) or else `hull` (its convex hull), with a warning at its
part's line; a primitive with no volume (a zero-size box, as robot descriptions use for a
marker link) is left out with a warning. So the spec compiles as is, and says what was changed.

Mimic joints become ordinary joints with their own limits (rigc has no coupled axes); a
comment on the joint names the joint it mimics, its multiplier and offset, so a pose can set
both (value = multiplier * q + offset).

yourdfpy (the `urdf` extra) parses the file: a maintained parser that also gives the tests an
independent forward kinematics. A `.xacro` file (how most ROS descriptions ship) is expanded
first by xacro, ROS's own tool as a Python package (the same extra), with `$(find NAME)` given by
`--package NAME=DIR` and `$(arg NAME)` by `--xacro-arg NAME=VALUE`: no ROS install needed.
"""

from __future__ import annotations

import io
import math
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rigc import meshes
from rigc.diagnostics import Diagnostic, UsageError
from rigc.frontend import load_rig
from rigc.frontend.spec_edit import comment_text
from rigc.geometry.parts import build_part_instances
from rigc.geometry.skeleton import compute_skeleton
from rigc.geometry.transforms import affine_inverse, matmul
from rigc.meshes.measure import diagonal

CONTINUOUS_TURNS = 10  # a continuous joint's range: this many full turns each way
ROUND_TRIP = 1e-9  # the largest entry error allowed when Euler angles rebuild a part's rotation
# (near 90 degrees of pitch the angles lose a few digits: 5e-12 seen; 1e-9 is 1 nm at 1 m)


@dataclass
class _Joint:
    name: str
    parent: int  # index into the importer's joint list; -1 for the root
    link: str  # the URDF link this joint moves (its child link; the root link for the root)
    head: np.ndarray  # model space at rest
    frame: np.ndarray  # (3, 3) columns: local x, y, z in model space
    dof: dict[str, tuple[float, float]]
    comment: str = ""
    tail: np.ndarray | None = None


@dataclass
class _Part:
    name: str
    joint: int
    link: str
    shape: dict  # the shape key's mapping ({"box": {...}}, {"mesh": {...}})
    pose: np.ndarray  # (4, 4) rigid placement in the bone frame
    scale: tuple[float, float, float] | None = None
    color: tuple[float, float, float] | None = None
    union: bool = True
    notes: list[str] = field(default_factory=list)


def identifier(name: str) -> str:
    """The contract's renaming: every character outside [A-Za-z0-9_] becomes `_`, and a
    leading `_` goes before a digit (or an empty name)."""
    out = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return out if out and not out[0].isdigit() else "_" + out


def _plain(name: str) -> str:
    """An identifier as a YAML value that reads back as that string: quoted when YAML's core
    schema would read it as a boolean or null (a link named `true`, a robot named `null`)."""
    return f'"{name}"' if _RESERVED.fullmatch(name) else name


_RESERVED = re.compile(r"true|True|TRUE|false|False|FALSE|null|Null|NULL")


def import_urdf(
    urdf_path: Path,
    spec_path: Path,
    geometry: str = "visual",
    packages: dict[str, Path] | None = None,
    check_overlaps: bool = True,
    shown: str | None = None,
    notes: list[Diagnostic] | None = None,
    xacro_args: dict[str, str] | None = None,
) -> str:
    """The spec text for the URDF at `urdf_path`, to be written at `spec_path` (mesh paths are
    relative to its folder; `shown`: how messages name it). Raises UsageError for what cannot be imported (an unreadable file,
    a missing mesh or package, a planar or floating joint). `notes` gets a warning for each
    change the spec makes to the robot (a mesh repaired, a shape left out). A `.xacro` file is
    expanded first (`expand_xacro`, with `xacro_args`)."""
    packages = {k: Path(v) for k, v in (packages or {}).items()}
    xacro = is_xacro(urdf_path)
    if xacro_args and not xacro:
        raise UsageError(f"{urdf_path}: --xacro-arg is for .xacro files; this one is plain URDF")
    source = expand_xacro(urdf_path, packages, xacro_args or {}) if xacro else None
    robot, unnamed, read_notes = _load(urdf_path, source)
    left_out: list[str] = [f"its <robot> has no name; the spec names it '{robot.name}'"] if unnamed else []
    left_out += read_notes
    if not robot.links:
        hint = next((f"; {n}" for n in read_notes if "xacro" in n), "")
        raise UsageError(f"{urdf_path}: URDF robot '{robot.name}' defines no links{hint}")
    try:  # what the robot's joints, links and meshes make impossible, named in the file
        joints, link_joint, link_rest = _skeleton(robot, left_out)
        parts = _parts(robot, geometry, joints, link_joint, link_rest, urdf_path, packages, left_out)
    except UsageError as exc:
        raise UsageError(f"{urdf_path}: {exc}") from None
    if not parts:
        empty = [m for m in left_out if m.startswith("link ")]
        why = (
            f"all {len(empty)} {geometry} shapes of its links have no volume (e.g. {empty[0]})"
            if empty
            else f"no {geometry} geometry in any link"
        )
        raise UsageError(f"{urdf_path}: {why}; try --geometry {_other(geometry)}")
    _tails(joints, parts)
    origin = urdf_path.name + "".join(f", xacro arg {k}={v}" for k, v in sorted((xacro_args or {}).items()))
    text = _spec_text(robot.name, origin, geometry, joints, parts, spec_path)
    if check_overlaps:
        overlapping = _overlapping_parts(text, spec_path, parts, shown or str(spec_path))
        if overlapping:
            for k in overlapping:
                parts[k].union = False
            text = _spec_text(robot.name, origin, geometry, joints, parts, spec_path)
    if notes is not None:
        for m in left_out:  # a shape left out, or the robot's name given
            said = f"{m}; left out of the spec" if m.startswith("link ") else m
            notes.append(Diagnostic.warning(str(urdf_path), 0, 0, "urdf-changed", said))
        notes.extend(_part_notes(text, parts, shown or str(spec_path)))
        notes.extend(_root_note(parts, spec_path, shown or str(spec_path)))
    return text


def _root_note(parts: list[_Part], spec_path: Path, shown: str) -> list[Diagnostic]:
    """A warning when some mesh lies outside the spec's folder (its default asset root, which
    rigc refuses to read outside of): the spec then compiles only with --root."""
    folder = spec_path.parent.resolve()
    files = [Path(p.shape["mesh"]["file"]).resolve() for p in parts if "mesh" in p.shape]
    outside = [f for f in files if not f.is_relative_to(folder)]
    if not outside:
        return []
    root = Path(os.path.commonpath([folder, *(f.parent for f in outside)]))
    return [
        Diagnostic.warning(
            shown,
            1,
            1,
            "asset-root",
            f"{len(outside)} mesh file(s) (e.g. {_rel(outside[0], spec_path)}) lie outside the spec's folder, "
            f"its default asset root: compile it with --root {root}, or write the spec inside {root}",
        )
    ]


def _part_notes(text: str, parts: list[_Part], shown: str) -> list[Diagnostic]:
    """Each part's notes as warnings at its shape's line in the spec text."""
    lines = text.splitlines()
    out = []
    for part in parts:
        if not part.notes:
            continue
        start = lines.index(f"  - name: {_plain(part.name)}")
        ((kind, _),) = part.shape.items()
        line = next(k for k in range(start, len(lines)) if lines[k].startswith(f"    {kind}: "))
        out += [Diagnostic.warning(shown, line + 1, 5, "urdf-mesh-repaired", n) for n in part.notes]
    return out


def _other(geometry: str) -> str:
    return "collision" if geometry == "visual" else "visual"


def is_xacro(path: Path) -> bool:
    """Whether the description is xacro (ROS's XML macros) to expand before it is URDF."""
    return path.suffix.lower() == ".xacro"


def description_stem(path: Path) -> str:
    """The description's name without its extensions: `panda` of panda.urdf.xacro, panda.xacro
    and panda.urdf (a name with other dots keeps them: robot.v2.urdf and robot.v2.xacro are
    robot.v2)."""
    stem = path.stem
    if is_xacro(path) and Path(stem).suffix.lower() == ".urdf":
        stem = Path(stem).stem
    return stem


def expand_xacro(path: Path, packages: dict[str, Path], args: dict[str, str]) -> bytes:
    """The URDF a .xacro file expands to, by xacro (ROS's own macro processor, as a Python
    package): `$(find NAME)` is `packages[NAME]` (what --package gives), `$(arg NAME)` is
    args[NAME] or the file's default. Why the shim: xacro finds packages through ROS 2's
    ament index (`ament_index_python.packages.get_package_share_directory`), which a machine
    without ROS lacks; for the length of the call that one function answers from `packages`."""
    import sys
    import types

    try:
        import xacro
    except ImportError:
        raise UsageError("rigc import urdf of a .xacro file needs xacro: pip install 'rigc[urdf]'") from None
    if not path.is_file():
        raise UsageError(f"{path}: no such file")

    def share_directory(name: str) -> str:
        if name not in packages:
            raise _UnknownPackage(
                f"it asks for $(find {name}); pass --package {name}=DIR (the package's folder)"
            )
        return str(packages[name].absolute())  # xacro joins a relative one to the including file's folder

    shim = types.ModuleType("ament_index_python.packages")
    shim.get_package_share_directory = share_directory  # type: ignore[attr-defined]
    parent = types.ModuleType("ament_index_python")
    parent.packages = shim  # type: ignore[attr-defined]
    saved = {k: sys.modules.get(k) for k in ("ament_index_python", "ament_index_python.packages")}
    sys.modules.update({"ament_index_python": parent, "ament_index_python.packages": shim})
    mappings = _ArgsAsked(args)
    try:
        document = xacro.process_file(str(path), mappings=mappings)
    except Exception as exc:  # xacro says what went wrong (a macro, an include, an expression)
        unknown = _unknown_package(exc)
        detail = str(unknown) if unknown else " ".join(str(exc).split())
        raise UsageError(f"{path}: xacro could not expand it: {detail}") from None
    finally:
        for key, module in saved.items():
            if module is None:
                sys.modules.pop(key, None)
            else:
                sys.modules[key] = module
    unused = sorted(set(args) - mappings.asked)
    if unused:  # xacro ignores them: a typo would silently give the file's default
        declared = ", ".join(sorted(mappings.asked)) or "none"
        raise UsageError(
            f"{path}: --xacro-arg {unused[0]}: the description declares no such arg (its args: {declared})"
        )
    return document.toxml(encoding="utf-8")


class _ArgsAsked(dict):
    """xacro's arg table, noting every name xacro asks it about: an `<xacro:arg>` declaration
    asks whether the name was given, `$(arg NAME)` reads it."""

    def __init__(self, given: dict[str, str]):
        super().__init__(given)
        self.asked: set[str] = set()

    def __contains__(self, name: object) -> bool:
        self.asked.add(str(name))
        return super().__contains__(name)

    def __getitem__(self, name: str) -> str:
        self.asked.add(name)
        return super().__getitem__(name)

    def get(self, name: str, default=None):
        self.asked.add(name)
        return super().get(name, default)


class _UnknownPackage(LookupError):
    """A .xacro's $(find NAME) of a package no --package names."""


def _unknown_package(exc: BaseException) -> _UnknownPackage | None:
    """The _UnknownPackage anywhere in an exception's chain of causes (xacro re-raises it
    wrapped once per macro or property it was evaluating)."""
    seen: set[int] = set()
    pending: list[BaseException | None] = [exc]
    while pending:
        current = pending.pop()
        if current is None or id(current) in seen:
            continue
        seen.add(id(current))
        if isinstance(current, _UnknownPackage):
            return current
        pending += [current.__cause__, current.__context__]
    return None


def _load(path: Path, source: bytes | None = None) -> tuple[object, bool, list[str]]:
    """(yourdfpy's robot, whether its name is the file's stem because the file gives none, what
    reading it had to get past, as warnings);
    `source`: the URDF text when it is not the file's own (an expanded .xacro)."""
    try:
        import yourdfpy
    except ImportError:
        raise UsageError("rigc import urdf needs yourdfpy: pip install 'rigc[urdf]'") from None
    if source is None and not path.is_file():
        raise UsageError(f"{path}: no such file")
    try:
        text, unnamed, notes = _named(path, source)
        robot = yourdfpy.URDF.load(io.BytesIO(text), load_meshes=False, build_scene_graph=False).robot
        return robot, unnamed, notes
    except UsageError:
        raise
    except Exception as exc:  # yourdfpy raises lxml's and its own errors on malformed files
        raise UsageError(f"{path}: not a URDF rigc can read ({type(exc).__name__}: {exc})") from None


def _named(path: Path, source: bytes | None) -> tuple[bytes, bool, list[str]]:
    """(the text for yourdfpy, whether the robot was named here, warnings): when its <robot>
    has no name (which URDF requires and yourdfpy fails on with a bare KeyError, as xacro output
    without one does), the text with the file's stem as the name. Prefixes used but never
    declared (Fetch's `<sensor:camera>`: urdfdom reads through them, lxml refuses the file) are
    declared on <robot>, with a name of their own. xacro elements left in a plain URDF (a file
    saved before its macros ran) are named: URDF ignores them, so their links are missing. A
    joint whose parent is an undeclared `world` (Drake's implicit fixed frame) gets that link."""
    from lxml import etree

    text = path.read_bytes() if source is None else source
    parser = etree.XMLParser(remove_blank_text=False, resolve_entities=False)
    notes: list[str] = []
    try:
        root = etree.fromstring(text, parser)
    except etree.XMLSyntaxError as exc:
        if "Namespace prefix" not in str(exc):
            raise
        text, declared = _declare_prefixes(text)
        root = etree.fromstring(text, parser)
        if declared:
            notes.append(
                f"it uses the XML namespace prefix{'es' if len(declared) > 1 else ''} {', '.join(declared)} "
                "without declaring it (ROS's parser ignores namespaces, XML does not); read as if declared"
            )
    if root.tag != "robot":
        raise UsageError(f"{path}: not a URDF: its root element is <{root.tag}>, not <robot>")
    leftover = [
        e for e in root.iter() if isinstance(e.tag, str) and e.tag.startswith("{") and "/wiki/xacro}" in e.tag
    ]
    if leftover:
        first = etree.QName(leftover[0]).localname
        notes.append(
            f"it still holds {len(leftover)} xacro element{'s' if len(leftover) > 1 else ''} (e.g. <xacro:{first}>), "
            "which URDF ignores: import the .xacro it was made from"
        )
    links = {link.get("name") for link in root.iterchildren("link")}
    if "world" not in links and any(p.get("link") == "world" for p in root.iterfind("joint/parent")):
        # Drake's convention: `world` is the fixed frame every model has, never declared
        root.insert(0, etree.Element("link", name="world"))
        notes.append(
            "a joint hangs from link 'world', which the file does not define: taken as the fixed world frame"
        )
        text = etree.tostring(root)
    if root.get("name"):
        return text, False, notes
    root.set("name", description_stem(path))
    return etree.tostring(root), True, notes


def _declare_prefixes(text: bytes) -> tuple[bytes, list[str]]:
    """The text with every element or attribute prefix it uses undeclared declared on its
    first <robot> tag (as urn:rigc:undeclared:PREFIX), and those prefixes."""
    used = set(re.findall(rb"</?([A-Za-z_][\w.-]*):[A-Za-z_]", text))
    used |= set(re.findall(rb"\s([A-Za-z_][\w.-]*):[A-Za-z_][\w.-]*\s*=", text))
    known = set(re.findall(rb"xmlns:([A-Za-z_][\w.-]*)\s*=", text)) | {b"xml", b"xmlns"}
    missing = sorted(used - known)
    robot = re.search(rb"<robot\b", text)
    if not missing or robot is None:
        return text, []
    declarations = b"".join(b' xmlns:%s="urn:rigc:undeclared:%s"' % (p, p) for p in missing)
    return text[: robot.end()] + declarations + text[robot.end() :], [p.decode() for p in missing]


def _origin(element) -> np.ndarray:
    return np.eye(4) if element is None or element.origin is None else np.asarray(element.origin, dtype=float)


def _skeleton(robot, notes: list[str]) -> tuple[list[_Joint], dict[str, int], dict[str, np.ndarray]]:
    """Joints parents-first (URDF order among siblings), the rigc joint of every link, and every
    link's rest world transform. `notes` gets what a pose author must know: a joint whose rigc
    name is not its URDF name, a limit the URDF left to its defaults."""
    children: dict[str, list] = {}
    child_links = set()
    defined = {link.name for link in robot.links}
    for kind, names in (("link", [x.name for x in robot.links]), ("joint", [x.name for x in robot.joints])):
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:  # yourdfpy keeps both; ROS's parser refuses the file ("is not unique")
            raise UsageError(
                f"URDF robot '{robot.name}': {kind} '{twice[0]}' is defined more than once; "
                f"give each {kind} its own name"
            )
    for joint in robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in defined:
                raise UsageError(
                    f"URDF robot '{robot.name}': joint '{joint.name}' names {role} link '{link}', which "
                    "the file does not define (a fragment meant to be attached to another robot?); "
                    "import the robot it is part of, or add the link"
                )
    for joint in robot.joints:
        children.setdefault(joint.parent, []).append(joint)
        child_links.add(joint.child)
    roots = [link.name for link in robot.links if link.name not in child_links]
    if not roots:
        raise UsageError(
            f"URDF robot '{robot.name}': every link is some joint's child (its joints form a loop)"
        )
    if len(roots) != 1:
        raise UsageError(
            f"URDF robot '{robot.name}' has {len(roots)} root links ({', '.join(roots)}); it needs one"
        )
    root, root_rest, free = _root(robot, roots[0], children, notes)
    joints = [_Joint(identifier(root), -1, root, root_rest[:3, 3].copy(), root_rest[:3, :3].copy(), free)]
    link_joint = {root: 0}
    link_rest = {root: root_rest}
    names = {joints[0].name}
    queue = [root]
    while queue:
        link = queue.pop(0)
        for joint in children.get(link, []):
            rest = matmul(link_rest[link], _origin(joint))
            link_rest[joint.child] = rest
            queue.append(joint.child)
            if joint.type == "fixed":
                link_joint[joint.child] = link_joint[link]
                continue
            name = _unique(identifier(joint.name), names)
            if name != joint.name:
                why = (
                    "its name is taken by the root link or another joint"
                    if name != identifier(joint.name)
                    else "a rigc name is letters, digits and _"
                )
                notes.append(
                    f"URDF joint '{joint.name}' is '{name}' in the spec ({why}); pose it by that name"
                )
            link_joint[joint.child] = len(joints)
            _axis_notes(joint, robot, notes)
            joints.append(
                _Joint(
                    name,
                    link_joint[link],
                    joint.child,
                    rest[:3, 3].copy(),
                    matmul(rest[:3, :3], _axis_frame(joint)),
                    _dof(joint, robot.name, notes),
                    _mimic_comment(joint),
                )
            )
    return joints, link_joint, link_rest


def _root(robot, root: str, children: dict[str, list], notes: list[str]):
    """(the spec's root link, its rest transform, its dof): the URDF's root, or below an empty
    one the child of its floating joint, free to turn (`_floating_base`)."""
    floating = _floating_base(robot, root, children)
    if floating is None:
        return root, np.eye(4), {}
    notes.append(
        f"URDF joint '{floating.name}' is floating from link '{root}', which holds nothing: link "
        f"'{floating.child}' is the spec's root (a rigc root moves freely: translate and rotate it in poses)"
    )
    return floating.child, _origin(floating), {a: (-180.0, 180.0) for a in "xyz"}


def _floating_base(robot, root: str, children: dict[str, list]):
    """The floating joint from an empty root link (`world` -> pelvis, as MuJoCo conversions and
    Unitree's files write it), or None. That joint is what rigc's root is: its child becomes the
    root, placed where the joint's origin puts it."""
    below = children.get(root, [])
    if len(below) != 1 or below[0].type != "floating":
        return None
    link = next(x for x in robot.links if x.name == root)
    return below[0] if not (link.visuals or link.collisions) else None


def _unique(name: str, used: set[str]) -> str:
    out, n = name, 1
    while out in used:
        out, n = f"{name}_{n}", n + 1
    used.add(out)
    return out


def _axis_frame(joint) -> np.ndarray:
    """(3, 3) columns x = the joint's unit axis (in the joint frame), y, z completing a right-
    handed frame: y from the joint frame's basis vector least aligned with the axis."""
    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
    norm = math.sqrt(float((axis * axis).sum()))
    if norm < 1e-12:
        raise UsageError(f"joint '{joint.name}': its axis is a zero vector")
    x = axis / norm
    e = np.eye(3)[int(np.argmin(np.abs(x)))]
    y = e - float((e * x).sum()) * x
    y /= math.sqrt(float((y * y).sum()))
    return np.column_stack([x, y, np.cross(x, y)])


def _dof(joint, robot: str, notes: list[str]) -> dict[str, tuple[float, float]]:
    limit = joint.limit
    if joint.type == "continuous":
        return {"x": (-360.0 * CONTINUOUS_TURNS, 360.0 * CONTINUOUS_TURNS)}
    if joint.type in ("revolute", "prismatic"):
        if limit is None:
            raise UsageError(
                f"URDF robot '{robot}': {joint.type} joint '{joint.name}' has no <limit> (URDF requires "
                "one for revolute and prismatic joints); add <limit lower=... upper=... effort=... velocity=...>"
            )
        lo, hi = getattr(limit, "lower", None), getattr(limit, "upper", None)
        if lo is None or hi is None:  # URDF: lower and upper are optional and default to 0
            missing = " and ".join(k for k, v in (("lower", lo), ("upper", hi)) if v is None)
            notes.append(f"joint '{joint.name}': its <limit> has no {missing}; URDF's default 0 is used")
            lo, hi = (0.0 if lo is None else lo), (0.0 if hi is None else hi)
        if lo > hi:
            raise UsageError(f"URDF robot '{robot}': joint '{joint.name}' has lower {lo} > upper {hi}")
        if joint.type == "revolute":
            return {"x": (math.degrees(lo), math.degrees(hi))}
        return {"tx": (float(lo), float(hi))}
    hint = (
        "; a floating joint is what rigc's root is: make its child the URDF's root link (remove the link above it and this joint)"
        if joint.type == "floating"
        else ""
    )
    raise UsageError(
        f"URDF robot '{robot}': joint '{joint.name}' is {joint.type}; rigc imports revolute, continuous, "
        f"prismatic and fixed joints{hint}"
    )


def _axis_notes(joint, robot, notes: list[str]) -> None:
    """What a pose author must know of a joint's axis and mimic: an axis not of unit length is
    used normalised (as KDL, MoveIt and Pinocchio do; yourdfpy moves a prismatic joint by
    q * axis instead), and a mimic of a joint the robot does not have couples nothing."""
    axis = joint.axis
    if axis is not None:
        length = math.sqrt(float(sum(float(a) * float(a) for a in axis)))
        if length > 1e-12 and abs(length - 1.0) > 1e-6:
            notes.append(
                f"URDF joint '{joint.name}': its axis {_vec(axis)} is not of unit length ({_n(length)}); "
                "rigc uses it normalised, so a pose value is the joint's angle or distance along the unit axis"
            )
    mimic = getattr(joint, "mimic", None)
    if mimic is not None and mimic.joint not in {j.name for j in robot.joints}:
        notes.append(
            f"URDF joint '{joint.name}' mimics '{mimic.joint}', which the robot does not have; "
            "the spec leaves it an independent joint"
        )


def _mimic_comment(joint) -> str:
    mimic = getattr(joint, "mimic", None)
    if mimic is None:
        return ""
    mult = 1.0 if mimic.multiplier is None else mimic.multiplier
    off = 0.0 if mimic.offset is None else mimic.offset
    return f"mimics '{mimic.joint}' in the URDF (value = {_n(mult)} * q + {_n(off)}); set both in a pose"


def _parts(robot, geometry, joints, link_joint, link_rest, urdf_path, packages, left_out) -> list[_Part]:
    parts: list[_Part] = []
    names: set[str] = set()  # part names (a namespace of their own)
    materials = _named_materials(robot)
    repairs: dict[Path, tuple[str | None, str | None]] = {}  # mesh file -> (repair, note)
    for link in robot.links:
        if link.name not in link_joint:
            continue  # not reachable from the root (a second tree): reported as several roots
        k = link_joint[link.name]
        bone = joints[k]
        world_bone = np.eye(4)
        world_bone[:3, :3], world_bone[:3, 3] = bone.frame, bone.head
        inv_bone = affine_inverse(world_bone)
        for item in link.visuals if geometry == "visual" else link.collisions:
            shape, extra, scale = _shape(item.geometry, link.name, urdf_path, packages)
            if shape is None:
                continue
            empty = _no_volume(shape)
            if scale is not None and min(map(abs, scale)) == 0:
                empty = f"mesh '{item.geometry.mesh.filename}' has scale {_vec(scale)}"
            if empty:
                left_out.append(f"link '{link.name}': its {geometry} {empty}, no volume")
                continue
            notes = []
            if "mesh" in shape:
                file = shape["mesh"]["file"]
                if file not in repairs:
                    uri = item.geometry.mesh.filename
                    try:
                        repairs[file] = _repair_for(file, uri)
                    except meshes.NoVolumeError as exc:
                        repairs[file] = (
                            None,
                            f"its {geometry} mesh '{uri}' has no volume ({_first_phrase(str(exc))})",
                        )
                    except UsageError as exc:
                        raise UsageError(f"link '{link.name}': {exc}") from None
                repair, note = repairs[file]
                if repair is None and note is not None:
                    left_out.append(f"link '{link.name}': {note}")
                    continue
                if repair is not None:
                    shape["mesh"]["repair"] = repair
                    notes.append(f"link '{link.name}': {note}")
            pose = matmul(matmul(matmul(inv_bone, link_rest[link.name]), _origin(item)), extra)
            color = _color(item, materials) if geometry == "visual" else None
            name = _unique(identifier(link.name), names)
            parts.append(_Part(name, k, link.name, shape, pose, scale, color, notes=notes))
    return parts


def _named_materials(robot) -> dict:
    """Every named material with a colour: the robot's own, then those defined inside a visual
    (as urdfdom collects them: a later visual may name one that an earlier one defined)."""
    named = {m.name: m for m in getattr(robot, "materials", []) or [] if m.name}
    for link in robot.links:
        for visual in link.visuals:
            material = getattr(visual, "material", None)
            if material is not None and material.name and getattr(material, "color", None) is not None:
                named.setdefault(material.name, material)
    return named


def _no_volume(shape: dict) -> str | None:
    """What makes a primitive empty ("box has size [0, 0, 0]"), or None when it has volume."""
    ((kind, body),) = shape.items()
    if kind == "box" and min(body["size"]) <= 0:
        return f"box has size {_vec(body['size'])}"
    if kind in ("cylinder", "sphere") and min(v for k, v in body.items() if k in ("radius", "length")) <= 0:
        return f"{kind} has " + ", ".join(f"{k} {_n(v)}" for k, v in body.items())
    return None


def _repair_for(file: Path, uri: str) -> tuple[str | None, str | None]:
    """(the first `repair` that makes the mesh file a closed solid, None when it is one as it
    is; a note saying why and what it does). Raises the mesh stage's NoVolumeError when the
    file holds no volume however repaired (flat, or only lines), and UsageError naming `uri`
    when it cannot be read as a mesh at all."""
    found: list[str] = []  # what each try left wrong, in the words of the mesh stage
    raw = _readable(file, uri)  # read once for all three tries
    for repair in (None, "holes", "hull"):
        try:
            meshes.solid_mesh(raw, repair=repair, hint=False)
        except meshes.NoVolumeError:
            if repair == "hull":
                raise
            found.append("it encloses no volume")
            continue
        except meshes.MeshFileError as exc:
            found.append(_first_phrase(str(exc)))
            continue
        if repair is None:
            return None, None
        if repair == "holes":
            return repair, (
                f"mesh '{uri}' is not a closed solid ({found[0]}); the spec asks for `repair: holes`, "
                "which fills its holes and leaves the rest as it is"
            )
        return repair, (
            f"mesh '{uri}' is not a closed solid ({found[0]}) and filling its holes does not make it "
            f"one ({found[1]}); the spec uses its convex hull (`repair: hull`), which only "
            "approximates its shape: fix the file, or try --geometry collision"
        )
    raise AssertionError("the hull of a mesh with volume is a closed solid")


def _readable(file: Path, uri: str):
    """The file read as a mesh (`meshes.read_mesh`); UsageError when it cannot be read at all
    (unreadable, empty): no repair changes that, so the robot cannot be imported as it is."""
    try:
        return meshes.read_mesh(file)
    except meshes.NoVolumeError:
        raise  # (an empty file: left out, as a flat one is)
    except meshes.MeshFileError as exc:
        raise UsageError(f"mesh '{uri}': {exc}") from None


def _first_phrase(message: str) -> str:
    """A mesh error's first finding, without its example ("the mesh is not closed: it has 10
    boundary edges")."""
    return re.split(r" \(|, e\.g\.|; ", message, maxsplit=1)[0]


_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])  # Rx(90): +Y -> +Z


def _shape(geom, link: str, urdf_path: Path, packages: dict[str, Path]):
    """(shape mapping, extra placement, scale) of one URDF geometry; rigc's round shapes run
    along +Y, URDF's cylinder along +Z (hence Rx(90))."""
    if geom is None:
        return None, None, None
    if geom.box is not None:
        return {"box": {"size": [float(v) for v in geom.box.size]}}, np.eye(4), None
    if geom.cylinder is not None:
        c = geom.cylinder
        return {"cylinder": {"radius": float(c.radius), "length": float(c.length)}}, _Y_TO_Z, None
    if geom.sphere is not None:
        return {"sphere": {"radius": float(geom.sphere.radius)}}, np.eye(4), None
    if geom.mesh is not None:
        file = _resolve(geom.mesh.filename, link, urdf_path, packages)
        scale = geom.mesh.scale
        s = None
        if scale is not None:
            values = np.broadcast_to(np.asarray(scale, dtype=float), (3,))
            if not np.allclose(values, 1.0, rtol=0, atol=0):
                s = (float(values[0]), float(values[1]), float(values[2]))
        return {"mesh": {"file": file}}, np.eye(4), s
    return None, None, None


def _resolve(uri: str, link: str, urdf_path: Path, packages: dict[str, Path]) -> Path:
    """A mesh URI as a file: package://NAME/rest through --package NAME=DIR, file:// and plain
    paths relative to the URDF's folder. `package:///NAME/rest` (an empty host, as Talos's
    URDF in example-robot-data writes 93 of its paths) is read as package://NAME/rest, as
    Pinocchio reads it (the path after package:// is looked up under the package folders)."""
    if uri.startswith("package://"):
        name, _, rest = uri[len("package://") :].lstrip("/").partition("/")
        if name not in packages:
            raise UsageError(
                f"link '{link}': mesh '{uri}' is in package '{name}'; pass --package {name}=DIR (the package's folder)"
            )
        path = packages[name] / rest
    elif uri.startswith("file://"):
        path = Path(uri[len("file://") :])
    else:
        path = Path(uri) if os.path.isabs(uri) else urdf_path.parent / uri
    if not path.is_file():
        raise UsageError(f"link '{link}': mesh '{uri}' resolves to {path}, which does not exist")
    return path.resolve()


def _color(item, materials) -> tuple[float, float, float] | None:
    material = getattr(item, "material", None)
    if material is None:
        return None
    if getattr(material, "color", None) is None and material.name in materials:
        material = materials[material.name]
    color = getattr(material, "color", None)
    if color is None or color.rgba is None:
        return None
    return tuple(float(min(max(c, 0.0), 1.0)) for c in list(color.rgba)[:3])  # type: ignore[return-value]


def _tails(joints: list[_Joint], parts: list[_Part]) -> None:
    """Each bone's tail: the mean of its children's heads when that is away from its head, else
    a stub along its local +Y of a tenth of the robot's size (URDF joints often share an origin;
    the tail sets only the bone's drawn length, since every frame is explicit)."""
    heads = np.array([j.head for j in joints])
    extent = diagonal(heads) if len(heads) > 1 else 0.0
    stub = 0.1 * extent if extent > 1e-9 else 0.1
    for i, joint in enumerate(joints):
        kids = [c.head for c in joints if c.parent == i]
        vec = np.mean(kids, axis=0) - joint.head if kids else np.zeros(3)
        joint.tail = vec if float((vec * vec).sum()) > 1e-12 else joint.frame[:, 1] * stub


def _euler_xyz(r: np.ndarray) -> np.ndarray:
    """Degrees (x, y, z) with R = Rz(z) Ry(y) Rx(x) (rigc's `rotate`), checked to rebuild R."""

    from scipy.spatial.transform import Rotation

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock: handled below
        angles = Rotation.from_matrix(r).as_euler("xyz", degrees=True)
    error = np.abs(Rotation.from_euler("xyz", angles, degrees=True).as_matrix() - r).max()
    if error > ROUND_TRIP:
        # within ~1e-7 rad of 90 degrees of pitch scipy calls it gimbal lock and drops the third
        # angle (Movo's collision frames: 1.8e-9 off). Here x is barely determined, but whatever
        # x is taken, M = R Rx(x)^T = Rz(z) Ry(y) gives y and z from entries that stay large
        # (M20 = -sin y, M22 = cos y, M01 = -sin z, M11 = cos z), so z absorbs x's error exactly
        x = math.atan2(r[2, 1], r[2, 2])
        c, s = math.cos(x), math.sin(x)
        m = matmul(r, np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]]))  # R Rx(x)^T
        closed = np.degrees([x, math.atan2(-m[2, 0], m[2, 2]), math.atan2(-m[0, 1], m[1, 1])])
        closed_error = np.abs(Rotation.from_euler("xyz", closed, degrees=True).as_matrix() - r).max()
        if closed_error < error:
            angles, error = closed, closed_error
    if error > ROUND_TRIP:
        raise RuntimeError(f"Euler angles do not rebuild the rotation ({error:.3g})")
    return np.where(np.abs(angles) < 1e-12, 0.0, angles)


def _n(v: float) -> str:
    """A number in the spec: the shortest repr that reads back exactly (no -0)."""
    v = float(v) + 0.0
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def _vec(v) -> str:
    return "[" + ", ".join(_n(c) for c in v) + "]"


def _rel(path: Path, spec_path: Path) -> str:
    return Path(os.path.relpath(path, spec_path.parent.resolve())).as_posix()


def _spec_text(robot_name, origin: str, geometry, joints, parts, spec_path) -> str:
    """The spec; `origin`: the source file's name (and the xacro args it was expanded with)."""
    lines = [
        _comment(
            f"# rigc spec imported from URDF {origin} (robot '{robot_name}', {geometry} geometry) by rigc import urdf"
        ),
        "rigc: 1",
        f"name: {_plain(identifier(robot_name))}",
        "up_axis: Z",
        "meters_per_unit: 1.0",
        "facing: [1, 0, 0]  # ROS robots face +X",
        "skeleton:",
    ]
    for joint in joints:
        comment = _comment(f"  # URDF {'link' if joint.parent < 0 else 'joint'} moving link '{joint.link}'")
        lines.append(f"  - name: {_plain(joint.name)}{comment}")
        if joint.comment:
            lines.append(_comment(f"    # {joint.comment}"))
        if joint.parent >= 0:
            lines.append(f"    parent: {_plain(joints[joint.parent].name)}")
            at = joint.head - joints[joint.parent].head
        else:
            at = joint.head
        lines.append(f"    at: {_vec(at)}")
        lines.append(f"    tail: {_vec(joint.tail)}")
        lines.append(f"    frame: {{x: {_vec(joint.frame[:, 0])}, y: {_vec(joint.frame[:, 1])}}}")
        dof = ", ".join(f"{a}: [{_n(lo)}, {_n(hi)}]" for a, (lo, hi) in joint.dof.items())
        if joint.parent >= 0:
            lines.append(f"    dof: {{{dof}}}")
        elif joint.dof:
            lines.append(f"    dof: {{{dof}}}  # a floating base: it turns (and translates) freely")
        else:
            lines.append("    dof: {}  # the base does not turn")
    lines.append("parts:")
    for part in parts:
        lines.append(f"  - name: {_plain(part.name)}")
        lines.append(f"    bone: {_plain(joints[part.joint].name)}")
        ((kind, body),) = part.shape.items()
        if kind == "mesh":
            repair = f", repair: {body['repair']}" if body.get("repair") else ""
            note = "  # the file is not a closed solid" if repair else ""
            lines.append(f"    mesh: {{file: {_quote(_rel(body['file'], spec_path))}{repair}}}{note}")
        else:
            inner = ", ".join(f"{k}: {_vec(v) if isinstance(v, list) else _n(v)}" for k, v in body.items())
            lines.append(f"    {kind}: {{{inner}}}")
        lines.append(f"    at: {_vec(part.pose[:3, 3])}")
        lines.append(f"    rotate: {_vec(_euler_xyz(part.pose[:3, :3]))}")
        if part.scale is not None:
            lines.append(f"    scale: {_vec(part.scale)}")
        if part.color is not None:
            lines.append(f"    color: {_vec(part.color)}")
        if not part.union:
            lines.append("    union: false  # overlaps another link at rest")
    return "\n".join(lines) + "\n"


def _quote(text: str) -> str:
    """A YAML double-quoted scalar; control characters as escapes (a raw newline would fold)."""
    return '"' + _CONTROL.sub(_escape, text.replace("\\", "\\\\").replace('"', '\\"')) + '"'


def _comment(text: str) -> str:
    """Text from the description made safe for a `#` comment: a newline in a name or an xacro
    argument would otherwise end the comment and put the rest into the spec as YAML."""
    return comment_text(text)


def _escape(match: re.Match) -> str:
    code = ord(match.group())
    return f"\\x{code:02x}" if code < 256 else f"\\u{code:04x}"


_CONTROL = re.compile("[\x00-\x1f\x7f\x85\u2028\u2029]")  # what ends a line for the parser, too


def _overlapping_parts(text: str, spec_path: Path, parts: list[_Part], shown: str) -> list[int]:
    """Parts whose solid overlaps a part of another link at rest (intersection volume above
    1e-9 of the smaller part's): compiled from the spec text itself, so the test is on exactly
    the solids rigc will build. Bounding boxes prune the pairs before any boolean."""
    folder = spec_path.parent.resolve()
    if not folder.is_dir():
        raise UsageError(f"{shown}: its folder {folder} does not exist")
    meshes = [p.shape["mesh"]["file"].parent for p in parts if "mesh" in p.shape]
    root = Path(os.path.commonpath([folder, *meshes]))
    # the text as the spec to be written (no probe file in the user's folder: it could not be
    # written in a read-only one, a traceback); a SpecError names that spec, at the same lines
    rig = load_rig(folder / spec_path.name, root=root, display_path=shown, source=text.encode("utf-8"))
    solids = build_part_instances(rig, compute_skeleton(rig)).solids
    boxes = [np.asarray(s.bounding_box()).reshape(2, 3) for s in solids]
    volumes = [s.volume() for s in solids]
    out: set[int] = set()
    for a in range(len(solids)):
        for b in range(a + 1, len(solids)):
            if parts[a].link == parts[b].link:
                continue
            if np.any(boxes[a][1] < boxes[b][0]) or np.any(boxes[b][1] < boxes[a][0]):
                continue
            common = (solids[a] ^ solids[b]).volume()
            if common > 1e-9 * min(volumes[a], volumes[b]):
                out.update((a, b))
    return sorted(out)
