"""Import a compiled asset into real Blender (the `bpy` module) and dump what Blender made of it.

Run with the dcc venv's Python (never the main venv: bpy pins its own numpy):

    .venv-dcc/bin/python tests/dcc/blender_probe.py --usd FILE.usda --out result.npz
    .venv-dcc/bin/python tests/dcc/blender_probe.py --glb FILE.glb --out result.npz

Several `--usd/--glb FILE --out OUT` pairs may be given; each file is imported into a fresh empty
scene of the same Blender process. The .npz holds (all coordinates in Blender's world space):

    bone_names          (B,)   the armature's bones
    group_names         (G,)   the mesh's vertex groups
    group_counts        (V,)   how many groups each vertex is in
    group_index         (K,)   flattened memberships, vertex by vertex (indices into group_names)
    group_weight        (K,)   their weights
    rest_points         (V, 3) the mesh's own vertices (undeformed) through matrix_world
    labels              (P,)   USD: "frame <f>"; glTF: the action names
    frames              (P,)   the frame evaluated for each label
    posed_points        (P, V, 3) the evaluated (armature-deformed) vertices
    skinning_matrices   (P, B, 4, 4) per bone, world pose * world rest^-1 (what deforms a vertex)
    bone_rest           (B, 4, 4) the bones' rest matrices (matrix_local) in world space
    armature_matrix     (4, 4) / mesh_matrix (4, 4): the objects' matrix_world
    fps                 ()     the scene's frame rate
    messages            (M,)   notes from the probe (what it had to guess)

Exit status: 0 on success; 1 (with a message on stderr) if the import did not give exactly one
armature and one mesh.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import bpy
import numpy as np


def _reset() -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)


def _one(kind: str) -> bpy.types.Object:
    found = [o for o in bpy.context.scene.objects if o.type == kind]
    if kind == "MESH" and len(found) > 1:
        # custom bone shapes and other helpers are meshes too: keep the armature-deformed ones
        found = [o for o in found if any(m.type == "ARMATURE" for m in o.modifiers)]
    if len(found) != 1:
        names = ", ".join(f"{o.name} ({o.type})" for o in bpy.context.scene.objects)
        raise SystemExit(f"blender_probe: expected one {kind} object, got {len(found)}: {names}")
    return found[0]


def _world(points: np.ndarray, matrix) -> np.ndarray:
    m = np.array(matrix, dtype=np.float64)
    return points @ m[:3, :3].T + m[:3, 3]


def _evaluated_points(obj: bpy.types.Object) -> np.ndarray:
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        return _world(co.reshape(-1, 3).astype(np.float64), evaluated.matrix_world)
    finally:
        evaluated.to_mesh_clear()


def _skinning_matrices(armature: bpy.types.Object) -> np.ndarray:
    """Per bone (armature order), the world-space deform matrix W P R^-1 W^-1 of the current pose."""
    bpy.context.view_layer.update()
    w = np.array(armature.matrix_world, dtype=np.float64)
    w_inv = np.linalg.inv(w)
    out = []
    for bone in armature.data.bones:
        pose = np.array(armature.pose.bones[bone.name].matrix, dtype=np.float64)
        rest = np.array(bone.matrix_local, dtype=np.float64)
        out.append(w @ pose @ np.linalg.inv(rest) @ w_inv)
    return np.array(out).reshape(-1, 4, 4)


def _groups(obj: bpy.types.Object) -> dict[str, np.ndarray]:
    mesh = obj.data
    counts = np.zeros(len(mesh.vertices), dtype=np.int32)
    index: list[int] = []
    weight: list[float] = []
    for v in mesh.vertices:
        counts[v.index] = len(v.groups)
        for g in v.groups:
            index.append(g.group)
            weight.append(g.weight)
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return {
        "group_names": np.array([g.name for g in obj.vertex_groups], dtype=str),
        "group_counts": counts,
        "group_index": np.array(index, dtype=np.int32),
        "group_weight": np.array(weight, dtype=np.float64),
        "rest_points": _world(co.reshape(-1, 3).astype(np.float64), obj.matrix_world),
    }


def _common(armature: bpy.types.Object, mesh: bpy.types.Object) -> dict[str, np.ndarray]:
    out = {"bone_names": np.array([b.name for b in armature.data.bones], dtype=str)}
    out.update(_groups(mesh))
    w = np.array(armature.matrix_world, dtype=np.float64)
    out["bone_rest"] = np.array(
        [w @ np.array(b.matrix_local, dtype=np.float64) for b in armature.data.bones]
    ).reshape(-1, 4, 4)
    out["armature_matrix"] = np.array(armature.matrix_world, dtype=np.float64)
    out["mesh_matrix"] = np.array(mesh.matrix_world, dtype=np.float64)
    out["fps"] = np.array(bpy.context.scene.render.fps / bpy.context.scene.render.fps_base)
    return out


def probe_usd(path: Path, frames: list[int] | None) -> dict[str, np.ndarray]:
    _reset()
    result = bpy.ops.wm.usd_import(
        filepath=str(path),
        import_skeletons=True,
        set_frame_range=True,
        apply_unit_conversion_scale=True,
        read_mesh_attributes=False,
    )
    if "FINISHED" not in result:
        raise SystemExit(f"blender_probe: usd_import of {path} returned {result}")
    scene = bpy.context.scene
    armature, mesh = _one("ARMATURE"), _one("MESH")
    if frames is None:
        frames = list(range(scene.frame_start, scene.frame_end + 1))
    posed, skinning = [], []
    for f in frames:
        scene.frame_set(f)
        posed.append(_evaluated_points(mesh))
        skinning.append(_skinning_matrices(armature))
    out = _common(armature, mesh)
    out.update(
        labels=np.array([f"frame {f}" for f in frames], dtype=str),
        frames=np.array(frames, dtype=np.int32),
        posed_points=np.array(posed),
        skinning_matrices=np.array(skinning),
        frame_range=np.array([scene.frame_start, scene.frame_end], dtype=np.int32),
        messages=np.array([], dtype=str),
    )
    return out


def _assign(armature: bpy.types.Object, action: bpy.types.Action) -> None:
    """Make `action` drive the armature (Blender 4.4+ slotted actions: pick the armature's slot)."""
    anim = armature.animation_data or armature.animation_data_create()
    for track in list(anim.nla_tracks):
        anim.nla_tracks.remove(track)
    anim.action = action
    slots = getattr(action, "slots", None)
    if slots is not None and len(slots) and getattr(anim, "action_slot", None) is None:
        mine = [s for s in slots if s.target_id_type == "OBJECT"]
        named = [s for s in mine if s.name_display == armature.name]
        anim.action_slot = (named or mine or list(slots))[0]


def probe_glb(path: Path) -> dict[str, np.ndarray]:
    _reset()
    result = bpy.ops.import_scene.gltf(filepath=str(path), disable_bone_shape=True)
    if "FINISHED" not in result:
        raise SystemExit(f"blender_probe: glTF import of {path} returned {result}")
    scene = bpy.context.scene
    armature, mesh = _one("ARMATURE"), _one("MESH")
    messages: list[str] = []
    labels, frames, posed, skinning = [], [], [], []
    for action in sorted(bpy.data.actions, key=lambda a: a.name):
        _assign(armature, action)
        start = int(round(action.frame_range[0]))
        scene.frame_set(start)
        labels.append(action.name)
        frames.append(start)
        posed.append(_evaluated_points(mesh))
        skinning.append(_skinning_matrices(armature))
        slot = getattr(armature.animation_data, "action_slot", None)
        messages.append(f"{action.name}: frame {start}, slot {slot.identifier if slot else None}")
    out = _common(armature, mesh)
    out.update(
        labels=np.array(labels, dtype=str),
        frames=np.array(frames, dtype=np.int32),
        posed_points=np.array(posed) if posed else np.zeros((0, len(out["rest_points"]), 3)),
        skinning_matrices=np.array(skinning).reshape(-1, len(out["bone_names"]), 4, 4),
        messages=np.array(messages, dtype=str),
    )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--usd", action="append", default=[], type=Path, help="a USD file")
    parser.add_argument("--glb", action="append", default=[], type=Path, help="a glTF/GLB file")
    parser.add_argument("--out", action="append", default=[], type=Path, help="an .npz per input")
    parser.add_argument("--frames", type=int, nargs="*", help="USD: frames to evaluate")
    args = parser.parse_args(argv)
    jobs = [("usd", p) for p in args.usd] + [("glb", p) for p in args.glb]
    if len(jobs) != len(args.out):
        parser.error("give one --out per --usd/--glb file (USD files first, then glTF)")
    for (kind, path), out in zip(jobs, args.out, strict=True):
        data = probe_usd(path, args.frames) if kind == "usd" else probe_glb(path)
        np.savez(out, **data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
