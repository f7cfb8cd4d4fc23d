"""Mesh files of mesh parts: read by extension, checked to be a closed solid, kept in the model.

The front end reads every mesh part (so `rigc validate` rejects exactly what `rigc compile`
would). A spec without mesh parts must not pay for numpy and the readers, so this module is
light and loads `files` and `solid` by name on first use, like the CLI loads its commands.
Modules: `files` (by extension: `obj`, `stl`, `ply`, `off`, `gltf`, over `base`), `solid`
(merging, `weld`, closed/manifold/winding checks, orientation).
"""

from __future__ import annotations

import importlib
from pathlib import Path

from rigc.frontend.context import SpecContext
from rigc.frontend.yaml_source import Path_
from rigc.model import MeshData

SUPPORTED = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")

FORMAT_NOTES = {
    ".obj": "Wavefront OBJ (text). No units or axes in the format: coordinates are model units "
    "in the frame the spec's `space` names. Only v and f are read; .mtl and textures are never opened.",
    ".stl": "STL, ASCII or binary. No units (3D printing tools assume millimetres; rigc does not): "
    "coordinates are model units. Every triangle stands alone; duplicates are merged by solid_mesh.",
    ".ply": "PLY, ascii or binary (either byte order). No units: coordinates are model units. "
    "Reads vertex x/y/z and face vertex_indices (or vertex_index).",
    ".off": "OFF (text). No units: coordinates are model units. Colours are ignored.",
    ".glb": "Binary glTF 2.0. glTF is Y-up and in metres; rigc applies the node transforms and "
    "nothing else (no axis or unit conversion): model units are metres if the rig's are.",
    ".gltf": "glTF 2.0 JSON; buffers must be embedded (data: URIs): a separate .bin is refused. "
    "Y-up, metres, as for .glb.",
}

_HINTS = {
    ".fbx": "export the part as .glb or .obj",
    ".blend": "export the part from Blender as .glb or .obj",
    ".dae": "export the part as .glb or .obj",
    ".3ds": "export the part as .glb or .obj",
    ".usd": "export the part as .glb or .obj",
    ".usda": "export the part as .glb or .obj",
    ".usdc": "export the part as .glb or .obj",
    ".usdz": "export the part as .glb or .obj",
    ".3mf": "export the part as .stl or .obj",
    ".step": "tessellate it in your CAD tool and export .stl",
    ".stp": "tessellate it in your CAD tool and export .stl",
}


def unsupported_message(ext: str) -> str:
    """What to say of a mesh file rigc does not read, and what to export instead."""
    hint = _HINTS.get(ext)
    text = f"'{ext}' files are not supported; rigc reads {', '.join(SUPPORTED)}"
    return f"{text}: {hint}" if hint else text


def read_part_mesh(
    ctx: SpecContext, where: Path_, file: Path, label: str, weld: float | None
) -> MeshData | None:
    """Read and check one part's mesh file; on a defect, report it at `where` (the spec's `file`
    value) as '<label>: <what is wrong>' and return None. Notes of the reader (polygons
    ear-clipped, lines skipped) and an inside-out mesh turned outward are warnings."""
    files = importlib.import_module("rigc.frontend.meshes.files")
    solid = importlib.import_module("rigc.frontend.meshes.solid")
    try:
        raw = files.read_mesh(file)
        checked = solid.solid_mesh(raw, weld)
    except files.MeshFileError as exc:
        ctx.error(where, "mesh-invalid", f"{label}: {exc}")
        return None
    for note in raw.notes:
        ctx.warning(where, "mesh-note", f"{label}: {note}")
    if checked.flipped:
        ctx.warning(where, "mesh-inverted", f"{label} is wound inside out; rigc turned it outward")
    return MeshData(checked.vertices, checked.faces)
