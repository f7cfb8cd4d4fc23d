"""Mesh parts in the spec: each part's file through the mesh stage (rigc.meshes) into the
model, its defects as errors at the spec's `file` value and what the stage changed as warnings;
and the hint for a `space: bone` mesh that was exported in model coordinates.

The front end reads every mesh part, so `rigc validate` rejects exactly what `rigc compile`
would, with the same messages (both run this code). Light at import: no numpy here (the arrays
of a mesh part are only used through their own methods).
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rigc import meshes
from rigc.frontend.bones import bone_lengths
from rigc.frontend.context import SpecContext
from rigc.frontend.values import is_number
from rigc.frontend.yaml_source import Path_
from rigc.meshes.keys import file_up_axis
from rigc.model import Joint, MeshData, Part, Vec3

AHEAD_BYTES = 1 << 20  # mesh files read ahead in two threads from this many bytes in all

# Where an absolute `file:` of a spec is looked for: as written ("") where the files are; under
# the mirror of the client's filesystem in a job on a cluster worker (rigc.ci.sandbox sets it
# while the job runs), so `/abs/head.obj` reads the copy the client shipped, as a relative
# path does, instead of whatever the worker has (or has not) at that path.
absolute_prefix = ""


def named_mesh_files(data: Any, folder: Path) -> list[Path]:
    """The files the mesh parts of a loaded spec (plain data) name, whether they exist or not,
    resolved as `locate_mesh_file` does: relative to the spec's `folder` unless absolute. For
    what must find them before the front end runs: a cluster job's inputs, live reload's watch."""
    parts = data.get("parts") if isinstance(data, dict) else None
    files = []
    for part in parts if isinstance(parts, list) else []:
        mesh = part.get("mesh") if isinstance(part, dict) else None
        label = mesh.get("file") if isinstance(mesh, dict) else None
        if isinstance(label, str) and label:
            files.append(Path(label) if os.path.isabs(label) else folder / label)
    return files


def locate_mesh_file(
    ctx: SpecContext, label: str, root: Callable[[], Path] | None = None
) -> tuple[Path | None, tuple[str, str] | None]:
    """(the file a part's `file: label` names, None) when it exists inside the asset root as a
    regular file of a supported format, else (None, (error code, message)). `root`: gives the
    resolved asset root (default `ctx.asset_root.resolve`; asked only once the file exists)."""
    if "\0" in label:
        return None, (
            "mesh-missing",
            f"mesh file '{label.replace(chr(0), '<NUL>')}' holds a NUL character; no file has that name",
        )
    candidate = Path(absolute_prefix + label) if os.path.isabs(label) else ctx.spec_path.parent / label
    try:
        resolved = candidate.resolve(strict=True)
    except (OSError, RuntimeError):
        return None, ("mesh-missing", f"mesh file '{label}' does not exist (looked for {candidate})")
    root = (root or ctx.asset_root.resolve)()
    if not resolved.is_relative_to(root):
        return None, (
            "outside-root",
            f"mesh file '{label}' resolves to {resolved}, outside the asset root {root}; move it inside or pass --root",
        )
    if not resolved.is_file():
        return None, ("mesh-unreadable", f"mesh file '{label}' is not a regular file")
    refused = meshes.unsupported_message(resolved.suffix)
    if refused:
        return None, ("mesh-format", f"mesh file '{label}': {refused}")
    return resolved, None


class MeshReads:
    """The spec's mesh part files, read ahead two at a time when there is enough to read.

    The trick: before the part checks run one by one, every mesh part that names a readable
    file (and asks for no `repair`: MeshFix keeps global state) is submitted to a pool of two
    threads, in spec order; the checks then take each result in their own order, so messages,
    warnings and the model are exactly those of reading in turn (an error is the same exception,
    raised where the part is checked). Why: the mesh stage is numpy work on large arrays, which
    releases the GIL, and a machine has at least two cores; measured on the bench's mesh rig
    (10 x 50k-triangle PLYs): 0.59x the time of reading in turn. Below AHEAD_BYTES of files,
    or with one file, reading stays inline (a pool would cost more than it saves).

    It also locates each file once (`locate`): the asset root resolved once per spec, each
    label once (a resolve is a few lstat calls per path component)."""

    def __init__(self, ctx: SpecContext):
        self._ctx = ctx
        self._root = functools.cache(ctx.asset_root.resolve)
        self._located: dict[str, tuple[Path | None, tuple[str, str] | None]] = {}
        self._ahead: dict[tuple, object] = {}
        wanted: dict[tuple, int] = {}
        for _, item in ctx.items("parts"):
            key = self._key(item)
            if key is not None:
                wanted.setdefault(key, key[0].stat().st_size)
        if len(wanted) < 2 or sum(wanted.values()) < AHEAD_BYTES:
            return
        from concurrent.futures import ThreadPoolExecutor

        pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="rigc-mesh")
        self._ahead = {key: pool.submit(meshes.load_mesh, *key) for key in wanted}
        pool.shutdown(wait=False)  # the threads end once the queue is done

    def locate(self, label: str) -> tuple[Path | None, tuple[str, str] | None]:
        """`locate_mesh_file(ctx, label)`, computed once per label."""
        found = self._located.get(label)
        if found is None:
            found = self._located[label] = locate_mesh_file(self._ctx, label, self._root)
        return found

    def _key(self, item) -> tuple | None:
        spec = item.get("mesh") if isinstance(item, dict) else None
        if not isinstance(spec, dict) or spec.get("repair") is not None:
            return None
        label = spec.get("file")
        if not (isinstance(label, str) and label):
            return None
        file, problem = self.locate(label)
        if problem is not None:
            return None
        return (file, float(spec["weld"]) if is_number(spec.get("weld")) else None, None)

    def load(self, file: Path, weld: float | None, repair: str | None) -> meshes.SolidMesh:
        """`meshes.load_mesh(file, weld, repair)`, from the read-ahead when it made it."""
        future = self._ahead.pop((file, weld, repair), None)
        return future.result() if future is not None else meshes.load_mesh(file, weld, repair)


def read_part_mesh(
    ctx: SpecContext,
    where: Path_,
    file: Path,
    label: str,
    weld: float | None,
    repair: str | None = None,
    reads: MeshReads | None = None,
) -> MeshData | None:
    """Read, clean, repair (if asked) and check one part's mesh file; on a defect, report it at
    `where` (the spec's `file` value) as '<label>: <what is wrong>' and return None. The
    reader's notes, each change of the hygiene and an inside-out mesh turned outward are
    warnings. `reads`: the spec's files read ahead (`MeshReads`)."""
    try:
        solid = reads.load(file, weld, repair) if reads is not None else meshes.load_mesh(file, weld, repair)
    except meshes.MeshFileError as exc:
        ctx.error(where, "mesh-invalid", f"{label}: {exc}")
        return None
    spec_up = "Z" if ctx.section("up_axis") == "Z" else "Y"
    for code, said in [("mesh-note", n) for n in solid.notes] + [("mesh-cleaned", c) for c in solid.changes]:
        # What a file says is said once, at its first part (Romeo's 44 parts of a few Z_UP
        # files printed the note 44 times), and a file's up axis only where it is not the spec's.
        up = file_up_axis(said)
        if up == spec_up or (file, said) in ctx.said_of_files:
            continue
        ctx.said_of_files.add((file, said))
        if up is not None:
            turn = "[90, 0, 0]" if (up, spec_up) == ("Y", "Z") else "[-90, 0, 0]" if up == "Z" else None
            said += (
                f", as RViz reads it, though the spec is {spec_up}-up; some tools (Gazebo) turn such a file"
            )
            said += (
                f" to the scene's up axis: if the part comes out turned, give it rotate: {turn}"
                if turn
                else ""
            )
        ctx.warning(where, code, f"{label}: {said}")
    if solid.flipped:
        ctx.warning(where, "mesh-inverted", f"{label} is wound inside out; rigc turned it outward")
    return MeshData(solid.vertices, solid.faces, solid.repaired)


def check_mesh_spaces(
    ctx: SpecContext, joints: tuple[Joint, ...], parts: list[Part], heads: list[Vec3], tails: list[Vec3]
) -> None:
    """Warn when a `space: bone` mesh placed by default looks as if it were in model
    coordinates: its bounds hold the bone (head and tail) where it is in model space, but not
    where a bone-frame mesh holds it (from the origin along +Y, the bone's length). That is how
    an exported robot link or a scene-placed glTF looks; left in the bone frame it would come out
    displaced, or lying on its side (a bone along model +Z turns the mesh's +Y onto it)."""
    index = {ctx.entry_name("parts", i): i for i, _ in ctx.items("parts")}
    lengths = bone_lengths(heads, tails)
    for part in parts:
        i = index.get(part.name)
        if part.shape != "mesh" or part.space != "bone" or part.mesh is None or i is None:
            continue
        if any(key in ctx.section("parts")[i] for key in ("at", "rotate", "scale")):
            continue  # placed on purpose
        v = part.mesh.vertices
        lo, hi = v.min(axis=0).tolist(), v.max(axis=0).tolist()
        size = math.dist(lo, hi)
        if not size > 0:
            continue
        near = 0.25 * size

        def holds(a, b, lo=lo, hi=hi, near=near) -> bool:
            return _box_distance(lo, hi, a) <= near and _box_distance(lo, hi, b) <= near

        in_model = holds(heads[part.bone], tails[part.bone])
        in_bone = holds((0.0, 0.0, 0.0), (0.0, lengths[part.bone], 0.0))
        if in_model and not in_bone:
            ctx.warning(
                ("parts", i, "mesh", "file"),
                "mesh-space",
                f"part '{part.name}': mesh file '{part.file_label}' looks like it is in model coordinates: "
                f"its bounds hold bone '{joints[part.bone].name}' where it is in model space, not where the "
                "bone frame puts it (from the origin along +Y); add `space: model` to the part's mesh",
            )


def _box_distance(lo: list[float], hi: list[float], p) -> float:
    """Distance from point p to the box [lo, hi] (0 inside)."""
    return math.sqrt(sum(max(a - x, 0.0, x - b) ** 2 for a, b, x in zip(lo, hi, p, strict=True)))
