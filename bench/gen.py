"""Synthetic rigs for the benchmark: centipedes of capsules at a chosen input triangle count.

A centipede has a spine chain of `n_seg` joints along +Z and, on every spine joint, a left and
a right leg of two joints (hip, knee): 5 joints and 5 capsule parts per segment. Every part
overlaps its parent's (legs start inside the spine, knees inside the thigh), so the union is
one connected shell. Radii alternate along the spine and every capsule is turned about its own
axis by a different angle, so neighbouring tessellations never coincide exactly.

Input triangles = the sum over parts of their tessellated triangle counts (what manifold3d
builds for each capsule before the union); `segments` is chosen to hit a target count.

    .venv/bin/python bench/gen.py [--out build/bench]   # writes every spec, prints counts
"""

from __future__ import annotations

import argparse
from functools import cache
from pathlib import Path

import yaml

# name -> (spine segments, target input triangles); parts = 5 * spine segments
SIZES: dict[str, tuple[int, int]] = {
    "10k": (4, 10_000),
    "100k": (40, 100_000),
    "1m": (120, 1_000_000),
}
VALIDATE_SEGMENTS = 100  # the 500-joint spec for validation timing

SPINE_LENGTH = 1.0
SPINE_RADII = (0.30, 0.27)  # alternating along the spine
THIGH = ((0.7, -0.35, 0.0), 0.12)  # (tail offset, radius)
SHIN = ((0.15, -0.55, 0.0), 0.09)
SEGMENT_RANGE = range(8, 129)


@cache
def capsule_triangles(segments: int) -> int:
    """Triangles manifold3d makes for one capsule part (the same hull as rigc.geometry.parts)."""
    from manifold3d import Manifold

    ball = Manifold.sphere(0.1, max(3, segments))
    return Manifold.batch_hull([ball.translate((0.0, -0.5, 0.0)), ball.translate((0.0, 0.5, 0.0))]).num_tri()


def expected_triangles(n_seg: int, spine_segments: int, leg_segments: int) -> int:
    return n_seg * capsule_triangles(spine_segments) + 4 * n_seg * capsule_triangles(leg_segments)


def choose_segments(n_seg: int, target: int) -> tuple[int, int]:
    """(spine, leg) segments whose total triangle count is nearest `target`.

    Among equally near choices, the one with the spine about 1.5x finer than the legs (it is
    2.5x thicker) wins, so the mesh density is roughly even.
    """
    best = None
    for leg in SEGMENT_RANGE:
        for spine in SEGMENT_RANGE:
            err = abs(expected_triangles(n_seg, spine, leg) - target) / target
            key = (round(err, 3), abs(spine - 1.5 * leg))
            if best is None or key < best[0]:
                best = (key, (spine, leg))
    assert best is not None
    return best[1]


def centipede(
    n_seg: int,
    spine_segments: int = 32,
    leg_segments: int = 24,
    name: str | None = None,
    distinct: bool = False,
) -> dict:
    """The spec (plain data, as YAML would load it) of an n_seg-segment centipede.

    By default the legs repeat (as a centipede's do), so rigc builds each distinct capsule once.
    `distinct=True` tapers the body and makes left and right differ slightly, so every part is
    a different capsule (the worst case for the part stage); triangle counts are unchanged.
    """
    skeleton: list[dict] = []
    parts: list[dict] = []
    spine_dof = {"x": [-20, 20], "y": [-10, 10], "z": [-30, 30]}
    leg_dof = {"x": [-45, 45], "z": [-30, 30]}
    walk: dict[str, list[float]] = {}
    for i in range(n_seg):
        s = f"s{i:03d}"
        joint: dict = {"name": s}
        if i == 0:
            joint["at"] = [0.0, 1.0, 0.0]
        else:
            joint["parent"] = f"s{i - 1:03d}"
            joint["at"] = [0.0, 0.0, SPINE_LENGTH]
        if i == n_seg - 1:
            joint["tail"] = [0.0, 0.0, SPINE_LENGTH]
        joint["dof"] = _copy(spine_dof)
        skeleton.append(joint)
        taper = 1.0 - 0.3 * i / max(n_seg, 1) if distinct else 1.0
        parts.append(
            _capsule(s, SPINE_RADII[i % 2] * taper + _nudge(parts, distinct), spine_segments, 7.0 + 13.0 * i)
        )
        walk[s] = [0.0, 0.0, 5.0 if i % 2 else -5.0]
        for side, sign in (("l", 1.0), ("r", -1.0)):
            (tx, ty, tz), thigh_r = THIGH
            (kx, ky, kz), shin_r = SHIN
            hip, knee = f"{s}_hip_{side}", f"{s}_knee_{side}"
            skeleton.append(
                {
                    "name": hip,
                    "parent": s,
                    "at": [sign * 0.1, 0.0, 0.5 * SPINE_LENGTH],
                    "tail": [sign * tx, ty, tz],
                    "dof": _copy(leg_dof),
                }
            )
            skeleton.append(
                {
                    "name": knee,
                    "parent": hip,
                    "at": [sign * tx, ty, tz],
                    "tail": [sign * kx, ky, kz],
                    "dof": _copy(leg_dof),
                }
            )
            side_scale = taper * (1.0 if sign > 0 or not distinct else 0.9937)
            parts.append(
                _capsule(
                    hip,
                    thigh_r * side_scale + _nudge(parts, distinct),
                    leg_segments,
                    3.0 + 11.0 * i + (0 if sign > 0 else 5.0),
                )
            )
            parts.append(
                _capsule(
                    knee,
                    shin_r * side_scale + _nudge(parts, distinct),
                    leg_segments,
                    5.0 + 17.0 * i + (0 if sign > 0 else 3.0),
                )
            )
            swing = 20.0 if (i + (sign > 0)) % 2 else -20.0
            walk[hip] = [swing, 0.0, 0.0]
    return {
        "rigc": 1,
        "name": name or f"centipede{n_seg}",
        "up_axis": "Y",
        "meters_per_unit": 1.0,
        "skeleton": skeleton,
        "parts": parts,
        "poses": {"walk": walk},
    }


def _nudge(parts: list, distinct: bool) -> float:
    """A radius offset unique to the next part (1e-6 per part index), so no two coincide."""
    return len(parts) * 1e-6 if distinct else 0.0


def _copy(dof: dict) -> dict:
    """A fresh copy, so the YAML has no anchors or aliases."""
    return {axis: list(lim) for axis, lim in dof.items()}


def _capsule(bone: str, radius: float, segments: int, turn: float) -> dict:
    return {
        "bone": bone,
        "capsule": {"radius": round(radius, 9)},
        "rotate": [0.0, round(turn % 90.0, 3), 0.0],
        "segments": segments,
    }


def write_spec(data: dict, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# generated by bench/gen.py: a synthetic centipede for rigc's benchmark\n"
    text += yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=200)
    path.write_text(text, encoding="utf-8")
    return path


def size_spec(size: str) -> tuple[dict, dict]:
    """(spec data, facts) for one of SIZES."""
    n_seg, target = SIZES[size]
    spine, leg = choose_segments(n_seg, target)
    data = centipede(n_seg, spine, leg, name=f"centipede_{size}")
    facts = {
        "size": size,
        "segments_spine": spine,
        "segments_leg": leg,
        "joints": len(data["skeleton"]),
        "parts": len(data["parts"]),
        "target_triangles": target,
        "expected_triangles": expected_triangles(n_seg, spine, leg),
    }
    return data, facts


def size_spec_distinct(size: str) -> dict:
    """The same rig as `size_spec(size)` with every capsule different (see `centipede`)."""
    n_seg, target = SIZES[size]
    spine, leg = choose_segments(n_seg, target)
    return centipede(n_seg, spine, leg, name=f"centipede_{size}_distinct", distinct=True)


def size_spec_smooth(size: str) -> dict:
    """The same rig as `size_spec(size)` with `skinning: smooth` (the smooth-skinning bench)."""
    data, _ = size_spec(size)
    return {**data, "name": f"centipede_{size}_smooth", "skinning": "smooth"}


def write_size(size: str, out: Path) -> tuple[Path, dict]:
    data, facts = size_spec(size)
    write_spec(size_spec_distinct(size), Path(out) / f"centipede_{size}_distinct.yaml")
    write_spec(size_spec_smooth(size), Path(out) / f"centipede_{size}_smooth.yaml")
    return write_spec(data, Path(out) / f"centipede_{size}.yaml"), facts


def write_validation_spec(out: Path) -> Path:
    """The 500-joint (and 500-part) spec used for validation timing."""
    data = centipede(VALIDATE_SEGMENTS, name="centipede_validate")
    assert len(data["skeleton"]) == 500
    return write_spec(data, Path(out) / "centipede_500_joints.yaml")


MESH_RIG_PARTS = 10
MESH_RIG_TRIANGLES = 500_000


def ellipsoid_mesh(rings: int, sectors: int, radii: tuple[float, float, float], turn: float):
    """(points (V, 3) float32, faces (F, 3) int32) of a closed, outward-wound UV ellipsoid
    centred at the origin, long along +Y, turned `turn` degrees about Y: 2 * sectors * (rings - 1)
    triangles (pole fans plus split quads)."""
    import numpy as np

    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]  # ring latitudes, poles excluded
    phi = np.linspace(0.0, 2.0 * np.pi, sectors, endpoint=False) + np.radians(turn)
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack(
        [
            radii[0] * st * np.cos(phi),
            np.broadcast_to(radii[1] * ct, (rings - 1, sectors)),
            radii[2] * st * np.sin(phi),
        ],
        axis=-1,
    ).reshape(-1, 3)
    points = np.vstack([[0.0, radii[1], 0.0], ring, [0.0, -radii[1], 0.0]]).astype(np.float32)
    south = len(points) - 1
    j = np.arange(sectors)
    nxt = (j + 1) % sectors
    faces = [np.stack([np.zeros(sectors, dtype=np.int64), 1 + nxt, 1 + j], axis=1)]  # north fan
    for r in range(rings - 2):
        a, b = 1 + r * sectors + j, 1 + r * sectors + nxt
        c, d = a + sectors, b + sectors
        faces += [np.stack([a, b, d], axis=1), np.stack([a, d, c], axis=1)]
    last = 1 + (rings - 2) * sectors
    faces.append(np.stack([np.full(sectors, south), last + j, last + nxt], axis=1))  # south fan
    return points, np.vstack(faces).astype(np.int32)


def write_ply(path: Path, points, faces) -> None:
    """A binary little-endian PLY of triangles (one numpy record array per element)."""
    import numpy as np

    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(points)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    records = np.zeros(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    records["n"], records["v"] = 3, faces
    path.write_bytes(header.encode("ascii") + np.asarray(points, dtype="<f4").tobytes() + records.tobytes())


def mesh_rig(
    out: Path, parts: int = MESH_RIG_PARTS, triangles: int = MESH_RIG_TRIANGLES
) -> tuple[dict, dict]:
    """(spec data, facts) of a tentacle: a chain of `parts` bones, each with one mesh part, a
    UV ellipsoid of ~triangles / parts triangles (binary PLY in out/meshes/) overlapping its
    neighbours; each ellipsoid is turned differently so no two tessellations line up."""
    sectors = max(8, int(round((triangles / parts / 2.0) ** 0.5)))
    rings = max(3, int(round(triangles / parts / (2.0 * sectors))) + 1)
    meshes = Path(out) / "meshes"
    meshes.mkdir(parents=True, exist_ok=True)
    skeleton, part_list, total = [], [], 0
    for k in range(parts):
        name = f"t{k:02d}"
        joint: dict = {"name": name, "at": [0.0, 1.0, 0.0]}  # root: 1 up; others: 1 along the parent
        if k:
            joint["parent"] = f"t{k - 1:02d}"
        if k == parts - 1:
            joint["tail"] = [0.0, 1.0, 0.0]
        joint["dof"] = {"x": [-30, 30], "z": [-30, 30]}
        skeleton.append(joint)
        radius = 0.35 - 0.015 * k
        points, faces = ellipsoid_mesh(rings, sectors, (radius, 0.75, radius * 0.9), 7.0 + 13.0 * k)
        write_ply(meshes / f"{name}.ply", points, faces)
        total += len(faces)
        part_list.append({"bone": name, "mesh": {"file": f"meshes/{name}.ply"}, "at": [0.0, 0.5, 0.0]})
    data = {
        "rigc": 1,
        "name": "tentacle_mesh",
        "up_axis": "Y",
        "meters_per_unit": 1.0,
        "skeleton": skeleton,
        "parts": part_list,
        "poses": {"curl": {f"t{k:02d}": [20.0, 0.0, 0.0] for k in range(parts)}},
    }
    return data, {"parts": parts, "triangles": total, "rings": rings, "sectors": sectors}


def write_mesh_rig(out: Path) -> tuple[Path, dict]:
    data, facts = mesh_rig(Path(out))
    return write_spec(data, Path(out) / "tentacle_mesh.yaml"), facts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/bench", help="folder for the specs")
    args = ap.parse_args()
    for size in SIZES:
        path, facts = write_size(size, Path(args.out))
        print(f"{path}: {facts}")
    print(write_validation_spec(Path(args.out)))
    print(write_mesh_rig(Path(args.out)))


if __name__ == "__main__":
    main()
