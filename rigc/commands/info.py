"""`rigc info SPEC [--json]`: the joint tree (lengths, limits), parts and poses of a spec."""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from rigc.commands import options
from rigc.compiler import compile_rig
from rigc.diagnostics import EXIT_OK
from rigc.frontend import load_rig
from rigc.geometry.skeleton import compute_skeleton
from rigc.model import Rig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.add_argument("spec", metavar="SPEC")
    options.add_root(parser)
    parser.add_argument("--json", action="store_true", help="print the same content as JSON")


def describe(rig: Rig) -> dict[str, Any]:
    """The info content as plain data (the --json output)."""
    skel = compute_skeleton(rig)
    joints = []
    for i, j in enumerate(rig.joints):
        joints.append(
            {
                "name": j.name,
                "parent": rig.joints[j.parent].name if j.parent >= 0 else None,
                "depth": int(skel.depth[i]),
                "head": [round(float(v), 6) for v in skel.heads[i]],
                "tail": [round(float(v), 6) for v in skel.tails[i]],
                "length": round(float(skel.lengths[i]), 6),
                "roll": j.roll,
                "dof": None
                if not j.dof_given
                else {
                    a: list(lim)
                    for a, lim in zip(("x", "y", "z", "tx", "ty", "tz"), (*j.limits, *j.slides), strict=True)
                    if lim is not None
                },
                "skinning": "smooth" if rig.smooth_joints()[i] else "rigid",
                "blend": j.blend,
                "line": j.line,
            }
        )
    parts = []
    for p in rig.parts:
        shape: dict[str, Any] = {"type": p.shape}
        for key in ("radius", "length", "size", "file_label", "space"):
            value = getattr(p, key)
            if value is not None and not (key == "space" and p.shape != "mesh"):
                shape["file" if key == "file_label" else key] = (
                    list(value) if isinstance(value, tuple) else value
                )
        parts.append(
            {
                "name": p.name,
                "bone": rig.joints[p.bone].name,
                "shape": shape,
                "color": [round(c, 4) for c in p.color],
                "segments": p.segments,
                "line": p.line,
            }
        )
    poses = []
    for k, pose in enumerate(rig.poses, start=1):
        changed = {rig.joints[i].name: list(r) for i, r in enumerate(pose.rotations) if any(r)}
        poses.append(
            {"name": pose.name, "time_code": k, "rotations": changed, "translate": list(pose.translate)}
        )
    return {
        "name": rig.name,
        "up_axis": rig.up_axis,
        "meters_per_unit": rig.meters_per_unit,
        "joints": joints,
        "parts": parts,
        "poses": poses,
        "skinning": rig.skinning,
        "smooth": _smooth_facts(rig),
    }


def _smooth_facts(rig: Rig) -> dict[str, Any] | None:
    """For a rig with smooth joints (it is compiled to count them): which joints blend, their
    band widths and how many vertices blend; None for a rigid rig (nothing is compiled)."""
    if not any(rig.smooth_joints()):
        return None
    compiled = compile_rig(rig)
    widths = compiled.band_width
    assert widths is not None
    bands = {j.name: round(float(w), 6) for j, w in zip(rig.joints, widths, strict=True) if np.isfinite(w)}
    return {
        "joints": [j.name for j, on in zip(rig.joints, rig.smooth_joints(), strict=True) if on],
        "band_width": bands,
        "blended_vertices": compiled.blended_vertices,
        "vertices": len(compiled.points),
        "triangles": len(compiled.faces),
        "max_influences": compiled.influences.width,
    }


def _fmt_limits(j: dict) -> str:
    if j["dof"] is None:
        return "free"
    if not j["dof"]:
        return "locked"
    return " ".join(f"{a}[{lo:g},{hi:g}]" for a, (lo, hi) in j["dof"].items())


def _tree_order(joints: list[dict]) -> list[dict]:
    """The joints depth first (children in spec order), as the indentation draws them: in
    parents-first order the biped's clavicle_r was printed, indented, under toe_l."""
    children: dict[str | None, list[dict]] = {}
    for j in joints:
        children.setdefault(j["parent"], []).append(j)
    out: list[dict] = []
    stack = list(reversed(children.get(None, [])))
    while stack:
        j = stack.pop()
        out.append(j)
        stack.extend(reversed(children.get(j["name"], [])))
    return out


def run(args: argparse.Namespace) -> int:
    info = describe(load_rig(args.spec, root=args.root))
    if args.json:
        print(json.dumps(info, indent=2, sort_keys=False))
        return EXIT_OK
    print(
        f"{info['name']}: up {info['up_axis']}, {info['meters_per_unit']:g} m/unit, {len(info['joints'])} joints, {len(info['parts'])} parts, {len(info['poses'])} poses"
    )
    print("joints:")
    for j in _tree_order(info["joints"]):
        band = ""
        if info["smooth"] is not None and j["skinning"] == "smooth":
            width = info["smooth"]["band_width"].get(j["name"])
            band = f"  smooth (band {width:.4g})" if width is not None else "  smooth (no seam to blend)"
        print(f"  {'  ' * j['depth']}{j['name']}  length {j['length']:.4g}  {_fmt_limits(j)}{band}")
    print("parts:")
    for p in info["parts"]:
        shape = p["shape"]
        params = ", ".join(f"{k} {v}" for k, v in shape.items() if k != "type")
        print(f"  {p['name']}  on {p['bone']}: {shape['type']} ({params})")
    smooth = info["smooth"]
    if smooth is None:
        print("skinning: rigid (every vertex follows one joint)")
    else:
        print(
            f"skinning: smooth at {len(smooth['joints'])} joints: {smooth['blended_vertices']} of {smooth['vertices']} "
            f"vertices blend up to {smooth['max_influences']} joints ({smooth['triangles']} triangles)"
        )
    print("poses:")
    print("  rest (time 0)")
    for pose in info["poses"]:
        moved = ", ".join(pose["rotations"]) or "nothing"
        print(f"  {pose['name']} (time {pose['time_code']}): moves {moved}")
    return EXIT_OK
