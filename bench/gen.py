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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/bench", help="folder for the specs")
    args = ap.parse_args()
    for size in SIZES:
        path, facts = write_size(size, Path(args.out))
        print(f"{path}: {facts}")
    print(write_validation_spec(Path(args.out)))


if __name__ == "__main__":
    main()
