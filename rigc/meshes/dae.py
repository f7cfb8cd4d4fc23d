"""Collada (.dae), the visual meshes of most ROS robots, read with pycollada: the scene flattened.

What is read: the scene's geometry instances, each placed by its node transforms composed down
the hierarchy (pycollada's bound geometry), triangles, polylists and polygons (triangulated by
pycollada), every coordinate scaled by the file's `<unit meter=...>` into metres (ROS, Blender
and SolidWorks write metres or millimetres). A file with no scene gives every geometry once,
untransformed. A node transform with a negative determinant (a mirror) reverses its triangles'
winding so the surface keeps facing outwards. Each geometry instance is its own body (vertices
are merged within it only).

Not applied: `<up_axis>` (ROS tools read the coordinates as stored); it is noted, and a part
warns where it differs from the spec's up axis.
Only geometry: materials, images, lights, cameras, controllers and animations are ignored, and
no other file is opened (pycollada's loader for referenced files is given one that refuses).
"""

from __future__ import annotations

import io
import re
import warnings

import numpy as np

from rigc.meshes import base
from rigc.meshes.keys import UP_AXIS_NOTE


def read_dae(data: bytes) -> base.RawMesh:
    import collada  # heavy (lxml, dateutil): only when a .dae part is read
    from collada.common import DaeError

    head = data[:4096].lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head.startswith(b"<"):
        raise base.fail(f"the file is not a Collada file: it is not XML{base.looks_like(data, 'Collada')}")
    _refuse_nan(data)
    # pycollada builds np.matrix objects (PendingDeprecationWarning), and a file's infinities
    # make NaNs in its transforms (RuntimeWarnings): the checks below say what is wrong instead
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        return _read(collada, DaeError, data)


_FLOAT_ARRAY = re.compile(rb"<float_array\b([^>]*)>([^<]*)")
_NAN = re.compile(rb"(?i)(?<![\w.+-])[-+]?nan(?![\w.])")
_ARRAY_ID = re.compile(rb"\bid\s*=\s*[\"']([^\"']*)")


def _refuse_nan(data: bytes) -> None:
    """pycollada reads a NaN in a float array as 0 (so a part would be silently misshapen):
    refuse it as the other formats do. A regex over the arrays' text, not a second parse."""
    if b"nan" not in data.lower():  # 5 ms on a 3.6 MB file (a case-blind regex: 20 ms)
        return
    for match in _FLOAT_ARRAY.finditer(data):
        if _NAN.search(match.group(2)):
            raise base.fail(
                f"{_array_name(match.group(1))} holds 'nan', a coordinate that is not a finite number; "
                "fix or re-export the file"
            )


def _array_name(attributes: bytes) -> str:
    found = _ARRAY_ID.search(attributes)
    return f"float_array '{found.group(1).decode('utf-8', 'replace')}'" if found else "a float_array"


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
    # lxml's errors are SyntaxErrors; a reference to a missing element ends in pycollada as an
    # AttributeError or TypeError on None
    except (AttributeError, TypeError):
        raise base.fail(
            "the file is not a valid Collada file: an element refers to one it does not have "
            '(e.g. an <input source="#..."> naming no <source> or <vertices>)'
        ) from None
    except (DaeError, ValueError, KeyError, IndexError, SyntaxError) as exc:
        raise base.fail(f"the file is not a valid Collada file: {_short(exc)}") from None
    meter = doc.assetInfo.unitmeter if doc.assetInfo is not None else None
    unit = 1.0 if meter is None else float(meter)  # (not `or`: a unit of 0 is an error, not 1)
    if not (np.isfinite(unit) and unit > 0):
        raise base.fail(f"the file's <unit meter> is {unit:g}; it must be a positive number")
    if unit != 1.0:
        notes.append(f"coordinates scaled by the file's unit ({unit:g} m) into metres")
    up = doc.assetInfo.upaxis if doc.assetInfo is not None else None
    if up is not None:  # (rigc.frontend.mesh_parts says it only where it differs from the spec's)
        notes.append(UP_AXIS_NOTE.format(up))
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
    if not all(np.isfinite(v).all() for v in verts):
        _refuse_float32_overflow(data)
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


def _refuse_float32_overflow(data: bytes) -> None:
    """pycollada reads float arrays as float32, so a value past 3.4e38 comes out infinite: name
    it as the file writes it (the rare path, after a failed check: each array parsed again)."""
    for match in _FLOAT_ARRAY.finditer(data):
        values = np.array(match.group(2).split(), dtype=np.float64)
        big = np.flatnonzero(~(np.abs(values) <= base.MAX_COORDINATE))
        if len(big):
            raise base.fail(
                f"{_array_name(match.group(1))} holds {values[big[0]]:g}; rigc reads coordinates up to "
                f"{base.MAX_COORDINATE:g} in size"
            )


def _instances(doc) -> list:
    """(primitives, determinant of the placing matrix) per geometry instance of the scene."""
    if doc.scene is not None:
        out = []
        for bound in doc.scene.objects("geometry"):
            matrix = np.asarray(bound.matrix, dtype=np.float64)
            if not np.isfinite(matrix).all():
                raise base.fail(
                    "a node's transform holds a value that is not a finite number; fix the node's "
                    "<matrix>, <translate>, <rotate> or <scale>"
                )
            det = float(np.linalg.det(matrix[:3, :3]))
            out.append((list(bound.primitives()), det))
        return out
    return [(list(g.primitives), 1.0) for g in doc.geometries]


def _triangles(prim) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices, triangles) of a triangle set, polylist or polygons; None for lines."""
    kind = type(prim).__name__
    if "Line" in kind:
        return None
    if getattr(prim, "vertex", None) is None or prim.vertex_index is None:
        return None
    v = np.asarray(prim.vertex, dtype=np.float64).reshape(-1, 3)
    corners = np.asarray(prim.vertex_index, dtype=np.int64).reshape(-1)
    if len(corners) and (corners.min() < 0 or corners.max() >= len(v)):
        bad = int(corners.min()) if corners.min() < 0 else int(corners.max())
        raise base.fail(
            f"a {_noun(kind)} uses vertex {bad:,}, but the source has {len(v):,} (0 to {len(v) - 1:,})"
        )
    if "Triangle" in kind:
        return v, corners.reshape(-1, 3)
    # polylists and polygons: triangulated here, as polygons of the other formats are (fanned,
    # or ear-clipped when concave), after checking <vcount> against <p>: pycollada's own
    # fanning sized arrays by a wrong vcount (1e9: 24 GB) or failed on a negative one
    counts = np.asarray(getattr(prim, "original", prim).vcounts, dtype=np.int64).reshape(-1)
    if len(counts) and counts.min() < 3:
        k = int(np.argmax(counts < 3))
        raise base.fail(
            f"polygon {k:,} of a <{_noun(kind)}> has {int(counts[k])} corners (<vcount>); a polygon needs at least 3"
        )
    if int(counts.sum()) != len(corners):
        raise base.fail(
            f"a <{_noun(kind)}>'s <vcount> adds up to {int(counts.sum()):,} corners, but its <p> holds {len(corners):,}"
        )
    base.check_counts(len(v), int((counts - 2).sum()))
    faces, _ = base.triangulate(v, corners, counts)
    return v, faces


def _noun(kind: str) -> str:
    return "polylist" if "Polylist" in kind else "polygons" if "Polygon" in kind else "triangles"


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
