"""The expansion pass: `symmetry`, `repeat` and `mirror_poses` rewritten into plain v1 entries.

It runs between the schema check (on the spec as written) and the semantic checks, so
everything after the front end sees an ordinary rig. Every generated entry keeps the
positions of the written entry it came from, and a note ("twin of 'thigh_l' by symmetry") that
the context appends to every diagnostic about it; the model gets `Generated` records.

Order of the steps: twins (of written entries, `repeat` kept), then repeats (of written entries
and twins alike), then the limits and part placements of twins (which need the rest frames of
the expanded skeleton, rigc.frontend.mirror), then the poses (chain names to links, mirrored poses).
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field
from typing import Any

from rigc.diagnostics import did_you_mean
from rigc.frontend import mirror
from rigc.frontend.bones import derive_heads_tails
from rigc.frontend.context import SpecContext
from rigc.frontend.values import is_number
from rigc.frontend.yaml_source import Path_, Positions
from rigc.model import AXES, REST, SHAPES, Generated, Joint

MAX_JOINTS = 65536  # glTF's skin limit (JOINTS_0 as unsigned short); a repeat may not pass it
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def uses_expansion(data: Any) -> bool:
    """Does the spec use symmetry, mirror_poses or repeat? (Plain specs skip the pass.)"""
    if not isinstance(data, dict):
        return False
    if "symmetry" in data or "mirror_poses" in data:
        return True
    seq = data.get("skeleton")
    return isinstance(seq, list) and any(isinstance(e, dict) and "repeat" in e for e in seq)


@dataclass
class _Entry:
    """One entry of the expanded skeleton or parts list."""

    data: Any  # the entry (a dict, or whatever was written)
    src: int  # index of the written entry it comes from
    notes: list[str] = field(default_factory=list)
    twin_of: _Entry | None = None  # a twin: the (expanded) entry it mirrors
    link: int = 0
    scale: float = 1.0


@dataclass(frozen=True)
class Expansion:
    """A spec with its generated entries written out, and how each one was generated."""

    data: dict  # the plain v1 document
    positions: Positions
    notes: dict[Path_, str]  # ("skeleton", k), ("parts", k), ("poses", p[, joint]) -> how generated
    generated: dict[tuple[str, int], Generated]  # ("skeleton" | "parts", k) -> its origin
    written: dict[tuple[str, int], int]  # ("skeleton" | "parts", k) -> index of its written entry
    chains: tuple[str, ...] = ()  # the names of repeated joints (a name for all their links)


@dataclass(frozen=True)
class _Patterns:
    """The name patterns of one symmetry: its plane and each left/right pair."""

    plane: str
    pairs: list[tuple[str, str, str, str, str]]  # (left prefix, left suffix, right prefix, right suffix, key)

    def twin(self, name: str) -> tuple[str, str] | None:
        """(twin name, the pattern key that matched) for a left-hand name, else None."""
        for lp, ls, rp, rs, key in self.pairs:
            if name.startswith(lp) and name.endswith(ls) and len(name) >= len(lp) + len(ls):
                rest = name[len(lp) : len(name) - len(ls)]
                return f"{rp}{rest}{rs}", key
        return None


def expand_spec(ctx: SpecContext) -> Expansion | None:
    """The expanded document, or None when the expansion keys are malformed (already reported by
    the schema, or here): then nothing after this pass can say anything reliable."""
    data = ctx.data
    patterns = _patterns(ctx)
    if patterns is False:
        return None
    skeleton = data.get("skeleton") if isinstance(data.get("skeleton"), list) else []
    parts = data.get("parts") if isinstance(data.get("parts"), list) else []
    joints = [_Entry(e, i) for i, e in enumerate(skeleton)]
    part_entries = [_Entry(e, i) for i, e in enumerate(parts)]
    if patterns is not None:
        if _explicit_frames(ctx, patterns, skeleton):
            return None
        joints, part_entries = _twins(ctx, patterns, joints, part_entries)
    chains = _repeat_counts(ctx, joints)
    if chains is None:
        return None
    joints, part_entries, links = _repeats(joints, part_entries, chains)
    pairs = _twin_pairs(joints)
    frames = _rest_frames(ctx, joints) if patterns is not None else None
    signs = _mirror_signs(ctx, patterns, joints, frames) if patterns is not None else {}
    if patterns is not None and signs is not None:
        _map_twins(ctx, joints, part_entries, signs)
    poses, pose_sources = _poses(ctx, links)
    if "mirror_poses" in data:
        _mirror_poses(ctx, patterns, poses, pose_sources, pairs, signs, joints, frames)
    out = {k: v for k, v in data.items() if k not in ("symmetry", "mirror_poses")}
    out["skeleton"] = [e.data for e in joints]
    out["parts"] = [e.data for e in part_entries]
    if poses is not None:
        out["poses"] = poses
    mirrors = data.get("mirror_poses") if isinstance(data.get("mirror_poses"), dict) else {}
    positions, notes = _positions(ctx.positions, joints, part_entries, pose_sources, mirrors)
    generated = {}
    written = {
        (section, k): e.src
        for section, entries in (("skeleton", joints), ("parts", part_entries))
        for k, e in enumerate(entries)
    }
    bone_dict = {_name(e.data): id(e.data) for e in joints}
    for section, entries in (("skeleton", joints), ("parts", part_entries)):
        for k, e in enumerate(entries):
            if e.notes:
                key = id(e.data) if section == "skeleton" else bone_dict.get(e.data.get("bone"))
                s = signs.get(key) if signs else None
                generated[(section, k)] = Generated(
                    written=e.src,
                    how=", ".join(e.notes),
                    signs=tuple(mirror.axis_signs(s)[a] for a in AXES)
                    if e.twin_of is not None and s
                    else None,  # type: ignore[arg-type]
                    plane=patterns.plane if e.twin_of is not None and patterns else None,
                    link=e.link,
                    scale=e.scale,
                )
    return Expansion(out, positions, notes, generated, written, tuple(links))


# ---- symmetry ---------------------------------------------------------------------------------


def _explicit_frames(ctx: SpecContext, patterns: _Patterns, skeleton: list) -> bool:
    """Refuse `frame` (robot joints) where symmetry depends on it: on a joint that gets a twin
    and on every joint above one. The mirror derives those frames from the contract's
    head/tail/roll rules, and an explicit frame would be silently mirrored wrong; a joint
    elsewhere (a centre head with no twins below) may keep its frame. True if any is refused."""
    parent = {}
    for entry in skeleton:
        if (
            isinstance(entry, dict)
            and isinstance(entry.get("name"), str)
            and isinstance(entry.get("parent"), str)
        ):
            parent[entry["name"]] = entry["parent"]
    names = {e["name"] for e in skeleton if isinstance(e, dict) and isinstance(e.get("name"), str)}

    def written(name: str) -> str:  # a link of a repeated joint (`arm_1`) is its written entry's
        base, sep, link = name.rpartition("_")
        return base if name not in names and sep and link.isdigit() and base in names else name

    involved: set[str] = set()
    for name in names:
        if patterns.twin(name) is not None:
            node: str | None = name
            while node is not None and node not in involved:
                involved.add(node)
                node = written(parent[node]) if node in parent else None
    found = False
    for i, entry in enumerate(skeleton):
        if isinstance(entry, dict) and "frame" in entry and entry.get("name") in involved:
            ctx.error(
                ("skeleton", i, "frame"),
                "symmetry-frame",
                f"joint '{entry.get('name', i + 1)}': symmetry does not mirror an explicit `frame`, and this "
                "joint gets a twin or has one below it; write both sides without `symmetry`, or give this "
                "joint head, tail and roll instead",
                at_key=True,
            )
            found = True
    return found


def _patterns(ctx: SpecContext) -> _Patterns | None | bool:
    """The symmetry patterns; None without `symmetry`; False if it is unusable."""
    sym = ctx.data.get("symmetry")
    if sym is None:
        return None
    if (
        not isinstance(sym, dict)
        or not isinstance(sym.get("names"), dict)
        or sym.get("plane", "x") not in mirror.PLANES
    ):
        return False  # the schema said what is wrong
    pairs, ok = [], True
    for left, right in sym["names"].items():
        for text, path, at_key in (
            (left, ("symmetry", "names", left), True),
            (right, ("symmetry", "names", left), False),
        ):
            if not isinstance(text, str):
                ok = False  # the schema said so
            elif text.count("*") != 1:
                ctx.error(
                    path,
                    "symmetry-pattern",
                    f'symmetry.names: pattern {text!r} must hold exactly one \'*\' (the rest of the name), e.g. "*_l": "*_r"',
                    at_key=at_key,
                )
                ok = False
        if ok:
            lp, ls = left.split("*")
            rp, rs = right.split("*")
            pairs.append((lp, ls, rp, rs, left))
    if not ok:
        return False
    return _Patterns(sym.get("plane", "x"), pairs)


def _name(entry: Any) -> str | None:
    return entry.get("name") if isinstance(entry, dict) and isinstance(entry.get("name"), str) else None


def _twins(
    ctx: SpecContext, patterns: _Patterns, joints: list[_Entry], parts: list[_Entry]
) -> tuple[list[_Entry], list[_Entry]]:
    """Each run of written entries with twins, followed by their twins (joints, then parts)."""
    normal = mirror.normal_index(patterns.plane)
    twin_name = _twin_names(ctx, patterns, joints, parts)
    twin_of = _link_twins(joints, twin_name)
    joints = _interleave(
        joints, lambda e: _name(e.data) in twin_name, lambda e: _twin_joint(e, twin_of, normal)
    )
    parts = _interleave(
        parts,
        lambda e: (
            isinstance(e.data, dict)
            and isinstance(e.data.get("bone"), str)
            and twin_of(e.data["bone"]) is not None
        ),
        lambda e: _twin_part(ctx, e, twin_of, patterns),
    )
    return joints, parts


def _link_twins(joints: list[_Entry], twin_name: dict[str, str]):
    """name -> its twin's name, or None: a written joint's (`twin_name`), or a link's of a
    repeated one (`arm_l_1` -> `arm_r_1`: twins are made before repeats, so a joint or part hung
    on one link of a mirrored chain would otherwise stay on the left, its twin there too)."""
    counts: dict[str, int] = {}  # repeated joints with twins: their link counts
    for e in joints:
        name = _name(e.data)
        rep = e.data.get("repeat") if name in twin_name else None
        count = rep.get("count") if isinstance(rep, dict) else rep
        if isinstance(count, int) and not isinstance(count, bool):
            counts[name] = count  # type: ignore[index]

    def twin_of(name: str) -> str | None:
        if name in twin_name:
            return twin_name[name]
        base, sep, link = name.rpartition("_")
        if sep and base in counts and link.isdigit() and link == str(int(link)) and int(link) < counts[base]:
            return f"{twin_name[base]}_{link}"
        return None

    return twin_of


def _twin_names(
    ctx: SpecContext, patterns: _Patterns, joints: list[_Entry], parts: list[_Entry]
) -> dict[str, str]:
    """Written joint name -> its twin's, for every joint that may have one (the others reported)."""
    written = {n for e in joints if (n := _name(e.data))}
    twin_name: dict[str, str] = {}
    used = set()
    for e in joints:
        name = _name(e.data)
        match = patterns.twin(name) if name else None
        if match is None:
            continue
        twin, key = match
        used.add(key)
        base = ("skeleton", e.src, "name")
        if not _NAME.fullmatch(twin):
            ctx.error(
                base,
                "twin-name",
                f"joint '{name}': its twin's name '{twin}' (by symmetry.names \"{key}\") is not a valid name; "
                "use letters, digits and _, not starting with a digit",
            )
        elif "parent" not in e.data:
            ctx.error(
                base,
                "twin-root",
                f"joint '{name}' is the root, so it cannot have a twin (it would be a second root); rename it so no symmetry pattern matches",
            )
        elif twin in written:
            other = next(o for o in joints if _name(o.data) == twin)
            ctx.error(
                ("skeleton", other.src, "name"),
                "written-and-generated",
                f"joint '{twin}' is written here and also generated as the twin of '{name}' by symmetry; remove this entry (symmetry writes it)",
            )
        else:
            twin_name[name] = twin  # type: ignore[index]
    for p in parts:  # a pattern may be there for part names only
        name = _name(p.data)
        if name and (match := patterns.twin(name)):
            used.add(match[1])
    for left in patterns.pairs:
        if left[4] not in used:
            ctx.error(
                ("symmetry", "names", left[4]),
                "pattern-unused",
                f'symmetry.names: pattern "{left[4]}" matches no joint or part name{did_you_mean(left[4], written)}; fix it or remove it',
                at_key=True,
            )
    return twin_name


def _twin_joint(e: _Entry, twin_of, normal: int) -> _Entry:
    """The twin entry: renamed, on its parent's twin, `at`/`tail` reflected, roll negated (its
    dof is mapped later, once the frames are known)."""
    d = copy.deepcopy(e.data)
    name = _name(e.data)
    d["name"] = twin_of(name)
    if isinstance(d.get("parent"), str) and twin_of(d["parent"]) is not None:
        d["parent"] = twin_of(d["parent"])
    for key in ("at", "tail"):
        if _vec3(d.get(key)):
            d[key] = mirror.reflect(d[key], normal)
    if is_number(d.get("roll")):
        d["roll"] = mirror.flip(d["roll"])
    return _Entry(d, e.src, [f"twin of '{name}' by symmetry"], twin_of=e)


def _twin_part(ctx: SpecContext, e: _Entry, twin_of, patterns: _Patterns) -> _Entry | None:
    """A part's twin on the twin bone, its name mapped (its placement is mapped later)."""
    d = copy.deepcopy(e.data)
    bone = d["bone"]
    d["bone"] = twin_of(bone)
    if isinstance(d.get("name"), str):
        match = patterns.twin(d["name"])
        if match is None:
            ctx.error(
                ("parts", e.src, "name"),
                "twin-part-name",
                f"part '{d['name']}' on bone '{bone}' gets a twin on '{twin_of(bone)}', but its name matches no "
                "pattern of symmetry.names; rename it to match one, or leave the name out (the twin's default name follows its bone)",
            )
            return None
        if not _NAME.fullmatch(match[0]):
            ctx.error(
                ("parts", e.src, "name"),
                "twin-name",
                f"part '{d['name']}': its twin's name '{match[0]}' (by symmetry.names \"{match[1]}\") is not a valid name",
            )
            return None
        d["name"] = match[0]
    mesh = d.get("mesh")
    if isinstance(mesh, dict) and mesh.get("space") == "model":
        ctx.error(
            ("parts", e.src, "mesh", "space"),
            "twin-model-space",
            f"part '{e.data.get('name', bone)}' on bone '{bone}' gets a twin, but a mesh in model space cannot be "
            "mirrored (it takes no scale); give it space: bone",
        )
        return None
    line = ctx.positions.value(("parts", e.src))[0]
    return _Entry(d, e.src, [f"twin of the part on line {line} by symmetry"], twin_of=e)


def _interleave(entries: list[_Entry], has_twin, make) -> list[_Entry]:
    """The contract's order: each run of entries with twins, then their twins."""
    out: list[_Entry] = []
    run: list[_Entry] = []
    for e in entries:
        if has_twin(e):
            out.append(e)
            twin = make(e)
            if twin is not None:
                run.append(twin)
        else:
            out.extend(run)
            run = []
            out.append(e)
    return out + run


def _vec3(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 3 and all(map(is_number, v))


# ---- repeat -----------------------------------------------------------------------------------


def _repeat_counts(ctx: SpecContext, joints: list[_Entry]) -> dict[int, tuple[int, float]] | None:
    """(count, scale) per repeated entry (by id of its dict); None if the joints would pass
    MAX_JOINTS or a chain's scale cannot be raised to its count (both reported)."""
    chains: dict[int, tuple[int, float]] = {}
    for e in joints:
        rep = e.data.get("repeat") if isinstance(e.data, dict) else None
        if isinstance(rep, dict):
            count, scale = rep.get("count"), rep.get("scale", 1)
        else:
            count, scale = rep, 1
        if (
            _name(e.data) is not None  # no name: the schema says so, there is nothing to number
            and isinstance(count, int)
            and not isinstance(count, bool)
            and count >= 1
            and is_number(scale)
            and scale > 0
        ):
            chains[id(e.data)] = (count, scale)
    total = len(joints) + sum(n - 1 for n, _ in chains.values())
    if total > MAX_JOINTS:  # first: a billion links must not be walked before this is said
        big = max((e for e in joints if id(e.data) in chains), key=lambda e: chains[id(e.data)][0])
        ctx.error(
            ("skeleton", big.src, "repeat"),
            "too-many-joints",
            f"joint '{_name(big.data)}': repeat makes the skeleton {total} joints; a rig holds at most {MAX_JOINTS} "
            "(glTF's skin limit); repeat fewer links",
        )
        return None
    for e in list(joints):
        if id(e.data) not in chains:
            continue
        count, scale = chains[id(e.data)]
        try:
            reach = float(scale) ** (count - 1)
        except OverflowError:
            reach = float("inf")
        if not 0.0 < reach < float("inf"):
            ctx.error(
                ("skeleton", e.src, "repeat"),
                "not-finite",
                f"joint '{_name(e.data)}': repeat's scale {scale} to the power {count - 1} (its last link) is "
                "not a finite size; use a scale nearer 1 or fewer links",
            )
            del chains[id(e.data)]  # left one joint: the spec's other errors are still found
    names: dict[str, _Entry] = {}
    for e in joints:  # a chain's own name too: `tail` written twice, once repeated, was accepted
        name = _name(e.data)
        if name is None:
            continue
        if name in names and (id(e.data) in chains or id(names[name].data) in chains):
            line = ctx.positions.value(("skeleton", names[name].src, "name"))[0]
            ctx.error(
                ("skeleton", e.src, "name"),
                "duplicate-name",
                f"joint name '{name}' is already used on line {line}; joint names must be unique",
            )
        names.setdefault(name, e)
    link = re.compile(r"(.+)_([0-9]+)")
    bases = {_name(e.data): chains[id(e.data)][0] for e in joints if id(e.data) in chains}
    for name, e in names.items():  # a written name that is also a link's (by its number, not a walk)
        found = link.fullmatch(name)
        if found and found[1] in bases and int(found[2]) < bases[found[1]] and found[2] == str(int(found[2])):
            base, i = found[1], int(found[2])
            ctx.error(
                ("skeleton", e.src, "name"),
                "written-and-generated",
                f"joint '{name}' is written here and also generated as link {i} of '{base}' by repeat; "
                "rename one of them",
            )
    return chains


def _scaled(v: Any, f: float) -> Any:
    """A number or list of numbers times f (kept as written when f is 1)."""
    if f == 1:
        return v
    if is_number(v):
        return v * f
    if isinstance(v, list) and all(map(is_number, v)):
        return [c * f for c in v]
    return v


def _repeats(
    joints: list[_Entry], parts: list[_Entry], chains: dict[int, tuple[int, float]]
) -> tuple[list[_Entry], list[_Entry], dict[str, list[str]]]:
    """Repeated entries become their links; references to a chain's name are resolved."""
    links: dict[str, list[str]] = {}
    out: list[_Entry] = []
    twins_of_links: dict[tuple[int, int], _Entry] = {}  # (id of written dict, link) -> link entry
    for e in joints:
        if id(e.data) not in chains:
            out.append(e)
            continue
        count, s = chains[id(e.data)]
        base = e.data["name"]
        names = [f"{base}_{i}" for i in range(count)]
        links[base] = names
        for i, name in enumerate(names):
            f = s**i
            d = {k: copy.deepcopy(v) for k, v in e.data.items() if k != "repeat"}
            d["name"] = name
            if i > 0:
                d["parent"] = names[i - 1]
                for key in ("at", "tail"):
                    if key in d:
                        d[key] = _scaled(d[key], f)
            twin_of = twins_of_links.get((id(e.twin_of.data), i)) if e.twin_of is not None else None
            link = _Entry(d, e.src, [f"link {i} of '{base}' by repeat", *e.notes], twin_of, i, s)
            twins_of_links[(id(e.data), i)] = link
            out.append(link)
    for e in out:  # a joint hanging from a chain's name hangs from its last link
        parent = e.data.get("parent") if isinstance(e.data, dict) else None
        if isinstance(parent, str) and parent in links:
            e.data["parent"] = links[parent][-1]
    out_parts: list[_Entry] = []
    twin_parts: dict[tuple[int, int], _Entry] = {}
    for p in parts:
        bone = p.data.get("bone") if isinstance(p.data, dict) else None
        if not (isinstance(bone, str) and bone in links):
            out_parts.append(p)
            continue
        chain = links[bone]
        s = next(chains[id(e.data)][1] for e in joints if _name(e.data) == bone and id(e.data) in chains)
        for i, name in enumerate(chain):
            d = _scaled_part(p.data, s**i)
            d["bone"] = name
            if isinstance(d.get("name"), str):
                d["name"] = f"{d['name']}_{i}"
            twin_of = twin_parts.get((id(p.twin_of.data), i)) if p.twin_of is not None else None
            entry = _Entry(d, p.src, [f"link {i} of '{bone}' by repeat", *p.notes], twin_of, i, s)
            twin_parts[(id(p.data), i)] = entry
            out_parts.append(entry)
    return out, out_parts, links


def _scaled_part(part: dict, f: float) -> dict:
    """A part on link i: its shape's sizes, `at` and (mesh parts) `scale` times s^i."""
    d = copy.deepcopy(part)
    if f == 1:
        return d
    for shape in SHAPES:
        spec = d.get(shape)
        if not isinstance(spec, dict):
            continue
        if shape == "mesh":
            d["scale"] = _scaled(d.get("scale", 1), f)
        for key in ("radius", "length", "size"):
            if key in spec:
                spec[key] = _scaled(spec[key], f)
    if "at" in d:
        d["at"] = _scaled(d["at"], f)
    return d


# ---- twins' limits and placements -------------------------------------------------------------


def _twin_pairs(joints: list[_Entry]) -> dict[str, str]:
    """Joint name -> the name of its mirror (both directions)."""
    pairs: dict[str, str] = {}
    for e in joints:
        if e.twin_of is not None and _name(e.data) and _name(e.twin_of.data):
            pairs[_name(e.data)] = _name(e.twin_of.data)  # type: ignore[index]
            pairs[_name(e.twin_of.data)] = _name(e.data)  # type: ignore[index]
    return pairs


@dataclass
class _Frames:
    """Heads, tails and (on demand) rest frames of the expanded skeleton, by joint name. Only
    the centre joints the mirror needs, and their ancestors, get a frame: a 2,000-link chain
    needs none of its own."""

    heads: dict[str, tuple[float, float, float]]
    tails: dict[str, tuple[float, float, float]]
    rolls: dict[str, float]
    parent: dict[str, str]
    size: float
    memo: dict[str, mirror.Frame] = field(default_factory=dict)

    def frame(self, name: str) -> mirror.Frame:
        chain = [name]
        while chain[-1] in self.parent and chain[-1] not in self.memo:
            chain.append(self.parent[chain[-1]])
        for n in reversed(chain):
            if n not in self.memo:
                p = self.parent.get(n)
                self.memo[n] = mirror.frame_of(
                    self.heads[n],
                    self.tails[n],
                    self.rolls[n],
                    None if p is None else (self.heads[p], self.tails[p], self.memo[p]),
                )
        return self.memo[name]


def _rest_frames(ctx: SpecContext, joints: list[_Entry]) -> _Frames | None:
    """Frames by the contract's rules; None if the skeleton is not yet a valid tree (the
    semantic checks report why)."""
    entries = [e.data for e in joints]
    if not all(
        _name(d) and all(_vec3(d[k]) for k in ("at", "tail") if k in d) and is_number(d.get("roll", 0))
        for d in entries
    ):
        return None
    by_name = {d["name"]: d for d in entries}
    roots = [d for d in entries if "parent" not in d]
    if len(by_name) != len(entries) or len(roots) != 1:
        return None
    children: dict[str, list[dict]] = {}
    for d in entries:
        if "parent" in d:
            if not isinstance(d["parent"], str) or d["parent"] not in by_name:
                return None  # (a list or map there: the schema's error, not a crash here)
            children.setdefault(d["parent"], []).append(d)
    order, stack = [], [roots[0]]
    while stack:
        d = stack.pop()
        order.append(d)
        stack.extend(reversed(children.get(d["name"], [])))
    if len(order) != len(entries):
        return None  # a cycle
    index = {d["name"]: k for k, d in enumerate(order)}
    model = tuple(
        Joint(
            name=d["name"],
            parent=index[d["parent"]] if "parent" in d else -1,
            at=tuple(map(float, d.get("at", (0, 0, 0)))),  # type: ignore[arg-type]
            tail=tuple(map(float, d["tail"])) if "tail" in d else None,  # type: ignore[arg-type]
            roll=float(d.get("roll", 0)),
            limits=(None, None, None),
            dof_given=False,
            spec_index=k,
            line=0,
            column=0,
        )
        for k, d in enumerate(order)
    )
    heads, tails = derive_heads_tails(model, ctx.data.get("up_axis", "Y"))
    if any(h == t for h, t in zip(heads, tails, strict=True)):
        return None  # zero length: reported by the semantic checks
    pts = [*heads, *tails]
    size = max(max(p[k] for p in pts) - min(p[k] for p in pts) for k in range(3)) or 1.0
    return _Frames(
        {j.name: h for j, h in zip(model, heads, strict=True)},
        {j.name: t for j, t in zip(model, tails, strict=True)},
        {j.name: j.roll for j in model},
        {j.name: model[j.parent].name for j in model if j.parent >= 0},
        size,
    )


def _mirror_signs(
    ctx: SpecContext, patterns: _Patterns, joints: list[_Entry], frames: _Frames | None
) -> dict[int, mirror.Signs] | None:
    """D (local signs) per twin and per original with a twin (by id of its dict), from the
    twin's anchor, the nearest centre joint above it; None if the frames are unknown."""
    if frames is None:
        return None
    normal = mirror.normal_index(patterns.plane)
    side = {_name(e.data) for e in joints if e.twin_of is not None} | {
        _name(e.twin_of.data) for e in joints if e.twin_of is not None
    }
    out: dict[int, mirror.Signs] = {}
    for e in joints:
        if e.twin_of is None:
            continue
        mine, theirs = _name(e.data), _name(e.twin_of.data)
        tol = 1e-9 * frames.size
        if all(
            max(abs(a - b) for a, b in zip(points[mine], points[theirs], strict=True)) <= tol  # type: ignore[index]
            for points in (frames.heads, frames.tails)
        ):
            ctx.warning(  # (an off-plane part on it is a true twin: a cheek on a centre bone)
                ("skeleton", e.src, "name"),
                "twin-in-plane",
                f"joint '{theirs}' lies in the symmetry plane {patterns.plane}, so its twin '{mine}' lies on it: "
                "a part of it that is in the plane too hides its twin, and a mirrored pose moves the hidden "
                "one; rename it so no symmetry pattern matches, or move it off the plane",
            )
        anchor = frames.parent[_name(e.data)]  # type: ignore[index]
        while anchor in side:
            anchor = frames.parent[anchor]
        signs = centre_signs(frames, anchor, normal)
        if signs is None:
            ctx.error(
                ("skeleton", e.src, "name"),
                "not-mirrorable",
                f"joint '{_name(e.twin_of.data)}' cannot be mirrored across plane {patterns.plane}: the centre joint "
                f"'{anchor}' it hangs from is not symmetric across the plane (a centre joint's head and bone must lie "
                "in the plane, with a roll that is a multiple of 90 degrees)",
            )
            continue
        out[id(e.data)] = out[id(e.twin_of.data)] = signs
    return out


def centre_signs(frames: _Frames, name: str, normal: int) -> mirror.Signs | None:
    """D of a centre joint: its head on the plane and its frame mirror-consistent, else None."""
    if abs(frames.heads[name][normal]) > 1e-9 * frames.size:
        return None
    return mirror.local_signs(frames.frame(name), normal)


def _odd_cylinder(part: dict, signs: mirror.Signs) -> bool:
    """A cylinder's tessellation is symmetric about local Z, and about local X only for an even
    segment count (rigc's sphere and capsule are symmetric about both; measured)."""
    segments = part.get("segments", 32)
    if not isinstance(segments, int) or isinstance(segments, bool):
        return False  # not a count: the schema says so
    return "cylinder" in part and signs[0] < 0 and segments % 2 == 1


def _map_twins(
    ctx: SpecContext, joints: list[_Entry], parts: list[_Entry], signs: dict[int, mirror.Signs]
) -> None:
    """Twins' dof limits and parts' placement, mapped by their D (see rigc.frontend.mirror)."""
    bone_signs = {_name(e.data): signs[id(e.data)] for e in joints if id(e.data) in signs}
    for e in joints:
        if e.twin_of is None or id(e.data) not in signs:
            continue
        sign = mirror.axis_signs(signs[id(e.data)])
        dof = e.twin_of.data.get("dof")
        if isinstance(dof, dict):
            e.data["dof"] = {
                a: mirror.mirror_limit(lim, sign[a]) if a in sign and _limit(lim) else copy.deepcopy(lim)
                for a, lim in dof.items()
            }
    for p in parts:
        if p.twin_of is None or p.data.get("bone") not in bone_signs:
            continue
        s = bone_signs[p.data["bone"]]
        sign = mirror.axis_signs(s)
        src = p.twin_of.data
        if _vec3(src.get("at")):
            p.data["at"] = [mirror.mirror_value(v, k) for v, k in zip(src["at"], s, strict=True)]
        if _vec3(src.get("rotate")):
            p.data["rotate"] = [
                mirror.mirror_value(v, sign[a]) for v, a in zip(src["rotate"], AXES, strict=True)
            ]
        if "mesh" in src or _odd_cylinder(src, s):
            scale = src.get("scale", 1)
            if is_number(scale) or _vec3(scale):
                vec = [scale] * 3 if is_number(scale) else scale
                p.data["scale"] = [mirror.mirror_value(v, k) for v, k in zip(vec, s, strict=True)]


def _limit(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(map(is_number, v))


# ---- poses ------------------------------------------------------------------------------------


def _poses(
    ctx: SpecContext, links: dict[str, list[str]]
) -> tuple[dict | None, dict[tuple[str, str], tuple[str, str]]]:
    """Written poses with chain names turned into their links; and where each pose entry came
    from: (pose, joint) -> (written pose, written joint)."""
    poses = ctx.data.get("poses")
    sources: dict[tuple[str, str], tuple[str, str]] = {}
    if not isinstance(poses, dict):
        return poses, sources
    out: dict = {}
    for name, body in poses.items():
        if not isinstance(body, dict):
            out[name] = body
            continue
        new: dict = {}
        for joint, value in body.items():
            for target in links.get(joint, [joint]):
                if target in body and joint in links:
                    continue  # the link's own entry overrides the chain's
                new[target] = copy.deepcopy(value)
                sources[(name, target)] = (name, joint)
        out[name] = new
    return out, sources


def _mirror_poses(
    ctx: SpecContext,
    patterns: _Patterns | None,
    poses: dict | None,
    sources: dict[tuple[str, str], tuple[str, str]],
    pairs: dict[str, str],
    signs: dict[int, mirror.Signs] | None,
    joints: list[_Entry],
    frames: _Frames | None,
) -> None:
    """Pose A = the mirror image of pose B, for each `A: B` (appended after the written poses)."""
    mirrors = ctx.data.get("mirror_poses")
    if not isinstance(mirrors, dict):
        return
    if patterns is None:
        ctx.error(
            ("mirror_poses",),
            "mirror-without-symmetry",
            "mirror_poses needs symmetry (its plane, and its names to say which joint is whose twin); add a symmetry section",
            at_key=True,
        )
        return
    frames = frames if signs is not None else None
    normal = mirror.normal_index(patterns.plane)
    by_id = {_name(e.data): signs.get(id(e.data)) for e in joints} if signs else {}
    for target, source in mirrors.items():
        path: Path_ = ("mirror_poses", target)
        if not isinstance(source, str):
            continue  # the schema said so
        if _refused_mirror(ctx, path, target, source, poses, mirrors):
            continue
        body = poses[source]
        if frames is None or not isinstance(body, dict):
            continue
        new: dict = {}
        for joint, value in body.items():
            s = by_id.get(joint)
            if s is None and joint in pairs:
                continue  # a twin that cannot be mirrored: reported with the skeleton
            if s is None and joint in frames.heads:
                s = centre_signs(frames, joint, normal)
            if s is None:
                if joint in frames.heads:
                    ctx.error(
                        ("poses", source, joint),
                        "not-mirrorable",
                        f"pose '{target}' mirrors '{source}', but joint '{joint}' has no twin and is not symmetric across "
                        f"plane {patterns.plane} (a centre joint's head and bone must lie in the plane, with a roll that "
                        f"is a multiple of 90 degrees); leave it out of '{source}' or give it a twin",
                    )
                continue
            mirrored = pairs.get(joint, joint)
            new[mirrored] = _mirror_pose_value(value, mirror.axis_signs(s), normal)
            sources[(target, mirrored)] = sources.get((source, joint), (source, joint))
        poses[target] = new
        sources[(target, "")] = ("mirror_poses", target)


def _refused_mirror(ctx: SpecContext, path: Path_, target: str, source: str, poses, mirrors: dict) -> bool:
    """Report why `target: source` in mirror_poses cannot be generated (True), if it cannot."""
    if target == REST or source == REST:
        ctx.error(
            path,
            "rest-redefined",
            "mirror_poses: pose 'rest' is implicit (every joint at 0) and is its own mirror; use another pose",
            at_key=target == REST,
        )
        return True
    if isinstance(poses, dict) and target in poses:  # before the source: `{q: p, p: q}` is this
        ctx.error(
            path,
            "written-and-generated",
            f"pose '{target}' is written in poses and also generated by mirror_poses; remove one",
            at_key=True,
        )
        return True
    if source in mirrors:
        ctx.error(
            path,
            "mirror-of-mirror",
            f"mirror_poses: '{target}' mirrors '{source}', which mirror_poses generates itself; "
            "mirror a pose written in poses",
        )
        return True
    if not isinstance(poses, dict) or source not in poses:
        known = list(poses) if isinstance(poses, dict) else []
        ctx.error(
            path,
            "unknown-pose",
            f"mirror_poses: '{source}' is not a pose written in poses{did_you_mean(source, known)}",
        )
        return True
    return False


def _mirror_pose_value(value: Any, sign: dict[str, int], normal: int) -> Any:
    if isinstance(value, list) and len(value) == 3 and all(map(is_number, value)):
        return [mirror.mirror_value(v, sign[a]) for v, a in zip(value, AXES, strict=True)]
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if k in sign and is_number(v):
                out[k] = mirror.mirror_value(v, sign[k])
            elif k == "translate" and _vec3(v):
                out[k] = mirror.reflect(v, normal)
            else:
                out[k] = copy.deepcopy(v)
        return out
    return copy.deepcopy(value)


# ---- positions --------------------------------------------------------------------------------


def _positions(
    old: Positions,
    joints: list[_Entry],
    parts: list[_Entry],
    pose_sources: dict[tuple[str, str], tuple[str, str]],
    mirrors: dict,
) -> tuple[Positions, dict[Path_, str]]:
    """Positions of the expanded document: each entry at its written entry's positions."""
    buckets: dict[Path_, list[tuple[Path_, tuple[int, int], bool]]] = {}
    new = Positions()
    for table, is_key in ((old.values, False), (old.keys, True)):
        for path, pos in table.items():
            if len(path) >= 2 and path[0] in ("skeleton", "parts", "poses"):
                head = path[:3] if path[0] == "poses" and len(path) >= 3 else path[:2]
                buckets.setdefault(head, []).append((path, pos, is_key))
            else:
                (new.keys if is_key else new.values)[path] = pos

    def copy_tree(src: Path_, dst: Path_) -> None:
        for path, pos, is_key in buckets.get(src, ()):
            (new.keys if is_key else new.values)[dst + path[len(src) :]] = pos

    notes: dict[Path_, str] = {}
    for section, entries in (("skeleton", joints), ("parts", parts)):
        for k, e in enumerate(entries):
            copy_tree((section, e.src), (section, k))
            if e.notes:
                notes[(section, k)] = ", ".join(e.notes)
    for (pose, joint), (src_pose, src_joint) in pose_sources.items():
        if src_pose == "mirror_poses":  # the mirrored pose itself: at its mirror_poses entry
            for table, dst in ((old.values, new.values), (old.keys, new.keys)):
                if ("mirror_poses", src_joint) in table:
                    dst[("poses", pose)] = table[("mirror_poses", src_joint)]
            notes[("poses", pose)] = f"mirror of pose '{mirrors.get(pose)}' by mirror_poses"
            continue
        copy_tree(("poses", src_pose, src_joint), ("poses", pose, joint))
        if src_pose == pose and src_joint != joint:
            notes[("poses", pose, joint)] = f"a link of '{src_joint}' by repeat"
    for head, rows in buckets.items():  # pose entries themselves (poses, name)
        if head[0] == "poses" and len(head) == 2:
            for path, pos, is_key in rows:
                (new.keys if is_key else new.values)[path] = pos
    return new, notes
