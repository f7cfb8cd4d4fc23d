"""Pose fingerprints: what a rig IS in a pose, in numbers, and what changed between two of them.

A golden image can miss a change (a twist of a round part, a hand behind the body, a change
smaller than a pixel); the numbers cannot. Per pose, `fingerprint` records every joint's own
pose angles and rest offset (the causes a spec can change), its posed world rotation, head and
tail (the effects), the mesh's vertex and triangle counts, each part's triangle count, posed
bounds, centroid and spread (RMS distance from the centroid: a rigid motion keeps it, a change
of shape or binding does not), and a digest of the posed vertices quantised at `QUANTUM` of the
model size.

`compare` checks a fingerprint against its golden with one tolerance relative to the model
size (lengths within tol x size, rotation-matrix entries within tol, angles within tol radians)
and says in words what changed: the joints whose own angles or offset changed first (the
cause, in degrees and model units), then how many joints below them moved with them, then the
parts and the mesh. The digest is exact, so it is reported but never fails a check on its own:
across machines the last bits of the posed vertices may differ, and a fingerprint made on one
machine must pass on another.

Files are JSON with sorted keys and numbers rounded to 10 significant digits of the model size
(rotations and angles to 9 decimals), -0 written as 0: byte-stable across machines unless a
value sits within a last-bit difference of a rounding boundary.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rigc import __version__
from rigc.compiler import CompiledRig
from rigc.geometry.skeleton import pose_arrays, posed_world
from rigc.geometry.transforms import column_bounds
from rigc.meshes.measure import diagonal, unique_sorted
from rigc.model import AXES, SLIDES, Pose

FORMAT = "rigc-pose-fingerprint/1"
DEFAULT_GEOMETRY_TOLERANCE = 1e-6  # relative to the model size (rest bounding-box diagonal)
QUANTUM = 1e-6  # of the model size: the grid the vertex digest rounds posed vertices to
_ANGLE_DECIMALS = 9


def model_size(compiled: CompiledRig) -> float:
    """The rest mesh's bounding-box diagonal (model units): the scale of every tolerance."""
    return diagonal(compiled.points, floor=1e-12)


def fingerprint(compiled: CompiledRig, pose: Pose | str, posed: np.ndarray | None = None) -> dict[str, Any]:
    """The fingerprint of one pose, as plain JSON data with rounded numbers. `posed`: the pose's
    vertices when the caller has them already (a renderer's scene)."""
    rig, skel = compiled.rig, compiled.skeleton
    pose = rig.pose(pose) if isinstance(pose, str) else pose
    size = model_size(compiled)
    length = _rounder(size)
    world = posed_world(skel, *pose_arrays(pose))
    tails = world[:, :3, 3] + world[:, :3, 1] * skel.lengths[:, None]
    joints = {}
    for i, joint in enumerate(rig.joints):
        own = {a: _round(v, _ANGLE_DECIMALS) for a, v in zip(AXES, pose.rotations[i], strict=True)}
        if joint.parent < 0:
            own["translate"] = [length(v) for v in pose.translate]
        if joint.slides_any:  # only sliding joints carry these: other rigs' goldens stay as they were
            own.update({a: length(v) for a, v in zip(SLIDES, pose.slide_of(i), strict=True)})
        joints[joint.name] = {
            "parent": rig.joints[joint.parent].name if joint.parent >= 0 else None,
            "pose": own,
            "offset": {
                "translation": [length(v) for v in skel.offsets[i, :3, 3]],
                "rotation": _rounded_rows(skel.offsets[i, :3, :3]),
            },
            "head": [length(v) for v in world[i, :3, 3]],
            "tail": [length(v) for v in tails[i]],
            "rotation": _rounded_rows(world[i, :3, :3]),
        }
    points = compiled.posed_points(pose) if posed is None else posed
    return {
        "format": FORMAT,
        "rigc": __version__,
        "rig": rig.name,
        "pose": pose.name,
        "model_size": length(size),
        "joints": joints,
        "parts": _parts(compiled, points, length),
        "mesh": {
            "vertices": int(len(points)),
            "triangles": int(len(compiled.faces)),
            "quantum": length(QUANTUM * size),
            "digest": _digest(points, compiled.faces, QUANTUM * size),
        },
    }


def _parts(compiled: CompiledRig, points: np.ndarray, length) -> dict[str, Any]:
    """Per part: its triangles, and the posed bounds, centroid and spread of its vertices."""
    out = {}
    for k, part in enumerate(compiled.rig.parts):
        faces = compiled.faces[compiled.part_faces(k)]
        entry: dict[str, Any] = {"triangles": int(len(faces))}
        if len(faces):
            own = points[unique_sorted(faces)]
            lo, hi = column_bounds(own)
            entry["bounds"] = [[length(v) for v in lo], [length(v) for v in hi]]
            centroid = own.mean(axis=0)
            entry["centroid"] = [length(v) for v in centroid]
            entry["spread"] = length(float(np.sqrt(((own - centroid) ** 2).sum(axis=1).mean())))
        out[part.name] = entry
    return out


def _digest(points: np.ndarray, faces: np.ndarray, quantum: float) -> str:
    grid = np.round(np.asarray(points, dtype=np.float64) / quantum).astype("<i8")
    h = hashlib.sha256(grid.tobytes())
    h.update(np.ascontiguousarray(faces, dtype="<i4").tobytes())
    return h.hexdigest()


def _round(value: float, decimals: int) -> float:
    return round(float(value), decimals) + 0.0  # + 0.0 turns -0.0 into 0.0


def _rounder(size: float):
    """Lengths rounded to 10 significant digits of the model size."""
    decimals = max(0, 9 - math.floor(math.log10(size)))
    return lambda v: _round(v, decimals)


def _rounded_rows(m: np.ndarray) -> list[list[float]]:
    return [[_round(v, _ANGLE_DECIMALS) for v in row] for row in m]


def dumps(fp: dict[str, Any]) -> str:
    """The file's text: sorted keys, one value per line, a vector or matrix on one line (so a
    change reads as a one-line diff), a final newline."""
    return _dump(fp, "") + "\n"


def _dump(value: Any, indent: str) -> str:
    if isinstance(value, dict) and value:
        inner = indent + "  "
        items = [f"{inner}{json.dumps(k)}: {_dump(value[k], inner)}" for k in sorted(value)]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    return json.dumps(value, separators=(", ", ": "))


def load(path: Path) -> dict[str, Any]:
    """A golden fingerprint; ValueError (with the reason) if it is not one rigc can read."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"cannot read {path} ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path} is not a {FORMAT} file")
    try:  # every field `compare` reads, read once: a golden it cannot use is unreadable, not a crash
        compare(data, data)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        what = f"it has no {exc.args[0]!r}" if isinstance(exc, KeyError) else f"{type(exc).__name__}: {exc}"
        raise ValueError(
            f"{path} cannot be compared ({what}; written by an older rigc?); rewrite it with --update"
        ) from None
    return data


# ---- comparison -------------------------------------------------------------------------------


@dataclass
class Changes:
    """What differs between a golden fingerprint and the current one, most telling first."""

    causes: list[str] = field(default_factory=list)  # joints whose own angles or offset changed, in words
    cause_joints: list[str] = field(default_factory=list)  # their names
    followers: list[str] = field(default_factory=list)  # joints that moved because one above them changed
    moved: list[str] = field(default_factory=list)  # other joints whose posed world transform changed
    joints: list[str] = field(default_factory=list)  # joints added or removed
    parts: list[str] = field(default_factory=list)
    mesh: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # differences that do not fail the check

    @property
    def ok(self) -> bool:
        return not (self.causes or self.moved or self.joints or self.parts or self.mesh)

    def summary(self) -> str:
        """One line: the cause first, then what moved with it."""
        if self.ok:
            return "fingerprint matches" + (f" ({self.notes[0]})" if self.notes else "")
        bits = [*self.joints, *self.causes]
        if self.followers:
            n = len(self.followers)
            bits.append(
                f"{n} joint{'s' if n != 1 else ''} below moved with {'it' if len(self.causes) == 1 else 'them'}"
            )
        if self.moved:
            names = ", ".join(f"'{n}'" for n in self.moved[:3]) + (", ..." if len(self.moved) > 3 else "")
            bits.append(f"{len(self.moved)} joint{'s' if len(self.moved) != 1 else ''} moved ({names})")
        if self.parts:
            bits.append(
                self.parts[0]
                if len(self.parts) == 1
                else f"{len(self.parts)} parts changed: {self.parts[0]}, ..."
            )
        bits.extend(self.mesh)
        return "; ".join(bits)

    def lines(self) -> list[str]:
        """Every difference, one per line, causes first."""
        followers = [f"joint '{n}' moved with a changed joint above it" for n in self.followers]
        moved = [f"joint '{n}' moved" for n in self.moved]
        return [*self.joints, *self.causes, *followers, *moved, *self.parts, *self.mesh, *self.notes]


def compare(
    golden: dict[str, Any], actual: dict[str, Any], tolerance: float = DEFAULT_GEOMETRY_TOLERANCE
) -> Changes:
    """What changed from `golden` to `actual` beyond `tolerance` (relative to the model size)."""
    changes = Changes()
    size = float(golden.get("model_size") or actual["model_size"])
    lengths = tolerance * size
    old, new = golden.get("joints", {}), actual["joints"]
    changes.joints = [f"joint '{n}' is gone" for n in sorted(set(old) - set(new))]
    changes.joints += [f"joint '{n}' is new" for n in sorted(set(new) - set(old))]
    moved = []
    for name in (n for n in new if n in old):  # the current (parents-first) order
        cause = _cause(old[name], new[name], lengths, tolerance)
        if cause:
            changes.causes.append(f"joint '{name}' {cause}")
            changes.cause_joints.append(name)
        elif _moved(old[name], new[name], lengths, tolerance):
            moved.append(name)
    below = {n for n in moved if _below(n, set(changes.cause_joints), new)}
    changes.followers = [n for n in moved if n in below]
    changes.moved = [n for n in moved if n not in below]
    changes.parts = _part_changes(golden.get("parts", {}), actual["parts"], lengths)
    changes.mesh, changes.notes = _mesh_changes(golden.get("mesh", {}), actual["mesh"])
    if not changes.ok:
        changes.notes = []  # "differs below the tolerance" is only news when nothing else differs
    return changes


def _cause(old: dict, new: dict, lengths: float, tolerance: float) -> str:
    """'turned 5 degrees about x (20 -> 25)', a translate, a rest-offset change, or ''."""
    bits = []
    for axis in AXES:
        a, b = float(old["pose"].get(axis, 0.0)), float(new["pose"].get(axis, 0.0))
        if abs(b - a) > math.degrees(tolerance):
            bits.append(f"turned {_num(b - a)} degrees about {axis} ({_num(a)} -> {_num(b)})")
    for axis in SLIDES:
        a, b = float(old["pose"].get(axis, 0.0)), float(new["pose"].get(axis, 0.0))
        if abs(b - a) > lengths:
            bits.append(f"slid {_num(b - a)} model units along {axis} ({_num(a)} -> {_num(b)})")
    moved = _distance(old["pose"].get("translate", [0, 0, 0]), new["pose"].get("translate", [0, 0, 0]))
    if moved > lengths:
        bits.append(f"is translated {_num(moved)} model units elsewhere")
    shift = _distance(old["offset"]["translation"], new["offset"]["translation"])
    turn = _rotation_change(old["offset"]["rotation"], new["offset"]["rotation"])
    if shift > lengths or turn > tolerance:
        angle = _angle_between(old["offset"]["rotation"], new["offset"]["rotation"])
        bits.append(f"has a new rest offset (moved {_num(shift)} model units, turned {_num(angle)} degrees)")
    return " and ".join(bits)


def _moved(old: dict, new: dict, lengths: float, tolerance: float) -> bool:
    if _distance(old["head"], new["head"]) > lengths or _distance(old["tail"], new["tail"]) > lengths:
        return True
    return _rotation_change(old["rotation"], new["rotation"]) > tolerance


def _below(name: str, ancestors: set[str], joints: dict) -> bool:
    parent = joints[name]["parent"]
    while parent is not None:
        if parent in ancestors:
            return True
        parent = joints[parent]["parent"] if parent in joints else None
    return False


def _part_changes(old: dict, new: dict, lengths: float) -> list[str]:
    out = [f"part '{n}' is gone" for n in sorted(set(old) - set(new))]
    out += [f"part '{n}' is new" for n in sorted(set(new) - set(old))]
    for name in (n for n in new if n in old):
        a, b = old[name], new[name]
        if b["triangles"] == 0 and a["triangles"] > 0:
            out.append(f"part '{name}' vanished (no triangles left in the union)")
        elif a["triangles"] == 0 and b["triangles"] > 0:
            out.append(f"part '{name}' appeared ({b['triangles']} triangles)")
        elif a["triangles"] != b["triangles"]:
            out.append(f"part '{name}' has {b['triangles']} triangles, was {a['triangles']}")
        elif a["triangles"] > 0:
            shift = max(
                _distance(a["centroid"], b["centroid"]),
                *(_distance(p, q) for p, q in zip(a["bounds"], b["bounds"], strict=True)),
            )
            if abs(b["spread"] - a["spread"]) > lengths:
                out.append(
                    f"part '{name}' changed shape (spread {_num(a['spread'])} -> {_num(b['spread'])} model units)"
                )
            elif shift > lengths:
                out.append(f"part '{name}' moved by {_num(shift)} model units")
    return out


def _mesh_changes(old: dict, new: dict) -> tuple[list[str], list[str]]:
    """(failures, notes): counts that differ fail; a differing digest alone is a note."""
    counts = [f"{old.get(k)} -> {new[k]} {k}" for k in ("vertices", "triangles") if old.get(k) != new[k]]
    if counts:
        return [f"mesh: {', '.join(counts)}"], []
    if old.get("digest") != new["digest"]:
        return [], ["posed vertices differ from the golden's below the tolerance (digest differs)"]
    return [], []


def _distance(a, b) -> float:
    return float(np.linalg.norm(np.subtract(a, b, dtype=np.float64)))


def _rotation_change(a, b) -> float:
    """The largest entry difference of two rotation matrices (compared with the tolerance)."""
    return float(np.abs(np.subtract(a, b, dtype=np.float64)).max())


def _angle_between(a, b) -> float:
    """Degrees between two rotations: |A - B|_F = 2 sqrt(2) sin(angle / 2), exact for small
    angles too (unlike acos of the trace)."""
    frobenius = float(np.linalg.norm(np.subtract(a, b, dtype=np.float64)))
    return math.degrees(2.0 * math.asin(min(1.0, frobenius / (2.0 * math.sqrt(2.0)))))


def _num(v: float) -> str:
    return f"{v:.3g}" if abs(v) < 1e-3 and v != 0 else f"{round(v, 4):g}"
