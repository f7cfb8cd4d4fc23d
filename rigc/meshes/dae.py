"""Collada (.dae), the visual meshes of most ROS robots, read with pycollada: the scene flattened.

What is read: the scene's geometry instances, each placed by its node transforms composed down
the hierarchy (pycollada's bound geometry), triangles, polylists and polygons (triangulated by
pycollada), every coordinate scaled by the file's `<unit meter=...>` into metres (ROS, Blender
and SolidWorks write metres or millimetres). A file with no scene gives every geometry once,
untransformed. A node transform with a negative determinant (a mirror) reverses its triangles'
winding so the surface keeps facing outwards. Each geometry instance is its own body (vertices
are merged within it only).

Not applied: `<up_axis>` (ROS tools read the coordinates as stored; a Z_UP file is noted).
Only geometry: materials, images, lights, cameras, controllers and animations are ignored, and
no other file is opened (pycollada's loader for referenced files is given one that refuses).
"""

from __future__ import annotations

import io
import re
import warnings

import numpy as np

from rigc.meshes import base


def read_dae(data: bytes) -> base.RawMesh:
    import collada  # heavy (lxml, dateutil): only when a .dae part is read
    from collada.common import DaeError

    head = data[:4096].lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head.startswith(b"<"):
        raise base.fail(f"the file is not a Collada file: it is not XML{base.looks_like(data, 'Collada')}")
    with warnings.catch_warnings():  # pycollada builds np.matrix objects (PendingDeprecationWarning)
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        return _read(collada, DaeError, data)


def _read(collada, DaeError, data: bytes) -> base.RawMesh:
    notes = []
    data, trailing = _through_root_end(data)
    if trailing:
        notes.append(
            f"the file goes on for {base.plural(trailing, 'byte')} after its closing </COLLADA>; "
            "rigc read the document up to it and ignored the rest"
        )
    try:
        doc = collada.Collada(
            io.BytesIO(data),
            ignore=[collada.common.DaeUnsupportedError, collada.common.DaeBrokenRefError],
            aux_file_loader=_no_other_file,
        )
    except (DaeError, ValueError, KeyError, IndexError, SyntaxError) as exc:  # lxml's are SyntaxErrors
        raise base.fail(f"the file is not a valid Collada file: {_short(exc)}") from None
    unit = float(doc.assetInfo.unitmeter or 1.0) if doc.assetInfo is not None else 1.0
    if not (np.isfinite(unit) and unit > 0):
        raise base.fail(f"the file's <unit meter> is {unit:g}; it must be a positive number")
    if unit != 1.0:
        notes.append(f"coordinates scaled by the file's unit ({unit:g} m) into metres")
    up = doc.assetInfo.upaxis if doc.assetInfo is not None else None
    if up not in (None, "Y_UP"):
        notes.append(f"the file says {up}; coordinates are read as stored (no axis conversion)")
    verts, faces, bodies = [], [], []
    offset = 0
    try:
        instances = _instances(doc)
        for body, (geometry_primitives, det) in enumerate(instances):
            for prim in geometry_primitives:
                tris = _triangles(prim)
                if tris is None:
                    continue
                v, t = tris
                if det < 0:
                    t = t[:, ::-1]
                verts.append(v * unit)
                faces.append(t + offset)
                bodies.append(np.full(len(t), body))
                offset += len(v)
                base.check_counts(offset, sum(len(f) for f in faces))
    except DaeError as exc:
        raise base.fail(f"the file's geometry cannot be read: {_short(exc)}") from None
    if not faces:
        raise base.fail("the file is empty: its scene has no triangles", no_volume=True)
    return base.finish(
        np.concatenate(verts),
        np.concatenate(faces),
        notes,
        where_vertex=lambda i: f"vertex {i:,} (after node transforms)",
        bodies=np.concatenate(bodies),
    )


def _through_root_end(data: bytes) -> tuple[bytes, int]:
    """(the document up to its closing </COLLADA>, how many bytes other than white space came
    after it). XML allows only comments there, and lxml refuses the whole file otherwise, yet
    real files have more: ros-industrial's KUKA LBR iiwa 14 base_link.dae goes on for 55 lines
    (78 kB of another version's polylists) after its end."""
    end = data.find(b"</COLLADA>")
    if end < 0:
        return data, 0
    end += len(b"</COLLADA>")
    rest = data[end:]
    if not rest.strip() or rest.lstrip().startswith(b"<!--"):
        return data, 0
    return data[:end], len(rest)


def _instances(doc) -> list:
    """(primitives, determinant of the placing matrix) per geometry instance of the scene."""
    if doc.scene is not None:
        out = []
        for bound in doc.scene.objects("geometry"):
            det = float(np.linalg.det(np.asarray(bound.matrix, dtype=np.float64)[:3, :3]))
            out.append((list(bound.primitives()), det))
        return out
    return [(list(g.primitives), 1.0) for g in doc.geometries]


def _triangles(prim) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices, triangles) of a triangle set, polylist or polygons; None for lines."""
    kind = type(prim).__name__
    if "Line" in kind:
        return None
    if "Triangle" not in kind:  # polylists and polygons
        prim = prim.triangleset()
    if getattr(prim, "vertex", None) is None or prim.vertex_index is None:
        return None
    v = np.asarray(prim.vertex, dtype=np.float64).reshape(-1, 3)
    idx = np.asarray(prim.vertex_index, dtype=np.int64).reshape(-1, 3)
    if len(idx) and (idx.min() < 0 or idx.max() >= len(v)):
        raise base.fail(f"a triangle uses vertex {int(idx.max()):,}, but the source has {len(v):,}")
    return v, idx


def _no_other_file(name: str):
    """pycollada asks for referenced files (images, external documents): none is opened."""
    return None


def _short(exc: Exception) -> str:
    """pycollada's message without its class names ("DaeMalformedError: XML Parsing Error: x")."""
    text = " ".join(str(exc).split())
    text = re.sub(r"^(Dae\w*Error: |XML Parsing Error: )+", "", text) or "unreadable XML"
    return text if len(text) <= 160 else text[:157] + "..."


FORMAT = base.Format(
    {
        ".dae": "Collada (XML), read with pycollada: the scene's node transforms and the file's "
        "<unit meter> are applied (coordinates in metres), <up_axis> is not (coordinates as stored)."
    },
    read_dae,
)
